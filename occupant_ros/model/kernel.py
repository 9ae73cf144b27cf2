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
    A_AX, A_AY, A_BELT_FORCE, A_ERR_FORCE, A_ERR_OFF, A_ERR_ON, A_ERR_SIGNAL,
    A_FREE_TIME, A_L_REF, A_LOCKED, A_STARTED, A_T, A_YAW_ACC, A_YAW_RATE,
    O_BELT, O_DIVERGED, O_ERR, O_HEAD_X, O_HEAD_Y, O_HEAD_Z, O_LOCKED,
    O_Q0, O_Q1, O_Q2, O_T1_X, O_T1_Y, O_T1_Z,
    P_A_H, P_A_S, P_A_T1, P_ARMS_C, P_ARMS_D0, P_ARMS_K, P_ARMS_ON, P_B_H,
    P_BELT_F0, P_BELT_N, P_BELT_ON, P_BELT_X0, P_BUCKLE_X, P_BUCKLE_Y,
    P_BUCKLE_Z, P_C_0, P_DRING_X, P_DRING_Y, P_DRING_Z, P_DT, P_ERR_DURATION,
    P_ERR_ON, P_ERR_PEAK, P_ERR_SLOPE, P_G, P_HEAD0_X, P_HIP_X,
    P_HIP_Y, P_K_0, P_LOCK_ACC, P_LOCK_RATE, P_M_H, P_M_S, P_MAX_RATE, P_NDOF,
    P_Q0_0, P_SEAT_BETA, P_SEAT_C, P_SEAT_GAMMA, P_SEAT_K, P_SEAT_ON,
    P_SPOOL_SLACK, P_T10_X, P_UNLOCK_HOLD, P_WHEEL_X, P_WHEEL_Y, P_WHEEL_Z,
    P_YAW_TAU, S_AX, S_AY, S_ERR, S_T, S_YAW_ACC, S_YAW_RATE,
)

_JIT = dict(cache=True, nogil=True, error_model="numpy")
SCRATCH = 72  # floats of per-lane scratch space (slot map in each function)


# --- kinematics ---------------------------------------------------------------
@njit(**_JIT)
def point_kinematics(q, qd, a, b, pos, jac, acc_c):
    """Position, Jacobian and convective acceleration of P = a e1 + b e2.

    q, qd: (3,) coordinates [rad] and rates [rad/s]; a, b: lever lengths [m].
    Writes pos (3,) [m], jac (3, 3) = dP/dq [m/rad] and acc_c (3,) = Jdot qd
    [m/s^2] in place.
    """
    th1, ph, th2 = q[0], q[1], q[2]
    w1, wp, w2 = qd[0], qd[1], qd[2]
    cp, sp = math.cos(ph), math.sin(ph)
    for k in range(2):
        if k == 0:
            lev, th, wt, col = a, th1, w1, 0
        else:
            lev, th, wt, col = b, th2, w2, 2
        ct, st = math.cos(th), math.sin(th)
        if k == 0:
            pos[0] = lev * ct
            pos[1] = lev * st * cp
            pos[2] = lev * st * sp
            jac[0, 1] = 0.0
            jac[1, 1] = -lev * st * sp
            jac[2, 1] = lev * st * cp
            jac[0, 2] = 0.0
            jac[1, 2] = 0.0
            jac[2, 2] = 0.0
            acc_c[0] = 0.0
            acc_c[1] = 0.0
            acc_c[2] = 0.0
        else:
            pos[0] += lev * ct
            pos[1] += lev * st * cp
            pos[2] += lev * st * sp
            jac[1, 1] += -lev * st * sp
            jac[2, 1] += lev * st * cp
        # d e/d theta
        jac[0, col] = -lev * st
        jac[1, col] = lev * ct * cp
        jac[2, col] = lev * ct * sp
        # e_tt = -e ; e_tp = (0, -ct sp, ct cp) ; e_pp = (0, -st cp, -st sp)
        acc_c[0] += lev * (-ct * wt * wt)
        acc_c[1] += lev * (-st * cp * wt * wt - 2.0 * ct * sp * wt * wp - st * cp * wp * wp)
        acc_c[2] += lev * (-st * sp * wt * wt + 2.0 * ct * cp * wt * wp - st * sp * wp * wp)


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


@njit(**_JIT)
def belt_geometry(p, ps, vs, u_sum):
    """Belt path length [m] and pay-out rate [m/s] for sternum pos/vel ps, vs.

    Writes u_sum = unit(D-ring - ps) + unit(buckle - ps): the direction of the
    force the belt's two segments put on the sternum per newton of tension.
    """
    length = 0.0
    for k in range(2):
        if k == 0:
            dx, dy, dz = p[P_DRING_X] - ps[0], p[P_DRING_Y] - ps[1], p[P_DRING_Z] - ps[2]
        else:
            dx, dy, dz = p[P_BUCKLE_X] - ps[0], p[P_BUCKLE_Y] - ps[1], p[P_BUCKLE_Z] - ps[2]
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        length += d
        if k == 0:
            u_sum[0], u_sum[1], u_sum[2] = dx / d, dy / d, dz / d
        else:
            u_sum[0] += dx / d
            u_sum[1] += dy / d
            u_sum[2] += dz / d
    rate = -(u_sum[0] * vs[0] + u_sum[1] * vs[1] + u_sum[2] * vs[2])
    return length, rate


@njit(**_JIT)
def seat_force(p, ps, vs, f):
    """Add the three-plane seat's penalty force on the sternum to f (3,) [N].

    Backrest: plane through the hip containing Y and the seat-back direction
    e0 = e(beta, pi/2), normal n_b = (sin beta, 0, -cos beta). Side wings:
    planes through the hip containing n_b and e0 tilted sideways by gamma, so
    the sternum moves freely while the rod's sideways tilt stays below gamma
    (the "width" of the backrest). Force = max(0, k*intrusion - c*intrusion
    rate) along the inward normal: no adhesion, no friction [S 3.1.2].
    """
    beta = p[P_SEAT_BETA]
    gam = p[P_SEAT_GAMMA]
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gam), math.sin(gam)
    for k in range(3):
        if k == 0:
            nx, ny, nz = sb, 0.0, -cb
        elif k == 1:  # left wing, inward normal sin(g) e0 - cos(g) Y
            nx, ny, nz = sg * cb, -cg, sg * sb
        else:  # right wing
            nx, ny, nz = sg * cb, cg, sg * sb
        s = nx * ps[0] + ny * ps[1] + nz * ps[2]
        if s < 0.0:
            sdot = nx * vs[0] + ny * vs[1] + nz * vs[2]
            fn = -p[P_SEAT_K] * s - p[P_SEAT_C] * sdot
            if fn > 0.0:
                f[0] += fn * nx
                f[1] += fn * ny
                f[2] += fn * nz


@njit(**_JIT)
def arms_force(p, ps, vs, f):
    """Add the driver's arms (spring-damper sternum <-> steering wheel) to f [N]."""
    dx, dy, dz = ps[0] - p[P_WHEEL_X], ps[1] - p[P_WHEEL_Y], ps[2] - p[P_WHEEL_Z]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    ux, uy, uz = dx / d, dy / d, dz / d
    ddot = ux * vs[0] + uy * vs[1] + uz * vs[2]
    fm = p[P_ARMS_K] * (p[P_ARMS_D0] - d) - p[P_ARMS_C] * ddot
    f[0] += fm * ux
    f[1] += fm * uy
    f[2] += fm * uz


# --- equations of motion ------------------------------------------------------
@njit(**_JIT)
def mass_matrix_and_forces(q, qd, frame, p, belt_tension, mm, rhs, w, jac):
    """Assemble M(q) and the generalized-force vector of M qdd = rhs.

    frame: (4,) = hip acceleration ax, ay [m/s^2], yaw rate w [rad/s], yaw
    acceleration wd [rad/s^2]. belt_tension: shoulder-belt tension [N] acting
    on the sternum along the sum of the unit vectors to D-ring and buckle.
    Writes mm (3, 3) [kg m^2] and rhs (3,) [N m]; w (>= 15,) and jac (3, 3)
    are scratch space (the hot loop allocates nothing).
    """
    pos = w[0:3]
    vel = w[3:6]
    acc_c = w[6:9]
    force = w[9:12]
    u_sum = w[12:15]
    ax, ay, w, wd = frame[0], frame[1], frame[2], frame[3]
    g = p[P_G]
    for i in range(3):
        rhs[i] = -p[P_K_0 + i] * (q[i] - p[P_Q0_0 + i]) - p[P_C_0 + i] * qd[i]
        for j in range(3):
            mm[i, j] = 0.0
    for body in range(2):
        if body == 0:
            m, a, b = p[P_M_S], p[P_A_S], 0.0
        else:
            m, a, b = p[P_M_H], p[P_A_H], p[P_B_H]
            if m == 0.0:
                continue
        point_kinematics(q, qd, a, b, pos, jac, acc_c)
        for i in range(3):
            vel[i] = jac[i, 0] * qd[0] + jac[i, 1] * qd[1] + jac[i, 2] * qd[2]
        # gravity, system force, Euler (-m wd x r), Coriolis (-2m w x v),
        # centripetal (-m w x (w x r)) with w = (0, 0, w)
        force[0] = m * (-ax + wd * pos[1] + 2.0 * w * vel[1] + w * w * pos[0])
        force[1] = m * (-ay - wd * pos[0] - 2.0 * w * vel[0] + w * w * pos[1])
        force[2] = -m * g
        if body == 0:
            if p[P_SEAT_ON] != 0.0:
                seat_force(p, pos, vel, force)
            if p[P_ARMS_ON] != 0.0:
                arms_force(p, pos, vel, force)
            if belt_tension != 0.0:
                belt_geometry(p, pos, vel, u_sum)
                for i in range(3):
                    force[i] += belt_tension * u_sum[i]
        for i in range(3):
            force[i] -= m * acc_c[i]
        for i in range(3):
            rhs[i] += jac[0, i] * force[0] + jac[1, i] * force[1] + jac[2, i] * force[2]
            for j in range(3):
                mm[i, j] += m * (jac[0, i] * jac[0, j] + jac[1, i] * jac[1, j] + jac[2, i] * jac[2, j])
    if p[P_NDOF] == 2.0:
        # single pendulum: theta2 is inert (no lever carries it)
        mm[2, 0] = mm[0, 2] = mm[2, 1] = mm[1, 2] = 0.0
        mm[2, 2] = 1.0
        rhs[2] = 0.0


@njit(**_JIT)
def solve3(mm, rhs, out):
    """out = mm^-1 rhs for a symmetric positive definite 3x3 (Cramer's rule)."""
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
def belt_tension_at(p, aux, q, qd, t, w, jac):
    """Shoulder-belt tension [N]: elastic (locked) plus ERR; also the ERR part.

    w (>= 12,) and jac (3, 3): scratch.
    """
    fe = err_force(p, aux, t)
    if p[P_BELT_ON] == 0.0:
        return 0.0, 0.0
    tension = fe
    if aux[A_LOCKED] != 0.0:
        ps = w[0:3]
        vs = w[3:6]
        vs[:] = 0.0
        acc_c = w[6:9]
        u_sum = w[9:12]
        point_kinematics(q, qd, p[P_A_S], 0.0, ps, jac, acc_c)
        length, _ = belt_geometry(p, ps, vs, u_sum)
        tension += belt_table_force(p, length - aux[A_L_REF])
    return tension, fe


@njit(**_JIT)
def derivative(x, t, frame, p, aux, dx, w, jac, mm):
    """dx = d/dt (q, qd) for state x (6,) at time t [s]; returns belt tension [N].

    w (>= 21,), jac and mm (3, 3): scratch.
    """
    rhs = w[15:18]
    qdd = w[18:21]
    q = x[0:3]
    qd = x[3:6]
    tension, _ = belt_tension_at(p, aux, q, qd, t, w, jac)
    mass_matrix_and_forces(q, qd, frame, p, tension, mm, rhs, w, jac)
    solve3(mm, rhs, qdd)
    for i in range(3):
        dx[i] = qd[i]
        dx[3 + i] = qdd[i]
    return tension


@njit(**_JIT)
def hip_frame(p, ax, ay, w, wd, frame):
    """Move sensor acceleration to the hip point by general plane motion (App. A).

    a_hip = a_sensor + wd x r + w x (w x r), r = sensor -> hip, w = (0, 0, w).
    """
    rx, ry = p[P_HIP_X], p[P_HIP_Y]
    frame[0] = ax - wd * ry - w * w * rx
    frame[1] = ay + wd * rx - w * w * ry
    frame[2] = w
    frame[3] = wd


@njit(**_JIT)
def rk4_step(x, t, h, f0, f1, p, aux, w, jac, mm):
    """One classical RK4 step of size h from t; f0/f1: (4,) frame at t and t+h.

    The frame inputs are interpolated linearly inside the step; the retractor
    and ERR trigger state (aux) are held for the step. w (>= 55,), jac, mm: scratch.
    """
    fm = w[21:25]
    for i in range(4):
        fm[i] = 0.5 * (f0[i] + f1[i])
    k1 = w[25:31]
    k2 = w[31:37]
    k3 = w[37:43]
    k4 = w[43:49]
    xt = w[49:55]
    derivative(x, t, f0, p, aux, k1, w, jac, mm)
    for i in range(6):
        xt[i] = x[i] + 0.5 * h * k1[i]
    derivative(xt, t + 0.5 * h, fm, p, aux, k2, w, jac, mm)
    for i in range(6):
        xt[i] = x[i] + 0.5 * h * k2[i]
    derivative(xt, t + 0.5 * h, fm, p, aux, k3, w, jac, mm)
    for i in range(6):
        xt[i] = x[i] + h * k3[i]
    derivative(xt, t + h, f1, p, aux, k4, w, jac, mm)
    for i in range(6):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(**_JIT)
def update_retractor(x, t, h, frame, p, aux, w, jac):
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
    ps = w[0:3]
    acc_c = w[3:6]
    vs = w[6:9]
    u_sum = w[9:12]
    q = x[0:3]
    qd = x[3:6]
    point_kinematics(q, qd, p[P_A_S], 0.0, ps, jac, acc_c)
    for i in range(3):
        vs[i] = jac[i, 0] * qd[0] + jac[i, 1] * qd[1] + jac[i, 2] * qd[2]
    length, rate = belt_geometry(p, ps, vs, u_sum)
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
        slack_now = length <= aux[A_L_REF]
        if (not acc_trip) and (not rate_trip) and slack_now:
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
def write_output(x, p, aux, out, w, jac):
    pos = w[0:3]
    acc_c = w[3:6]
    point_kinematics(x[0:3], x[3:6], p[P_A_H], p[P_B_H], pos, jac, acc_c)
    out[O_HEAD_X] = pos[0] - p[P_HEAD0_X]
    out[O_HEAD_Y] = pos[1] - p[P_HEAD0_X + 1]
    out[O_HEAD_Z] = pos[2] - p[P_HEAD0_X + 2]
    point_kinematics(x[0:3], x[3:6], p[P_A_T1], 0.0, pos, jac, acc_c)
    out[O_T1_X] = pos[0] - p[P_T10_X]
    out[O_T1_Y] = pos[1] - p[P_T10_X + 1]
    out[O_T1_Z] = pos[2] - p[P_T10_X + 2]
    out[O_BELT] = aux[A_BELT_FORCE]
    out[O_Q0] = x[0]
    out[O_Q1] = x[1]
    out[O_Q2] = x[2]
    out[O_LOCKED] = aux[A_LOCKED]
    out[O_ERR] = aux[A_ERR_FORCE]
    out[O_DIVERGED] = 1.0 if state_diverged(x, p) else 0.0


@njit(**_JIT)
def advance_lane(x, aux, p, sample, out, w, jac, mm):
    """Advance one lane to the time of ``sample`` and write its output row.

    x (6,), aux (N_AUX,), p (N_PARAM,), sample (6,), out (N_OUT,); w
    (SCRATCH,), jac and mm (3, 3) are scratch space. The first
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
        f0 = w[55:59]
        f1 = w[59:63]
        s0 = w[63:67]
        s1 = w[67:71]
        s0[0], s0[1], s0[2], s0[3] = aux[A_AX], aux[A_AY], aux[A_YAW_RATE], aux[A_YAW_ACC]
        s1[0], s1[1], s1[2], s1[3] = ax1, ay1, w1, wd1
        for k in range(n_sub):
            a0 = k / n_sub
            a1 = (k + 1) / n_sub
            hip_frame(p, s0[0] + a0 * (s1[0] - s0[0]), s0[1] + a0 * (s1[1] - s0[1]),
                      s0[2] + a0 * (s1[2] - s0[2]), s0[3] + a0 * (s1[3] - s0[3]), f0)
            hip_frame(p, s0[0] + a1 * (s1[0] - s0[0]), s0[1] + a1 * (s1[1] - s0[1]),
                      s0[2] + a1 * (s1[2] - s0[2]), s0[3] + a1 * (s1[3] - s0[3]), f1)
            ts = t0 + k * h
            rk4_step(x, ts, h, f0, f1, p, aux, w, jac, mm)
            update_retractor(x, ts + h, h, f1, p, aux, w, jac)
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
    tension, fe = belt_tension_at(p, aux, x[0:3], x[3:6], t1, w, jac)
    aux[A_BELT_FORCE] = tension
    aux[A_ERR_FORCE] = fe
    write_output(x, p, aux, out, w, jac)


@njit(**_JIT)
def run_lanes_serial(x, aux, p, samples, out):
    """Advance every lane through samples (Ns, T, 6); Ns is 1 (shared) or N."""
    n = x.shape[0]
    w = np.empty(SCRATCH)
    jac = np.empty((3, 3))
    mm = np.empty((3, 3))
    for i in range(n):
        si = 0 if samples.shape[0] == 1 else i
        pi = 0 if p.shape[0] == 1 else i
        for k in range(samples.shape[1]):
            advance_lane(x[i], aux[i], p[pi], samples[si, k], out[i, k], w, jac, mm)


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def run_lanes_parallel(x, aux, p, samples, out):
    """Same as run_lanes_serial, lanes spread over the cores (large batches)."""
    n = x.shape[0]
    for j in prange(n):
        i = np.int64(j)  # prange indices may be unsigned; keep index arithmetic signed
        si = i if samples.shape[0] != 1 else np.int64(0)
        pi = i if p.shape[0] != 1 else np.int64(0)
        w = np.empty(SCRATCH)
        jac = np.empty((3, 3))
        mm = np.empty((3, 3))
        for k in range(samples.shape[1]):
            advance_lane(x[i], aux[i], p[pi], samples[si, k], out[i, k], w, jac, mm)


@njit(**_JIT)
def static_residual(q, p, res):
    """Generalized force at rest (qd = 0, vehicle at rest, belt slack) [N m]."""
    mm = np.empty((3, 3))
    jac = np.empty((3, 3))
    w = np.empty(SCRATCH)
    qd = np.zeros(3)
    frame = np.zeros(4)
    mass_matrix_and_forces(q, qd, frame, p, 0.0, mm, res, w, jac)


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

