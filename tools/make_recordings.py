#!/usr/bin/env python3
"""Generate the bundled reconstructed volunteer recordings (bags/*.mcap) from tools/reconstruction.yaml.

The traces are simple analytic shapes (smoothstep ramps, sine and raised-cosine
lobes) parameterised by the table; this tool deliberately never imports the
occupant model, so the references cannot inherit its behaviour. Output is
deterministic: fixed stamps from t = 0, no wall-clock time anywhere.

    python tools/make_recordings.py [--table tools/reconstruction.yaml] [--output-dir bags] [--dataset KEY ...]
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

try:
    from occupant_ros.recording import convention as cv
except ImportError:  # run from a source checkout without PYTHONPATH
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from occupant_ros.recording import convention as cv
from occupant_ros.errors import OccupantError
from occupant_ros.loading import read_yaml
from occupant_ros.recording._writer import RecordingWriter

GENERATOR_VERSION = "1.0"
TABLE_FORMAT_VERSION = 1
REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_TABLE = REPO_ROOT / "tools" / "reconstruction.yaml"
DEFAULT_OUTPUT_DIR = REPO_ROOT / "bags"
STATUSES = ("published", "assumed")
AXES = ("x", "y", "z")


class TableError(OccupantError):
    """The reconstruction table is malformed."""


# --------------------------------------------------------------------------- table access
def _is_tagged(node: Any) -> bool:
    return isinstance(node, dict) and "value" in node


def _check_tagged(node: dict[str, Any], where: str) -> None:
    for key in ("unit", "status", "source"):
        if not isinstance(node.get(key), str) or not node[key].strip():
            raise TableError(f"{where}: tagged value lacks a non-empty '{key}'")
    status, source, note = node["status"], node["source"], node.get("note", "")
    if status not in STATUSES:
        raise TableError(f"{where}: status {status!r} is not published|assumed")
    if status == "assumed" and (source != "assumed" or not str(note).strip()):
        raise TableError(f"{where}: an assumed value needs source 'assumed' and a one-line note")
    if status == "published" and source == "assumed":
        raise TableError(f"{where}: a published value must name its source")


def _walk_tagged(node: Any, path: str, visit: Callable[[str, dict[str, Any]], None]) -> None:
    if _is_tagged(node):
        visit(path, node)
    elif isinstance(node, dict):
        for key, child in node.items():
            _walk_tagged(child, f"{path}.{key}" if path else str(key), visit)


def _num(node: Any, where: str) -> float:
    if not _is_tagged(node):
        raise TableError(f"{where}: expected a tagged value {{value, unit, status, source}}")
    value = node["value"]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TableError(f"{where}: value must be a finite number, not {value!r}")
    return float(value)


def load_table(path: Path) -> dict[str, Any]:
    """Read and check the table: format, dataset keys, and the tag of every value."""
    table = read_yaml(path, error=TableError, aliases=True)  # the table repeats shapes through anchors
    if not isinstance(table, dict) or table.get("format_version") != TABLE_FORMAT_VERSION:
        raise TableError(f"{path}: expected a mapping with format_version: {TABLE_FORMAT_VERSION}")
    if not isinstance(table.get("datasets"), dict) or not table["datasets"]:
        raise TableError(f"{path}: no datasets")
    _walk_tagged(table, "", lambda where, node: _check_tagged(node, f"{path}: {where}"))
    for key, entry in table["datasets"].items():
        expected = f"{entry.get('study')}_{entry.get('manoeuvre')}_{entry.get('belt')}"
        if key != expected:
            raise TableError(f"{path}: dataset key {key!r} must be <study>_<manoeuvre>_<belt> = {expected!r}")
    return table


# --------------------------------------------------------------------------- shapes
def smoothstep(u: np.ndarray) -> np.ndarray:
    """0 -> 1 with zero slope at both ends (cubic Hermite), clamped outside [0, 1]."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def smoothstep_rate(u: np.ndarray, duration: float) -> np.ndarray:
    """d smoothstep(u)/dt for u = (t - t0)/duration."""
    inside = (u > 0.0) & (u < 1.0)
    return np.where(inside, 6.0 * u * (1.0 - u) / duration, 0.0)


def braking_accel(tau: np.ndarray, p: Mapping[str, Any], where: str) -> np.ndarray:
    """Longitudinal acceleration [m/s²]: smoothstep ramp down to -peak, hold, smoothstep release."""
    start, ramp = _num(p["start_s"], f"{where}.start_s"), _num(p["ramp_s"], f"{where}.ramp_s")
    hold, release = _num(p["hold_s"], f"{where}.hold_s"), _num(p["release_s"], f"{where}.release_s")
    peak = _num(p["peak_decel_g"], f"{where}.peak_decel_g") * cv.GRAVITY_MPS2
    on = smoothstep((tau - start) / ramp)
    off = smoothstep((tau - start - ramp - hold) / release)
    return -peak * (on - off)


def lane_change_accel(tau: np.ndarray, p: Mapping[str, Any], where: str) -> tuple[np.ndarray, np.ndarray]:
    """Lateral acceleration [m/s²] (one sine period) and its time derivative [m/s³]."""
    start, period = _num(p["start_s"], f"{where}.start_s"), _num(p["period_s"], f"{where}.period_s")
    amplitude = _num(p["amplitude_g"], f"{where}.amplitude_g") * cv.GRAVITY_MPS2
    direction = p["first_direction"]["value"]
    if direction not in ("left", "right"):
        raise TableError(f"{where}.first_direction: 'left' or 'right', not {direction!r}")
    sign = 1.0 if direction == "left" else -1.0  # REP 103: left = +y
    phase = 2.0 * math.pi * (tau - start) / period
    inside = (tau >= start) & (tau <= start + period)
    ay = np.where(inside, sign * amplitude * np.sin(phase), 0.0)
    jerk = np.where(inside, sign * amplitude * 2.0 * math.pi / period * np.cos(phase), 0.0)
    return ay, jerk


def rise_rebound(tau: np.ndarray, p: Mapping[str, Any], steady: float, where: str) -> np.ndarray:
    """Smooth rise to a peak, partial rebound to a steady value, return to 0 after the manoeuvre."""
    start, peak_s = _num(p["start_s"], f"{where}.start_s"), _num(p["peak_s"], f"{where}.peak_s")
    peak = _num(p["peak_m"], f"{where}.peak_m")
    rebound = _num(p["rebound_s"], f"{where}.rebound_s")
    ret_start, ret = _num(p["return_start_s"], f"{where}.return_start_s"), _num(p["return_s"], f"{where}.return_s")
    if not start < peak_s < peak_s + rebound <= ret_start:
        raise TableError(f"{where}: need start_s < peak_s < peak_s + rebound_s <= return_start_s")
    rise = peak * smoothstep((tau - start) / (peak_s - start))
    settle = (steady - peak) * smoothstep((tau - peak_s) / rebound)
    back = -steady * smoothstep((tau - ret_start) / ret)
    return rise + settle + back


def biphasic(tau: np.ndarray, p: Mapping[str, Any], where: str) -> np.ndarray:
    """Two consecutive raised-cosine lobes with signed peaks (first opposite to the first vehicle push)."""
    start = _num(p["start_s"], f"{where}.start_s")
    lobe1, lobe2 = _num(p["lobe1_s"], f"{where}.lobe1_s"), _num(p["lobe2_s"], f"{where}.lobe2_s")
    peak1, peak2 = _num(p["first_peak_m"], f"{where}.first_peak_m"), _num(p["second_peak_m"], f"{where}.second_peak_m")

    def lobe(t0: float, width: float, peak: float) -> np.ndarray:
        u = (tau - t0) / width
        return np.where((u >= 0.0) & (u <= 1.0), peak * 0.5 * (1.0 - np.cos(2.0 * math.pi * u)), 0.0)

    return lobe(start, lobe1, peak1) + lobe(start + lobe1, lobe2, peak2)


def _steady_value(table: Mapping[str, Any], entry: Mapping[str, Any], body: str, axis: str, where: str) -> float:
    node = entry["reference"][body][axis]["steady_m"]
    if _is_tagged(node):
        return _num(node, where)
    # Derived: a base dataset's steady value minus a reduction weighted by this dataset's subjects.
    base_key = node.get("base")
    base = table["datasets"].get(base_key)
    if base is None:
        raise TableError(f"{where}.base: unknown dataset {base_key!r}")
    base_value = _steady_value(table, base, body, axis, f"{base_key}.reference.{body}.{axis}.steady_m")
    subjects = entry["subjects"]["value"]
    reduction = node["minus_subject_weighted"]
    male, female = int(subjects.get("male", 0)), int(subjects.get("female", 0))
    weighted = (
        male * _num(reduction["male"], f"{where}.male") + female * _num(reduction["female"], f"{where}.female")
    ) / (male + female)
    return base_value - weighted


def channel_mean(
    table: Mapping[str, Any], key: str, body: str, axis: str, tau: np.ndarray
) -> np.ndarray | None:
    """Mean (or median) trace of one channel; None when the channel is not reconstructed (NaN)."""
    entry = table["datasets"][key]
    spec = entry["reference"][body][axis]
    where = f"{key}.reference.{body}.{axis}"
    if spec is None:
        return None
    shape = spec.get("shape")
    if shape == "rise_rebound":
        return rise_rebound(tau, spec, _steady_value(table, entry, body, axis, f"{where}.steady_m"), where)
    if shape == "biphasic":
        return biphasic(tau, spec, where)
    if shape == "constant":
        return np.full_like(tau, _num(spec["value_m"], f"{where}.value_m"))
    raise TableError(f"{where}: unknown shape {shape!r} (rise_rebound|biphasic|constant)")


def corridor(mean: np.ndarray, spec: Mapping[str, Any], where: str) -> tuple[np.ndarray, np.ndarray]:
    """Lower/upper bound: mean -/+ (relative width x |mean| + floor); asymmetric widths for quantiles."""
    lower_rel, upper_rel = _num(spec["lower_rel"], f"{where}.lower_rel"), _num(spec["upper_rel"], f"{where}.upper_rel")
    floor = _num(spec["floor_m"], f"{where}.floor_m")
    return mean - (lower_rel * np.abs(mean) + floor), mean + (upper_rel * np.abs(mean) + floor)


# --------------------------------------------------------------------------- datasets
@dataclass(frozen=True)
class ReconstructedDataset:
    metadata: cv.DatasetMetadata
    t: np.ndarray  # header stamps [s], from 0
    ax: np.ndarray
    ay: np.ndarray
    yaw_rate: np.ndarray
    yaw_acc: np.ndarray
    err_events: tuple[tuple[float, bool], ...]
    references: dict[str, np.ndarray]  # topic -> (n, 3)


def provenance_of(table: Mapping[str, Any], key: str) -> dict[str, cv.Provenance]:
    """Dotted path -> provenance of every tagged value that went into the dataset (err -> err_settings)."""
    entry = table["datasets"][key]
    found: dict[str, cv.Provenance] = {}

    def visit(path: str, node: dict[str, Any]) -> None:
        found[path] = cv.Provenance(status=node["status"], source=node["source"], note=str(node.get("note", "")))

    for name, child in entry.items():
        _walk_tagged(child, "err_settings" if name == "err" else name, visit)
    _walk_tagged(table["sampling"], "sampling", visit)
    found["onset_s"] = found.pop("sampling.onset_s")
    return found


def build_dataset(table: Mapping[str, Any], key: str) -> ReconstructedDataset:
    entry = table["datasets"][key]
    sampling = table["sampling"]
    rate = _num(sampling["rate_hz"], "sampling.rate_hz")
    duration = _num(sampling["duration_s"], "sampling.duration_s")
    onset = _num(sampling["onset_s"], "sampling.onset_s")
    n = round(duration * rate) + 1
    t = np.arange(n) / rate
    tau = t - onset

    vehicle = entry["vehicle"]
    speed = _num(vehicle["speed_mps"], f"{key}.vehicle.speed_mps")
    ax = np.zeros(n) if vehicle.get("braking") is None else braking_accel(tau, vehicle["braking"], f"{key}.vehicle.braking")
    ay, jerk_y = (np.zeros(n), np.zeros(n))
    if vehicle.get("lane_change") is not None:
        ay, jerk_y = lane_change_accel(tau, vehicle["lane_change"], f"{key}.vehicle.lane_change")
    # Steady-state cornering: yaw rate = a_y / v at the assumed constant speed.
    yaw_rate, yaw_acc = ay / speed, jerk_y / speed

    err_events: tuple[tuple[float, bool], ...] = ()
    err_settings = None
    if entry.get("err") is not None:
        err = entry["err"]
        err_settings = cv.ErrSettings(
            force_N=_num(err["force_N"], f"{key}.err.force_N"),
            trigger_before_onset_s=_num(err["trigger_before_onset_s"], f"{key}.err.trigger_before_onset_s"),
            release_after_onset_s=_num(err["release_after_onset_s"], f"{key}.err.release_after_onset_s"),
        )
        err_events = ((onset - err_settings.trigger_before_onset_s, True),)
        err_events += ((onset + err_settings.release_after_onset_s, False),)

    references: dict[str, np.ndarray] = {}
    for body in cv.BODIES:
        bounds = {bound: np.full((n, 3), np.nan) for bound in cv.CORRIDOR_BOUNDS}
        for column, axis in enumerate(AXES):
            mean = channel_mean(table, key, body, axis, tau)
            if mean is None:
                continue
            spec = entry["reference"][body][axis]
            lower, upper = corridor(mean, spec["corridor"], f"{key}.reference.{body}.{axis}.corridor")
            bounds["mean"][:, column], bounds["lower"][:, column], bounds["upper"][:, column] = mean, lower, upper
        for bound, values in bounds.items():
            references[cv.REFERENCE_DISPLACEMENT_TOPICS[(body, bound)]] = values

    subjects = entry["subjects"]["value"]
    metadata = cv.DatasetMetadata(
        study=entry["study"],
        dataset_no=entry["dataset_no"],
        manoeuvre=entry["manoeuvre"],
        occupant=entry["occupant"],
        belt=entry["belt"],
        err_settings=err_settings,
        seat_back_angle_deg=_num(entry["seat_back_angle_deg"], f"{key}.seat_back_angle_deg"),
        sensor_to_hip_m=tuple(float(v) for v in entry["sensor_to_hip_m"]["value"]),
        subjects=cv.Subjects(male=subjects["male"], female=subjects["female"], tests=subjects.get("tests")),
        corridor_definition=entry["corridor_definition"],
        onset_s=onset,
        sources=tuple(entry["sources"]),
        provenance=provenance_of(table, key),
        reconstruction=True,
        generator=f"tools/make_recordings.py {GENERATOR_VERSION} (reconstruction.yaml format {TABLE_FORMAT_VERSION})",
    )
    return ReconstructedDataset(metadata, t, ax, ay, yaw_rate, yaw_acc, err_events, references)


def write_dataset(data: ReconstructedDataset, path: Path) -> None:
    """Write in time order (one step at a time) so MCAP chunks do not overlap and readers stream."""
    pending_err = list(data.err_events)
    with RecordingWriter(path, data.metadata) as writer:
        for i, t in enumerate(data.t):
            t = float(t)
            while pending_err and pending_err[0][0] <= t + 1e-12:
                writer.write_err(*pending_err.pop(0))
            writer.write_imu(t, float(data.ax[i]), float(data.ay[i]), float(data.yaw_rate[i]))
            writer.write_accel(t, float(data.ax[i]), float(data.ay[i]), float(data.yaw_acc[i]))
            for topic, values in data.references.items():
                writer.write_point(topic, t, *(float(v) for v in values[i]))
        for event in pending_err:  # events after the last sample still belong to the file
            writer.write_err(*event)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", type=Path, default=DEFAULT_TABLE)
    parser.add_argument("--output-dir", type=Path, default=DEFAULT_OUTPUT_DIR)
    parser.add_argument("--dataset", action="append", help="only this dataset key (repeatable)")
    args = parser.parse_args(argv)
    try:
        table = load_table(args.table)
        keys = args.dataset or list(table["datasets"])
        unknown = [key for key in keys if key not in table["datasets"]]
        if unknown:
            raise TableError(f"unknown dataset {', '.join(unknown)} (known: {', '.join(table['datasets'])})")
        if not args.output_dir.is_dir():
            raise TableError(f"output directory {args.output_dir} does not exist")
        built = [(key, build_dataset(table, key)) for key in keys]  # build all first: a table error writes nothing
        for key, data in built:
            path = args.output_dir / f"{key}.mcap"
            write_dataset(data, path)
            print(f"{path}: {path.stat().st_size} bytes")
    except (OccupantError, KeyError, TypeError) as exc:
        what = f"missing table entry {exc}" if isinstance(exc, KeyError) else str(exc)
        print(f"make_recordings: {what}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
