"""Scores against arc-length corridors: a body's horizontal path (y over x) against an ARCGen corridor.

A reference that carries `/reference/<body>_trajectory/{mean,inner,outer}` (as `occupant corridor
--arc-length` writes them) has a characteristic path and a corridor around it that are not functions
of time. The model's path of that body from the onset to the end of the reference span is scored by
the share of its length that lies inside the corridor (the closed boundary of the inner and the outer
bound joined end to end) and by its mean distance from the characteristic path at the same share of arc
length (both paths resampled to the same number of points by arc length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..recording import convention as cv
from ._inputs import OUTPUT_COLUMNS

PARTS = ("mean", "inner", "outer")


@dataclass(frozen=True)
class ArcReference:
    """One body's arc-length corridor [m], each (m, 2) points (x, y) in path order."""

    body: str
    mean: np.ndarray
    inner: np.ndarray
    outer: np.ndarray

    @property
    def polygon(self) -> np.ndarray:
        """The corridor as one closed boundary: the inner bound, then the outer one from the end the inner
        bound stops at (ARCGen runs the outer bound back to the start; either direction is taken)."""
        ahead = np.hypot(*(self.inner[-1] - self.outer[0])) <= np.hypot(*(self.inner[-1] - self.outer[-1]))
        return np.concatenate((self.inner, self.outer if ahead else self.outer[::-1]))


@dataclass(frozen=True)
class ArcMetrics:
    share_inside: float  # share of the model path's length inside the corridor [-]
    mean_distance_m: float  # mean distance from the characteristic path at equal arc-length share [m]
    path_length_m: float  # the model path's length [m]

    def as_dict(self) -> dict[str, float]:
        return {"share_inside": self.share_inside, "mean_distance_m": self.mean_distance_m,
                "path_length_m": self.path_length_m}


def arc_references(raw_refs: dict[str, tuple[np.ndarray, np.ndarray]]) -> list[ArcReference]:
    """The arc-length corridors of a recording's reference topics (read_reference_channels)."""
    out = []
    for body in cv.REFERENCE_BODIES:
        topics = [f"/reference/{body}_trajectory/{part}" for part in PARTS]
        if all(t in raw_refs for t in topics):
            parts = [raw_refs[t][1][:, :2] for t in topics]
            if all(p.shape[0] >= 2 and np.all(np.isfinite(p)) for p in parts):
                out.append(ArcReference(body, *parts))
    return out


def inside(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Whether each point (n, 2) lies inside the closed polygon (m, 2) (even-odd rule)."""
    x, y = points[:, 0:1], points[:, 1:2]
    x0, y0 = polygon[:, 0], polygon[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    inside: np.ndarray = np.count_nonzero(crosses & (x < x_cross), axis=1) % 2 == 1
    return inside


def by_arc_length(path: np.ndarray, n: int) -> np.ndarray:
    """n points (n, 2) evenly spaced by arc length along a path (m, 2)."""
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))))
    if s[-1] <= 0.0:
        return np.repeat(path[:1], n, axis=0)
    u = np.linspace(0.0, s[-1], n)
    return np.column_stack((np.interp(u, s, path[:, 0]), np.interp(u, s, path[:, 1])))


def score_path(path: np.ndarray, ref: ArcReference) -> ArcMetrics | None:
    """The metrics of a model path (k, 2) [m]; None if it is not finite or has fewer than 2 points."""
    if path.shape[0] < 2 or not np.all(np.isfinite(path)):
        return None
    seg = np.hypot(*np.diff(path, axis=0).T)
    length = float(seg.sum())
    mid = 0.5 * (path[1:] + path[:-1])
    share = float(seg[inside(mid, ref.polygon)].sum() / length) if length > 0.0 else float(inside(path[:1], ref.polygon)[0])
    n = max(ref.mean.shape[0], 2)
    distance = float(np.mean(np.hypot(*(by_arc_length(path, n) - by_arc_length(ref.mean, n)).T)))
    return ArcMetrics(share, distance, length)


def model_path(plot_t: np.ndarray, plot_values: np.ndarray, lane: int, body: str, start: float) -> np.ndarray:
    """The model's (x, y) path [m] of `body` on the plot grid from `start` on."""
    keep = plot_t >= start
    cols = [OUTPUT_COLUMNS.index(f"{body}_{axis}") for axis in ("x", "y")]
    path: np.ndarray = plot_values[lane][keep][:, cols]
    return path


__all__ = ["ArcMetrics", "ArcReference", "arc_references", "by_arc_length", "inside", "model_path", "score_path"]
