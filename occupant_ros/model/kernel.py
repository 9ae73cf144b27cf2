"""Compiled core: equations of motion, restraints, the integrators (velocity Verlet, RK4) and the sample loop.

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
from typing import Any

import numpy as np
from numba import njit, prange

from .layout import METHOD_VERLET, N_STATE, Aux, Out, Param, Sample, State

_JIT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
# functions called per step are inlined into advance_lane at numba-IR level: a call that
# passes arrays marshals each array's fields; results stay bit for bit the same.
# advance_lane itself is compiled once for its callers: inlined into them, numba took more
# than 5 minutes of CPU to compile one (docs/performance-log.md)
_HOT: dict[str, Any] = dict(inline="always", **_JIT)
# the sample step and the loops around it allocate nothing, so they are compiled without numba's
# reference counting (numba's per-function `_nrt` option): every array they see is owned by a
# caller for the whole call. With it, each inlined helper took and dropped a reference on each
# array argument, a call and an atomic operation each, about half of a Verlet step's time
# (docs/performance-log.md). A function compiled so must not create an array.
_STEP: dict[str, Any] = dict(_nrt=False, **_JIT)


# --- kinematics ---------------------------------------------------------------
@njit(**_HOT)
def belt_table_force(p, elongation):
    """Belt tension [N] for an elongation [m] by linear interpolation of the table.

    Tension-only: zero for elongation <= first table point; beyond the last
    point the last segment's slope is extended.
    """
    n = int(p[Param.BELT_N])
    if elongation <= p[Param.BELT_TABLE_ELONGATION]:
        return 0.0
    for i in range(1, n):
        x_hi = p[Param.BELT_TABLE_ELONGATION + i]
        if elongation <= x_hi or i == n - 1:
            x_lo = p[Param.BELT_TABLE_ELONGATION + i - 1]
            f_lo = p[Param.BELT_TABLE_FORCE + i - 1]
            f_hi = p[Param.BELT_TABLE_FORCE + i]
            return f_lo + (f_hi - f_lo) * (elongation - x_lo) / (x_hi - x_lo)
    return 0.0


@njit(**_HOT)
def err_force(p, aux, t):
    """ERR pulse [N] at time t: ramp up at the slope, hold, ramp down (Fig. 3.8)."""
    t_on = aux[Aux.ERR_ON]
    if p[Param.ERR_ON] == 0.0 or math.isnan(t_on) or t < t_on:
        return 0.0
    peak = p[Param.ERR_PEAK]
    slope = p[Param.ERR_SLOPE]
    up = min(1.0, (t - t_on) * slope / peak)
    t_end = t_on + p[Param.ERR_DURATION]
    if not math.isnan(aux[Aux.ERR_OFF]) and aux[Aux.ERR_OFF] < t_end:
        t_end = aux[Aux.ERR_OFF]
    down = 1.0
    if t > t_end:
        down = max(0.0, 1.0 - (t - t_end) * slope / peak)
    return peak * min(up, down)


# --- equations of motion (scalar hot path: tuples stay in registers) --------
@njit(**_HOT)
def _trig(th1, phi, th2):
    """(cos theta1, sin theta1, cos phi, sin phi, cos theta2, sin theta2): every
    function of a state below takes these once instead of recomputing them."""
    return math.cos(th1), math.sin(th1), math.cos(phi), math.sin(phi), math.cos(th2), math.sin(th2)


@njit(**_HOT)
def _point(a, b, c1, s1, cp, sp, c2, s2, th1_rate, phi_rate, th2_rate):
    """P = a e(theta1, phi) + b e(theta2, phi): position, Jacobian columns,
    velocity and convective acceleration Jdot qd, all as tuples.

    c1, s1 = cos/sin theta1; cp, sp = cos/sin phi; c2, s2 = cos/sin theta2.
    """
    rho = a * s1 + b * s2  # distance of P from the X axis
    pos = (a * c1 + b * c2, rho * cp, rho * sp)
    j0 = (-a * s1, a * c1 * cp, a * c1 * sp)
    j1 = (0.0, -rho * sp, rho * cp)
    j2 = (-b * s2, b * c2 * cp, b * c2 * sp)
    vel = (j0[0] * th1_rate + j2[0] * th2_rate,
           j0[1] * th1_rate + j1[1] * phi_rate + j2[1] * th2_rate,
           j0[2] * th1_rate + j1[2] * phi_rate + j2[2] * th2_rate)
    sq = a * s1 * th1_rate * th1_rate + b * s2 * th2_rate * th2_rate
    cr = a * c1 * th1_rate + b * c2 * th2_rate
    acc = (
        -(a * c1 * th1_rate * th1_rate + b * c2 * th2_rate * th2_rate),
        -sq * cp - 2.0 * cr * sp * phi_rate - rho * cp * phi_rate * phi_rate,
        -sq * sp + 2.0 * cr * cp * phi_rate - rho * sp * phi_rate * phi_rate,
    )
    return pos, j0, j1, j2, vel, acc


@njit(**_HOT)
def _belt(p, ps, vs):
    """Belt path length [m], pay-out rate [m/s] and the force direction per newton
    of tension on the sternum: unit(D-ring - ps) + unit(buckle - ps)."""
    dx, dy, dz = p[Param.DRING_X] - ps[0], p[Param.DRING_Y] - ps[1], p[Param.DRING_Z] - ps[2]
    bx, by, bz = p[Param.BUCKLE_X] - ps[0], p[Param.BUCKLE_Y] - ps[1], p[Param.BUCKLE_Z] - ps[2]
    ld = math.sqrt(dx * dx + dy * dy + dz * dz)
    lb = math.sqrt(bx * bx + by * by + bz * bz)
    u = (dx / ld + bx / lb, dy / ld + by / lb, dz / ld + bz / lb)
    rate = -(u[0] * vs[0] + u[1] * vs[1] + u[2] * vs[2])
    return ld + lb, rate, u


@njit(**_HOT)
def _seat(p, ps, vs):
    """Three-plane seat penalty force on the sternum [N] (tuple).

    Backrest: plane through the hip containing Y and the seat-back direction
    e0 = e(beta, pi/2), inward normal n_b = (sin beta, 0, -cos beta). Side
    wings: planes through the hip containing n_b and e0 tilted sideways by
    gamma, inward normals sin(gamma) e0 -/+ cos(gamma) Y, so the sternum moves
    freely while the rod's sideways tilt stays below gamma (the backrest's
    "width"). Force = max(0, k*intrusion - c*intrusion rate) along the normal:
    no adhesion, no friction [thesis §3.1.2].
    """
    cb, sb = p[Param.SEAT_COS_BETA], p[Param.SEAT_SIN_BETA]
    cg, sg = p[Param.SEAT_COS_GAMMA], p[Param.SEAT_SIN_GAMMA]
    fx, fy, fz = 0.0, 0.0, 0.0
    for plane in range(3):
        if plane == 0:
            nx, ny, nz = sb, 0.0, -cb
        elif plane == 1:
            nx, ny, nz = sg * cb, -cg, sg * sb
        else:
            nx, ny, nz = sg * cb, cg, sg * sb
        dist = nx * ps[0] + ny * ps[1] + nz * ps[2]
        if dist < 0.0:
            fn = -p[Param.SEAT_K] * dist - p[Param.SEAT_C] * (nx * vs[0] + ny * vs[1] + nz * vs[2])
            if fn > 0.0:
                fx += fn * nx
                fy += fn * ny
                fz += fn * nz
    return fx, fy, fz


@njit(**_HOT)
def _arms(p, ps, vs):
    """Driver's arms: spring-damper between sternum and steering wheel [N], its force
    limited to +-ARMS_FMAX (the arms brace and pull no harder than that)."""
    dx, dy, dz = ps[0] - p[Param.WHEEL_X], ps[1] - p[Param.WHEEL_Y], ps[2] - p[Param.WHEEL_Z]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    ux, uy, uz = dx / d, dy / d, dz / d
    fm = p[Param.ARMS_K] * (p[Param.ARMS_D0] - d) - p[Param.ARMS_C] * (ux * vs[0] + uy * vs[1] + uz * vs[2])
    fm = max(-p[Param.ARMS_FMAX], min(p[Param.ARMS_FMAX], fm))
    return fm * ux, fm * uy, fm * uz


@njit(**_HOT)
def _eom(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, ax, ay, w, wd, p, tension, ref_length):
    """Non-zero entries of M(q) qdd = rhs: (M00, M02, M11, M22, r0, r1, r2).

    M01 = M12 = 0 identically (e_theta is orthogonal to e_phi for both rods).
    tr: _trig(th1, phi, th2), computed once per state by the caller.
    frame: hip acceleration ax, ay [m/s^2], yaw rate w [rad/s], yaw
    acceleration wd [rad/s^2]. tension: shoulder-belt tension [N] without the
    webbing's elastic part; ref_length: the locked belt's reference length
    [m] (NaN: unlocked), whose elastic tension is added here from the belt
    path this evaluation computes anyway.
    """
    c1, s1, cp, sp, c2, s2 = tr
    g = p[Param.GRAVITY]
    m00 = m02 = m11 = m22 = 0.0
    # the torso's spring is linear up to its torque limit, then holds that torque (the muscles'
    # strength); its damper stays linear
    limit = p[Param.TORSO_TORQUE_LIMIT]
    r0 = -max(-limit, min(limit, p[Param.K_THETA1] * (th1 - p[Param.REST_THETA1]))) - p[Param.C_THETA1] * th1_rate
    r1 = -p[Param.K_PHI] * (phi - p[Param.REST_PHI]) - p[Param.C_PHI] * phi_rate
    if p[Param.NECK_TORSO] != 0.0:
        # neck spring-damper on the head rod's angle relative to the torso rod:
        # V = k/2 ((th2 - th1) - (th2_0 - th1_0))^2, D = c/2 (th2_rate - th1_rate)^2,
        # so its torque on theta2 acts with the opposite sign on theta1
        neck = (p[Param.K_THETA2] * ((th2 - th1) - (p[Param.REST_THETA2] - p[Param.REST_THETA1]))
                + p[Param.C_THETA2] * (th2_rate - th1_rate))
        r0 += neck
        r2 = -neck
    else:
        r2 = -p[Param.K_THETA2] * (th2 - p[Param.REST_THETA2]) - p[Param.C_THETA2] * th2_rate
    for body in range(2):
        if body == 0:
            m, a, b = p[Param.STERNUM_MASS], p[Param.STERNUM_DISTANCE], 0.0
        else:
            m, a, b = p[Param.HEAD_MASS], p[Param.HEAD_A], p[Param.HEAD_B]
            if m == 0.0:
                continue
        pos, j0, j1, j2, vel, acc = _point(a, b, c1, s1, cp, sp, c2, s2, th1_rate, phi_rate, th2_rate)
        # gravity, system force (-m a_hip), Euler (-m wd x r), Coriolis
        # (-2m w x v), centripetal (-m w x (w x r)), w = (0, 0, w); minus the
        # convective term m Jdot qd of Lagrange's equations
        fx = m * (-ax + wd * pos[1] + 2.0 * w * vel[1] + w * w * pos[0] - acc[0])
        fy = m * (-ay - wd * pos[0] - 2.0 * w * vel[0] + w * w * pos[1] - acc[1])
        fz = m * (-g - acc[2])
        if body == 0:
            if p[Param.SEAT_ON] != 0.0:
                sx, sy, sz = _seat(p, pos, vel)
                fx += sx
                fy += sy
                fz += sz
            if p[Param.ARMS_ON] != 0.0:
                hx, hy, hz = _arms(p, pos, vel)
                fx += hx
                fy += hy
                fz += hz
            locked = not math.isnan(ref_length)
            if tension != 0.0 or locked:
                length, _, u = _belt(p, pos, vel)
                if locked:
                    tension += belt_table_force(p, length - ref_length)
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
    if p[Param.NDOF] == 2.0:
        # single pendulum: theta2 is inert (no lever carries it)
        m02, m22, r2 = 0.0, 1.0, 0.0
    return m00, m02, m11, m22, r0, r1, r2


@njit(**_JIT)
def mass_matrix_and_forces(q, qd, frame, p, belt_tension, mm, rhs):
    """Array form of the equations of motion: writes mm (3, 3) [kg m^2] and
    rhs (3,) [N m] of M(q) qdd = rhs. frame (4,) = ax, ay, w, wd at the hip."""
    m00, m02, m11, m22, r0, r1, r2 = _eom(
        _trig(q[0], q[1], q[2]), q[0], q[1], q[2], qd[0], qd[1], qd[2], frame[0], frame[1], frame[2], frame[3],
        p, belt_tension, math.nan)
    mm[:, :] = 0.0
    mm[0, 0], mm[0, 2], mm[2, 0], mm[1, 1], mm[2, 2] = m00, m02, m02, m11, m22
    rhs[0], rhs[1], rhs[2] = r0, r1, r2


@njit(**_JIT)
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


@njit(**_HOT)
def _locked_ref_length(p, aux):
    """Reference length of the locked belt [m]; NaN while unlocked or without a belt."""
    if p[Param.BELT_ON] != 0.0 and aux[Aux.LOCKED] != 0.0:
        return aux[Aux.BELT_REF_LENGTH]
    return math.nan


@njit(**_HOT)
def _belt_length(p, tr):
    """Belt path length [m] at the posture whose trigonometry is tr = _trig(q)."""
    a = p[Param.STERNUM_DISTANCE]
    c1, s1, cp, sp = tr[0], tr[1], tr[2], tr[3]
    length, _, _ = _belt(p, (a * c1, a * s1 * cp, a * s1 * sp), (0.0, 0.0, 0.0))
    return length


@njit(**_HOT)
def _belt_tension(p, aux, length, t):
    """Shoulder-belt tension [N] (elastic when locked, plus ERR) and its ERR part; length: the belt path [m]."""
    fe = err_force(p, aux, t)
    if p[Param.BELT_ON] == 0.0:
        return 0.0, 0.0
    tension = fe
    if aux[Aux.LOCKED] != 0.0:
        tension += belt_table_force(p, length - aux[Aux.BELT_REF_LENGTH])
    return tension, fe


@njit(**_HOT)
def _qdd(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, t, ax, ay, w, wd, p, aux):
    """Generalized accelerations [rad/s^2] at state (q, qd) and time t; tr = _trig(q)."""
    m00, m02, m11, m22, r0, r1, r2 = _eom(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, ax, ay, w, wd, p,
                                          err_force(p, aux, t), _locked_ref_length(p, aux))
    det = m00 * m22 - m02 * m02
    return (r0 * m22 - r2 * m02) / det, r1 / m11, (r2 * m00 - r0 * m02) / det


@njit(**_HOT)
def hip_frame(p, ax, ay, w, wd):
    """Move sensor acceleration to the hip point by general plane motion (App. A).

    a_hip = a_sensor + wd x r + w x (w x r), r = sensor -> hip, w = (0, 0, w).
    Returns (ax_hip, ay_hip, w, wd).
    """
    rx, ry = p[Param.HIP_X], p[Param.HIP_Y]
    return ax - wd * ry - w * w * rx, ay + wd * rx - w * w * ry, w, wd


@njit(**_STEP)
def rk4_step(x, t, h, frame0, frame1, p, aux):
    """One classical RK4 step of size h from t, in place on x (N_STATE,).

    frame0/frame1: hip frame tuples (ax, ay, w, wd) at t and t+h, linear in
    between; the retractor and ERR trigger state (aux) are held for the step.
    """
    frame_mid = (0.5 * (frame0[0] + frame1[0]), 0.5 * (frame0[1] + frame1[1]),
                 0.5 * (frame0[2] + frame1[2]), 0.5 * (frame0[3] + frame1[3]))
    th1, phi, th2 = x[State.THETA1], x[State.PHI], x[State.THETA2]
    th1_rate, phi_rate, th2_rate = x[State.THETA1_RATE], x[State.PHI_RATE], x[State.THETA2_RATE]
    # stage k: qdd<k> = generalized acceleration at the stage's state, qd<k> the velocity there
    qdd1 = _qdd(_trig(th1, phi, th2), th1, phi, th2, th1_rate, phi_rate, th2_rate, t,
                frame0[0], frame0[1], frame0[2], frame0[3], p, aux)
    hh = 0.5 * h
    qd2 = (th1_rate + hh * qdd1[0], phi_rate + hh * qdd1[1], th2_rate + hh * qdd1[2])
    q2 = (th1 + hh * th1_rate, phi + hh * phi_rate, th2 + hh * th2_rate)
    qdd2 = _qdd(_trig(q2[0], q2[1], q2[2]), q2[0], q2[1], q2[2], qd2[0], qd2[1], qd2[2],
                t + hh, frame_mid[0], frame_mid[1], frame_mid[2], frame_mid[3], p, aux)
    qd3 = (th1_rate + hh * qdd2[0], phi_rate + hh * qdd2[1], th2_rate + hh * qdd2[2])
    q3 = (th1 + hh * qd2[0], phi + hh * qd2[1], th2 + hh * qd2[2])
    qdd3 = _qdd(_trig(q3[0], q3[1], q3[2]), q3[0], q3[1], q3[2], qd3[0], qd3[1], qd3[2],
                t + hh, frame_mid[0], frame_mid[1], frame_mid[2], frame_mid[3], p, aux)
    qd4 = (th1_rate + h * qdd3[0], phi_rate + h * qdd3[1], th2_rate + h * qdd3[2])
    q4 = (th1 + h * qd3[0], phi + h * qd3[1], th2 + h * qd3[2])
    qdd4 = _qdd(_trig(q4[0], q4[1], q4[2]), q4[0], q4[1], q4[2], qd4[0], qd4[1], qd4[2],
                t + h, frame1[0], frame1[1], frame1[2], frame1[3], p, aux)
    h6 = h / 6.0
    x[State.THETA1] = th1 + h6 * (th1_rate + 2.0 * qd2[0] + 2.0 * qd3[0] + qd4[0])
    x[State.PHI] = phi + h6 * (phi_rate + 2.0 * qd2[1] + 2.0 * qd3[1] + qd4[1])
    x[State.THETA2] = th2 + h6 * (th2_rate + 2.0 * qd2[2] + 2.0 * qd3[2] + qd4[2])
    x[State.THETA1_RATE] = th1_rate + h6 * (qdd1[0] + 2.0 * qdd2[0] + 2.0 * qdd3[0] + qdd4[0])
    x[State.PHI_RATE] = phi_rate + h6 * (qdd1[1] + 2.0 * qdd2[1] + 2.0 * qdd3[1] + qdd4[1])
    x[State.THETA2_RATE] = th2_rate + h6 * (qdd1[2] + 2.0 * qdd2[2] + 2.0 * qdd3[2] + qdd4[2])


@njit(**_HOT)
def verlet_step(x, t, h, frame0, frame1, p, aux):
    """One velocity-Verlet step of size h from t, in place on x (N_STATE,); returns _trig of the new q.

    q1 = q + h qd + h^2/2 qdd0; qd1 = qd + h/2 (qdd0 + qdd1), where qdd1 is
    evaluated at q1 with the Euler-predicted velocity qd + h qdd0 (the forces
    depend on velocity: dampers, Coriolis terms), so one right-hand-side
    evaluation per step; second order. qdd1 is kept in aux (QDD_*) as the next
    step's qdd0 ("first same as last"); whoever changes what the forces depend
    on besides the state and time (retractor lock, ERR trigger) clears
    QDD_VALID. Stable for h times the fastest damping rate below 1 and the
    fastest angular frequency below 2 (layout.Param.STABLE_STEP keeps h within
    half of both). frame0/frame1 as in rk4_step.
    """
    th1, phi, th2 = x[State.THETA1], x[State.PHI], x[State.THETA2]
    th1_rate, phi_rate, th2_rate = x[State.THETA1_RATE], x[State.PHI_RATE], x[State.THETA2_RATE]
    if aux[Aux.QDD_VALID] != 0.0:
        qdd0 = (aux[Aux.QDD_THETA1], aux[Aux.QDD_PHI], aux[Aux.QDD_THETA2])
    else:
        qdd0 = _qdd(_trig(th1, phi, th2), th1, phi, th2, th1_rate, phi_rate, th2_rate, t,
                    frame0[0], frame0[1], frame0[2], frame0[3], p, aux)
    hh = 0.5 * h
    half = (th1_rate + hh * qdd0[0], phi_rate + hh * qdd0[1], th2_rate + hh * qdd0[2])
    q1 = (th1 + h * half[0], phi + h * half[1], th2 + h * half[2])
    tr = _trig(q1[0], q1[1], q1[2])
    qdd1 = _qdd(tr, q1[0], q1[1], q1[2], half[0] + hh * qdd0[0], half[1] + hh * qdd0[1], half[2] + hh * qdd0[2],
                t + h, frame1[0], frame1[1], frame1[2], frame1[3], p, aux)
    x[State.THETA1], x[State.PHI], x[State.THETA2] = q1[0], q1[1], q1[2]
    x[State.THETA1_RATE] = half[0] + hh * qdd1[0]
    x[State.PHI_RATE] = half[1] + hh * qdd1[1]
    x[State.THETA2_RATE] = half[2] + hh * qdd1[2]
    aux[Aux.QDD_THETA1], aux[Aux.QDD_PHI], aux[Aux.QDD_THETA2] = qdd1[0], qdd1[1], qdd1[2]
    aux[Aux.QDD_VALID] = 1.0
    return tr


@njit(**_JIT)
def update_retractor(x, t, h, frame, p, aux):
    """update_retractor_at with the state's own trigonometry."""
    update_retractor_at(x, _trig(x[State.THETA1], x[State.PHI], x[State.THETA2]), t, h, frame, p, aux, False)


@njit(**_HOT)
def _acc_trips(p, ax, ay):
    limit = p[Param.LOCK_ACC]
    if p[Param.LOCK_RESULTANT] != 0.0:
        # a ball or pendulum sensor responds to the horizontal acceleration's magnitude
        return ax * ax + ay * ay > limit * limit
    return ax < -limit or abs(ay) > limit


@njit(**_HOT)
def scheme_step(x, t, h, frame0, frame1, p, aux):
    """One step of the configured scheme (numerics.method) from t, in place on x; returns _trig of the new q."""
    if p[Param.METHOD] == METHOD_VERLET:
        return verlet_step(x, t, h, frame0, frame1, p, aux)
    rk4_step(x, t, h, frame0, frame1, p, aux)
    return _trig(x[State.THETA1], x[State.PHI], x[State.THETA2])


@njit(**_HOT)
def acc_lock_fraction(p, frame0, frame1):
    """Fraction s in [0, 1) of a step at which the hip acceleration, linear from frame0
    to frame1, first trips the retractor's sensor; 1.0 if it does not trip by the end
    or already trips at the start."""
    ax0, ay0, ax1, ay1 = frame0[0], frame0[1], frame1[0], frame1[1]
    if _acc_trips(p, ax0, ay0) or not _acc_trips(p, ax1, ay1):
        return 1.0
    limit = p[Param.LOCK_ACC]
    dx, dy = ax1 - ax0, ay1 - ay0
    if p[Param.LOCK_RESULTANT] != 0.0:
        # |a0 + s d|^2 = limit^2: the root where the magnitude rises through the limit
        qa = dx * dx + dy * dy
        qb = 2.0 * (ax0 * dx + ay0 * dy)
        qc = ax0 * ax0 + ay0 * ay0 - limit * limit
        frac = (-qb + math.sqrt(max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa)
    else:
        frac = 1.0
        if ax1 < -limit:
            frac = min(frac, (-limit - ax0) / dx)
        if ay1 > limit:
            frac = min(frac, (limit - ay0) / dy)
        if ay1 < -limit:
            frac = min(frac, (-limit - ay0) / dy)
    return min(max(frac, 0.0), 1.0)


@njit(**_HOT)
def update_retractor_at(x, tr, t, h, frame, p, aux, trip):
    """Lock/unlock the retractor after a step (discrete state, held within steps).

    Locks when the hip's deceleration or |lateral acceleration| exceeds the
    limit (LOCK_RESULTANT: when the magnitude of the horizontal acceleration
    does) or the pay-out rate exceeds its limit [thesis §3.1.2]; the film spool then
    pays out SPOOL_SLACK more before the force builds [thesis §2.3] (none if the ERR
    has already wound the spool tight). Unlocks when, for UNLOCK_HOLD, the
    accelerations and pay-out rate are below their limits and the belt is
    slack (assumed release rule, docs/model.md). tr = _trig(q); trip: lock
    regardless of the sensor (the step ends where its acceleration crosses the limit).
    Returns the belt path length [m] at the state (NaN without a belt), for the step's output.
    """
    if p[Param.BELT_ON] == 0.0:
        return math.nan
    c1, s1, cp, sp = tr[0], tr[1], tr[2], tr[3]
    pos, _, _, _, vel, _ = _point(p[Param.STERNUM_DISTANCE], 0.0, c1, s1, cp, sp, 1.0, 0.0,
                                  x[State.THETA1_RATE], x[State.PHI_RATE], 0.0)
    length, rate, _ = _belt(p, pos, vel)
    acc_trip = trip or _acc_trips(p, frame[0], frame[1])
    rate_trip = rate > p[Param.LOCK_RATE]
    if aux[Aux.LOCKED] == 0.0:
        if acc_trip or rate_trip:
            aux[Aux.LOCKED] = 1.0
            slack = p[Param.SPOOL_SLACK]
            if err_force(p, aux, t) > 0.0:
                slack = 0.0
            aux[Aux.BELT_REF_LENGTH] = length + slack
            aux[Aux.FREE_TIME] = 0.0
    else:
        if (not acc_trip) and (not rate_trip) and length <= aux[Aux.BELT_REF_LENGTH]:
            aux[Aux.FREE_TIME] += h
            if aux[Aux.FREE_TIME] >= p[Param.UNLOCK_HOLD]:
                aux[Aux.LOCKED] = 0.0
                aux[Aux.FREE_TIME] = 0.0
        else:
            aux[Aux.FREE_TIME] = 0.0
    return length


@njit(**_HOT)
def state_diverged(x, p):
    for i in range(N_STATE):
        if not math.isfinite(x[i]):
            return True
    if x[State.THETA1] < 0.05 or x[State.THETA1] > math.pi - 0.05:
        return True
    for i in range(State.THETA1_RATE, State.THETA2_RATE + 1):
        if abs(x[i]) > p[Param.MAX_RATE]:
            return True
    return False


@njit(**_HOT)
def write_output(x, tr, p, aux, out):
    """One output row: head, T1 and sternum displacement from the initial posture, belt, q, flags; tr = _trig(q)."""
    c1, s1, cp, sp, c2, s2 = tr
    head = _point(p[Param.HEAD_A], p[Param.HEAD_B], c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    t1_pos = _point(p[Param.T1_DISTANCE], 0.0, c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    sternum = _point(p[Param.STERNUM_DISTANCE], 0.0, c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    out[Out.HEAD_X] = head[0] - p[Param.HEAD0_X]
    out[Out.HEAD_Y] = head[1] - p[Param.HEAD0_Y]
    out[Out.HEAD_Z] = head[2] - p[Param.HEAD0_Z]
    out[Out.T1_X] = t1_pos[0] - p[Param.T1_0_X]
    out[Out.T1_Y] = t1_pos[1] - p[Param.T1_0_Y]
    out[Out.T1_Z] = t1_pos[2] - p[Param.T1_0_Z]
    out[Out.CHEST_X] = sternum[0] - p[Param.STERNUM0_X]
    out[Out.CHEST_Y] = sternum[1] - p[Param.STERNUM0_Y]
    out[Out.CHEST_Z] = sternum[2] - p[Param.STERNUM0_Z]
    out[Out.BELT_FORCE] = aux[Aux.BELT_FORCE]
    out[Out.THETA1] = x[State.THETA1]
    out[Out.PHI] = x[State.PHI]
    out[Out.THETA2] = x[State.THETA2]
    out[Out.LOCKED] = aux[Aux.LOCKED]
    out[Out.ERR_FORCE] = aux[Aux.ERR_FORCE]
    out[Out.DIVERGED] = 1.0 if state_diverged(x, p) else 0.0


@njit(**_HOT)
def _yaw_acc(p, aux, dt_s, yaw_rate_new, yaw_acc_new):
    """The sample's yaw acceleration [rad/s^2]: as given, or (NaN) the first-order filtered derivative of
    the yaw rate (time constant YAW_TAU) over the dt_s [s] since the previous sample."""
    if not math.isnan(yaw_acc_new):
        return yaw_acc_new
    yaw_acc_old = aux[Aux.PREV_YAW_ACC]
    raw = (yaw_rate_new - aux[Aux.PREV_YAW_RATE]) / dt_s
    return yaw_acc_old + dt_s / (p[Param.YAW_TAU] + dt_s) * (raw - yaw_acc_old)


@njit(**_HOT)
def _frame_at(frame0, frame1, frac):
    """The hip frame (ax, ay, w, wd) the fraction frac of the way from frame0 to frame1."""
    return (frame0[0] + frac * (frame1[0] - frame0[0]), frame0[1] + frac * (frame1[1] - frame0[1]),
            frame0[2] + frac * (frame1[2] - frame0[2]), frame0[3] + frac * (frame1[3] - frame0[3]))


@njit(**_HOT)
def _sub_steps(p, dt_s):
    """(number of sub-steps, their size [s]) over dt_s [s]: none longer than DT, nor (Verlet) STABLE_STEP."""
    h_max = p[Param.DT]
    if 0.0 < p[Param.STABLE_STEP] < h_max and p[Param.METHOD] == METHOD_VERLET:
        h_max = p[Param.STABLE_STEP]
    n_sub = int(math.ceil(dt_s / h_max - 1e-9))
    if n_sub < 1:
        n_sub = 1
    return n_sub, dt_s / n_sub


@njit(**_HOT)
def _err_trigger(p, aux, err_signal, t_new):
    """ERR trigger by the input signal: rising edge starts, falling edge releases (the time trigger is set
    once at reset, see Stepper); NaN: no signal."""
    if p[Param.ERR_ON] == 0.0 or math.isnan(err_signal):
        return
    on = err_signal > 0.5
    if on and aux[Aux.ERR_SIGNAL] == 0.0:
        aux[Aux.ERR_ON] = t_new
        aux[Aux.ERR_OFF] = math.nan
        aux[Aux.QDD_VALID] = 0.0
    elif (not on) and aux[Aux.ERR_SIGNAL] != 0.0:
        aux[Aux.ERR_OFF] = t_new
        aux[Aux.QDD_VALID] = 0.0
    aux[Aux.ERR_SIGNAL] = 1.0 if on else 0.0


@njit(**_HOT)
def _finish_sample(x, tr, p, aux, out, sample, yaw_acc_new, length):
    """After the integration to the sample's time: the ERR trigger, the sample kept as the previous one,
    the belt force and the output row (tr = _trig(q), length: the belt path [m])."""
    t_new = sample[Sample.T]
    _err_trigger(p, aux, sample[Sample.ERR], t_new)
    aux[Aux.PREV_T] = t_new
    aux[Aux.PREV_AX] = sample[Sample.AX]
    aux[Aux.PREV_AY] = sample[Sample.AY]
    aux[Aux.PREV_YAW_RATE] = sample[Sample.YAW_RATE]
    aux[Aux.PREV_YAW_ACC] = yaw_acc_new
    tension, fe = _belt_tension(p, aux, length, t_new)
    aux[Aux.BELT_FORCE] = tension
    aux[Aux.ERR_FORCE] = fe
    write_output(x, tr, p, aux, out)


@njit(**_STEP)
def advance_lane(x, aux, p, sample, out):
    """Advance one lane to the time of ``sample`` and write its output row.

    x (N_STATE,), aux (N_AUX,), p (N_PARAM,), sample (N_SAMPLE,), out (N_OUT,).
    The first sample after a reset only sets the time origin. Callers
    guarantee finite ax, ay, yaw rate and strictly increasing time.
    The sub-step loop stays in this body, not in a helper of its own: numba processes an inlined
    body again at each level it is inlined through, and with the loop one level deeper `occupant
    warmup` took 1.6 times the CPU time (docs/performance-log.md).
    """
    t_new = sample[Sample.T]
    ax_new, ay_new, yaw_rate_new = sample[Sample.AX], sample[Sample.AY], sample[Sample.YAW_RATE]
    yaw_acc_new = sample[Sample.YAW_ACC]
    if aux[Aux.STARTED] == 0.0:
        tr = _trig(x[State.THETA1], x[State.PHI], x[State.THETA2])
        length = _belt_length(p, tr)
        aux[Aux.STARTED] = 1.0
        if math.isnan(yaw_acc_new):
            yaw_acc_new = 0.0
    else:
        t_old = aux[Aux.PREV_T]
        yaw_acc_new = _yaw_acc(p, aux, t_new - t_old, yaw_rate_new, yaw_acc_new)
        n_sub, h = _sub_steps(p, t_new - t_old)
        ax_old, ay_old, yaw_rate_old = aux[Aux.PREV_AX], aux[Aux.PREV_AY], aux[Aux.PREV_YAW_RATE]
        yaw_acc_old = aux[Aux.PREV_YAW_ACC]
        frame_end = hip_frame(p, ax_old, ay_old, yaw_rate_old, yaw_acc_old)
        for k in range(n_sub):
            frac = (k + 1) / n_sub  # of the way from the previous sample to this one
            frame_start = frame_end
            frame_end = hip_frame(p, ax_old + frac * (ax_new - ax_old), ay_old + frac * (ay_new - ay_old),
                                  yaw_rate_old + frac * (yaw_rate_new - yaw_rate_old),
                                  yaw_acc_old + frac * (yaw_acc_new - yaw_acc_old))
            t_step = t_old + k * h
            h_rest = h
            if p[Param.BELT_ON] != 0.0 and aux[Aux.LOCKED] == 0.0:  # once locked, the sensor cannot matter
                # the sensor trips inside the step: end a step there and lock, so the lock
                # instant is not rounded up to the step's end
                frac = acc_lock_fraction(p, frame_start, frame_end)
                if frac < 1.0:
                    frame_cross = _frame_at(frame_start, frame_end, frac)
                    h_part = frac * h
                    if h_part > 0.0:
                        tr = scheme_step(x, t_step, h_part, frame_start, frame_cross, p, aux)
                    else:
                        tr = _trig(x[State.THETA1], x[State.PHI], x[State.THETA2])
                    update_retractor_at(x, tr, t_step + h_part, h_part, frame_cross, p, aux, True)
                    aux[Aux.QDD_VALID] = 0.0
                    t_step += h_part
                    h_rest = h - h_part
                    frame_start = frame_cross
            tr = scheme_step(x, t_step, h_rest, frame_start, frame_end, p, aux)
            locked = aux[Aux.LOCKED]
            length = update_retractor_at(x, tr, t_step + h_rest, h_rest, frame_end, p, aux, False)
            if aux[Aux.LOCKED] != locked:
                aux[Aux.QDD_VALID] = 0.0  # the kept acceleration had the other belt state
            if k + 1 < n_sub and state_diverged(x, p):  # (write_output checks the last sub-step)
                break
    _finish_sample(x, tr, p, aux, out, sample, yaw_acc_new, length)


@njit(**_STEP)
def _advance_rows(x, aux, p, samples, out):
    """One lane through samples (T, N_SAMPLE) into out (T, N_OUT). Compiled once for both loops below,
    without reference counting (as advance_lane), so the rows' views per sample cost no atomic operation."""
    for k in range(samples.shape[0]):
        advance_lane(x, aux, p, samples[k], out[k])


@njit(**_JIT)
def run_lanes_serial(x, aux, p, samples, out):
    """Advance every lane through samples (Ns, T, N_SAMPLE); Ns is 1 (shared) or N."""
    n_lanes = x.shape[0]
    for i in range(n_lanes):
        si = 0 if samples.shape[0] == 1 else i
        pi = 0 if p.shape[0] == 1 else i
        _advance_rows(x[i], aux[i], p[pi], samples[si], out[i])


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def run_lanes_parallel(x, aux, p, samples, out):
    """Same as run_lanes_serial, lanes spread over the cores (large batches)."""
    n_lanes = x.shape[0]
    for j in prange(n_lanes):
        i = np.int64(j)  # prange indices may be unsigned; keep index arithmetic signed
        si = i if samples.shape[0] != 1 else np.int64(0)
        pi = i if p.shape[0] != 1 else np.int64(0)
        _advance_rows(x[i], aux[i], p[pi], samples[si], out[i])


@njit(**_JIT)
def _largest_rate(mm, c):
    """Largest eigenvalue of mm^-1 c for symmetric mm (positive definite) and c (positive semi-definite)
    with the equations' pattern: entries (0, 1) and (1, 2) zero, so phi is a 1x1 block and
    (theta1, theta2) a 2x2 one, det(c - lambda mm) = 0 a quadratic there."""
    m00, m02, m22, c00, c02, c22 = mm[0, 0], mm[0, 2], mm[2, 2], c[0, 0], c[0, 2], c[2, 2]
    qa = m00 * m22 - m02 * m02
    qb = -(c00 * m22 + c22 * m00 - 2.0 * c02 * m02)
    qc = c00 * c22 - c02 * c02
    return max(c[1, 1] / mm[1, 1], (-qb + math.sqrt(max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa))


@njit(**_JIT)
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
    tr = _trig(q[0], q[1], q[2])
    _, j0, j1, j2, _, _ = _point(p[Param.STERNUM_DISTANCE], 0.0, tr[0], tr[1], tr[2], tr[3], tr[4], tr[5],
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


@njit(**_JIT)
def static_residual(q, p, res):
    """Generalized force at rest (qd = 0, vehicle at rest, belt slack) [N m]."""
    m00, m02, m11, m22, r0, r1, r2 = _eom(_trig(q[0], q[1], q[2]), q[0], q[1], q[2], 0.0, 0.0, 0.0,
                                          0.0, 0.0, 0.0, 0.0, p, 0.0, math.nan)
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
            # no step lowers the residual: converged if the Newton step is already at the angle's
            # rounding (very stiff springs put the residual's floating-point floor above tol)
            tiny = abs(step[0]) + abs(step[1]) + abs(step[2]) < 1e-12 * (abs(q[0]) + abs(q[1]) + abs(q[2]))
            return q, norm < tol or tiny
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
from .layout import N_OUT, Summary  # noqa: E402  (kept beside the code that uses it)


@njit(**_HOT)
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


@njit(**_STEP)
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
