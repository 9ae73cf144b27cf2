"""The replay report's last section: how it was made (command, packages, files and their hashes,
parameter values and restraints as run), from the provenance that metrics.json holds too."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..evaluation import RecordingReplay
from ._report_markdown import fence, md_code, md_text


def provenance_markdown(prov: dict[str, Any], results: list[RecordingReplay]) -> list[str]:
    """The section "How this report was made" from metrics.json's provenance and the recordings' restraints."""
    md = ["## How this report was made", "",
          "Everything needed to reproduce it; metrics.json holds the same under `provenance` and per recording "
          "under `restraints`.", ""]
    if prov.get("command"):
        command = " ".join(prov["command"].split())
        ticks = fence(command, at_least=3)
        md += [f"{ticks}sh", command, ticks, ""]
    pk = prov["packages"]
    md += ["| | |", "|---|---|",
           "| packages | " + ", ".join(f"{k} {v}" for k, v in pk.items() if v) + " |",
           f"| ISO/TS 18571 | {prov['iso18571']} |",
           f"| model, drive | {prov['model']}, {prov.get('drive') or '–'} |",
           "| overrides (--set) | " + (", ".join(f"`{k}={v}`" for k, v in prov["overrides"].items()) or "none") + " |"]
    for f in prov["parameter_set_files"]:
        md.append(f"| parameter-set file | {md_code(f['path'])} sha256 `{f['sha256']}` |")
    md.append(f"| model constants | {md_code(prov['model_yaml']['path'])} sha256 `{prov['model_yaml']['sha256']}` |")
    for r in prov["recordings"]:
        md.append(f"| recording | {md_code(r['path'])} sha256 `{r['sha256']}` |")
    md.append("")
    if prov["parameter_sets"]:
        keys = list(prov["parameter_sets"][0]["values"])
        units = prov["parameter_sets"][0]["units"]
        md += ["Parameter values as run:", "",
               "| set | file | " + " | ".join(f"{k} [{units[k]}]" for k in keys) + " |",
               "|---|---|" + "---|" * len(keys)]
        for ps in prov["parameter_sets"]:
            md.append(f"| {md_text(ps['label'])} | {md_text(Path(ps['file'].split(' ')[0]).name)}:{md_text(ps['name'])} | "
                      + " | ".join(f"{ps['values'][k]:.6g}" for k in keys) + " |")
        md.append("")
    md += ["Restraints as run (per recording: its belt, the ERR settings after the recording's metadata and "
           "--set):", "", "| recording | belt | lock accel. [m/s²] | film-spool slack [m] | ERR | ERR force [N] "
           "| ERR activation [s] | ERR ramp [N/s] | ERR duration [s] |", "|---|---|---|---|---|---|---|---|---|"]
    for rec in results:
        if not rec.configs:
            continue
        c = rec.configs[0]
        act = "signal" if math.isnan(c.err.activation_time) else f"{c.err.activation_time:g}"
        md.append(f"| {md_text(rec.name)} | {c.belt_kind} | {c.belt.lock_acceleration:g} | {c.belt.film_spool_slack:g} | "
                  f"{'on' if c.err.enabled else 'off'} | {c.err.peak_force:g} | {act} | {c.err.ramp_slope:g} | "
                  f"{c.err.duration:g} |")
    md.append("")
    return md


__all__ = ["provenance_markdown"]
