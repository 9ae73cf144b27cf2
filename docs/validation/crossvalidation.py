"""Leave-one-study-out cross-validation of `occupant calibrate` -> docs/validation/crossvalidation.md.

For each study S (SAFER Longitudinal, SAFER Lateral, Graz, [M11]), the calibration without S
(neck_torso/without_<S>/) is scored on S only: its published figures (model family median vs
published) and its recordings (ISO/TS 18571 rating of every one of the seven sets against the
reconstructed mean: family median and range; corridor share and peak error of the family
median). Leaving S out also leaves out every recording channel whose reconstructed magnitude
was set from S's figures (`magnitudes_from` in config/calibration_targets.yaml). Next to it: the
all-studies calibration (neck_torso/all/, which saw S) and the thesis-protocol families.
The model options (neck reference, lock sensing, muscle rest posture) are those of the
calibration base (config/calibration_base/), the same in every fold: they are not chosen here.

  PYTHONPATH=. python docs/validation/crossvalidation.py --run   # calibrate every fold (minutes each), then score
  PYTHONPATH=. python docs/validation/crossvalidation.py         # score the committed folds only
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from occupant_ros.evaluation import reference_channels
from occupant_ros.evaluation.metrics import MetricsError, corridor_share, iso18571
from occupant_ros.recording import open_recording, read_reference_channels, read_vehicle_samples
from occupant_ros.tuning._figures import configured_family
from occupant_ros.tuning._objective import WINDOW_BEFORE_ONSET_S
from occupant_ros.tuning.calibration import Problem, run_recording
from occupant_ros.tuning.targets import load_targets

ROOT = Path(__file__).resolve().parents[2]
HERE = ROOT / "docs" / "validation" / "crossvalidation"
STUDIES = ("safer_longitudinal", "safer_lateral", "graz", "m11")
NECKS = ("torso",)
RUN_ARGS = ["--particles", "20", "--iterations", "30"]
MODELS = ("single", "double")
# folds whose held-out reference is itself built from the other studies' figures: the
# reconstructed Graz magnitudes come from SAFER Longitudinal (forward) and SAFER Lateral
# (lateral), so predicting them from those studies is not a test of independence
NOT_INDEPENDENT = {"graz": "its reconstructed magnitudes are set from SAFER Longitudinal and SAFER Lateral figures"}


def calibrate(neck: str, study: str | None) -> None:
    out = HERE / f"neck_{neck}" / ("all" if study is None else f"without_{study}")
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "occupant_ros.cli", "calibrate", "--output-dir", str(out),
           "--neck-reference", neck, *RUN_ARGS, *([] if study is None else ["--exclude-study", study])]
    print("+", " ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, check=True, cwd=ROOT)


def corridor_bounds(rec) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """channel -> (lower, upper) of the recording's corridor on rec.grid (the published-definition bounds)."""
    with open_recording(rec.path) as r:
        raw = read_reference_channels(r)
        t0 = float(next(iter(read_vehicle_samples(r)))[0])
    out = {}
    for ch in reference_channels(raw, t0):
        if ch.lower is not None and ch.upper is not None:
            lo, up = np.interp(rec.grid, ch.t, ch.lower), np.interp(rec.grid, ch.t, ch.upper)
            out[ch.name] = (np.minimum(lo, up), np.maximum(lo, up))
    return out


def score(base: Path, study: str, targets) -> dict[str, dict[str, float]]:
    """model -> metric -> value for held-out `study` (1 ms model, the configuration in `base`)."""
    held = targets.only_study(study)
    out: dict[str, dict[str, float]] = {}
    for model in MODELS:
        row: dict[str, float] = {}
        restraint, names, values = configured_family(model, base)
        problem = Problem(held, model, model_yaml=base / "model.yaml")
        if any(f.fit for f in held.figures.values()):
            sc = problem.score([(restraint, values)])
            for name, f in held.figures.items():
                if f.fit:
                    row[f"{name} error [%]"] = 100.0 * (float(sc.figures[name][0]) - f.value) / f.value
        for key, rec in problem.recordings.items():
            sim, _ = run_recording(rec, model, [(restraint, values)])
            bounds = corridor_bounds(rec)
            t = rec.grid
            start = float(t[0]) + WINDOW_BEFORE_ONSET_S  # the manoeuvre onset
            win = t >= start
            for ch, ref in rec.mean.items():
                if ch not in sim or ch not in bounds or float(np.max(np.abs(ref))) < 0.005:
                    continue  # no excursion to compare (x of the pure lane change)
                y = sim[ch]  # (7, n)
                lo, hi = bounds[ch]
                shares = [corridor_share(t, y[j], lo, hi, start, float(t[-1])) for j in range(len(names))]
                row[f"{key} {ch} corridor [%]"] = 100.0 * float(np.median(shares))
                peak_ref = float(ref[win][np.argmax(np.abs(ref[win]))])
                peaks = [float(y[j][win][np.argmax(np.abs(y[j][win]))]) for j in range(len(names))]
                row[f"{key} {ch} peak error [mm]"] = 1e3 * (float(np.median(peaks)) - peak_ref)
                if ch.startswith("head"):
                    ratings = []
                    for j in range(len(names)):
                        try:
                            ratings.append(iso18571(t[win], ref[win], y[j][win]).overall)
                        except MetricsError:
                            pass
                    if ratings:
                        row[f"{key} {ch} ISO (median of the sets)"] = float(np.median(ratings))
                        row[f"{key} {ch} ISO (worst set)"] = float(np.min(ratings))
                        row[f"{key} {ch} ISO (best set)"] = float(np.max(ratings))
        out[model] = row
    return out


def fmt(v: float | None) -> str:
    if v is None or not math.isfinite(v):
        return "–"
    return f"{v:.2f}" if abs(v) < 2 else f"{v:.0f}"


def main() -> int:
    if "--run" in sys.argv[1:]:
        for neck in NECKS:
            for study in (None, *STUDIES):
                calibrate(neck, study)
    targets = load_targets(ROOT / "config" / "calibration_targets.yaml")
    lines = ["# Leave-one-study-out cross-validation (generated by docs/validation/crossvalidation.py)", "",
             "Each block: one held-out study. *held out* = calibrated on the other studies (and [M11]), scored on "
             "this one; *all* = the all-studies calibration (saw this study); *thesis* = the thesis-protocol "
             "families (dataset No. 2, muscle parameters only). Figure errors: family median (ratios: ratio of "
             "medians) against the published value. Recordings, from the manoeuvre onset: corridor = median over "
             "the seven sets of the share of samples inside the reconstructed corridor; peak error = median set "
             "peak minus the reference mean's peak; ISO = ISO/TS 18571 overall rating of each of the seven sets "
             "against the reconstructed mean (median, worst and best set), head channels only. "
             "References are reconstructions (docs/recording-convention.md). A fold leaves out the held-out "
             "study's figures and recordings, and the other recordings' channels whose reconstructed magnitude "
             "was set from its figures (`magnitudes_from` in config/calibration_targets.yaml).",
             ""]
    summary: dict[str, list[float]] = {}
    for study in STUDIES:
        cols: list[tuple[str, Path]] = []
        for neck in NECKS:
            cols.append((f"held out, neck {neck}", HERE / f"neck_{neck}" / f"without_{study}"))
            cols.append((f"all, neck {neck}", HERE / f"neck_{neck}" / "all"))
        cols.append(("thesis", ROOT / "config" / "thesis_protocol"))
        cols = [(label, d) for label, d in cols if (d / "parameter_sets.yaml").is_file()]
        scores = [(label, score(d, study, targets)) for label, d in cols]
        for model in MODELS:
            keys = list(dict.fromkeys(k for _, s in scores for k in s[model]))
            note = f" (not independent: {NOT_INDEPENDENT[study]}; left out of the summary)" if study in NOT_INDEPENDENT else ""
            lines += [f"## {study}, {model} pendulum{note}", "",
                      "| metric | " + " | ".join(label for label, _ in scores) + " |",
                      "|---|" + "---|" * len(scores)]
            for k in keys:
                lines.append(f"| {k} | " + " | ".join(fmt(s[model].get(k)) for _, s in scores) + " |")
                for label, s in scores:
                    v = s[model].get(k)
                    if v is not None and "ISO (median" in k and study not in NOT_INDEPENDENT:
                        summary.setdefault(f"{model}: {label}", []).append(v)
            lines.append("")
    lines += ["## Mean ISO rating (family median) over the rated head channels of the independent folds "
              "(held out where the column says so)", "",
              "| family: calibration | mean ISO | channels |", "|---|---|---|"]
    for k, v in summary.items():
        lines.append(f"| {k} | {np.mean(v):.3f} | {len(v)} |")
    text = "\n".join(lines) + "\n"
    (ROOT / "docs" / "validation" / "crossvalidation.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
