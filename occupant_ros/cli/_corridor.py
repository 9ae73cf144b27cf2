"""`occupant corridor`: turn a lab's own runs into a reference recording that replays like the bundled bags."""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError, RecordingError, quote
from ..evaluation.corridor import METHODS, CorridorError, arc_length_corridor, time_corridor
from ..outputs import check_output_path
from ..recording import RecordingWriter, open_recording, read_reference_channels
from ..recording import convention as cv
from ..recording.reader import stamp_seconds
from ._csvio import BoundedLines

_AXES = "xyz"
TRAJECTORY_STEP_S = 0.001  # stamp spacing of the points of an arc-length corridor (orders them; not time)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", nargs="+", type=Path, metavar="RUN",
                   help="runs: MCAP recordings with /volunteer/<id>/<body>_displacement topics (one or more runs "
                        "each), or CSV files (one run each: t [s], then head_x ... t1_z [m])")
    p.add_argument("--output", type=Path, required=True, metavar="REF.mcap", help="reference recording to write")
    p.add_argument("--method", choices=METHODS, default="mean_sd",
                   help="corridor: mean ± 1 SD, or median with 16/84 %% quantiles (default: %(default)s)")
    p.add_argument("--arc-length", action="store_true",
                   help="also ARCGen arc-length corridors of each body's horizontal path (y over x) from the onset")
    p.add_argument("--vehicle", type=Path, metavar="BAG.mcap",
                   help="recording whose /vehicle/* topics and dataset metadata the output carries "
                        "(default: the first MCAP run; required for CSV runs only)")


@dataclasses.dataclass
class Run:
    source: Path
    run_id: str
    t: np.ndarray  # (n,) s after the file's first IMU stamp
    bodies: dict[str, np.ndarray]  # body -> (n, 3) m


def _log(msg: str) -> None:
    print(f"occupant corridor: {msg}", file=sys.stderr, flush=True)


def _first_imu_stamp(rec, path: Path) -> float:
    rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
    for _, _, msg in rec.messages([cv.IMU_TOPIC]):
        return stamp_seconds(msg)
    raise RecordingError(f"{path}: {cv.IMU_TOPIC} has no messages")


def _mcap_runs(path: Path) -> list[Run]:
    with open_recording(path) as rec:
        t0 = _first_imu_stamp(rec, path)
        raw = read_reference_channels(rec)
    runs: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for topic, (t, xyz) in raw.items():
        parts = topic.split("/")
        if len(parts) == 4 and parts[1] == "volunteer" and parts[3].endswith("_displacement"):
            body = parts[3][: -len("_displacement")]
            if body in cv.BODIES:
                runs.setdefault(parts[2], {})[body] = (t - t0, xyz)
    if not runs:
        raise CorridorError(f"{path}: no /volunteer/<id>/<body>_displacement topics (a run per volunteer id)")
    out = []
    for run_id, bodies in sorted(runs.items()):
        times = [t for t, _ in bodies.values()]
        t = times[0]
        if any(tt.shape != t.shape or not np.allclose(tt, t, atol=1e-9) for tt in times):
            raise CorridorError(f"{path}: run {run_id} has its bodies on different time bases")
        order = np.argsort(t, kind="stable")
        out.append(Run(path, run_id, t[order], {b: xyz[order] for b, (_, xyz) in bodies.items()}))
    return out


def _csv_run(path: Path) -> Run:
    columns = [f"{b}_{a}" for b in cv.BODIES for a in _AXES]
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            lines = BoundedLines(fh, path)
            rows = []
            for row in csv.reader(lines):
                rows.append(row)
                lines.record_done()
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise CorridorError(f"{path}: cannot read as CSV ({getattr(exc, 'strerror', None) or exc})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise CorridorError(f"{path}: empty CSV (expected a header t, {', '.join(columns)})")
    names = [c.strip() for c in rows[0]]
    if "t" not in names or not any(c in names for c in columns):
        raise CorridorError(f"{path}: a CSV run needs a header with t and some of {', '.join(columns)}")
    unknown = [n for n in names if n != "t" and n not in columns]
    if unknown or len(set(names)) != len(names):
        what = f"unknown column {quote(unknown[0])}" if unknown else "a column twice"
        raise CorridorError(f"{path}: {what} (expected t, {', '.join(columns)})")
    values = np.empty((len(rows) - 1, len(names)))
    for k, row in enumerate(rows[1:], 2):
        if len(row) != len(names):
            raise CorridorError(f"{path}: line {k}: {len(row)} fields, the header has {len(names)}")
        try:
            values[k - 2] = [float(cell) for cell in row]
        except ValueError:
            raise CorridorError(f"{path}: line {k}: not a number") from None
    t = values[:, names.index("t")]
    if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise CorridorError(f"{path}: t must be finite and increasing")
    if not np.all(np.isfinite(values)):
        raise CorridorError(f"{path}: values must be finite")
    bodies = {}
    for b in cv.BODIES:
        if any(f"{b}_{a}" in names for a in _AXES):
            bodies[b] = np.column_stack([values[:, names.index(f"{b}_{a}")] if f"{b}_{a}" in names
                                         else np.full(t.size, np.nan) for a in _AXES])
    return Run(path, path.stem, t, bodies)


def _check_alike(runs: list[Run]) -> None:
    if len(runs) < 2:
        where = runs[0].source if runs else "no runs"
        raise CorridorError(f"{where}: a corridor needs at least 2 runs, got {len(runs)}")
    for r in runs:
        if r.t.size < 2:
            raise CorridorError(f"{r.source}: run {r.run_id} has {r.t.size} sample(s); a corridor needs at least "
                                f"2 per run")
    first = runs[0]
    dt = float(np.median(np.diff(first.t)))
    for r in runs[1:]:
        if set(r.bodies) != set(first.bodies):
            raise CorridorError(f"{r.source}: run {r.run_id} has bodies {sorted(r.bodies)}, the first run "
                                f"({first.source}) {sorted(first.bodies)}")
        span, span0 = r.t[-1] - r.t[0], first.t[-1] - first.t[0]
        if r.t.size != first.t.size or abs(span - span0) > 0.5 * dt or abs(r.t[0] - first.t[0]) > 0.5 * dt:
            raise CorridorError(f"{r.source}: run {r.run_id} has {r.t.size} samples over {r.t[0]:.3f}-{r.t[-1]:.3f} s, "
                                f"the first run ({first.source}) {first.t.size} over {first.t[0]:.3f}-"
                                f"{first.t[-1]:.3f} s: runs must have the same length")
        for b, xyz in r.bodies.items():
            finite, finite0 = np.isfinite(xyz).all(axis=0), np.isfinite(first.bodies[b]).all(axis=0)
            if not np.array_equal(finite, finite0):
                raise CorridorError(f"{r.source}: run {r.run_id} {b} has other finite axes than the first run")


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    vehicle = args.vehicle or next((p for p in args.runs if p.suffix.lower() != ".csv"), None)
    inputs = [*args.runs, *([vehicle] if vehicle is not None else [])]
    out.parent.mkdir(parents=True, exist_ok=True)
    check_output_path(out, inputs)  # refused before any work: the output must not replace a run or the vehicle bag
    runs: list[Run] = []
    for i, path in enumerate(args.runs, 1):
        got = [_csv_run(path)] if path.suffix.lower() == ".csv" else _mcap_runs(path)
        runs += got
        _log(f"[{i}/{len(args.runs)}] {path.name}: {len(got)} run(s)")
    ids = [(r.source, r.run_id) for r in runs]
    if len(set(ids)) != len(ids):
        raise CorridorError("a run is given twice")
    _check_alike(runs)
    if vehicle is None:
        raise InputError("CSV runs carry no vehicle input: give --vehicle BAG.mcap")

    first = runs[0]
    corridors = {}
    for body in first.bodies:
        stack = np.stack([_interp3(first.t, r.t, r.bodies[body]) for r in runs])  # (runs, n, 3)
        corridors[body] = [time_corridor(first.t, stack[:, :, a], args.method)
                           if np.all(np.isfinite(stack[:, :, a])) else None for a in range(3)]

    with open_recording(vehicle) as rec:
        meta = rec.metadata
        t0 = _first_imu_stamp(rec, vehicle)
        onset = meta.onset_s
    trajectories = {}
    if args.arc_length:
        keep = first.t >= onset
        for body in first.bodies:
            if corridors[body][0] is None or corridors[body][1] is None:
                continue
            _log(f"ARCGen: {body} y over x, {len(runs)} runs")
            curves = [_interp3(first.t, r.t, r.bodies[body])[keep][:, :2] for r in runs]
            trajectories[body] = arc_length_corridor(curves)
        if not trajectories:
            raise CorridorError("--arc-length: no body has finite x and y in every run (an arc-length corridor "
                                "is the path y over x); leave out --arc-length for runs without a y axis")

    subjects = dataclasses.replace(meta.subjects, tests=len(runs))
    new_meta = dataclasses.replace(
        meta, corridor_definition=args.method, subjects=subjects,
        generator=f"occupant corridor (occupant_ros {__version__}): {len(runs)} runs, {args.method}"
                  + (", ARCGen arc-length" if args.arc_length else ""))
    _write(out, new_meta, vehicle, t0, first.t, corridors, trajectories, runs, inputs)
    _log(f"wrote {out}: {len(corridors)} body corridor(s) from {len(runs)} runs ({args.method})")
    return 0


def _interp3(t: np.ndarray, tr: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, tr, xyz[:, a]) for a in range(3)])


def _write(out: Path, meta: cv.DatasetMetadata, vehicle: Path, t0: float, t: np.ndarray, corridors: dict,
           trajectories: dict, runs: list[Run], inputs: list[Path]) -> None:
    with RecordingWriter(out, meta, inputs=inputs) as w, open_recording(vehicle) as rec:
        types = rec.topics()
        copied = sorted(topic for topic in types if topic.startswith("/vehicle/") and topic in types)
        for topic, log_time, msg in rec.messages(copied):
            w.write_copy(topic, types[topic], log_time, msg)
        for body, axes in corridors.items():
            for bound in cv.CORRIDOR_BOUNDS:
                topic = cv.REFERENCE_DISPLACEMENT_TOPICS[(body, bound)]
                vals = np.column_stack([np.full(t.size, np.nan) if c is None else
                                        {"mean": c.centre, "lower": c.lower, "upper": c.upper}[bound] for c in axes])
                for k, tk in enumerate(t):
                    w.write_point(topic, t0 + float(tk), *map(float, vals[k]))
        for r in runs:  # the runs themselves, for `occupant tune --target volunteers`
            for body, xyz in r.bodies.items():
                topic = cv.volunteer_topic(_safe_id(r, runs), body)
                vals = _interp3(t, r.t, xyz)
                for k, tk in enumerate(t):
                    w.write_point(topic, t0 + float(tk), *map(float, vals[k]))
        start = t0 + float(meta.onset_s)
        for body, arc in trajectories.items():
            for name, pts in (("mean", arc.average), ("inner", arc.inner), ("outer", arc.outer)):
                topic = f"/reference/{body}_trajectory/{name}"
                for k, (x, y) in enumerate(pts):
                    w.write_point(topic, start + k * TRAJECTORY_STEP_S, float(x), float(y), float("nan"))


def _safe_id(r: Run, runs: list[Run]) -> str:
    """Volunteer ids unique across files: the file stem is prefixed where two files share an id."""
    clash = sum(1 for x in runs if x.run_id == r.run_id) > 1
    text = f"{r.source.stem}_{r.run_id}" if clash else r.run_id
    return "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in text)
