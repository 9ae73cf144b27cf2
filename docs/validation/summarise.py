"""Family-level summary of the validation replays -> docs/validation/summary.md.

Per held-out dataset and channel: each set's ISO/TS 18571 rating and corridor
share (from `occupant replay`), and the family's: best and median set rating,
and the share of reference samples where the family band [min, max over the 7
sets] overlaps the corridor. Plus the three checks behind the thesis's
qualitative findings (forward head excursion in braking, family spread, ERR
reduction of T1). Uses occupant_ros.evaluation.replay_recording (the same code path
as the committed reports). Run: PYTHONPATH=. python docs/validation/summarise.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from occupant_ros.config import load_model_config, load_parameter_sets
from occupant_ros.evaluation import recording_overrides, replay_recording
from occupant_ros.model import Stepper
from occupant_ros.recording import convention as cv
from occupant_ros.recording import open_recording, read_reference_channels, read_vehicle_samples

ROOT = Path(__file__).resolve().parents[2]
BAGS = ROOT / "bags"
HELD_OUT = [
    ("No. 1", "safer_longitudinal_braking_standard"),
    ("No. 3", "safer_lateral_lane_change_standard"),
    ("No. 5", "graz_combined_standard"),
    ("No. 4 (ERR)", "safer_lateral_combined_err"),
]


def fmt(v: float | None, digits: int = 2) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def family_table(model: str) -> tuple[list[str], dict[str, dict[str, float]]]:
    sets = list(load_parameter_sets()[model])
    lines = [f"### {model} pendulum ({sets[0]}–{sets[-1]})", "",
             "| dataset | channel | ISO per set (" + " ".join(sets) + ") | corridor share per set [%] "
             "| family: best ISO | median ISO | band overlaps corridor [%] | peak ref / family min–max [mm] |",
             "|---|---|---|---|---|---|---|---|"]
    peaks: dict[str, dict[str, float]] = {}
    for label, stem in HELD_OUT:
        r = replay_recording(BAGS / f"{stem}.mcap", model, sets)
        start = float(r.metadata.onset_s)
        for ch in r.channels:
            ms = [r.metrics.get((s, ch.name)) for s in sets]
            iso = [m.iso.overall if m is not None and m.iso is not None else math.nan for m in ms]
            share = [100 * m.corridor_share if m is not None and m.corridor_share is not None else math.nan
                     for m in ms]
            col = ch.column
            band_lo = np.interp(ch.t, r.plot_t, np.min(r.plot_values[:, :, col], axis=0))
            band_hi = np.interp(ch.t, r.plot_t, np.max(r.plot_values[:, :, col], axis=0))
            win = (ch.t >= start)
            overlap = math.nan
            if ch.lower is not None and ch.upper is not None:
                lo = np.minimum(ch.lower, ch.upper)[win]
                hi = np.maximum(ch.lower, ch.upper)[win]
                overlap = 100 * float(np.mean((band_hi[win] >= lo) & (band_lo[win] <= hi)))
            fin = [v for v in iso if math.isfinite(v)]
            model_peaks = np.max(np.abs(r.plot_values[:, r.plot_t >= start, col]), axis=1)
            ref_peak = float(np.nanmax(np.abs(ch.mean[win])))
            peaks.setdefault(stem, {})[ch.name] = float(model_peaks.max() - model_peaks.min())
            peaks[stem][ch.name + "_ref"] = ref_peak
            peaks[stem][ch.name + "_max"] = float(model_peaks.max())
            peaks[stem][ch.name + "_min"] = float(model_peaks.min())
            lines.append(
                f"| {label} | {ch.name} | {' '.join(fmt(v) for v in iso)} | {' '.join(fmt(v, 0) for v in share)} "
                f"| {fmt(max(fin) if fin else None)} | {fmt(float(np.median(fin)) if fin else None)} "
                f"| {fmt(overlap, 0)} | {1e3 * ref_peak:.0f} / {1e3 * model_peaks.min():.0f}–{1e3 * model_peaks.max():.0f} |"
            )
    return lines + [""], peaks


def err_reduction() -> list[str]:
    """T1 x peak: model with ERR vs standard belt on the No. 4 input; volunteers: No. 4 vs No. 2 reference."""
    def ref_peak(stem: str, body: str) -> float:
        with open_recording(BAGS / f"{stem}.mcap") as rec:
            t, xyz = read_reference_channels(rec)[cv.REFERENCE_DISPLACEMENT_TOPICS[(body, "mean")]]
        return float(np.nanmax(xyz[:, 0]))

    with open_recording(BAGS / "safer_lateral_combined_err.mcap") as rec:
        meta = rec.metadata
        has_err = rec.topics().get(cv.ERR_TOPIC) == cv.BOOL_TYPE
        samples = np.array(list(read_vehicle_samples(rec)))
    samples[:, 0] -= samples[0, 0]
    over = recording_overrides(meta, has_err)
    lines = ["| body | volunteers: No. 2 → No. 4 peak x [mm] (reduction) | "
             "double DA–DG mean: standard → ERR on the No. 4 input [mm] (reduction) |", "|---|---|---|"]
    for body in ("t1", "head"):
        std_ref, err_ref = ref_peak("safer_lateral_combined_standard", body), ref_peak("safer_lateral_combined_err", body)
        peaks = {}
        for belt in ("standard", "err"):
            o = dict(over) if belt == "err" else {k: v for k, v in over.items() if not k.startswith("err.")}
            cfg = load_model_config(model="double", occupant=meta.occupant, belt=belt, overrides=o)
            res = Stepper([cfg.with_parameters(ps) for ps in load_parameter_sets()["double"].values()]).run(samples)
            out = res.t1 if body == "t1" else res.head
            peaks[belt] = float(np.mean(np.max(out[:, :, 0], axis=1)))
        lines.append(
            f"| {body} | {1e3 * std_ref:.0f} → {1e3 * err_ref:.0f} ({100 * (1 - err_ref / std_ref):.0f} %) "
            f"| {1e3 * peaks['standard']:.0f} → {1e3 * peaks['err']:.0f} "
            f"({100 * (1 - peaks['err'] / peaks['standard']):.0f} %) |"
        )
    return lines + [""]


def main() -> None:
    out = ["# Validation summary (generated by docs/validation/summarise.py)", "",
           "References are reconstructions (docs/recording-convention.md), not measured volunteer data. "
           "ISO = ISO/TS 18571 overall rating (– where the metric is undefined, e.g. a flat reference); "
           "corridor share and band overlap over onset … end of the reference.", ""]
    spreads = {}
    for model in ("single", "double"):
        lines, peaks = family_table(model)
        out += lines
        spreads[model] = peaks
    out += ["## Family spread of peak |displacement| (max − min over the 7 sets) [mm]", "",
            "| dataset | channel | single | double |", "|---|---|---|---|"]
    for _, stem in HELD_OUT:
        for ch in ("head_x", "head_y"):
            if ch in spreads["single"].get(stem, {}) and ch in spreads["double"].get(stem, {}):
                out.append(f"| {stem} | {ch} | {1e3 * spreads['single'][stem][ch]:.0f} "
                           f"| {1e3 * spreads['double'][stem][ch]:.0f} |")
    out += ["", "## ERR: forward peak reduction, dataset No. 4 (ERR 170 N, 200 ms before onset)", ""]
    out += err_reduction()
    (Path(__file__).parent / "summary.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
