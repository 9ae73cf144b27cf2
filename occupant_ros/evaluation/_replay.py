"""Run one recording through the model and score it against its reference channels.

The vehicle stream is read and stepped in chunks (CHUNK_SAMPLES at a time
through Stepper.run, the code path the node uses), and only the model values at
the reference times and on a bounded plot grid over the reference span are
kept, so memory does not grow with the length of a recording.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ThreadPoolExecutor
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import DEFAULT_DRIVE, SetChoice
from ..errors import RecordingError
from ..model import ModelConfig, Stepper
from ..recording import (
    DEFAULT_LIMITS,
    DatasetMetadata,
    SizeLimits,
    open_recording,
    read_reference_channels,
    read_vehicle_samples,
)
from ..recording import convention as cv
from ._inputs import OUTPUT_COLUMNS, ReferenceChannel, as_choices, recording_configs, reference_channels
from ._prediction_bag import PredictionBag
from .arc_length import ArcMetrics, ArcReference, arc_references, model_path, score_path
from .metrics import ChannelMetrics, MetricsError, compare_channel

CHUNK_SAMPLES = 1000
# Model values on a uniform grid over the reference span, for plots and peaks:
# at least this fine, and never more than PLOT_MAX_POINTS points.
PLOT_STEP_S = 0.001
PLOT_MAX_POINTS = 10001



@dataclass
class RecordingReplay:
    """Everything a report needs about one replayed recording."""

    path: Path
    metadata: DatasetMetadata
    model: str
    parameter_sets: list[str]  # set labels, one per lane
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
    plot_inputs: np.ndarray | None = None  # (M, 3) ax, ay [m/s^2], yaw rate [rad/s] on plot_t
    set_choices: list[SetChoice] = field(default_factory=list)  # where each lane's set comes from
    configs: list[ModelConfig] = field(default_factory=list)  # each lane's configuration as run
    arcs: list[ArcReference] = field(default_factory=list)  # arc-length corridors the recording carries
    arc_metrics: dict[tuple[str, str], ArcMetrics | None] = field(default_factory=dict)  # (set, body)

    @property
    def name(self) -> str:
        return self.path.stem


# --------------------------------------------------------------------------- resampling
def interpolate(t_src: np.ndarray, values: np.ndarray, t_dst: np.ndarray) -> np.ndarray:
    """Linear interpolation along axis 1: values (N, T, ...) sampled at t_src (T,) -> (N, len(t_dst), ...).

    t_src must increase. Outside [t_src[0], t_src[-1]] the end segments extend
    linearly; callers that must not extrapolate select their targets first.
    With one source sample every target gets that sample.
    """
    t_src = np.asarray(t_src, dtype=float)
    t_dst = np.asarray(t_dst, dtype=float)
    values = np.asarray(values, dtype=float)
    if t_src.size == 1:
        return np.repeat(values[:, :1], t_dst.size, axis=1)
    idx = np.clip(np.searchsorted(t_src, t_dst, side="right") - 1, 0, t_src.size - 2)
    w = (t_dst - t_src[idx]) / (t_src[idx + 1] - t_src[idx])
    w = w.reshape((1, -1) + (1,) * (values.ndim - 2))
    out: np.ndarray = values[:, idx] * (1.0 - w) + values[:, idx + 1] * w
    return out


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
            self.values[:, idx, :] = interpolate(t, v, sel[valid])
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
    sets: list[str | SetChoice],
    drive: str = DEFAULT_DRIVE,
    overrides: dict[str, Any] | None = None,
    output_bag: Path | None = None,
    progress: Any = None,
    chunk_samples: int = CHUNK_SAMPLES,
    workers: int | None = None,
    executor: Executor | None = None,
    on_stepped: Callable[[RecordingReplay], None] | None = None,
    limits: SizeLimits = DEFAULT_LIMITS,
) -> RecordingReplay:
    """Replay one recording through all `sets` in one batched Stepper and compute every channel's metrics.

    The channel ratings run on `executor` if one is given (a pool shared by recordings
    replayed side by side), else on `workers` threads of their own (default: one per CPU);
    the ISO/TS 18571 kernels release the GIL. `on_stepped(result)` is called once the model
    has run, before the ratings fill `result.metrics` (so its plots can be drawn meanwhile).
    `limits` caps the recording's decompressed chunks and messages.
    """
    path = Path(path)
    choices = as_choices(list(sets))
    labels = [c.label for c in choices]
    with ExitStack() as stack:
        rec = stack.enter_context(open_recording(path, limits))
        meta = rec.metadata
        raw_refs = _references(rec, path)
        configs = recording_configs(meta, model, choices, drive, dict(overrides or {}),
                                    has_err_topic=rec.topics().get(cv.ERR_TOPIC) == cv.BOOL_TYPE)
        stepper = Stepper(configs)

        samples = read_vehicle_samples(rec)
        first = next(samples, None)
        if first is None:
            raise RecordingError(f"{path}: {cv.IMU_TOPIC} has no messages")
        t0 = float(first[0])
        channels = reference_channels(raw_refs, t0)
        plot_t, targets = _plot_grid(channels, path)
        resampler = StreamingResampler(targets, stepper.n, len(OUTPUT_COLUMNS))
        input_resampler = StreamingResampler(plot_t, 1, 3)  # the input pulse, for the report's plots

        writer = None if output_bag is None else PredictionBag(
            stack, path, output_bag, meta, [topic_token(s) for s in labels], t0, limits, stepper)
        diverged = np.zeros(stepper.n, dtype=bool)
        count, t_last = 0, 0.0
        for chunk in _chunks(itertools.chain([first], samples), chunk_samples):
            chunk = chunk.copy()
            chunk[:, 0] -= t0  # the model runs on time since the first IMU stamp (ns-exact float arithmetic)
            res = stepper.run(chunk)
            out = np.concatenate((res.head, res.t1, res.chest, res.belt_force[..., None]), axis=2)  # OUTPUT_COLUMNS
            resampler.feed(res.t, out)
            input_resampler.feed(res.t, chunk[None, :, 1:4])
            diverged |= res.diverged.any(axis=1)
            if writer is not None:
                writer.write_chunk(res)
            count += chunk.shape[0]
            t_last = float(res.t[-1])
            if progress is not None:
                progress(t_last)
        if writer is not None:
            writer.finish()

    values = resampler.values
    index = {t: i for i, t in enumerate(targets)}
    result = RecordingReplay(
        path=path, metadata=meta, model=model, parameter_sets=list(labels),
        configured_back_angle_deg=math.degrees(configs[0].seat.back_angle),
        t0=t0, samples=count, duration_s=t_last, channels=channels,
        plot_t=plot_t, plot_values=values[:, [index[t] for t in plot_t], :],
        diverged={name: bool(d) for name, d in zip(labels, diverged)},
        output_bag=output_bag, set_choices=choices, configs=list(configs), plot_inputs=input_resampler.values[0],
        arcs=arc_references(raw_refs),
    )
    if on_stepped is not None:
        on_stepped(result)
    _score(result, values, index, workers, executor)
    return result


def _references(rec: Any, path: Path) -> dict[str, Any]:
    """The recording's reference channels; a recording with no reference mean to compare with is refused."""
    rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
    raw_refs = read_reference_channels(rec)
    if not any(cv.REFERENCE_DISPLACEMENT_TOPICS[(b, "mean")] in raw_refs for b in cv.REFERENCE_BODIES) \
            and cv.BELT_FORCE_TOPICS["mean"] not in raw_refs:
        present = ", ".join(sorted(rec.topics())) or "none"
        raise RecordingError(f"{path}: no reference mean topic (/reference/<body>_displacement/mean or "
                             f"/reference/belt_force/mean) to compare with (topics present: {present})")
    return raw_refs


def _plot_grid(channels: list[ReferenceChannel], path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The plot grid over the reference span, and every time the model is wanted at (grid and references)."""
    if not channels:
        raise RecordingError(f"{path}: the reference topics hold no finite values to compare with")
    ref_lo = min(float(c.t[0]) for c in channels)
    ref_hi = max(float(c.t[-1]) for c in channels)
    # a whole number of PLOT_STEP_S steps, so the grid contains every ms (and so 100 Hz / 1 kHz sample times)
    n_plot = int(min(PLOT_MAX_POINTS, max(2, math.ceil((ref_hi - ref_lo) / PLOT_STEP_S - 1e-9) + 1)))
    plot_t = np.linspace(ref_lo, ref_hi, n_plot)
    return plot_t, np.unique(np.concatenate([plot_t, *[c.t for c in channels]]))


def _score(result: RecordingReplay, values: np.ndarray, index: dict[float, int], workers: int | None,
           executor: Executor | None) -> None:
    """Every channel's metrics into result.metrics (or the reason into result.metric_errors).

    values: the model at the resampler's targets (lanes, targets, columns), index: target time -> row."""
    start = float(result.metadata.onset_s)
    plot_t = result.plot_t
    jobs = []
    for ch in result.channels:
        ref_idx = [index[t] for t in ch.t]
        in_window = (plot_t >= start) & (plot_t <= ch.t[-1])
        for lane, name in enumerate(result.parameter_sets):
            predicted = values[lane, ref_idx, ch.column]
            model_peak = None
            fine = result.plot_values[lane, in_window, ch.column]
            if fine.size and np.all(np.isfinite(fine)):
                i = int(np.argmax(np.abs(fine)))
                model_peak = (float(fine[i]), float(plot_t[in_window][i]))
            jobs.append(((name, ch.name), (ch.t, ch.mean, predicted, ch.lower, ch.upper, start, float(ch.t[-1]),
                                           model_peak)))
    for key, outcome in zip((k for k, _ in jobs), _map_parallel(_compare, [a for _, a in jobs], workers, executor)):
        if isinstance(outcome, ChannelMetrics):
            result.metrics[key] = outcome
        else:
            result.metric_errors[key] = outcome
    for ref in result.arcs:  # the path from the onset on, as `occupant corridor --arc-length` builds them
        for lane, name in enumerate(result.parameter_sets):
            path = model_path(plot_t, result.plot_values, lane, ref.body, start)
            result.arc_metrics[(name, ref.body)] = score_path(path, ref)


def topic_token(label: str) -> str:
    """A set label as one ROS name token: letters, digits and _, not starting with a digit."""
    token = re.sub(r"[^A-Za-z0-9_]", "_", label)
    return token if token and not token[0].isdigit() else f"s{token}"


def _compare(args: tuple[Any, ...]) -> ChannelMetrics | str:
    t, mean, predicted, lower, upper, start, end, model_peak = args
    try:
        return compare_channel(t, mean, predicted, lower, upper, start=start, end=end, model_peak=model_peak)
    except MetricsError as exc:
        return str(exc)


def _map_parallel(fn: Callable[[Any], Any], items: list[Any], workers: int | None,
                  executor: Executor | None = None) -> list[Any]:
    if executor is not None:
        return list(executor.map(fn, items))
    workers = min(len(items), workers or os.cpu_count() or 1)
    if workers <= 1:
        return [fn(a) for a in items]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(fn, items))
