"""Model vs published figures for the configured families, and the requirements on the shipped ones.

Everything is computed by the model at call time from the configuration
(config/model.yaml + config/parameter_sets.yaml, or $OCCUPANT_ROS_CONFIG_DIR)
and compared with the published values of config/calibration_targets.yaml.
docs/validation/figures.py prints and writes these tables; the test suite
checks the requirements (test/test_published_figures.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import load_model_config, load_parameter_sets, parameter_set_values
from ..evaluation.metrics import iso18571
from ..paths import config_dir
from ._objective import WINDOW_BEFORE_ONSET_S
from .calibration import FamilyScore, Problem, configured_restraint, run_recording
from .targets import Targets

# lateral datasets whose family-median ISO/TS 18571 rating of head_y must not drop by more than
# ISO_DROP_ALLOWED below the thesis-protocol family's (config/thesis_protocol/, rated the same way)
LATERAL_ISO_BAGS = {"No. 3": "safer_lateral_lane_change_standard", "No. 5": "graz_combined_standard"}
ISO_DROP_ALLOWED = 0.04


@dataclass(frozen=True)
class FamilyFigures:
    model: str
    sets: list[str]
    score: FamilyScore  # one family: figures[name] (1,), per_set[name] (1, 7)

    def family(self, name: str) -> float:
        return float(self.score.figures[name][0])

    def per_set(self, name: str) -> np.ndarray:
        return self.score.per_set[name][0]


def configured_family(model: str, base: Path | None = None) -> tuple[dict[str, float], list[str], list[dict]]:
    """Restraint values, set names and muscle values of the configured family."""
    base = base or config_dir()
    cfg = load_model_config(model, model_yaml=base / "model.yaml", parameter_sets_yaml=base / "parameter_sets.yaml")
    restraint = configured_restraint(cfg)
    sets = load_parameter_sets(base / "parameter_sets.yaml")[model]
    return restraint, list(sets), [parameter_set_values(model, ps) for ps in sets.values()]


def family_figures(targets: Targets, model: str, base: Path | None = None,
                   overrides: dict | None = None) -> FamilyFigures:
    """Every figure of `targets` for the configured family of `model`; overrides: model.yaml keys every
    lane takes (an occupant preset's body.stature and body.mass, for one)."""
    base = base or config_dir()
    restraint, names, values = configured_family(model, base)
    problem = Problem(targets, model, model_yaml=base / "model.yaml", model_overrides=overrides)
    return FamilyFigures(model, names, problem.score([(restraint, values)]))


def lateral_iso(model: str, targets: Targets, base: Path | None = None) -> dict[str, float]:
    """Family-median ISO/TS 18571 rating of head_y per lateral dataset (label -> rating).

    Each set's head_y on the recording's reference grid from the manoeuvre
    onset, rated against the reference mean (as `occupant replay` rates it).
    """
    base = base or config_dir()
    restraint, names, values = configured_family(model, base)
    keys = {stem: key for key, tr in targets.traces.items() for stem in LATERAL_ISO_BAGS.values()
            if tr.file.stem == stem}
    sub = Targets(targets.steady_window, targets.manoeuvres, {},
                  {k: targets.traces[k] for k in keys.values()}, targets.path)
    problem = Problem(sub, model, model_yaml=base / "model.yaml")
    out: dict[str, float] = {}
    for label, stem in LATERAL_ISO_BAGS.items():
        key = keys[stem]
        rec = problem.recordings[key]
        sim, _ = run_recording(rec, model, [(restraint, values)])
        win = rec.grid >= rec.grid[0] + WINDOW_BEFORE_ONSET_S
        ref = rec.mean["head_y"][win]
        out[label] = float(np.median([iso18571(rec.grid[win], ref, y[win]).overall for y in sim["head_y"]]))
    return out


@dataclass(frozen=True)
class Requirement:
    """One requirement on a shipped family: what is required, the model's value, met or not."""

    model: str
    what: str
    required: str
    value: str
    met: bool


def requirements(figs: FamilyFigures, iso: dict[str, float] | None = None,
                 iso_thesis: dict[str, float] | None = None) -> list[Requirement]:
    """The requirements on the shipped families (docs/validation/calibration.md lists them)."""
    m = figs.model
    out: list[Requirement] = []
    head = figs.per_set("passenger_head_peak")
    med = float(np.median(head))
    tol = 0.15 if m == "double" else 0.20
    out.append(Requirement(m, "passenger peak head, median of the 7 sets", f"195 mm ± {tol:.0%}",
                           f"{1e3 * med:.0f} mm", abs(med - 0.195) <= tol * 0.195))
    if m == "double":
        out.append(Requirement(m, "passenger peak head, the 7 sets bracket 195 mm", "min < 195 mm < max",
                               f"{1e3 * head.min():.0f}–{1e3 * head.max():.0f} mm", head.min() < 0.195 < head.max()))
    chest = float(np.median(figs.per_set("passenger_chest_peak")))
    out.append(Requirement(m, "passenger peak chest, median", "110 mm ± 20%", f"{1e3 * chest:.0f} mm",
                           abs(chest - 0.1096) <= 0.2 * 0.1096))
    drv = float(np.median(figs.per_set("driver_head_peak")))
    out.append(Requirement(m, "driver peak head, median", "111 mm ± 20%", f"{1e3 * drv:.0f} mm",
                           abs(drv - 0.111) <= 0.2 * 0.111))
    ratio = figs.family("passenger_driver_head_ratio")
    out.append(Requirement(m, "passenger / driver head (ratio of medians)", "≥ 1.4", f"{ratio:.2f}", ratio >= 1.4))
    dh = float(np.median(figs.per_set("err_head_reduction_male")))
    dt = float(np.median(figs.per_set("err_t1_reduction_male")))
    out.append(Requirement(m, "ERR 170 N 200 ms before: steady head reduction, median", "≥ 50 mm",
                           f"{1e3 * dh:.0f} mm", dh >= 0.050))
    out.append(Requirement(m, "ERR: steady T1 reduction, median", "≥ 38 mm", f"{1e3 * dt:.0f} mm", dt >= 0.038))
    if m == "double":
        out.append(Requirement(m, "ERR: head reduction exceeds T1's (medians)", "head > T1",
                               f"{1e3 * dh:.1f} vs {1e3 * dt:.1f} mm", dh > dt + 1e-4))
    for label, v in (iso or {}).items():
        ref = (iso_thesis or {})[label]
        out.append(Requirement(m, f"{label} head_y ISO/TS 18571, family median",
                               f"≥ {ref - ISO_DROP_ALLOWED:.2f} (thesis protocol {ref:.2f})", f"{v:.2f}",
                               v >= ref - ISO_DROP_ALLOWED - 1e-9))
    return out


def figures_table(targets: Targets, families: list[FamilyFigures]) -> list[str]:
    """Markdown: every figure, published vs each family (median and range over the sets)."""
    head = "| figure | source | published | " + " | ".join(f"{f.model} median (range)" for f in families) + " |"
    lines = [head, "|---|---|---|" + "---|" * len(families)]
    for name, fig in targets.figures.items():
        scale, unit = (1e3, "mm") if fig.unit == "m" else ((100.0, "%") if fig.quantity == "reduction" else (1.0, ""))
        cells = []
        for f in families:
            v = f.family(name) * scale
            if name in f.score.per_set:
                s = f.per_set(name) * scale
                cells.append(f"{v:.{0 if scale != 1 else 2}f} ({s.min():.{0 if scale != 1 else 2}f}–"
                             f"{s.max():.{0 if scale != 1 else 2}f})")
            else:
                cells.append(f"{v:.2f}")
        pub = f"{fig.value * scale:.{0 if scale != 1 else 2}f} {unit}".strip()
        note = "" if fig.fit else " (not fitted)"
        lines.append(f"| {name}{note} | {fig.source} | {pub} | " + " | ".join(cells) + " |")
    return lines
