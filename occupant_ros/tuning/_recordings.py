"""A recording prepared for tuning: vehicle samples and reference traces on the objective grid."""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import MODELS, load_model_config
from ..errors import RecordingError, TuningError
from ..evaluation import interpolate, recording_overrides, reference_channels
from ..model import ModelConfig
from ..recording import convention as cv
from ..recording import open_recording, read_reference_channels, read_vehicle_samples
from ._objective import CHANNELS, WINDOW_BEFORE_ONSET_S

# Sign weight of the corridor spread: tanh(mean / (this x peak |mean|)) -> 0 where the mean is ~0.
SIGN_SOFTNESS = 0.05
_VOLUNTEER_TOPIC = re.compile(r"^/volunteer/([A-Za-z0-9_]+)/(head|t1)_displacement$")


@dataclass
class TuningRecording:
    """One recording prepared for tuning: inputs, reference traces on the objective grid."""

    path: Path
    sha256: str
    configs: dict[str, ModelConfig]  # model -> the recording's inputs (recording_overrides), the load's overrides
    samples: np.ndarray  # (T, 6), t relative to the first IMU stamp
    grid: np.ndarray  # (n,) uniform objective grid [s], onset - 0.5 s .. end of the references
    mean: dict[str, np.ndarray]  # channel -> (n,) corridor mean on the grid
    inner: dict[str, np.ndarray]  # channel -> (n,) corridor bound nearer zero (stiff end)
    outer: dict[str, np.ndarray]  # channel -> (n,) bound farther from zero (compliant end)
    volunteers: dict[str, dict[str, np.ndarray]]  # id -> channel -> (n,)
    missing: dict[str, str] = field(default_factory=dict)  # channel -> why there is no reference


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read: {exc.strerror}") from None
    return h.hexdigest()


def _on_grid(t: np.ndarray, v: np.ndarray, grid: np.ndarray) -> np.ndarray | None:
    """Linear interpolation of the finite samples onto the grid; None unless they cover the whole grid."""
    ok = np.isfinite(t) & np.isfinite(v)
    if ok.sum() < 2:
        return None
    t, v = t[ok], v[ok]
    step = grid[1] - grid[0] if grid.size > 1 else 0.0
    if t[0] > grid[0] + 0.5 * step or t[-1] < grid[-1] - 0.5 * step:
        return None  # no extrapolation: the reference does not span the window
    return interpolate(t, v[None], grid)[0]


def load_recording(path: Path, overrides: dict[str, Any] | None = None, model_yaml: Path | None = None,
                   ) -> TuningRecording:
    """Read a recording's vehicle samples and reference channels (RecordingError/TuningError if unusable); its
    configs are on `model_yaml` (default: config_dir()'s), `overrides` (--body, --set) winning over the recording's."""
    path = Path(path)
    with open_recording(path) as rec:
        meta = rec.metadata
        topics = rec.topics()
        rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
        raw = read_reference_channels(rec)
        samples = np.array(list(read_vehicle_samples(rec)), dtype=float).reshape(-1, 6)
    if samples.shape[0] < 2:
        raise TuningError(f"{path}: {cv.IMU_TOPIC} has fewer than 2 samples")
    t0 = float(samples[0, 0])
    samples[:, 0] -= t0
    channels = {c.name: c for c in reference_channels(raw, t0)}
    vol_raw: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for topic, (t, xyz) in raw.items():
        m = _VOLUNTEER_TOPIC.match(topic)
        if m:
            order = np.argsort(t, kind="stable")
            for axis, c in (("x", 0), ("y", 1)):
                vol_raw.setdefault(m.group(1), {})[f"{m.group(2)}_{axis}"] = (t[order] - t0, xyz[order, c])
    times = [c.t for c in channels.values()] + [tv[0] for v in vol_raw.values() for tv in v.values()]
    if not times:
        raise TuningError(f"{path}: no reference channels (/reference/* or /volunteer/*) to tune against")
    ref_t = np.concatenate(times)
    steps = np.diff(np.sort(np.unique(ref_t)))
    dt = float(np.median(steps)) if steps.size else 0.0
    start = max(float(meta.onset_s) - WINDOW_BEFORE_ONSET_S, float(samples[0, 0]), float(ref_t.min()))
    end = min(float(ref_t.max()), float(samples[-1, 0]))
    if not dt > 0 or end - start < 4 * dt:
        raise TuningError(f"{path}: reference channels span too little time after the onset to tune against")
    grid = start + dt * np.arange(int(math.floor((end - start) / dt + 1e-9)) + 1)
    mean: dict[str, np.ndarray] = {}
    inner: dict[str, np.ndarray] = {}
    outer: dict[str, np.ndarray] = {}
    missing: dict[str, str] = {}
    for name in CHANNELS:
        ch = channels.get(name)
        g = None if ch is None else _on_grid(ch.t, ch.mean, grid)
        if g is None:
            missing[name] = "no reference topic" if ch is None else "reference does not cover the window"
            continue
        mean[name] = g
        lo = None if ch.lower is None else _on_grid(ch.t, ch.lower, grid)
        hi = None if ch.upper is None else _on_grid(ch.t, ch.upper, grid)
        if lo is None or hi is None:
            inner[name] = outer[name] = g  # no corridor: every corridor target is the mean
            continue
        # Bound nearer zero = smaller excursion. Per sample, by the sign of the mean, smoothed by tanh so
        # the targets stay continuous where the mean crosses zero (there they collapse onto the mean).
        peak = max(float(np.max(np.abs(g))), 1e-12)
        s = np.tanh(g / (SIGN_SOFTNESS * peak))
        half = 0.5 * (hi - lo)
        centre = 0.5 * (hi + lo)
        inner[name] = centre - s * half
        outer[name] = centre + s * half
    volunteers: dict[str, dict[str, np.ndarray]] = {}
    for vid, chans in sorted(vol_raw.items()):
        on = {n: _on_grid(t, v, grid) for n, (t, v) in chans.items()}
        on = {n: v for n, v in on.items() if v is not None}
        if on:
            volunteers[vid] = on
    if not mean and not volunteers:
        raise TuningError(f"{path}: the reference channels hold no finite values over the tuning window")
    over = {**recording_overrides(meta, topics.get(cv.ERR_TOPIC) == cv.BOOL_TYPE, model_yaml), **(overrides or {})}
    configs = {m: load_model_config(model=m, occupant=meta.occupant, belt=meta.belt, overrides=over,
                                    model_yaml=model_yaml) for m in MODELS}
    return TuningRecording(path=path, sha256=_sha256(path), configs=configs, samples=samples, grid=grid,
                           mean=mean, inner=inner, outer=outer, volunteers=volunteers, missing=missing)
