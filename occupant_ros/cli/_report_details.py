"""The replay report's details of one recording: its metadata, the metrics and ISO/TS 18571
sub-scores of every set and channel, what is assumed, its plots and its arc-length scores."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import quote

from ..evaluation import RecordingReplay
from ..evaluation.metrics_file import assumed_reference_keys
from ._report_markdown import fmt, md_code, md_text


def recording_markdown(rec: RecordingReplay, plots: list[Path]) -> list[str]:
    """One recording's section: what it is, how every set scored on every channel, what is assumed, its plots."""
    lines = _metadata_table(rec)
    diverged = [name for name, d in rec.diverged.items() if d]
    if diverged:
        lines += [f"**Diverged:** {', '.join(map(md_text, diverged))} (state left its valid range; "
                  "values after that are not usable).", ""]
    flagged = {c.name: assumed_reference_keys(rec, c.name) for c in rec.channels}
    lines += _metrics_table(rec, flagged) + _subscores_table(rec) + _assumed_notes(rec, flagged)
    for plot in plots:
        lines += [f"![{md_text(plot.stem)}]({quote(plot.name)})", ""]
    return lines


def _metadata_table(rec: RecordingReplay) -> list[str]:
    m = rec.metadata
    lines = [f"### {md_text(rec.name)}", ""]
    err = "none" if m.err_settings is None else (
        f"{m.err_settings.force_N:g} N, triggered {m.err_settings.trigger_before_onset_s:g} s before onset")
    lines += [
        "| | |", "|---|---|",
        f"| study / dataset | {md_text(m.study)} / {md_text(m.dataset_no) if m.dataset_no is not None else '–'} |",
        f"| manoeuvre, occupant, belt | {md_text(m.manoeuvre)}, {md_text(m.occupant)}, {md_text(m.belt)} (ERR: {err}) |",
        f"| subjects | {m.subjects.male} male, {m.subjects.female} female |",
        f"| corridor | {md_text(m.corridor_definition)} |",
        f"| onset | {m.onset_s:g} s after the first IMU stamp |",
        f"| sensor to hip | {', '.join(f'{v:g}' for v in m.sensor_to_hip_m)} m |",
        f"| seat-back angle | recorded {m.seat_back_angle_deg:g}°, model {rec.configured_back_angle_deg:g}° |",
        f"| samples | {rec.samples} over {rec.duration_s:.2f} s |",
        f"| reconstruction | {'yes' if m.reconstruction else 'no'} ({md_text(m.generator or 'no generator')}) |",
        "",
    ]
    return lines


def _metrics_table(rec: RecordingReplay, flagged: dict[str, list[str]]) -> list[str]:
    header = ["set"]
    for c in rec.channels:
        mark = " †" if flagged[c.name] else ""
        unit = "mm" if c.unit == "m" else "N"
        header += [f"{c.name}{mark} RMSE [{unit}]", f"peak err [{unit}]", "t-peak err [s]", "in corridor [%]", "ISO"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in rec.parameter_sets:
        row = [name]
        for c in rec.channels:
            mt = rec.metrics.get((name, c.name))
            scale = 1000.0 if c.unit == "m" else 1.0
            if mt is None:
                row += ["–"] * 5
                continue
            row += [fmt(mt.rmse, scale), fmt(mt.peak_error, scale), fmt(mt.time_of_peak_error_s, 1.0, 3),
                    fmt(mt.corridor_share, 100.0, 0), fmt(None if mt.iso is None else mt.iso.overall, 1.0, 3)]
        lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


def _subscores_table(rec: RecordingReplay) -> list[str]:
    lines = ["ISO/TS 18571 sub-scores (corridor / phase / magnitude / slope):", ""]
    header = ["set"] + [c.name for c in rec.channels]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in rec.parameter_sets:
        row = [name]
        for c in rec.channels:
            mt = rec.metrics.get((name, c.name))
            if mt is None or mt.iso is None:
                row.append("–" if mt is None else f"undefined ({mt.iso_note})")
            else:
                i = mt.iso
                row.append(f"{i.corridor:.2f} / {i.phase:.2f} / {i.magnitude:.2f} / {i.slope:.2f}")
        lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


def _assumed_notes(rec: RecordingReplay, flagged: dict[str, list[str]]) -> list[str]:
    lines: list[str] = []
    if any(flagged.values()):
        lines.append("† reference values marked **assumed** (not measured) in the recording's provenance:")
        lines.append("")
        for channel, keys in flagged.items():
            if keys:
                lines.append(f"- {channel}: " + ", ".join(md_code(k) for k in keys))
        lines.append("")
    other = sorted(k for k, p in rec.metadata.provenance.items()
                   if p.status == "assumed" and not k.startswith("reference."))
    if other:
        lines += ["Other assumed recording values: " + ", ".join(md_code(k) for k in other), ""]
    return lines


def arc_markdown(rec: RecordingReplay) -> list[str]:
    """The arc-length scores of one recording, if it carries arc-length corridors."""
    if not rec.arcs:
        return []
    md = ["Arc-length corridors (path y over x from the onset): share of the model path's length inside "
          "the corridor, mean distance from the characteristic path at equal arc-length share.", "",
          "| set | " + " | ".join(f"{r.body} inside [%] | {r.body} mean distance [mm]" for r in rec.arcs) + " |",
          "|---|" + "---|---|" * len(rec.arcs)]
    for name in rec.parameter_sets:
        cells = []
        for ref in rec.arcs:
            m = rec.arc_metrics.get((name, ref.body))
            cells += ["–", "–"] if m is None else [fmt(m.share_inside, 100.0, 0), fmt(m.mean_distance_m, 1000.0)]
        md.append(f"| {md_text(name)} | " + " | ".join(cells) + " |")
    return md + [""]


__all__ = ["arc_markdown", "recording_markdown"]
