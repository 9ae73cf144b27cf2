"""Does the occupant sit up? Stiffness about the initial posture and return after a manoeuvre.

The pendulum is inverted: gravity pulls it away from upright, and only the
muscle springs (plus seat and belt, when in contact) hold it. About the
initial posture q0 the linearised balance without seat and belt is

    (K_springs - K_gravity) dq = generalized load,

with K_gravity = -d2V_gravity/dq2 (positive where gravity destabilises) and
K_springs = d2V_springs/dq2. The muscles alone hold the torso iff
K_springs - K_gravity is positive definite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import layout as L
from .params import ModelConfig, pack
from .stepper import SimulationResult

# the settle check's default tolerance [m]
RETURN_TOLERANCE = 0.015


@dataclass(frozen=True)
class PostureStiffness:
    """Stiffness matrices about the initial posture [N m/rad], order (theta1, phi, theta2).

    gravity: -d2V_gravity/dq2, gravity's destabilising stiffness.
    springs: d2V_springs/dq2 of the muscle springs (neck coupling included).
    active: the coordinates that move (theta2 is inert in the single pendulum).
    """

    gravity: np.ndarray
    springs: np.ndarray
    active: tuple[int, ...]

    @property
    def margin(self) -> float:
        """Smallest eigenvalue of springs - gravity over the active coordinates [N m/rad].

        Positive: the muscle springs alone hold the torso up at the initial
        posture (seat and belt off); negative: it falls without them.
        """
        idx = np.array(self.active)
        net = (self.springs - self.gravity)[np.ix_(idx, idx)]
        return float(np.linalg.eigvalsh(net).min())

    @property
    def holds(self) -> bool:
        return self.margin > 0.0


def posture_stiffness(config: ModelConfig) -> PostureStiffness:
    """Gravity's and the springs' stiffness about the configured initial posture (config.posture)."""
    P = L.Param
    p = pack(config)
    th1, phi, th2 = p[L.INIT_POSTURE]
    g = p[P.GRAVITY]
    # potential height Z = (a sin th1 + b sin th2) sin phi per mass; V = g sum m Z
    m_a = p[P.STERNUM_MASS] * p[P.STERNUM_DISTANCE] + p[P.HEAD_MASS] * p[P.HEAD_A]  # sum m a
    m_b = p[P.HEAD_MASS] * p[P.HEAD_B]  # sum m b
    s1, c1, s2, c2 = math.sin(th1), math.cos(th1), math.sin(th2), math.cos(th2)
    sp, cp = math.sin(phi), math.cos(phi)
    hessian = g * np.array([
        [-m_a * s1 * sp, m_a * c1 * cp, 0.0],
        [m_a * c1 * cp, -(m_a * s1 + m_b * s2) * sp, m_b * c2 * cp],
        [0.0, m_b * c2 * cp, -m_b * s2 * sp],
    ])
    k1, kp, k2 = p[L.STIFFNESS]
    if p[P.NECK_TORSO] != 0.0:
        springs = np.array([[k1 + k2, 0.0, -k2], [0.0, kp, 0.0], [-k2, 0.0, k2]])
    else:
        springs = np.diag([k1, kp, k2])
    active = (0, 1, 2) if p[P.NDOF] == 3.0 else (0, 1)
    return PostureStiffness(gravity=-hessian, springs=springs, active=active)


def gravity_stiffness(config: ModelConfig) -> np.ndarray:
    """Gravity's destabilising stiffness per DoF (theta1, phi, theta2) about the initial posture [N m/rad], (3,).

    The diagonal of :attr:`PostureStiffness.gravity`; a spring on one
    coordinate holds it against gravity alone only when stiffer than this
    (0 for the inert theta2 of the single pendulum).
    """
    return np.diag(posture_stiffness(config).gravity).copy()


def settle_time(result: SimulationResult, after: float, tolerance: float = RETURN_TOLERANCE) -> np.ndarray:
    """Per lane, the time after ``after`` [s] from which head, T1 and chest stay within ``tolerance`` [m].

    Distances are Euclidean displacements from the initial posture; the
    result must run well past ``after`` for the answer to mean anything.
    Returns (N,) [s]: 0 if within tolerance from ``after`` on, inf if the last
    sample is still outside (or the lane diverged).
    """
    t = result.t
    if not t.size or t[-1] <= after:
        raise ValueError(f"the result ends at {t[-1] if t.size else math.nan} s, not after {after} s")
    window = t >= after
    dist = np.max(np.stack([np.linalg.norm(x[:, window], axis=-1)
                            for x in (result.head, result.t1, result.chest)]), axis=0)
    outside = ~(dist <= tolerance) | result.diverged[:, window]  # NaN counts as outside
    tw = t[window]
    times = np.zeros(outside.shape[0])
    for lane, out in enumerate(outside):
        if out[-1]:
            times[lane] = math.inf
        elif out.any():
            last_out = int(np.flatnonzero(out)[-1])
            times[lane] = tw[last_out + 1] - after
    return times


def returns_to_posture(result: SimulationResult, manoeuvre_end: float, within: float = 2.0,
                       tolerance: float = RETURN_TOLERANCE) -> np.ndarray:
    """(N,) bool: each lane is within ``tolerance`` [m] of its initial posture from ``manoeuvre_end + within`` [s] on.

    The result must extend beyond ``manoeuvre_end + within``.
    """
    if result.t.size == 0 or result.t[-1] <= manoeuvre_end + within:
        raise ValueError(f"the result must run past {manoeuvre_end + within} s to check the return")
    return settle_time(result, manoeuvre_end, tolerance) <= within
