"""Metrics comparing a predicted trace with a reference (volunteer mean and corridor).

Pure numpy, and the project's ISO/TS 18571 rating (occupant_ros.evaluation.rating,
numba). Every function takes plain arrays on one time base; resampling the model onto
the reference time base is the caller's job (occupant_ros.evaluation._replay); the ISO
rating resamples both curves to 10 kHz itself, as the standard asks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import OccupantError
from .rating import RATE_HZ, IsoRating, IsoUndefined, rate, resample


class MetricsError(OccupantError):
    """Arrays given to a metric are malformed (shape, non-finite time, too few points)."""


@dataclass(frozen=True)
class ChannelMetrics:
    """All metrics of one channel over the evaluation window.

    Units are those of the inputs (m or N); times in s. `None` = undefined
    (no corridor given; a reference with no variation for ISO/TS 18571; a reference
    that is zero over the whole window has no peak, so no time of peak).
    """

    samples: int
    window_start_s: float
    window_end_s: float
    rmse: float
    peak_reference: float
    peak_model: float
    peak_error: float  # model - reference (signed peak values)
    time_of_peak_reference_s: float | None
    time_of_peak_model_s: float
    time_of_peak_error_s: float | None  # model - reference
    corridor_share: float | None
    iso: IsoRating | None
    iso_note: str = ""

    def as_dict(self) -> dict[str, object]:
        d = asdict(self)
        d["iso"] = None if self.iso is None else asdict(self.iso)
        return d


def _vectors(*arrays: np.ndarray) -> list[np.ndarray]:
    out = [np.asarray(a, dtype=float) for a in arrays]
    n = out[0].shape
    for a in out:
        if a.ndim != 1 or a.shape != n:
            raise MetricsError(f"arrays must be 1-D of equal length, got shapes {[x.shape for x in out]}")
    if n[0] == 0:
        raise MetricsError("empty trace")
    return out


def rmse(predicted: np.ndarray, reference: np.ndarray) -> float:
    """Root-mean-square difference of two traces on the same samples."""
    p, r = _vectors(predicted, reference)
    return float(np.sqrt(np.mean((p - r) ** 2)))


def peak(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(signed value, time) of the largest |y|; the first one on ties."""
    t, y = _vectors(t, y)
    i = int(np.argmax(np.abs(y)))
    return float(y[i]), float(t[i])


def sample_weights(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """Time each sample stands for inside [start, end]: half the interval to each neighbour, clipped."""
    (t,) = _vectors(t)
    if t.size == 1:
        return np.array([max(0.0, end - start)])
    mid = 0.5 * (t[1:] + t[:-1])
    lo = np.concatenate(([t[0]], mid))
    hi = np.concatenate((mid, [t[-1]]))
    out: np.ndarray = np.clip(np.minimum(hi, end) - np.maximum(lo, start), 0.0, None)
    return out


def corridor_share(t: np.ndarray, y: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                   start: float | None = None, end: float | None = None) -> float:
    """Share of the time in [start, end] (default: the whole trace) with lower <= y <= upper.

    Each sample stands for the time to the midpoints with its neighbours, so a
    non-uniform time base is weighted by time, not by sample count.
    """
    t, y, lo, up = _vectors(t, y, lower, upper)
    start = float(t[0]) if start is None else start
    end = float(t[-1]) if end is None else end
    w = sample_weights(t, start, end)
    total = float(w.sum())
    if total <= 0.0:
        raise MetricsError(f"corridor window [{start}, {end}] s holds no samples")
    inside = (y >= np.minimum(lo, up)) & (y <= np.maximum(lo, up))
    return float(w[inside].sum() / total)


def iso18571(t: np.ndarray, reference: np.ndarray, predicted: np.ndarray, rate_hz: float = RATE_HZ) -> IsoRating:
    """ISO/TS 18571 rating of `predicted` against `reference` (weights 0.4/0.2/0.2/0.2).

    Both curves are linearly interpolated onto a uniform grid at rate_hz (10 kHz, the
    standard's rate) from t[0] to t[-1], then rated by occupant_ros.evaluation.rating.
    Raises MetricsError if the rating is undefined (reference without variation, too few
    points, constant prediction).
    """
    t, r, p = _vectors(t, reference, predicted)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(r)) and np.all(np.isfinite(p))):
        raise MetricsError("ISO/TS 18571 needs finite traces")
    if t.size < 2 or not np.all(np.diff(t) > 0):
        raise MetricsError("ISO/TS 18571 needs an increasing time base")
    _, r, p = resample(t, r, p, rate_hz=rate_hz)
    try:
        return rate(r, p)
    except IsoUndefined as exc:
        raise MetricsError(str(exc)) from None


def compare_channel(
    t: np.ndarray,
    reference: np.ndarray,
    predicted: np.ndarray,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    start: float | None = None,
    end: float | None = None,
    model_peak: tuple[float, float] | None = None,
) -> ChannelMetrics:
    """Every metric of one channel over the window [start, end] of the reference time base t.

    predicted: the model on the same time base. model_peak: (value, time) of the
    model's peak found on a finer time base, if the caller has one (else taken
    from `predicted`). Samples where the prediction is NaN are left out.
    """
    t, r, p = _vectors(t, reference, predicted)
    start = float(t[0]) if start is None else float(start)
    end = float(t[-1]) if end is None else float(end)
    keep = (t >= start) & (t <= end) & np.isfinite(r) & np.isfinite(p)
    if lower is not None and upper is not None:
        lo, up = _vectors(lower, upper)
        keep &= np.isfinite(lo) & np.isfinite(up)
    if keep.sum() < 2:
        raise MetricsError(f"fewer than 2 comparable samples in [{start:g}, {end:g}] s")
    tw, rw, pw = t[keep], r[keep], p[keep]
    ref_peak = peak(tw, rw)
    # A reference that is zero throughout has no peak: its argmax would be the window start,
    # and a time-of-peak error measured from there says nothing about the model.
    ref_peak_time = ref_peak[1] if ref_peak[0] != 0.0 else None
    mod_peak = model_peak if model_peak is not None else peak(tw, pw)
    share = None
    if lower is not None and upper is not None:
        share = corridor_share(tw, pw, lo[keep], up[keep], start, end)
    iso: IsoRating | None = None
    note = ""
    try:
        iso = iso18571(tw, rw, pw)
    except MetricsError as exc:
        note = str(exc)
    return ChannelMetrics(
        samples=int(tw.size), window_start_s=start, window_end_s=end,
        rmse=rmse(pw, rw),
        peak_reference=ref_peak[0], peak_model=mod_peak[0], peak_error=mod_peak[0] - ref_peak[0],
        time_of_peak_reference_s=ref_peak_time, time_of_peak_model_s=mod_peak[1],
        time_of_peak_error_s=None if ref_peak_time is None else mod_peak[1] - ref_peak_time,
        corridor_share=share, iso=iso, iso_note=note,
    )
