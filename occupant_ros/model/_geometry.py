"""Where the occupant's points are, for adapters that draw or report them.

Positions are in the vehicle frame (REP 103) with the origin at the sensor
point, the reference of the input accelerations: the hip sits at
``ModelConfig.sensor_to_hip`` (same height as the sensor). `envelope` is the
family's spread of such a point's displacement over the lanes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .params import ModelConfig, anchors, head_levers


@dataclass(frozen=True)
class BodyPoints:
    """Body points [m], each (..., 3) like the q they were computed from."""

    hip: np.ndarray
    t1: np.ndarray
    sternum: np.ndarray  # where the belt and arms act ("chest")
    head: np.ndarray  # head centre of gravity


@dataclass(frozen=True)
class RestraintPoints:
    """Fixed restraint points [m], each (3,)."""

    d_ring: np.ndarray
    buckle: np.ndarray
    wheel: np.ndarray  # steering-wheel grip point (used by the driver's arms)


def _rods(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (..., 3) of rod 1 e(theta1, phi) and rod 2 e(theta2, phi)."""
    th1, phi, th2 = q[..., 0], q[..., 1], q[..., 2]
    cp, sp = np.cos(phi), np.sin(phi)
    e1 = np.stack([np.cos(th1), np.sin(th1) * cp, np.sin(th1) * sp], axis=-1)
    e2 = np.stack([np.cos(th2), np.sin(th2) * cp, np.sin(th2) * sp], axis=-1)
    return e1, e2


def _hip(config: ModelConfig) -> np.ndarray:
    return np.array([config.sensor_to_hip[0], config.sensor_to_hip[1], 0.0])


def body_points(config: ModelConfig, q: np.ndarray) -> BodyPoints:
    """Hip, T1, sternum and head positions for coordinates q (3,) or (N, 3) = (theta1, phi, theta2) [rad]."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (3,):
        raise ValueError(f"q must have shape (3,) or (N, 3), got {q.shape}")
    e1, e2 = _rods(q)
    hip = np.broadcast_to(_hip(config), e1.shape)
    head_a, head_b = head_levers(config)
    body = config.body
    return BodyPoints(
        hip=hip,
        t1=hip + body.t1_distance * e1,
        sternum=hip + body.sternum_distance * e1,
        head=hip + head_a * e1 + head_b * e2,
    )


def restraint_points(config: ModelConfig) -> RestraintPoints:
    """D-ring, buckle and wheel positions for this occupant's seat side."""
    hip = _hip(config)
    d_ring, buckle, wheel = anchors(config)
    return RestraintPoints(hip + np.asarray(d_ring), hip + np.asarray(buckle), hip + np.asarray(wheel))


@njit(cache=True, error_model="numpy")
def belt_pull(sternum_x: float, sternum_y: float, sternum_z: float, d_ring_x: float, d_ring_y: float,
              d_ring_z: float, tension: float) -> tuple[float, float, float]:
    """The shoulder belt's pull on the sternum [N]: |force| = belt tension, from the sternum towards the
    D-ring, as a load cell on the shoulder belt measures it (the lap side pulls with the same tension
    towards the buckle; the model applies both); zero if sternum and D-ring coincide."""
    dx, dy, dz = d_ring_x - sternum_x, d_ring_y - sternum_y, d_ring_z - sternum_z
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    k = tension / length if length > 0.0 else 0.0
    return k * dx, k * dy, k * dz


@njit(cache=True, error_model="numpy")
def belt_pulls(sternum: np.ndarray, d_ring: np.ndarray, tension: np.ndarray) -> np.ndarray:
    """belt_pull of every sample: sternum positions (T, 3) [m], the D-ring (3,) [m], tensions (T,) [N] -> (T, 3)."""
    out = np.empty((sternum.shape[0], 3))
    for i in range(sternum.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = belt_pull(sternum[i, 0], sternum[i, 1], sternum[i, 2],
                                                    d_ring[0], d_ring[1], d_ring[2], tension[i])
    return out


@njit(cache=True, error_model="numpy")
def _bound(a: float, b: float, upper: bool) -> float:
    if a != a or b != b:  # NaN: a lane without a value
        return np.nan
    return b if (b > a if upper else b < a) else a


@njit(cache=True, error_model="numpy")
def envelope(rows: np.ndarray, column: int, upper: bool) -> tuple[float, float, float]:
    """The family envelope (occupant_ros.topics.ENVELOPE_TOPICS): per component of rows[:, column:column + 3]
    the smallest (upper: largest) over the lanes (rows), the first of equal ones kept (as Python's min and
    max). A component that is NaN in any lane (a diverged set has no value) is NaN: an envelope without that
    set would claim a smaller spread than the family's. The node's compiled outputs, its forecast's envelope
    and `replay --output-bag` all call it."""
    x, y, z = rows[0, column], rows[0, column + 1], rows[0, column + 2]
    for i in range(1, rows.shape[0]):
        x = _bound(x, rows[i, column], upper)
        y = _bound(y, rows[i, column + 1], upper)
        z = _bound(z, rows[i, column + 2], upper)
    return x, y, z
