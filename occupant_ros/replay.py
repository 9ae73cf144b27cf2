"""`occupant replay`: run recordings through the model and score it against their reference channels.

The vehicle stream is read and stepped in chunks (CHUNK_SAMPLES at a time
through Stepper.run, the code path the node uses), and only the model values at
the reference times and on a bounded plot grid over the reference span are
kept, so memory does not grow with the length of a recording.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from occupant_ros.config import (
    DEFAULT_DRIVE, DEFAULT_MODEL, DEFAULT_PARAMETER_SET, DRIVES, MODELS, load_model_config, load_parameter_sets,
    parse_override,
)
from occupant_ros.errors import OccupantError, RecordingError
from occupant_ros.metrics import ChannelMetrics, MetricsError, compare_channel
from occupant_ros.model import ModelConfig, Stepper

from occupant_ros.recording import (
    DatasetMetadata, RecordingWriter, open_recording, read_reference_channels, read_vehicle_samples,
)
from occupant_ros.recording import convention as cv

CHUNK_SAMPLES = 1000
# Model values on a uniform grid over the reference span, for plots and peaks:
# at least this fine, and never more than PLOT_MAX_POINTS points.
PLOT_STEP_S = 0.001
PLOT_MAX_POINTS = 10001
# A progress line on stderr at most this often during one recording [s wall time].
PROGRESS_EVERY_S = 5.0

# Model output columns fed to the resampler: head xyz, T1 xyz, belt tension.
OUTPUT_COLUMNS = ("head_x", "head_y", "head_z", "t1_x", "t1_y", "t1_z", "belt_force")
_AXES = "xyz"
PREDICTED_BELT_TOPIC = "/occupant/belt_force"


class ReplayError(OccupantError):
    """A recording cannot be replayed (no reference channels, nothing to compare)."""


@dataclass(frozen=True)
class ReferenceChannel:
    """One compared channel: the reference mean and corridor on the recording's time base (s after first IMU stamp)."""

    name: str  # e.g. head_x, t1_y, belt_force (an OUTPUT_COLUMNS entry)
    topic: str  # the mean topic
    unit: str  # m | N
    t: np.ndarray
    mean: np.ndarray
    lower: np.ndarray | None
    upper: np.ndarray | None

    @property
    def column(self) -> int:
        return OUTPUT_COLUMNS.index(self.name)


@dataclass
class RecordingReplay:
    """Everything a report needs about one replayed recording."""

    path: Path
    metadata: DatasetMetadata
    model: str
    parameter_sets: list[str]
    configured_back_angle_deg: float
    t0: float  # first /vehicle/imu stamp [s]; all times below are relative to it
    samples: int
    duration_s: float
    channels: list[ReferenceChannel]
    plot_t: np.ndarray  # (M,)
    plot_values: np.ndarray  # (N sets, M, len(OUTPUT_COLUMNS))
    metrics: dict[tuple[str, str], ChannelMetrics] = field(default_factory=dict)  # (set, channel)
    metric_errors: dict[tuple[str, str], str] = field(default_factory=dict)
    diverged: dict[str, bool] = field(default_factory=dict)
    output_bag: Path | None = None

    @property
    def name(self) -> str:
        return self.path.stem


# --------------------------------------------------------------------------- CLI
def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="recording(s) following docs/recording-convention")
    p.add_argument("--report", type=Path, required=True, metavar="DIR",
                   help="directory for metrics.json, report.md and the plots (created)")
    p.add_argument("--model", choices=MODELS, default=DEFAULT_MODEL, help="pendulum model (default: %(default)s)")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--parameter-set", metavar="NAME", default=None,
                       help="parameter set (default: the middle set of the model's family, SD or DD)")
    which.add_argument("--family", action="store_true",
                       help="all parameter sets of the model (SA-SG or DA-DG) in one batched run")
    p.add_argument("--drive", choices=DRIVES, default=DEFAULT_DRIVE,
                   help="left- or right-hand drive, decides the seat side (default: %(default)s)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override a config/model.yaml value (as for simulate); the recording's "
                        "belt, occupant and sensor_to_hip still apply")
    p.add_argument("--output-bag", type=Path, metavar="OUT.mcap",
                   help="write inputs, references and predicted topics to one MCAP (with several "
                        "recordings: OUT_<recording>.mcap each)")


def run(args: argparse.Namespace) -> int:
    from occupant_ros import report  # matplotlib only when replay runs

    sets = parameter_set_names(args.model, args.parameter_set, args.family)
    overrides = dict(parse_override(text) for text in args.overrides)
    # Bad options fail once, before any recording is read.
    load_model_config(model=args.model, parameter_set=sets[0], drive=args.drive, overrides=overrides)
    results: list[RecordingReplay] = []
    failures: list[tuple[Path, str]] = []
    for i, path in enumerate(args.bags, 1):
        out_bag = _output_bag_path(args.output_bag, path, len(args.bags))
        started = time.monotonic()
        try:
            result = replay_recording(path, args.model, sets, drive=args.drive, overrides=overrides,
                                      output_bag=out_bag, progress=_progress_printer(path))
        except OccupantError as exc:
            text = " ".join(str(exc).split())
            print(f"occupant replay: error: {text}", file=sys.stderr)
            failures.append((path, text))
            continue
        results.append(result)
        print(f"occupant replay: [{i}/{len(args.bags)}] {path.name}: {result.samples} samples, "
              f"{len(sets)} set(s), {len(result.channels)} channel(s), {time.monotonic() - started:.1f} s",
              file=sys.stderr)
    if results:
        report.write_report(args.report, results, failures)
        print(f"occupant replay: report in {args.report}", file=sys.stderr)
    return 2 if failures else 0


def _progress_printer(path: Path):  # noqa: ANN202 - a callback
    last = [time.monotonic()]

    def progress(t_rel: float) -> None:
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVERY_S:
            last[0] = now
            print(f"occupant replay: {path.name}: {t_rel:.1f} s of recording processed", file=sys.stderr)

    return progress


def _output_bag_path(option: Path | None, bag: Path, count: int) -> Path | None:
    if option is None:
        return None
    if count == 1:
        return option
    return option.with_name(f"{option.stem}_{bag.stem}{option.suffix or '.mcap'}")


def parameter_set_names(model: str, parameter_set: str | None, family: bool) -> list[str]:
    """Parameter set names to run: the whole family, the named one, or the default."""
    if family:
        return list(load_parameter_sets()[model])
    return [parameter_set or DEFAULT_PARAMETER_SET[model]]


# --------------------------------------------------------------------------- configuration
def recording_overrides(meta: DatasetMetadata, has_err_topic: bool) -> dict[str, Any]:
    """Config overrides the recording's metadata implies (sensor position, ERR force and timing)."""
    over: dict[str, Any] = {
        "vehicle.sensor_to_hip_x": float(meta.sensor_to_hip_m[0]),
        "vehicle.sensor_to_hip_y": float(meta.sensor_to_hip_m[1]),
    }
    if meta.err_settings is not None:
        over["err.peak_force"] = float(meta.err_settings.force_N)
        if not has_err_topic:
            # No trigger signal recorded: fire at the documented time before onset.
            over["err.activation_time"] = meta.onset_s - meta.err_settings.trigger_before_onset_s
    return over


def recording_configs(meta: DatasetMetadata, model: str, sets: list[str], drive: str,
                      overrides: dict[str, Any], has_err_topic: bool) -> list[ModelConfig]:
    """One config per set: belt and occupant from the recording, seat-back angle kept as configured."""
    over = {**recording_overrides(meta, has_err_topic), **overrides}
    return [
        load_model_config(model=model, parameter_set=name, occupant=meta.occupant, belt=meta.belt,
                          drive=drive, overrides=over)
        for name in sets
    ]


# --------------------------------------------------------------------------- references
def reference_channels(raw: dict[str, tuple[np.ndarray, np.ndarray]], t0: float) -> list[ReferenceChannel]:
    """The comparable channels among /reference/* (components that are not all NaN)."""
    groups: list[tuple[str, dict[str, str], str, tuple[int, ...]]] = [
        (body, {b: cv.REFERENCE_DISPLACEMENT_TOPICS[(body, b)] for b in cv.CORRIDOR_BOUNDS}, "m", (0, 1, 2))
        for body in cv.BODIES
    ]
    groups.append(("belt_force", dict(cv.BELT_FORCE_TOPICS), "N", (0,)))
    channels: list[ReferenceChannel] = []
    for base, topics, unit, components in groups:
        if topics["mean"] not in raw:
            continue
        t_abs, mean = raw[topics["mean"]]
        if t_abs.size < 2:
            continue
        order = np.argsort(t_abs, kind="stable")
        t = t_abs[order] - t0
        for c in components:
            m = mean[order, c]
            if not np.any(np.isfinite(m)):
                continue
            bounds: dict[str, np.ndarray | None] = {}
            for b in ("lower", "upper"):
                bt = raw.get(topics[b])
                ok = bt is not None and bt[0].shape == t_abs.shape and np.allclose(np.sort(bt[0]), t_abs[order])
                if ok:
                    vals = bt[1][np.argsort(bt[0], kind="stable"), c]
                    bounds[b] = vals if np.any(np.isfinite(vals)) else None
                else:
                    bounds[b] = None  # corridor missing or on another time base: not used
            name = base if base == "belt_force" else f"{base}_{_AXES[c]}"
            channels.append(ReferenceChannel(name, topics["mean"], unit, t, m, bounds["lower"], bounds["upper"]))
    return channels


# --------------------------------------------------------------------------- streaming
class StreamingResampler:
    """Linear interpolation of a chunked model output onto fixed target times, chunk by chunk.

    Holds only the targets and one carried-over sample, so memory is set by the
    number of targets, not by the length of the stream.
    """

    def __init__(self, targets: np.ndarray, lanes: int, width: int) -> None:
        self.targets = np.asarray(targets, dtype=float)
        self.values = np.full((lanes, self.targets.size, width), np.nan)
        self._next = 0
        self._last_t: float | None = None
        self._last_v: np.ndarray | None = None

    def feed(self, t: np.ndarray, v: np.ndarray) -> None:
        """t (T,) increasing, v (lanes, T, width)."""
        if t.size == 0:
            return
        if self._last_t is not None and self._last_v is not None:
            t = np.concatenate(([self._last_t], t))
            v = np.concatenate((self._last_v[:, None, :], v), axis=1)
        end = int(np.searchsorted(self.targets, t[-1], side="right"))
        sel = self.targets[self._next:end]
        valid = sel >= t[0]  # targets before the first sample stay NaN
        if valid.any():
            idx = np.arange(self._next, end)[valid]
            for lane in range(v.shape[0]):
                for col in range(v.shape[2]):
                    self.values[lane, idx, col] = np.interp(sel[valid], t, v[lane, :, col])
        self._next = end
        self._last_t = float(t[-1])
        self._last_v = v[:, -1, :].copy()


def _chunks(samples: Iterator[np.ndarray], size: int) -> Iterator[np.ndarray]:
    buf = np.empty((size, 6))
    n = 0
    for s in samples:
        buf[n] = s
        n += 1
        if n == size:
            yield buf
            buf = np.empty((size, 6))
            n = 0
    if n:
        yield buf[:n]


def replay_recording(
    path: Path,
    model: str,
    sets: list[str],
    drive: str = DEFAULT_DRIVE,
    overrides: dict[str, Any] | None = None,
    output_bag: Path | None = None,
    progress: Any = None,
    chunk_samples: int = CHUNK_SAMPLES,
) -> RecordingReplay:
    """Replay one recording through all `sets` in one batched Stepper and compute every channel's metrics."""
    path = Path(path)
    with ExitStack() as stack:
        rec = stack.enter_context(open_recording(path))
        meta = rec.metadata
        topics = rec.topics()
        rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
        raw_refs = read_reference_channels(rec)
        if not any(cv.REFERENCE_DISPLACEMENT_TOPICS[(b, "mean")] in raw_refs for b in cv.BODIES) \
                and cv.BELT_FORCE_TOPICS["mean"] not in raw_refs:
            present = ", ".join(sorted(topics)) or "none"
            raise RecordingError(f"{path}: no reference mean topic (/reference/<body>_displacement/mean or "
                                 f"/reference/belt_force/mean) to compare with (topics present: {present})")
        configs = recording_configs(meta, model, sets, drive, dict(overrides or {}),
                                    has_err_topic=topics.get(cv.ERR_TOPIC) == cv.BOOL_TYPE)
        stepper = Stepper(configs)

        samples = read_vehicle_samples(rec)
        first = next(samples, None)
        if first is None:
            raise RecordingError(f"{path}: {cv.IMU_TOPIC} has no messages")
        t0 = float(first[0])
        channels = reference_channels(raw_refs, t0)
        if not channels:
            raise ReplayError(f"{path}: the reference topics hold no finite values to compare with")
        ref_lo = min(float(c.t[0]) for c in channels)
        ref_hi = max(float(c.t[-1]) for c in channels)
        # a whole number of PLOT_STEP_S steps, so the grid contains every ms (and so 100 Hz / 1 kHz sample times)
        n_plot = int(min(PLOT_MAX_POINTS, max(2, math.ceil((ref_hi - ref_lo) / PLOT_STEP_S - 1e-9) + 1)))
        plot_t = np.linspace(ref_lo, ref_hi, n_plot)
        targets = np.unique(np.concatenate([plot_t, *[c.t for c in channels]]))
        resampler = StreamingResampler(targets, stepper.n, len(OUTPUT_COLUMNS))

        writer = _BagCopier(stack, path, output_bag, meta, sets, t0) if output_bag is not None else None
        diverged = np.zeros(stepper.n, dtype=bool)
        count = 0
        t_last = 0.0

        def all_samples() -> Iterator[np.ndarray]:
            yield first
            yield from samples

        for chunk in _chunks(all_samples(), chunk_samples):
            chunk = chunk.copy()
            chunk[:, 0] -= t0  # the model runs on time since the first IMU stamp (ns-exact float arithmetic)
            res = stepper.run(chunk)
            out = np.concatenate((res.head, res.t1, res.belt_force[..., None]), axis=2)
            resampler.feed(res.t, out)
            diverged |= res.diverged.any(axis=1)
            if writer is not None:
                writer.write_chunk(res.t, out)
            count += chunk.shape[0]
            t_last = float(res.t[-1])
            if progress is not None:
                progress(t_last)
        if writer is not None:
            writer.finish()

    values = resampler.values
    index = {t: i for i, t in enumerate(targets)}
    result = RecordingReplay(
        path=path, metadata=meta, model=model, parameter_sets=list(sets),
        configured_back_angle_deg=math.degrees(configs[0].seat.back_angle),
        t0=t0, samples=count, duration_s=t_last, channels=channels,
        plot_t=plot_t, plot_values=values[:, [index[t] for t in plot_t], :],
        diverged={name: bool(d) for name, d in zip(sets, diverged)},
        output_bag=output_bag,
    )
    start = float(meta.onset_s)
    for ch in channels:
        ref_idx = [index[t] for t in ch.t]
        in_window = (plot_t >= start) & (plot_t <= ch.t[-1])
        for lane, name in enumerate(sets):
            predicted = values[lane, ref_idx, ch.column]
            model_peak = None
            fine = result.plot_values[lane, in_window, ch.column]
            if fine.size and np.all(np.isfinite(fine)):
                i = int(np.argmax(np.abs(fine)))
                model_peak = (float(fine[i]), float(plot_t[in_window][i]))
            try:
                result.metrics[(name, ch.name)] = compare_channel(
                    ch.t, ch.mean, predicted, ch.lower, ch.upper, start=start, end=float(ch.t[-1]),
                    model_peak=model_peak,
                )
            except MetricsError as exc:
                result.metric_errors[(name, ch.name)] = str(exc)
    return result


# --------------------------------------------------------------------------- output bag
class _BagCopier:
    """Writes an output MCAP in one pass: the input's vehicle and reference topics, then the prediction, chunk by chunk.

    The input topics are read through a second handle on the recording and
    copied up to the time of each model chunk, so the file stays roughly in
    time order without holding the stream in memory.
    """

    def __init__(self, stack: ExitStack, source: Path, out: Path, meta: DatasetMetadata,
                 sets: list[str], t0: float) -> None:
        self._rec = stack.enter_context(open_recording(source))
        copied = [topic for topic, type_name in self._rec.topics().items()
                  if type_name in cv.MESSAGE_DEFINITIONS and (topic.startswith("/vehicle/") or cv.is_reference_topic(topic))]
        self._types = self._rec.topics()
        self._source = self._rec.messages(sorted(copied))
        self._pending: tuple[str, int, Any] | None = None
        self._writer = RecordingWriter(out, meta)
        stack.callback(self._writer.abort)  # no-op after a successful finish()
        self._t0 = t0
        prefix = ["/occupant"] if len(sets) == 1 else [f"/occupant/{name}" for name in sets]
        self._prefixes = prefix

    def _copy(self, topic: str, log_time_ns: int, msg: Any) -> None:
        self._writer.write_copy(topic, self._types[topic], log_time_ns, msg)

    def write_chunk(self, t_rel: np.ndarray, out: np.ndarray) -> None:
        t_abs = t_rel + self._t0
        self._copy_until(round(float(t_abs[-1]) * 1e9))
        w = self._writer
        out = np.where(np.isinf(out), np.nan, out)  # a diverged lane: NaN = no value
        for k, t in enumerate(t_abs):
            tf = float(t)
            for lane, prefix in enumerate(self._prefixes):
                row = out[lane, k]
                w.write_point(f"{prefix}/head_displacement", tf, *map(float, row[0:3]))
                w.write_point(f"{prefix}/t1_displacement", tf, *map(float, row[3:6]))
                w.write_vector(f"{prefix}/belt_force", tf, float(row[6]), 0.0, 0.0)

    def _copy_until(self, limit_ns: float) -> None:
        while True:
            if self._pending is None:
                self._pending = next(self._source, None)
                if self._pending is None:
                    return
            topic, log_time, msg = self._pending
            if log_time > limit_ns:
                return
            self._copy(topic, log_time, msg)
            self._pending = None

    def finish(self) -> None:
        self._copy_until(math.inf)
        self._writer.close()
