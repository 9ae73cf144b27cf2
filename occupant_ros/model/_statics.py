"""At rest: the static equilibrium posture (Newton on the static residual) and the stable step size there."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._dynamics import eom, mass_matrix_and_forces, point, trig
from ._jit import JIT
from .layout import Param


@njit(**JIT)
def solve3(mm, rhs, out):
    """out = mm^-1 rhs for a 3x3 system (Cramer's rule)."""
    m00, m01, m02 = mm[0, 0], mm[0, 1], mm[0, 2]
    m10, m11, m12 = mm[1, 0], mm[1, 1], mm[1, 2]
    m20, m21, m22 = mm[2, 0], mm[2, 1], mm[2, 2]
    co0 = m11 * m22 - m12 * m21
    co1 = m12 * m20 - m10 * m22
    co2 = m10 * m21 - m11 * m20
    det = m00 * co0 + m01 * co1 + m02 * co2
    r0, r1, r2 = rhs[0], rhs[1], rhs[2]
    out[0] = (r0 * co0 + r1 * (m02 * m21 - m01 * m22) + r2 * (m01 * m12 - m02 * m11)) / det
    out[1] = (r0 * co1 + r1 * (m00 * m22 - m02 * m20) + r2 * (m02 * m10 - m00 * m12)) / det
    out[2] = (r0 * co2 + r1 * (m01 * m20 - m00 * m21) + r2 * (m00 * m11 - m01 * m10)) / det


@njit(**JIT)
def _largest_rate(mm, c):
    """Largest eigenvalue of mm^-1 c for symmetric mm (positive definite) and c (positive semi-definite)
    with the equations' pattern: entries (0, 1) and (1, 2) zero, so phi is a 1x1 block and
    (theta1, theta2) a 2x2 one, det(c - lambda mm) = 0 a quadratic there."""
    m00, m02, m22, c00, c02, c22 = mm[0, 0], mm[0, 2], mm[2, 2], c[0, 0], c[0, 2], c[2, 2]
    qa = m00 * m22 - m02 * m02
    qb = -(c00 * m22 + c22 * m00 - 2.0 * c02 * m02)
    qc = c00 * c22 - c02 * c02
    return max(c[1, 1] / mm[1, 1], (-qb + math.sqrt(max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa))


@njit(**JIT)
def stable_step(p, q):
    """Largest step [s] for which velocity Verlet stays well inside its stability limits at posture q.

    Its stability region reaches h*lambda = 1 for a damping rate lambda [1/s]
    and h*omega = 2 for an angular frequency omega [rad/s]; the step is held
    to half of both. lambda and omega^2 are bounded from above by a norm of
    M^-1 C and M^-1 K at q, with C and K the muscle dampers and springs plus
    the stiffest the contacts can be on the sternum (both seat wings' or
    backrest and one wing's, the arms', the belt table's steepest segment).
    Returns inf when nothing limits it (no dampers, springs or contacts).
    """
    mm = np.zeros((3, 3))
    rhs = np.empty(3)
    mass_matrix_and_forces(q, np.zeros(3), np.zeros(4), p, 0.0, mm, rhs)
    c = np.zeros((3, 3))
    k = np.zeros((3, 3))
    for m, gains in ((c, (p[Param.C_THETA1], p[Param.C_PHI], p[Param.C_THETA2])),
                     (k, (p[Param.K_THETA1], p[Param.K_PHI], p[Param.K_THETA2]))):
        m[0, 0], m[1, 1], m[2, 2] = gains[0], gains[1], gains[2]
        if p[Param.NECK_TORSO] != 0.0:  # the neck acts on theta2 - theta1
            m[0, 0] += gains[2]
            m[0, 2] = m[2, 0] = -gains[2]
    contact_c = 2.0 * p[Param.SEAT_C] * p[Param.SEAT_ON] + p[Param.ARMS_C] * p[Param.ARMS_ON]
    contact_k = 2.0 * p[Param.SEAT_K] * p[Param.SEAT_ON] + p[Param.ARMS_K] * p[Param.ARMS_ON]
    if p[Param.BELT_ON] != 0.0:
        steepest = 0.0
        for i in range(1, int(p[Param.BELT_N])):
            de = p[Param.BELT_TABLE_ELONGATION + i] - p[Param.BELT_TABLE_ELONGATION + i - 1]
            df = p[Param.BELT_TABLE_FORCE + i] - p[Param.BELT_TABLE_FORCE + i - 1]
            if de > 0.0:
                steepest = max(steepest, abs(df) / de)
        contact_k += 2.0 * steepest  # both belt segments pull on the sternum
    tr = trig(q[0], q[1], q[2])
    _, j0, j1, j2, _, _ = point(p[Param.STERNUM_DISTANCE], 0.0, tr[0], tr[1], tr[2], tr[3], tr[4], tr[5],
                                0.0, 0.0, 0.0)
    cols = (j0, j1, j2)
    for i in range(3):
        for j in range(3):
            jj = cols[i][0] * cols[j][0] + cols[i][1] * cols[j][1] + cols[i][2] * cols[j][2]
            c[i, j] += contact_c * jj
            k[i, j] += contact_k * jj
    if p[Param.NDOF] == 2.0:  # theta2 is inert in the single pendulum
        for i in range(3):
            c[2, i] = c[i, 2] = k[2, i] = k[i, 2] = 0.0
    damping_rate = _largest_rate(mm, c)
    omega = math.sqrt(_largest_rate(mm, k))
    h = math.inf
    if damping_rate > 0.0:
        h = 0.5 / damping_rate
    if omega > 0.0:
        h = min(h, 1.0 / omega)
    return h


@njit(**JIT)
def static_residual(q, p, res):
    """Generalized force at rest (qd = 0, vehicle at rest, belt slack) [N m]."""
    m00, m02, m11, m22, r0, r1, r2 = eom(trig(q[0], q[1], q[2]), q[0], q[1], q[2], 0.0, 0.0, 0.0,
                                         0.0, 0.0, 0.0, 0.0, p, 0.0, math.nan)
    res[0], res[1], res[2] = r0, r1, r2


@njit(**JIT)
def static_equilibrium(p, q_start, tol, max_iter):
    """Newton solve of static_residual(q) = 0 from q_start; returns (q, converged).

    Finite-difference Jacobian with backtracking: the seat penalty is only
    piecewise smooth, so full steps can overshoot its kink.
    """
    q = q_start.copy()
    res = np.empty(3)
    res_t = np.empty(3)
    jac = np.empty((3, 3))
    step = np.empty(3)
    qt = np.empty(3)
    static_residual(q, p, res)
    norm = math.sqrt(res[0] ** 2 + res[1] ** 2 + res[2] ** 2)
    for _ in range(max_iter):
        if norm < tol:
            return q, True
        for j in range(3):
            eps = 1e-7
            for i in range(3):
                qt[i] = q[i]
            qt[j] += eps
            static_residual(qt, p, res_t)
            for i in range(3):
                jac[i, j] = (res_t[i] - res[i]) / eps
        for i in range(3):
            res_t[i] = -res[i]
            # an inert coordinate (theta2 of the single pendulum) has an empty
            # row and column: pin it instead of dividing by zero
            if jac[i, 0] == 0.0 and jac[i, 1] == 0.0 and jac[i, 2] == 0.0 and jac[0, i] == 0.0 and jac[1, i] == 0.0:
                jac[i, i] = 1.0
        solve3(jac, res_t, step)
        lam = 1.0
        improved = False
        for _ls in range(30):
            for i in range(3):
                qt[i] = q[i] + lam * step[i]
            static_residual(qt, p, res_t)
            nt = math.sqrt(res_t[0] ** 2 + res_t[1] ** 2 + res_t[2] ** 2)
            if nt < norm:
                improved = True
                break
            lam *= 0.5
        if not improved:
            # no step lowers the residual: converged if the Newton step is already at the angle's
            # rounding (very stiff springs put the residual's floating-point floor above tol)
            tiny = abs(step[0]) + abs(step[1]) + abs(step[2]) < 1e-12 * (abs(q[0]) + abs(q[1]) + abs(q[2]))
            return q, norm < tol or tiny
        for i in range(3):
            q[i] = qt[i]
            res[i] = res_t[i]
        norm = nt
    return q, norm < tol
