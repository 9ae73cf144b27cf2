"""Compiled core: equations of motion, restraints, RK4 and the sample loop.

Everything here works on flat float64 arrays laid out by :mod:`.layout`; the
typed Python objects live in :mod:`.params` and :mod:`.stepper`.

Frames and coordinates (docs/model.md has the derivation):
vehicle frame, REP 103 (X forward, Y left, Z up), origin at the hip point.
A rod of polar angle ``theta`` (measured from +X, the thesis's polar axis
along the longitudinal axis, Fig. 3.3) and azimuth ``phi`` (about +X, from +Y
towards +Z) points along

    e(theta, phi) = (cos theta, sin theta cos phi, sin theta sin phi).

Upright is theta = phi = pi/2; the polar singularity (theta = 0, pi) lies
along the longitudinal axis, far from any seated posture.

Every point of the occupant is ``P = a e(theta1, phi) + b e(theta2, phi)``:
sternum (a = r_s, b = 0), T1 (a = r_T1, b = 0) and head (double pendulum:
a = r_T1, b = r_T1->head; single: a = r_hip->head, b = 0). With point masses
on massless rods, Lagrange's equations with Rayleigh dissipation reduce to

    M(q) qdd = sum_j J_j^T (F_j - m_j Jdot_j qd) - K (q - q0) - C qd,
    M(q) = sum_j m_j J_j^T J_j,

where J_j = dP_j/dq and F_j is every Cartesian force on mass j: gravity, the
system force of the hip's acceleration, the Euler, Coriolis and centripetal
forces, and (sternum only) seat, belt and arms. test/test_symbolic.py derives
the same system independently from the Lagrangian with sympy.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .layout import (
    A_AX,
    A_AY,
    A_BELT_FORCE,
    A_ERR_FORCE,
    A_ERR_OFF,
    A_ERR_ON,
    A_ERR_SIGNAL,
    A_FREE_TIME,
    A_L_REF,
    A_LOCKED,
    A_STARTED,
    A_T,
    A_YAW_ACC,
    A_YAW_RATE,
    O_BELT,
    O_DIVERGED,
    O_ERR,
    O_HEAD_X,
    O_HEAD_Y,
    O_HEAD_Z,
    O_LOCKED,
    O_Q0,
    O_Q1,
    O_Q2,
    O_T1_X,
    O_T1_Y,
    O_T1_Z,
    P_A_H,
    P_A_S,
    P_A_T1,
    P_ARMS_C,
    P_ARMS_D0,
    P_ARMS_K,
    P_ARMS_ON,
    P_B_H,
    P_BELT_F0,
    P_BELT_N,
    P_BELT_ON,
    P_BELT_X0,
    P_BUCKLE_X,
    P_BUCKLE_Y,
    P_BUCKLE_Z,
    P_C_0,
    P_DRING_X,
    P_DRING_Y,
    P_DRING_Z,
    P_DT,
    P_ERR_DURATION,
    P_ERR_ON,
    P_ERR_PEAK,
    P_ERR_SLOPE,
    P_G,
    P_HEAD0_X,
    P_HIP_X,
    P_HIP_Y,
    P_K_0,
    P_LOCK_ACC,
    P_LOCK_RATE,
    P_M_H,
    P_M_S,
    P_MAX_RATE,
    P_NDOF,
    P_Q0_0,
    P_SEAT_C,
    P_SEAT_CB,
    P_SEAT_CG,
    P_SEAT_K,
    P_SEAT_ON,
    P_SEAT_SB,
    P_SEAT_SG,
    P_SPOOL_SLACK,
    P_T10_X,
    P_UNLOCK_HOLD,
    P_WHEEL_X,
    P_WHEEL_Y,
    P_WHEEL_Z,
    P_YAW_TAU,
    S_AX,
    S_AY,
    S_ERR,
    S_T,
    S_YAW_ACC,
    S_YAW_RATE,
)

_JIT = dict(cache=True, nogil=True, error_model="numpy")


# --- kinematics ---------------------------------------------------------------
@njit(**_JIT)
def belt_table_force(p, elongation):
    """Belt tension [N] for an elongation [m] by linear interpolation of the table.

    Tension-only: zero for elongation <= first table point; beyond the last
    point the last segment's slope is extended.
    """
    n = int(p[P_BELT_N])
    if elongation <= p[P_BELT_X0]:
        return 0.0
    for i in range(1, n):
        x1 = p[P_BELT_X0 + i]
        if elongation <= x1 or i == n - 1:
            x0 = p[P_BELT_X0 + i - 1]
            f0 = p[P_BELT_F0 + i - 1]
            f1 = p[P_BELT_F0 + i]
            return f0 + (f1 - f0) * (elongation - x0) / (x1 - x0)
    return 0.0


@njit(**_JIT)
def err_force(p, aux, t):
    """ERR pulse [N] at time t: ramp up at the slope, hold, ramp down (Fig. 3.8)."""
    t_on = aux[A_ERR_ON]
    if p[P_ERR_ON] == 0.0 or math.isnan(t_on) or t < t_on:
        return 0.0
    peak = p[P_ERR_PEAK]
    slope = p[P_ERR_SLOPE]
    up = min(1.0, (t - t_on) * slope / peak)
    t_end = t_on + p[P_ERR_DURATION]
    if not math.isnan(aux[A_ERR_OFF]) and aux[A_ERR_OFF] < t_end:
        t_end = aux[A_ERR_OFF]
    down = 1.0
    if t > t_end:
        down = max(0.0, 1.0 - (t - t_end) * slope / peak)
    return peak * min(up, down)


# --- equations of motion (scalar hot path: tuples stay in registers) --------
@njit(**_JIT)
def _point(a, b, c1, s1, cp, sp, c2, s2, w1, wp, w2):
    """P = a e(theta1, phi) + b e(theta2, phi): position, Jacobian columns,
    velocity and convective acceleration Jdot qd, all as tuples."""
    rho = a * s1 + b * s2  # distance of P from the X axis
    pos = (a * c1 + b * c2, rho * cp, rho * sp)
    j0 = (-a * s1, a * c1 * cp, a * c1 * sp)
    j1 = (0.0, -rho * sp, rho * cp)
    j2 = (-b * s2, b * c2 * cp, b * c2 * sp)
    vel = (j0[0] * w1 + j2[0] * w2, j0[1] * w1 + j1[1] * wp + j2[1] * w2, j0[2] * w1 + j1[2] * wp + j2[2] * w2)
    sq = a * s1 * w1 * w1 + b * s2 * w2 * w2
    cr = a * c1 * w1 + b * c2 * w2
    acc = (
        -(a * c1 * w1 * w1 + b * c2 * w2 * w2),
        -sq * cp - 2.0 * cr * sp * wp - rho * cp * wp * wp,
        -sq * sp + 2.0 * cr * cp * wp - rho * sp * wp * wp,
    )
    return pos, j0, j1, j2, vel, acc


@njit(**_JIT)
def _belt(p, ps, vs):
    """Belt path length [m], pay-out rate [m/s] and the force direction per newton
    of tension on the sternum: unit(D-ring - ps) + unit(buckle - ps)."""
    dx, dy, dz = p[P_DRING_X] - ps[0], p[P_DRING_Y] - ps[1], p[P_DRING_Z] - ps[2]
    bx, by, bz = p[P_BUCKLE_X] - ps[0], p[P_BUCKLE_Y] - ps[1], p[P_BUCKLE_Z] - ps[2]
    ld = math.sqrt(dx * dx + dy * dy + dz * dz)
    lb = math.sqrt(bx * bx + by * by + bz * bz)
    u = (dx / ld + bx / lb, dy / ld + by / lb, dz / ld + bz / lb)
    rate = -(u[0] * vs[0] + u[1] * vs[1] + u[2] * vs[2])
    return ld + lb, rate, u


@njit(**_JIT)
def _seat(p, ps, vs):
    """Three-plane seat penalty force on the sternum [N] (tuple).

    Backrest: plane through the hip containing Y and the seat-back direction
    e0 = e(beta, pi/2), inward normal n_b = (sin beta, 0, -cos beta). Side
    wings: planes through the hip containing n_b and e0 tilted sideways by
    gamma, inward normals sin(gamma) e0 -/+ cos(gamma) Y, so the sternum moves
    freely while the rod's sideways tilt stays below gamma (the backrest's
    "width"). Force = max(0, k*intrusion - c*intrusion rate) along the normal:
    no adhesion, no friction [S 3.1.2].
    """
    cb, sb = p[P_SEAT_CB], p[P_SEAT_SB]
    cg, sg = p[P_SEAT_CG], p[P_SEAT_SG]
    fx, fy, fz = 0.0, 0.0, 0.0
    for k in range(3):
        if k == 0:
            nx, ny, nz = sb, 0.0, -cb
        elif k == 1:
            nx, ny, nz = sg * cb, -cg, sg * sb
        else:
            nx, ny, nz = sg * cb, cg, sg * sb
        dist = nx * ps[0] + ny * ps[1] + nz * ps[2]
        if dist < 0.0:
            fn = -p[P_SEAT_K] * dist - p[P_SEAT_C] * (nx * vs[0] + ny * vs[1] + nz * vs[2])
            if fn > 0.0:
                fx += fn * nx
                fy += fn * ny
                fz += fn * nz
    return fx, fy, fz


@njit(**_JIT)
def _arms(p, ps, vs):
    """Driver's arms: spring-damper between sternum and steering wheel [N]."""
    dx, dy, dz = ps[0] - p[P_WHEEL_X], ps[1] - p[P_WHEEL_Y], ps[2] - p[P_WHEEL_Z]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    ux, uy, uz = dx / d, dy / d, dz / d
    fm = p[P_ARMS_K] * (p[P_ARMS_D0] - d) - p[P_ARMS_C] * (ux * vs[0] + uy * vs[1] + uz * vs[2])
    return fm * ux, fm * uy, fm * uz


@njit(**_JIT)
def _eom(q0, q1, q2, w1, wp, w2, ax, ay, w, wd, p, tension):
    """Non-zero entries of M(q) qdd = rhs: (M00, M02, M11, M22, r0, r1, r2).

    M01 = M12 = 0 identically (e_theta is orthogonal to e_phi for both rods).
    frame: hip acceleration ax, ay [m/s^2], yaw rate w [rad/s], yaw
    acceleration wd [rad/s^2]. tension: shoulder-belt tension [N].
    """
    c1, s1 = math.cos(q0), math.sin(q0)
    cp, sp = math.cos(q1), math.sin(q1)
    c2, s2 = math.cos(q2), math.sin(q2)
    g = p[P_G]
    m00 = m02 = m11 = m22 = 0.0
    r0 = -p[P_K_0] * (q0 - p[P_Q0_0]) - p[P_C_0] * w1
    r1 = -p[P_K_0 + 1] * (q1 - p[P_Q0_0 + 1]) - p[P_C_0 + 1] * wp
    r2 = -p[P_K_0 + 2] * (q2 - p[P_Q0_0 + 2]) - p[P_C_0 + 2] * w2
    for body in range(2):
        if body == 0:
            m, a, b = p[P_M_S], p[P_A_S], 0.0
        else:
            m, a, b = p[P_M_H], p[P_A_H], p[P_B_H]
            if m == 0.0:
                continue
        pos, j0, j1, j2, vel, acc = _point(a, b, c1, s1, cp, sp, c2, s2, w1, wp, w2)
        # gravity, system force (-m a_hip), Euler (-m wd x r), Coriolis
        # (-2m w x v), centripetal (-m w x (w x r)), w = (0, 0, w); minus the
        # convective term m Jdot qd of Lagrange's equations
        fx = m * (-ax + wd * pos[1] + 2.0 * w * vel[1] + w * w * pos[0] - acc[0])
        fy = m * (-ay - wd * pos[0] - 2.0 * w * vel[0] + w * w * pos[1] - acc[1])
        fz = m * (-g - acc[2])
        if body == 0:
            if p[P_SEAT_ON] != 0.0:
                sx, sy, sz = _seat(p, pos, vel)
                fx += sx
                fy += sy
                fz += sz
            if p[P_ARMS_ON] != 0.0:
                hx, hy, hz = _arms(p, pos, vel)
                fx += hx
                fy += hy
                fz += hz
            if tension != 0.0:
                _, _, u = _belt(p, pos, vel)
                fx += tension * u[0]
                fy += tension * u[1]
                fz += tension * u[2]
        r0 += j0[0] * fx + j0[1] * fy + j0[2] * fz
        r1 += j1[0] * fx + j1[1] * fy + j1[2] * fz
        r2 += j2[0] * fx + j2[1] * fy + j2[2] * fz
        m00 += m * (j0[0] * j0[0] + j0[1] * j0[1] + j0[2] * j0[2])
        m02 += m * (j0[0] * j2[0] + j0[1] * j2[1] + j0[2] * j2[2])
        m11 += m * (j1[1] * j1[1] + j1[2] * j1[2])
        m22 += m * (j2[0] * j2[0] + j2[1] * j2[1] + j2[2] * j2[2])
    if p[P_NDOF] == 2.0:
        # single pendulum: theta2 is inert (no lever carries it)
        m02, m22, r2 = 0.0, 1.0, 0.0
    return m00, m02, m11, m22, r0, r1, r2


@njit(**_JIT)
def mass_matrix_and_forces(q, qd, frame, p, belt_tension, mm, rhs):
    """Array form of the equations of motion: writes mm (3, 3) [kg m^2] and
    rhs (3,) [N m] of M(q) qdd = rhs. frame (4,) = ax, ay, w, wd at the hip."""
    m00, m02, m11, m22, r0, r1, r2 = _eom(
        q[0], q[1], q[2], qd[0], qd[1], qd[2], frame[0], frame[1], frame[2], frame[3], p, belt_tension)
    mm[:, :] = 0.0
    mm[0, 0], mm[0, 2], mm[2, 0], mm[1, 1], mm[2, 2] = m00, m02, m02, m11, m22
    rhs[0], rhs[1], rhs[2] = r0, r1, r2


@njit(**_JIT)
def solve3(mm, rhs, out):
    """out = mm^-1 rhs for a 3x3 system (Cramer's rule)."""
    a, b, c = mm[0, 0], mm[0, 1], mm[0, 2]
    d, e, f = mm[1, 0], mm[1, 1], mm[1, 2]
    g, h, i = mm[2, 0], mm[2, 1], mm[2, 2]
    co0 = e * i - f * h
    co1 = f * g - d * i
    co2 = d * h - e * g
    det = a * co0 + b * co1 + c * co2
    r0, r1, r2 = rhs[0], rhs[1], rhs[2]
    out[0] = (r0 * co0 + r1 * (c * h - b * i) + r2 * (b * f - c * e)) / det
    out[1] = (r0 * co1 + r1 * (a * i - c * g) + r2 * (c * d - a * f)) / det
    out[2] = (r0 * co2 + r1 * (b * g - a * h) + r2 * (a * e - b * d)) / det


@njit(**_JIT)
def _belt_tension(p, aux, q0, q1, t):
    """Shoulder-belt tension [N] (elastic when locked, plus ERR) and its ERR part."""
    fe = err_force(p, aux, t)
    if p[P_BELT_ON] == 0.0:
        return 0.0, 0.0
    tension = fe
    if aux[A_LOCKED] != 0.0:
        a = p[P_A_S]
        s1 = math.sin(q0)
        ps = (a * math.cos(q0), a * s1 * math.cos(q1), a * s1 * math.sin(q1))
        length, _, _ = _belt(p, ps, (0.0, 0.0, 0.0))
        tension += belt_table_force(p, length - aux[A_L_REF])
    return tension, fe


@njit(**_JIT)
def _qdd(x0, x1, x2, x3, x4, x5, t, ax, ay, w, wd, p, aux):
    """Generalized accelerations [rad/s^2] at state x and time t."""
    tension, _ = _belt_tension(p, aux, x0, x1, t)
    m00, m02, m11, m22, r0, r1, r2 = _eom(x0, x1, x2, x3, x4, x5, ax, ay, w, wd, p, tension)
    det = m00 * m22 - m02 * m02
    return (r0 * m22 - r2 * m02) / det, r1 / m11, (r2 * m00 - r0 * m02) / det


@njit(**_JIT)
def hip_frame(p, ax, ay, w, wd):
    """Move sensor acceleration to the hip point by general plane motion (App. A).

    a_hip = a_sensor + wd x r + w x (w x r), r = sensor -> hip, w = (0, 0, w).
    Returns (ax_hip, ay_hip, w, wd).
    """
    rx, ry = p[P_HIP_X], p[P_HIP_Y]
    return ax - wd * ry - w * w * rx, ay + wd * rx - w * w * ry, w, wd


@njit(**_JIT)
def rk4_step(x, t, h, f0, f1, p, aux):
    """One classical RK4 step of size h from t, in place on x (6,).

    f0/f1: frame tuples (ax, ay, w, wd) at t and t+h, linear in between; the
    retractor and ERR trigger state (aux) are held for the step.
    """
    fm = (0.5 * (f0[0] + f1[0]), 0.5 * (f0[1] + f1[1]), 0.5 * (f0[2] + f1[2]), 0.5 * (f0[3] + f1[3]))
    y0, y1, y2, y3, y4, y5 = x[0], x[1], x[2], x[3], x[4], x[5]
    a1 = _qdd(y0, y1, y2, y3, y4, y5, t, f0[0], f0[1], f0[2], f0[3], p, aux)
    hh = 0.5 * h
    a2 = _qdd(y0 + hh * y3, y1 + hh * y4, y2 + hh * y5,
              y3 + hh * a1[0], y4 + hh * a1[1], y5 + hh * a1[2], t + hh, fm[0], fm[1], fm[2], fm[3], p, aux)
    v2 = (y3 + hh * a1[0], y4 + hh * a1[1], y5 + hh * a1[2])
    a3 = _qdd(y0 + hh * v2[0], y1 + hh * v2[1], y2 + hh * v2[2],
              y3 + hh * a2[0], y4 + hh * a2[1], y5 + hh * a2[2], t + hh, fm[0], fm[1], fm[2], fm[3], p, aux)
    v3 = (y3 + hh * a2[0], y4 + hh * a2[1], y5 + hh * a2[2])
    v4 = (y3 + h * a3[0], y4 + h * a3[1], y5 + h * a3[2])
    a4 = _qdd(y0 + h * v3[0], y1 + h * v3[1], y2 + h * v3[2],
              v4[0], v4[1], v4[2], t + h, f1[0], f1[1], f1[2], f1[3], p, aux)
    h6 = h / 6.0
    x[0] = y0 + h6 * (y3 + 2.0 * v2[0] + 2.0 * v3[0] + v4[0])
    x[1] = y1 + h6 * (y4 + 2.0 * v2[1] + 2.0 * v3[1] + v4[1])
    x[2] = y2 + h6 * (y5 + 2.0 * v2[2] + 2.0 * v3[2] + v4[2])
    x[3] = y3 + h6 * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0])
    x[4] = y4 + h6 * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1])
    x[5] = y5 + h6 * (a1[2] + 2.0 * a2[2] + 2.0 * a3[2] + a4[2])


@njit(**_JIT)
def update_retractor(x, t, h, frame, p, aux):
    """Lock/unlock the retractor after a step (discrete state, held within steps).

    Locks when the hip's deceleration or |lateral acceleration| exceeds the
    limit or the pay-out rate exceeds its limit [S 3.1.2]; the film spool then
    pays out SPOOL_SLACK more before the force builds [S 2.3] (none if the ERR
    has already wound the spool tight). Unlocks when, for UNLOCK_HOLD, the
    accelerations and pay-out rate are below their limits and the belt is
    slack (assumed release rule, docs/model.md).
    """
    if p[P_BELT_ON] == 0.0:
        return
    c1, s1 = math.cos(x[0]), math.sin(x[0])
    cp, sp = math.cos(x[1]), math.sin(x[1])
    pos, _, _, _, vel, _ = _point(p[P_A_S], 0.0, c1, s1, cp, sp, 1.0, 0.0, x[3], x[4], 0.0)
    length, rate, _ = _belt(p, pos, vel)
    acc_trip = frame[0] < -p[P_LOCK_ACC] or abs(frame[1]) > p[P_LOCK_ACC]
    rate_trip = rate > p[P_LOCK_RATE]
    if aux[A_LOCKED] == 0.0:
        if acc_trip or rate_trip:
            aux[A_LOCKED] = 1.0
            slack = p[P_SPOOL_SLACK]
            if err_force(p, aux, t) > 0.0:
                slack = 0.0
            aux[A_L_REF] = length + slack
            aux[A_FREE_TIME] = 0.0
    else:
        if (not acc_trip) and (not rate_trip) and length <= aux[A_L_REF]:
            aux[A_FREE_TIME] += h
            if aux[A_FREE_TIME] >= p[P_UNLOCK_HOLD]:
                aux[A_LOCKED] = 0.0
                aux[A_FREE_TIME] = 0.0
        else:
            aux[A_FREE_TIME] = 0.0


@njit(**_JIT)
def state_diverged(x, p):
    for i in range(6):
        if not math.isfinite(x[i]):
            return True
    if x[0] < 0.05 or x[0] > math.pi - 0.05:
        return True
    for i in range(3, 6):
        if abs(x[i]) > p[P_MAX_RATE]:
            return True
    return False


@njit(**_JIT)
def write_output(x, p, aux, out):
    """One output row: head and T1 displacement from the initial posture, belt, q, flags."""
    c1, s1 = math.cos(x[0]), math.sin(x[0])
    cp, sp = math.cos(x[1]), math.sin(x[1])
    c2, s2 = math.cos(x[2]), math.sin(x[2])
    head = _point(p[P_A_H], p[P_B_H], c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    t1 = _point(p[P_A_T1], 0.0, c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    out[O_HEAD_X] = head[0] - p[P_HEAD0_X]
    out[O_HEAD_Y] = head[1] - p[P_HEAD0_X + 1]
    out[O_HEAD_Z] = head[2] - p[P_HEAD0_X + 2]
    out[O_T1_X] = t1[0] - p[P_T10_X]
    out[O_T1_Y] = t1[1] - p[P_T10_X + 1]
    out[O_T1_Z] = t1[2] - p[P_T10_X + 2]
    out[O_BELT] = aux[A_BELT_FORCE]
    out[O_Q0] = x[0]
    out[O_Q1] = x[1]
    out[O_Q2] = x[2]
    out[O_LOCKED] = aux[A_LOCKED]
    out[O_ERR] = aux[A_ERR_FORCE]
    out[O_DIVERGED] = 1.0 if state_diverged(x, p) else 0.0


@njit(**_JIT)
def advance_lane(x, aux, p, sample, out):
    """Advance one lane to the time of ``sample`` and write its output row.

    x (6,), aux (N_AUX,), p (N_PARAM,), sample (6,), out (N_OUT,). The first
    sample after a reset only sets the time origin. Callers guarantee finite
    ax, ay, yaw rate and strictly increasing time.
    """
    t1 = sample[S_T]
    ax1, ay1, w1 = sample[S_AX], sample[S_AY], sample[S_YAW_RATE]
    sig = sample[S_ERR]
    if aux[A_STARTED] == 0.0:
        aux[A_STARTED] = 1.0
        wd1 = sample[S_YAW_ACC]
        if math.isnan(wd1):
            wd1 = 0.0
    else:
        t0 = aux[A_T]
        dt_s = t1 - t0
        wd1 = sample[S_YAW_ACC]
        if math.isnan(wd1):
            # first-order filtered derivative of the yaw rate (time constant YAW_TAU)
            raw = (w1 - aux[A_YAW_RATE]) / dt_s
            wd1 = aux[A_YAW_ACC] + dt_s / (p[P_YAW_TAU] + dt_s) * (raw - aux[A_YAW_ACC])
        n_sub = int(math.ceil(dt_s / p[P_DT] - 1e-9))
        if n_sub < 1:
            n_sub = 1
        h = dt_s / n_sub
        ax0, ay0, w0, wd0 = aux[A_AX], aux[A_AY], aux[A_YAW_RATE], aux[A_YAW_ACC]
        f1 = hip_frame(p, ax0, ay0, w0, wd0)
        for k in range(n_sub):
            a1 = (k + 1) / n_sub
            f0 = f1
            f1 = hip_frame(p, ax0 + a1 * (ax1 - ax0), ay0 + a1 * (ay1 - ay0),
                           w0 + a1 * (w1 - w0), wd0 + a1 * (wd1 - wd0))
            ts = t0 + k * h
            rk4_step(x, ts, h, f0, f1, p, aux)
            update_retractor(x, ts + h, h, f1, p, aux)
            if state_diverged(x, p):
                break
    # ERR trigger by the input signal: rising edge starts, falling edge releases
    # (the time trigger is set once at reset, see Stepper)
    if p[P_ERR_ON] != 0.0 and not math.isnan(sig):
        on = sig > 0.5
        if on and aux[A_ERR_SIGNAL] == 0.0:
            aux[A_ERR_ON] = t1
            aux[A_ERR_OFF] = math.nan
        elif (not on) and aux[A_ERR_SIGNAL] != 0.0:
            aux[A_ERR_OFF] = t1
        aux[A_ERR_SIGNAL] = 1.0 if on else 0.0
    aux[A_T] = t1
    aux[A_AX] = ax1
    aux[A_AY] = ay1
    aux[A_YAW_RATE] = w1
    aux[A_YAW_ACC] = wd1
    tension, fe = _belt_tension(p, aux, x[0], x[1], t1)
    aux[A_BELT_FORCE] = tension
    aux[A_ERR_FORCE] = fe
    write_output(x, p, aux, out)


@njit(**_JIT)
def run_lanes_serial(x, aux, p, samples, out):
    """Advance every lane through samples (Ns, T, 6); Ns is 1 (shared) or N."""
    n = x.shape[0]
    for i in range(n):
        si = 0 if samples.shape[0] == 1 else i
        pi = 0 if p.shape[0] == 1 else i
        for k in range(samples.shape[1]):
            advance_lane(x[i], aux[i], p[pi], samples[si, k], out[i, k])


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def run_lanes_parallel(x, aux, p, samples, out):
    """Same as run_lanes_serial, lanes spread over the cores (large batches)."""
    n = x.shape[0]
    for j in prange(n):
        i = np.int64(j)  # prange indices may be unsigned; keep index arithmetic signed
        si = i if samples.shape[0] != 1 else np.int64(0)
        pi = i if p.shape[0] != 1 else np.int64(0)
        for k in range(samples.shape[1]):
            advance_lane(x[i], aux[i], p[pi], samples[si, k], out[i, k])


@njit(**_JIT)
def static_residual(q, p, res):
    """Generalized force at rest (qd = 0, vehicle at rest, belt slack) [N m]."""
    m00, m02, m11, m22, r0, r1, r2 = _eom(q[0], q[1], q[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p, 0.0)
    res[0], res[1], res[2] = r0, r1, r2


@njit(**_JIT)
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
            return q, norm < tol
        for i in range(3):
            q[i] = qt[i]
            res[i] = res_t[i]
        norm = nt
    return q, norm < tol



# --- summaries: whole runs reduced inside the sample loop ----------------------
# Screening many cases needs a few numbers per run, not its trajectory: these
# loops call the same advance_lane per sample as run_lanes_* (so a summary
# equals the reduction of Stepper.run's outputs exactly) and keep one output
# row per case instead of one per sample.
from .layout import (  # noqa: E402  (kept beside the code that uses it)
    N_OUT,
    R_BELT_PEAK,
    R_BELT_PEAK_TIME,
    R_DIVERGED,
    R_DIVERGED_TIME,
    R_END_TIME,
    R_HEAD,
    R_HEAD_X_CRASH,
    R_HEAD_XY_CRASH,
    R_HEAD_Y_CRASH,
    R_LOCK_TIME,
    R_T1,
)


@njit(**_JIT)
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


@njit(**_JIT)
def summarize_lane(x, aux, p, samples, crash_time, row, summary):
    """Advance one lane through samples (T, 6) and reduce its outputs into summary (N_SUMMARY,).

    x, aux: the lane's start state (changed in place); row: scratch (N_OUT,).
    Peaks start at zero with NaN times (the first sample only sets the time
    origin, displacement 0). The run stops at the first diverged sample, which
    is not taken into the peaks. crash_time [s]: NaN for none.
    """
    summary[:] = 0.0
    for base in (R_HEAD, R_T1):
        summary[base + 1] = math.nan
        summary[base + 3] = math.nan
        summary[base + 5] = math.nan
    summary[R_HEAD_X_CRASH] = math.nan
    summary[R_HEAD_Y_CRASH] = math.nan
    summary[R_HEAD_XY_CRASH] = math.nan
    summary[R_BELT_PEAK_TIME] = math.nan
    summary[R_LOCK_TIME] = math.nan
    summary[R_DIVERGED_TIME] = math.nan
    summary[R_END_TIME] = math.nan
    t_prev = math.nan
    hx_prev = 0.0
    hy_prev = 0.0
    for k in range(samples.shape[0]):
        advance_lane(x, aux, p, samples[k], row)
        t = samples[k, S_T]
        if row[O_DIVERGED] != 0.0:
            summary[R_DIVERGED] = 1.0
            summary[R_DIVERGED_TIME] = t
            break
        hx, hy = row[O_HEAD_X], row[O_HEAD_Y]
        _track_peaks(summary, R_HEAD, hx, hy, t)
        _track_peaks(summary, R_T1, row[O_T1_X], row[O_T1_Y], t)
        if row[O_BELT] > summary[R_BELT_PEAK]:
            summary[R_BELT_PEAK] = row[O_BELT]
            summary[R_BELT_PEAK_TIME] = t
        if row[O_LOCKED] != 0.0 and math.isnan(summary[R_LOCK_TIME]):
            summary[R_LOCK_TIME] = t
        if not math.isnan(crash_time) and math.isnan(summary[R_HEAD_X_CRASH]) and t >= crash_time:
            if k == 0 or t == crash_time:
                cx, cy = hx, hy
            else:
                w = (crash_time - t_prev) / (t - t_prev)
                cx = hx_prev + w * (hx - hx_prev)
                cy = hy_prev + w * (hy - hy_prev)
            summary[R_HEAD_X_CRASH] = cx
            summary[R_HEAD_Y_CRASH] = cy
            summary[R_HEAD_XY_CRASH] = math.sqrt(cx * cx + cy * cy)
        t_prev, hx_prev, hy_prev = t, hx, hy
        summary[R_END_TIME] = t


@njit(**_JIT)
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
