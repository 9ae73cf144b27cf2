"""The replay report's first page: which set, how good, where not (the decision, the acceptance
table, the ranking, the grades per recording, the best set's shortfalls) and links to the plots."""

from __future__ import annotations

import math
from pathlib import Path
from urllib.parse import quote

import numpy as np

from ..evaluation import Acceptance, RecordingReplay, SetStanding, standings
from ..evaluation.rating import GRADES, grade
from ._report_markdown import anchor, fmt, md_text


def _plot_links(rec: RecordingReplay, plots: list[Path]) -> str:
    names = {"overview": "overview (input, belt force)", "head": "head", "t1": "T1", "chest": "chest",
             "belt_force": "belt force"}
    links = [f"[{names.get(p.stem[len(rec.name) + 1:], md_text(p.stem))}]({quote(p.name)})" for p in plots]
    return " · ".join(links + [f"[details](#{anchor(rec.name)})"])


def _mean(values: list[float], digits: int = 0) -> str:
    return fmt(float(np.mean(values)) if values else None, 1.0, digits)


def _decision(ranked: list[SetStanding]) -> list[str]:
    md = ["## Decision", ""]
    best = ranked[0] if ranked and ranked[0].ratings else None
    if best is None:
        return md + ["No channel could be rated (ISO/TS 18571 undefined everywhere); see the details below.", ""]
    total = len(best.ratings)
    worst = best.worst
    assert worst is not None
    md += [f"**Best set: {md_text(best.label)}**: mean ISO/TS 18571 rating {best.mean_iso:.3f} "
           f"(**{grade(best.mean_iso)}**) over {total} channel ratings in "
           f"{len({r for r, _, _ in best.ratings})} recording(s); good or excellent in "
           f"{best.count('good', 'excellent')} of {total}, poor in {best.count('poor')}. "
           f"Weakest: {worst[1]} in {md_text(worst[0])} ({worst[2]:.3f}, {grade(worst[2])}).", ""]
    same = [st.label for st in ranked if st.same_as == best.label]
    if same:
        md += [f"Same parameter values as {md_text(best.label)}, so the same results: "
               + ", ".join(map(md_text, same)) + ".", ""]
    others = [st for st in ranked[1:] if st.same_as is None and st.ratings]
    if others:
        gap = best.mean_iso - others[0].mean_iso
        md += [f"Next: {md_text(others[0].label)} ({others[0].mean_iso:.3f}), {gap:.3f} lower.", ""]
    return md


def _ranking_table(ranked: list[SetStanding]) -> list[str]:
    md = ["### Ranking of sets across recordings", "",
          "Sets with the same parameter values (the same set in two files) share a rank; the later ones "
          "say which set they equal.", "",
          r"| rank | set | mean ISO | grade | good+ / fair / poor | worst channel | mean \|peak err\| [mm] "
          r"| mean \|t-peak err\| [ms] | in corridor [%] |",
          "|---|---|---|---|---|---|---|---|---|"]
    for st in ranked:
        w = st.worst
        worst = f"{w[1]} in {md_text(w[0])} ({w[2]:.2f})" if w else "–"
        iso = st.mean_iso
        flag = f" (diverged in {', '.join(map(md_text, st.diverged))})" if st.diverged else ""
        if st.same_as is not None:
            flag += f" (same values as {md_text(st.same_as)})"
        rank = f"{st.rank}=" if st.same_as is not None or any(o.same_as == st.label for o in ranked) else str(st.rank)
        md.append(f"| {rank} | {md_text(st.label)}{flag} | {fmt(iso, 1.0, 3)} | "
                  f"{grade(iso) if math.isfinite(iso) else '–'} | "
                  f"{st.count('good', 'excellent')} / {st.count('fair')} / {st.count('poor')} | {worst} | "
                  f"{_mean(st.peak_errors_mm, 1)} | {_mean(st.timing_errors_ms)} | "
                  f"{fmt(float(np.mean(st.shares)) if st.shares else None, 100.0, 0)} |")
    return md + [""]


def _grades_table(ranked: list[SetStanding], results: list[RecordingReplay]) -> list[str]:
    md = ["### Grades per recording", "", "Mean ISO overall over the recording's rated channels, and its grade.", "",
          "| set | " + " | ".join(f"[{md_text(r.name)}](#{anchor(r.name)})" for r in results) + " |",
          "|---|" + "---|" * len(results)]
    for st in ranked:
        cells = []
        for rec in results:
            vals = [v for r, _, v in st.ratings if r == rec.name]
            cells.append(f"{np.mean(vals):.2f} {grade(float(np.mean(vals)))}" if vals else "–")
        md.append(f"| {md_text(st.label)} | " + " | ".join(cells) + " |")
    return md + [""]


def _shortfalls(best: SetStanding, results: list[RecordingReplay]) -> list[str]:
    md = [f"### {md_text(best.label)}: peak and timing errors, where it falls short", "",
          "| recording | channel | ISO | grade | reference peak | model peak | peak err | t-peak err [ms] "
          "| in corridor [%] | plots |", "|---|---|---|---|---|---|---|---|---|---|"]
    for rec in results:
        for ch in rec.channels:
            m = rec.metrics.get((best.label, ch.name))
            if m is None:
                continue
            scale, unit = (1000.0, "mm") if ch.unit == "m" else (1.0, "N")
            iso = None if m.iso is None else m.iso.overall
            g = grade(iso) if iso is not None else "undefined"
            mark = "**" if g in ("fair", "poor") else ""
            md.append(f"| {md_text(rec.name)} | {ch.name} | {mark}{fmt(iso, 1.0, 3)}{mark} | {mark}{g}{mark} | "
                      f"{fmt(m.peak_reference, scale)} {unit} | {fmt(m.peak_model, scale)} {unit} | "
                      f"{fmt(m.peak_error, scale)} {unit} | {fmt(m.time_of_peak_error_s, 1000.0, 0)} | "
                      f"{fmt(m.corridor_share, 100.0, 0)} | [plots](#{anchor(rec.name)}) |")
    return md + [""]


def acceptance_markdown(verdict: Acceptance) -> list[str]:
    """The acceptance rule's pass/fail table: per set and group, the share of recordings that pass."""
    rule = verdict.rule
    md = ["### Acceptance", "",
          f"ISO/TS 18571 overall rating from {rule.lead_s:g} s before the onset to the end of each reference; "
          f"a channel passes at ≥ {rule.channel_pass:g}, a group (one set's channel over the recordings) when "
          f"≥ {rule.group_share:.0%} of its recordings pass, a set when all its groups pass; a channel whose "
          "reference has no variation in the window is not rated, a diverged one fails. "
          f"**{'All sets pass' if verdict.passed else 'Not every set passes'}.**", "",
          "| set | verdict | " + " | ".join(dict.fromkeys(g.channel for g in verdict.groups)) + " |"]
    channels = list(dict.fromkeys(g.channel for g in verdict.groups))
    md.append("|---|---|" + "---|" * len(channels))
    by_key = {(g.set, g.channel): g for g in verdict.groups}
    for name in verdict.sets():
        cells = []
        for c in channels:
            g = by_key.get((name, c))
            if g is None or not g.judged():
                cells.append("–" if g is None else "not rated")
                continue
            ok = g.passes(rule)
            cells.append(f"{'pass' if g.passed(rule) else '**fail**'} {sum(ok)}/{len(ok)}")
        md.append(f"| {md_text(name)} | {'pass' if verdict.set_passed(name) else '**fail**'} | "
                  + " | ".join(cells) + " |")
    return md + [""]


def first_page(results: list[RecordingReplay], plots: dict[str, list[Path]],
               verdict: Acceptance | None = None) -> list[str]:
    """Which set, how good, where not: ranking, grades per recording, the best set's shortfalls."""
    ranked = standings(results)
    md = _decision(ranked)
    md += [f"ISO/TS 18571 grades of the overall rating: excellent > {GRADES[0][1]:.2f}, good > {GRADES[1][1]:.2f}, "
           f"fair > {GRADES[2][1]:.2f}, else poor. Ratings at 10 kHz against the reference mean over the "
           "evaluation window (onset to the end of the reference); docs/replay.md.", ""]
    if verdict is not None:
        md += acceptance_markdown(verdict)
    md += _ranking_table(ranked) + _grades_table(ranked, results)
    if ranked and ranked[0].ratings:
        md += _shortfalls(ranked[0], results)
    md += ["### Plots", ""]
    md += [f"- {md_text(rec.name)}: {_plot_links(rec, plots[rec.name])}" for rec in results]
    md.append("")
    return md


__all__ = ["acceptance_markdown", "first_page"]
