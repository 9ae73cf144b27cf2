"""Reference corridors from a lab's own runs: mean ± SD, 16/84 % quantiles, ARCGen arc-length corridors.

Functional core over arrays; reading runs and writing the reference recording is
occupant_ros.cli._corridor's job.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import QUOTE_LIMIT, OccupantError, one_line, quote

METHODS = ("mean_sd", "median_q16_q84")  # the recording convention's corridor definitions
ARC_POINTS = 100  # points along the arc length of an ARCGen corridor
# the optional GPL-3.0 dependency of arc-length corridors: setup.py's extra arc-length, requirements-dev.txt
ARC_LENGTH_INSTALL = "pip install arcgen-python (the package's extra arc-length)"
MIN_ARC_LENGTH_M = 1e-6  # [m] a path shorter than this does not move (below any displacement sensor's resolution)


class CorridorError(OccupantError):
    """Runs cannot be turned into a corridor (too few, different lengths or channels)."""


@dataclass(frozen=True)
class TimeCorridor:
    """Centre and bounds of a channel on the common time base t (s after the first IMU stamp)."""

    t: np.ndarray  # (n,)
    centre: np.ndarray  # (n,) mean or median
    lower: np.ndarray  # (n,)
    upper: np.ndarray  # (n,)


def time_corridor(t: np.ndarray, runs: np.ndarray, method: str) -> TimeCorridor:
    """Corridor of runs (k, n) sampled on t (n,): mean ± 1 SD (sample SD) or median and 16/84 % quantiles."""
    runs = np.asarray(runs, dtype=float)
    if runs.ndim != 2 or runs.shape[1] != np.asarray(t).size:
        raise CorridorError(f"runs must be (k, n) on a time base of n samples, got {runs.shape}")
    if runs.shape[0] < 2:
        raise CorridorError(f"a corridor needs at least 2 runs, got {runs.shape[0]}")
    if method == "mean_sd":
        centre = runs.mean(axis=0)
        sd = runs.std(axis=0, ddof=1)
        return TimeCorridor(np.asarray(t, float), centre, centre - sd, centre + sd)
    if method == "median_q16_q84":
        q16, q50, q84 = np.quantile(runs, [0.16, 0.5, 0.84], axis=0)
        return TimeCorridor(np.asarray(t, float), q50, q16, q84)
    raise CorridorError(f"corridor method {quote(method)} is not one of {', '.join(METHODS)}")


@dataclass(frozen=True)
class ArcCorridor:
    """ARCGen result in a plane (e.g. head y over head x): characteristic average and corridor bounds."""

    average: np.ndarray  # (m, 2)
    inner: np.ndarray  # (m, 2)
    outer: np.ndarray  # (m, 2)


def arc_length_corridor(curves: list[np.ndarray], points: int = ARC_POINTS) -> ArcCorridor:
    """ARCGen (Hartlen & Cronin 2022) over curves (each (n_i, 2)) that are not functions of time.

    Signals are arc-length re-parameterised, registered (2 interior control points) and
    averaged; the corridor is the envelope of one-SD ellipses (arcgen defaults).
    """
    if len(curves) < 2:
        raise CorridorError(f"an arc-length corridor needs at least 2 runs, got {len(curves)}")
    for k, c in enumerate(curves, 1):
        c = np.asarray(c, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2 or c.shape[0] < 3 or not np.all(np.isfinite(c)):
            raise CorridorError("each curve must be (n >= 3, 2) finite points")
        # arcgen re-parameterises by arc length: a path that does not move has none (arcgen fails inside)
        length = float(np.hypot(*np.diff(c, axis=0).T).sum())
        if not length > MIN_ARC_LENGTH_M:
            raise CorridorError(f"run {k} does not move in the plane (path length {length:.3g} m): "
                                "no arc-length corridor")
    try:
        from arcgen import arcgen  # GPL-3.0, opt-in, used only here (docs/replay.md)
    except ImportError:
        raise CorridorError("arc-length corridors need arcgen-python (GPL-3.0, not installed by default): "
                            + ARC_LENGTH_INSTALL) from None

    try:
        avg, inner, outer, *_ = arcgen([np.asarray(c, dtype=float) for c in curves], nResamplePoints=points,
                                       CorridorRes=points, Diagnostics="off")
    except (ValueError, IndexError, np.linalg.LinAlgError) as exc:  # e.g. runs without spread
        raise CorridorError(f"ARCGen found no corridor ({one_line(exc, QUOTE_LIMIT)}): do the runs differ?") from None
    if not all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in (avg, inner, outer)):
        raise CorridorError("ARCGen found no finite corridor: do the runs differ?")
    return ArcCorridor(np.asarray(avg), np.asarray(inner), np.asarray(outer))


__all__ = ["ARC_LENGTH_INSTALL", "ARC_POINTS", "METHODS", "ArcCorridor", "CorridorError", "TimeCorridor", "arc_length_corridor",
           "time_corridor"]
