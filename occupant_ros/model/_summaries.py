"""Whole runs reduced inside the sample loop: peaks, times and the head at the crash, one row per run.

Screening many cases needs a few numbers per run, not its trajectory: these
loops call the same advance_lane per sample as run_lanes_* (so a summary
equals the reduction of Stepper.run's outputs exactly) and keep one output
row per case instead of one per sample.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._jit import HOT, JIT, STEP
from ._loop import advance_lane
from .layout import N_OUT, Out, Sample, Summary


@njit(**HOT)
def _track_peaks(summary, base, x, y, t):
    """Running peaks of one point: signed x and y of largest magnitude, resultant, times."""
    if abs(x) > abs(summary[base]):
        summary[base] = x
        summary[base + 1] = t
    if abs(y) > abs(summary[base + 2]):
        summary[base + 2] = y
        summary[base + 3] = t
    r = math.sqrt(x * x + y * y)
    if r > summary[base + 4]:
        summary[base + 4] = r
        summary[base + 5] = t


@njit(**STEP)
def summarize_lane(x, aux, p, samples, crash_time, row, summary):
    """Advance one lane through samples (T, N_SAMPLE) and reduce its outputs into summary (N_SUMMARY,).

    x, aux: the lane's start state (changed in place); row: scratch (N_OUT,).
    Peaks start at zero with NaN times (the first sample only sets the time
    origin, displacement 0). The run stops at the first diverged sample, which
    is not taken into the peaks. crash_time [s]: NaN for none.
    """
    summary[:] = 0.0
    for base in (Summary.HEAD_X_PEAK, Summary.CHEST_X_PEAK, Summary.T1_X_PEAK):
        summary[base + 1] = math.nan
        summary[base + 3] = math.nan
        summary[base + 5] = math.nan
    summary[Summary.HEAD_X_CRASH] = math.nan
    summary[Summary.HEAD_Y_CRASH] = math.nan
    summary[Summary.HEAD_XY_CRASH] = math.nan
    summary[Summary.BELT_FORCE_PEAK_TIME] = math.nan
    summary[Summary.LOCK_TIME] = math.nan
    summary[Summary.DIVERGED_TIME] = math.nan
    summary[Summary.END_TIME] = math.nan
    t_prev = math.nan
    hx_prev = 0.0
    hy_prev = 0.0
    for k in range(samples.shape[0]):
        advance_lane(x, aux, p, samples[k], row)
        t = samples[k, Sample.T]
        if row[Out.DIVERGED] != 0.0:
            summary[Summary.DIVERGED] = 1.0
            summary[Summary.DIVERGED_TIME] = t
            break
        hx, hy = row[Out.HEAD_X], row[Out.HEAD_Y]
        _track_peaks(summary, Summary.HEAD_X_PEAK, hx, hy, t)
        _track_peaks(summary, Summary.CHEST_X_PEAK, row[Out.CHEST_X], row[Out.CHEST_Y], t)
        _track_peaks(summary, Summary.T1_X_PEAK, row[Out.T1_X], row[Out.T1_Y], t)
        if row[Out.BELT_FORCE] > summary[Summary.BELT_FORCE_PEAK]:
            summary[Summary.BELT_FORCE_PEAK] = row[Out.BELT_FORCE]
            summary[Summary.BELT_FORCE_PEAK_TIME] = t
        if row[Out.LOCKED] != 0.0 and math.isnan(summary[Summary.LOCK_TIME]):
            summary[Summary.LOCK_TIME] = t
        if not math.isnan(crash_time) and math.isnan(summary[Summary.HEAD_X_CRASH]) and t >= crash_time:
            if k == 0 or t == crash_time:
                cx, cy = hx, hy
            else:
                w = (crash_time - t_prev) / (t - t_prev)
                cx = hx_prev + w * (hx - hx_prev)
                cy = hy_prev + w * (hy - hy_prev)
            summary[Summary.HEAD_X_CRASH] = cx
            summary[Summary.HEAD_Y_CRASH] = cy
            summary[Summary.HEAD_XY_CRASH] = math.sqrt(cx * cx + cy * cy)
        t_prev, hx_prev, hy_prev = t, hx, hy
        summary[Summary.END_TIME] = t


@njit(**JIT)
def run_summaries_serial(x0, aux0, p, lane, samples, bounds, crash_time, summary):
    """Summaries of independent runs, one core.

    Run i takes samples[bounds[i, 0]:bounds[i, 1]] (samples (S, 6); runs may
    share rows, e.g. one case under several configurations), starts from the
    state x0[lane[i]], aux0[lane[i]] with parameters p[lane[i]], and writes
    summary[i] (N_SUMMARY,). x0, aux0 are not changed.
    """
    row = np.empty(N_OUT)
    for i in range(lane.shape[0]):
        j = lane[i]
        x = x0[j].copy()
        aux = aux0[j].copy()
        summarize_lane(x, aux, p[j], samples[bounds[i, 0]:bounds[i, 1]], crash_time[i], row, summary[i])


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def run_summaries_parallel(x0, aux0, p, lane, samples, bounds, crash_time, summary):
    """Same as run_summaries_serial, runs spread over the cores."""
    for m in prange(lane.shape[0]):
        i = np.int64(m)
        j = lane[i]
        x = x0[j].copy()
        aux = aux0[j].copy()
        row = np.empty(N_OUT)
        summarize_lane(x, aux, p[j], samples[bounds[i, 0]:bounds[i, 1]], crash_time[i], row, summary[i])
