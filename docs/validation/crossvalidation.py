"""Leave-one-study-out cross-validation of `occupant calibrate` -> docs/validation/crossvalidation.md.

For each neck option (neck_<reference>/) and study S (SAFER Longitudinal, SAFER
Lateral, Graz), the calibration without S (without_<S>/) is scored on S only:
its published figures (peak and ERR figures: model family median vs
published) and its recordings (family-median ISO/TS 18571 rating and corridor
share per channel, peak error of the family median). Next to it: the same
numbers for the all-studies calibration (all/, which saw S) and for the
thesis-protocol families (config/thesis_protocol/).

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
from occupant_ros.tuning.calibration import Problem, run_recording
from occupant_ros.tuning.figures import configured_family
from occupant_ros.tuning.objective import WINDOW_BEFORE_ONSET_S
from occupant_ros.tuning.targets import load_targets

ROOT = Path(__file__).resolve().parents[2]
HERE = ROOT / "docs" / "validation" / "crossvalidation"
STUDIES = ("safer_longitudinal", "safer_lateral", "graz")
NECKS = ("torso", "vehicle")
RUN_ARGS = ["--particles", "20", "--iterations", "30", "--lock-sensing", "resultant"]
MODELS = ("single", "double")


def calibrate(neck: str, study: str | None) -> None:
    out = HERE / f"neck_{neck}" / ("all" if study is None else f"without_{study}")
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "occupant_ros.cli", "calibrate", "--output-dir", str(out), "--neck-reference", neck,
           *RUN_ARGS, *([] if study is None else ["--exclude-study", study])]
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
            sim, _ = run_recording(rec, problem.recording_base[key], model, [(restraint, values)])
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
                    mid = len(names) // 2  # the middle set (D) stands for the family: ISO is slow
                    try:
                        row[f"{key} {ch} ISO (set {names[mid]})"] = iso18571(t[win], ref[win], y[mid][win]).overall
                    except MetricsError:
                        pass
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
             "peak minus the reference mean's peak; ISO = ISO/TS 18571 overall rating of the middle set (D) "
             "against the reconstructed mean, head channels only (the rating library takes seconds per trace). "
             "References are reconstructions (docs/recording-convention.md).",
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
            lines += [f"## {study}, {model} pendulum", "",
                      "| metric | " + " | ".join(label for label, _ in scores) + " |",
                      "|---|" + "---|" * len(scores)]
            for k in keys:
                lines.append(f"| {k} | " + " | ".join(fmt(s[model].get(k)) for _, s in scores) + " |")
                for label, s in scores:
                    v = s[model].get(k)
                    if v is not None and "ISO" in k:
                        summary.setdefault(f"{model}: {label}", []).append(v)
            lines.append("")
    lines += ["## Mean ISO rating over the rated head channels of the three studies (held out where the column says so)", "",
              "| family: calibration | mean ISO | channels |", "|---|---|---|"]
    for k, v in summary.items():
        lines.append(f"| {k} | {np.mean(v):.3f} | {len(v)} |")
    text = "\n".join(lines) + "\n"
    (ROOT / "docs" / "validation" / "crossvalidation.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
