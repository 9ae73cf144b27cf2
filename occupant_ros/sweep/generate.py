"""Many built-in manoeuvres at once, written straight into one samples array.

The signals are those of ``model/manoeuvres.py`` (the definition), value for
value and bit for bit (``test/test_sweep.py`` compares them): the same
floating-point operations in the same order, element by element. What is
saved is everything around them: one pass over the output instead of one
numpy call per column and per case, and the cosines and sines only where a
ramp or the lane-change sine is between its ends. Outside those intervals
the clipped phase is exactly 0 or 1, so the value there is one constant per
end, computed once with the same numpy functions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model import N_SAMPLE, Sample
from ..model.manoeuvres import G

BRAKING, LANE_CHANGE, COMBINED = 0, 1, 2
KINDS = {"braking": BRAKING, "lane-change": LANE_CHANGE, "combined": COMBINED}


def _ramp_values(x: np.ndarray) -> np.ndarray:
    """manoeuvres._ramp after its clip, for clipped phases x."""
    return 0.5 - 0.5 * np.cos(math.pi * x)


def _sine_values(phase: np.ndarray) -> np.ndarray:
    """The lane change's unit sine of clipped phases (manoeuvres.lane_change)."""
    return np.sin(2.0 * math.pi * phase)


# column positions as compile-time constants of _fill
_T, _AX, _AY, _YAW_RATE, _YAW_ACC, _ERR = (int(c) for c in (Sample.T, Sample.AX, Sample.AY, Sample.YAW_RATE,
                                                           Sample.YAW_ACC, Sample.ERR))
RAMP_ENDS = _ramp_values(np.array([0.0, 1.0]))  # before and after a ramp
SINE_ENDS = _sine_values(np.array([0.0, 1.0]))  # before and after the sine (sin(2 pi) is not 0.0)


def _active(t: np.ndarray, t0: np.ndarray, width: np.ndarray, use: np.ndarray, values):
    """Per case, the samples [lo, hi) where (t - t0) / width may lie inside (0, 1), and the values there.

    Below lo, t < t0, so the clipped phase is 0; from hi on, t - t0 exceeds
    width by two samples' worth of time, far more than any rounding, so it is
    1. width 0 (a braking step): lo = hi = the first sample with t >= t0, as
    manoeuvres._ramp's (t >= t0). Cases where use is False get lo = hi = 0.
    Returns lo, hi (N,) int64, offsets (N,) into the values and the values.
    """
    margin = 2.0 * (t[1] - t[0]) if len(t) > 1 else 1.0
    step = width <= 0.0
    lo = np.searchsorted(t, np.where(step, t0, t0 - margin), side="left").astype(np.int64)
    hi = np.where(step, lo, np.searchsorted(t, t0 + width + margin, side="right")).astype(np.int64)
    lo[~use] = 0
    hi[~use] = 0
    hi = np.maximum(hi, lo)
    offsets = np.zeros(len(lo), dtype=np.int64)
    np.cumsum((hi - lo)[:-1], out=offsets[1:])
    tt, start, w = _gather(t, lo, hi, offsets, t0, width)
    phase = np.clip((tt - start) / w, 0.0, 1.0)  # as manoeuvres.py computes it, on these samples only
    return lo, hi, offsets, values(phase)


@njit(cache=True, nogil=True)
def _gather(t, lo, hi, offsets, t0, width):
    """t, t0 and width at every active sample, one after another (copies only)."""
    m = offsets[-1] + hi[-1] - lo[-1]
    tt = np.empty(m)
    start = np.empty(m)
    w = np.empty(m)
    for i in range(len(lo)):
        o = offsets[i] - lo[i]
        for j in range(lo[i], hi[i]):
            tt[o + j] = t[j]
            start[o + j] = t0[i]
            w[o + j] = width[i]
    return tt, start, w


@njit(cache=True, nogil=True)
def _fill(out, t, braking, lane, cx, cy, speed, err_time, r1, r2, sn, ramp_ends, sine_ends):
    nan = np.nan
    lo1, hi1, o1, v1 = r1
    lo2, hi2, o2, v2 = r2
    lo3, hi3, o3, v3 = sn
    before, after = ramp_ends[0], ramp_ends[1]
    for i in range(out.shape[0]):
        brakes, steers, e = braking[i], lane[i], err_time[i]
        for j in range(out.shape[1]):
            out[i, j, _T] = t[j]
            ax = 0.0
            if brakes:
                a = before if j < lo1[i] else (after if j >= hi1[i] else v1[o1[i] + j - lo1[i]])
                b = before if j < lo2[i] else (after if j >= hi2[i] else v2[o2[i] + j - lo2[i]])
                ax = cx[i] * (a - b)
            out[i, j, _AX] = ax
            ay = 0.0
            yaw_rate = 0.0
            if steers:
                s = sine_ends[0] if j < lo3[i] else (sine_ends[1] if j >= hi3[i] else v3[o3[i] + j - lo3[i]])
                ay = cy[i] * s
                yaw_rate = ay / speed[i]
            out[i, j, _AY] = ay
            out[i, j, _YAW_RATE] = yaw_rate
            out[i, j, _YAW_ACC] = nan
            out[i, j, _ERR] = nan if math.isnan(e) else (1.0 if t[j] >= e else 0.0)


def time_axis(length: float, rate: float) -> np.ndarray:
    """manoeuvres._blank's time column."""
    return np.arange(int(round(length * rate)) + 1) / rate


def fill_manoeuvres(out: np.ndarray, t: np.ndarray, kind: np.ndarray, braking_g: np.ndarray, lateral_g: np.ndarray,
                    onset: np.ndarray, duration: np.ndarray, rise: np.ndarray, left_first: np.ndarray,
                    speed: np.ndarray, err_time: np.ndarray) -> None:
    """Write N manoeuvres into out (N, T, 6), columns as model.SAMPLE_FIELDS.

    Case i is GENERATORS[kind[i]] called with: braking: severity_g =
    braking_g[i]; lane-change: severity_g = lateral_g[i]; combined: severity_g
    = lateral_g[i], braking_severity_g = braking_g[i]; and onset, duration,
    rise, left_first, speed [s, s, s, bool, m/s] as given (the entries a kind
    does not use are ignored), on the time axis t (T,) [s]. err_time (N,) [s]:
    the err column is (t >= err_time) as 0/1, NaN where err_time is NaN.
    """
    n = len(kind)
    if out.shape != (n, len(t), N_SAMPLE):
        raise ValueError(f"out must have shape ({n}, {len(t)}, {N_SAMPLE}), got {out.shape}")
    # a few cases at a time: the intermediate arrays stay small (in cache, no fresh pages)
    step = max(1, CHUNK_SAMPLES // max(len(t), 1))
    for a in range(0, n, step):
        b = min(a + step, n)
        _fill_some(out[a:b], t, *(np.asarray(x)[a:b] for x in (kind, braking_g, lateral_g, onset, duration, rise,
                                                                 left_first, speed, err_time)))


CHUNK_SAMPLES = 1 << 17


def _fill_some(out, t, kind, braking_g, lateral_g, onset, duration, rise, left_first, speed, err_time) -> None:
    f = np.ascontiguousarray
    kind = np.asarray(kind)
    braking = kind != LANE_CHANGE
    lane = kind != BRAKING
    onset, duration, rise = (f(np.asarray(a, dtype=float)) for a in (onset, duration, rise))
    r1 = _active(t, onset, rise, braking, _ramp_values)
    r2 = _active(t, onset + duration, rise, braking, _ramp_values)
    sn = _active(t, onset, duration, lane, _sine_values)
    sign = np.where(np.asarray(left_first, dtype=bool), 1.0, -1.0)
    cx = -np.asarray(braking_g, dtype=float) * G  # -severity_g * G * level
    cy = sign * np.asarray(lateral_g, dtype=float) * G  # sign * severity_g * G * sin(...)
    _fill(out, f(t, dtype=float), f(braking), f(lane), f(cx), f(cy), f(np.asarray(speed, dtype=float)),
          f(np.asarray(err_time, dtype=float)), r1, r2, sn, RAMP_ENDS, SINE_ENDS)
