"""The parameter-set file `occupant tune` writes: merge, provenance, render, atomic write.

A file-format concern apart from the search itself (occupant_ros.tuning.search): tuned
sets replace same-named sets of the base file, a `provenance` mapping records
how every set was obtained, and the text is validated with
parse_parameter_sets before it atomically replaces the output.
"""

from __future__ import annotations

import copy
import datetime as _dt
from pathlib import Path
from typing import Any

import yaml

from .. import __version__
from ..config import MODELS, parse_parameter_sets
from ..errors import OutputError, TuningError
from ..loading import parse_yaml, read_yaml
from ..outputs import write_text_atomic
from ._objective import WINDOW_BEFORE_ONSET_S
from ._result import TuningResult


def read_base(path: Path) -> dict[str, Any]:
    tree = read_yaml(path, error=TuningError)
    parse_parameter_sets(tree)  # the base must itself be valid (ConfigError naming the key otherwise)
    return tree


def merged_tree(base: dict[str, Any], result: TuningResult, base_path: Path) -> dict[str, Any]:
    """Base file with the tuned sets replacing same-named sets of the model, plus provenance."""
    tree = copy.deepcopy(base)
    model = result.model
    sets = dict(tree.get(model) or {})
    for ts in result.sets:
        sets[ts.name] = dict(ts.values)
    tree[model] = sets
    prov = tree.get("provenance") if isinstance(tree.get("provenance"), dict) else {}
    prov = copy.deepcopy(prov)
    date = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    run_id = f"{model}-{result.target}-seed{result.seed}-{date}"
    s = result.settings
    run_info = {
        "tool": f"occupant tune (occupant_ros {__version__})",
        "package_version": __version__,
        "date_utc": date,
        "recordings": [{"file": r.path.name, "sha256": r.sha256} for r in result.recordings],
        "target": result.target,
        "seed": result.seed,
        "swarm": {
            "particles": s.particles, "iterations": s.iterations, "evaluations_per_set": s.particles * s.iterations,
            "c1": s.c1, "c2": s.c2, "chi": round(s.chi, 6), "vmax_fraction_of_range": s.vmax_fraction,
            "bounds_handling": "clip to the bound and zero that velocity component",
            "search_bounds": {k: list(v) for k, v in result.bounds.items()},
        },
        "objective": {
            "definition": "sum of w * RMSE / peak|reference| over time traces and |rfft|/n spectra (docs/tuning.md)",
            "window": f"manoeuvre onset - {WINDOW_BEFORE_ONSET_S} s to the end of the references, reference time step",
            "weights_source": "thesis Table 3.4" if model == "single" else "thesis Table 3.5",
            "weights_used": {f"{ch} {term}": round(w, 6) for (ch, term), w in sorted(result.weights.items())},
            "dropped_channels": dict(result.dropped) or "none",
        },
        "candidates_tuned": result.candidates,
        "wall_time_s": round(result.seconds, 1),
        "reference_note": "bundled recordings are reconstructions (docs/recording-convention.md), not measured data",
    }
    mp = prov.get(model) if isinstance(prov.get(model), dict) else {}
    runs = dict(mp.get("runs") or {}) if isinstance(mp.get("runs"), dict) else {}
    set_prov = dict(mp.get("sets") or {}) if isinstance(mp.get("sets"), dict) else {}
    runs[run_id] = run_info
    for ts in result.sets:
        set_prov[ts.name] = {
            "run": run_id,
            "target": ts.target,
            "objective": round(ts.objective, 6),
            "initial_swarm_best": round(ts.initial_best, 6),
            "rmse": {ch: round(v, 6) for ch, v in ts.rmse.items()},
            "spectrum_rmse": {ch: round(v, 8) for ch, v in ts.spectrum_rmse.items()},
            "peak_head_x_m": round(ts.peak_head_x_m, 5),
        }
    set_prov = {k: v for k, v in set_prov.items() if k in sets}
    used_runs = {v.get("run") for v in set_prov.values() if isinstance(v, dict)}
    runs = {k: v for k, v in runs.items() if k in used_runs}
    for name in sets:
        if name not in set_prov:
            set_prov[name] = {"run": None, "note": f"not tuned; kept from {base_path.name}"}
    prov[model] = {"units": "rmse in m (displacement) and N (belt force)", "runs": runs, "sets": set_prov}
    tree["provenance"] = prov
    # a family written by `occupant calibrate` has one run for the whole family (no per-set entries)
    tuned_all = all(
        isinstance(prov.get(m), dict) and all(isinstance(v, dict) and v.get("run")
                                              for v in (prov[m].get("sets") or {}).values())
        for m in MODELS if m in tree
    )
    tree["status"] = "tuned" if tuned_all else f"partially tuned ({', '.join(m for m in MODELS if m in prov)})"
    tree["source"] = ("occupant tune: PSO [thesis §2.6, 3.4] against the bundled reconstructed recordings; see provenance"
                      if tuned_all else tree.get("source", ""))
    return tree


class _PlainDumper(yaml.SafeDumper):
    """Writes a value shared by two places twice instead of as an anchor and alias, which no reader accepts."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _flow(values: dict[str, Any]) -> str:
    return "{" + ", ".join(f"{k}: {v!r}" for k, v in values.items()) + "}"


def render_parameter_sets(tree: dict[str, Any]) -> str:
    """YAML text: header comment, then status/source/units/bounds, sets one per line, provenance last."""
    lines = [
        "# Muscle spring-damper and seat-width parameter sets (units below, search bounds thesis Tables 3.2/3.3).",
        "# Written by `occupant tune` or `occupant calibrate` (docs/tuning.md); `provenance` records how each set was obtained.",
    ]
    head = {k: tree[k] for k in ("status", "source", "units") if k in tree}
    lines.append(yaml.dump(head, Dumper=_PlainDumper, sort_keys=False, width=120).rstrip())
    lines.append("bounds:")
    for model, b in tree.get("bounds", {}).items():
        table = {"single": "  # thesis Table 3.2", "double": "  # thesis Table 3.3"}.get(model, "")
        lines.append(f"  {model}:{table}")
        lines += [f"    {k}: [{v[0]!r}, {v[1]!r}]" for k, v in b.items()]
    for model in MODELS:
        if model in tree:
            lines.append(f"{model}:")
            lines += [f"  {name}: {_flow(vals)}" for name, vals in tree[model].items()]
    if "provenance" in tree:
        lines.append(yaml.dump({"provenance": tree["provenance"]}, Dumper=_PlainDumper, sort_keys=False, width=120,
                               default_flow_style=None).rstrip())
    return "\n".join(lines) + "\n"


def write_parameter_sets(path: Path, tree: dict[str, Any]) -> None:
    """Validate, then atomically replace `path` (occupant_ros.outputs: never a link or special file)."""
    text = render_parameter_sets(tree)
    parse_parameter_sets(parse_yaml(text, "parameter sets"))  # the file we write must load; ConfigError otherwise
    try:
        write_text_atomic(path, text)
    except OutputError as exc:
        raise OutputError(f"--output {exc}") from None
