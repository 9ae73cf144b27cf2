"""Equations of motion: kinematics of the body points, the restraints' force laws (seat, arms, belt, ERR), M(q) qdd = rhs.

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
the same system independently from the Lagrangian with sympy. The scalar
functions return tuples, which stay in registers on the hot path.
"""

from __future__ import annotations

import math

from numba import njit

from ._jit import HOT, JIT
from .layout import Aux, Param


@njit(**HOT)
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


@njit(**HOT)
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


@njit(**HOT)
def trig(th1, phi, th2):
    """(cos theta1, sin theta1, cos phi, sin phi, cos theta2, sin theta2): every
    function of a state below takes these once instead of recomputing them."""
    return math.cos(th1), math.sin(th1), math.cos(phi), math.sin(phi), math.cos(th2), math.sin(th2)


@njit(**HOT)
def point(a, b, c1, s1, cp, sp, c2, s2, th1_rate, phi_rate, th2_rate):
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


@njit(**HOT)
def belt_path(p, ps, vs):
    """Belt path length [m], pay-out rate [m/s] and the force direction per newton
    of tension on the sternum: unit(D-ring - ps) + unit(buckle - ps)."""
    dx, dy, dz = p[Param.DRING_X] - ps[0], p[Param.DRING_Y] - ps[1], p[Param.DRING_Z] - ps[2]
    bx, by, bz = p[Param.BUCKLE_X] - ps[0], p[Param.BUCKLE_Y] - ps[1], p[Param.BUCKLE_Z] - ps[2]
    ld = math.sqrt(dx * dx + dy * dy + dz * dz)
    lb = math.sqrt(bx * bx + by * by + bz * bz)
    u = (dx / ld + bx / lb, dy / ld + by / lb, dz / ld + bz / lb)
    rate = -(u[0] * vs[0] + u[1] * vs[1] + u[2] * vs[2])
    return ld + lb, rate, u


@njit(**HOT)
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


@njit(**HOT)
def _arms(p, ps, vs):
    """Driver's arms: spring-damper between sternum and steering wheel [N], its force
    limited to +-ARMS_FMAX (the arms brace and pull no harder than that)."""
    dx, dy, dz = ps[0] - p[Param.WHEEL_X], ps[1] - p[Param.WHEEL_Y], ps[2] - p[Param.WHEEL_Z]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    ux, uy, uz = dx / d, dy / d, dz / d
    fm = p[Param.ARMS_K] * (p[Param.ARMS_D0] - d) - p[Param.ARMS_C] * (ux * vs[0] + uy * vs[1] + uz * vs[2])
    fm = max(-p[Param.ARMS_FMAX], min(p[Param.ARMS_FMAX], fm))
    return fm * ux, fm * uy, fm * uz


@njit(**HOT)
def eom(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, ax, ay, w, wd, p, tension, ref_length):
    """Non-zero entries of M(q) qdd = rhs: (M00, M02, M11, M22, r0, r1, r2).

    M01 = M12 = 0 identically (e_theta is orthogonal to e_phi for both rods).
    tr: trig(th1, phi, th2), computed once per state by the caller.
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
        pos, j0, j1, j2, vel, acc = point(a, b, c1, s1, cp, sp, c2, s2, th1_rate, phi_rate, th2_rate)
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
                length, _, u = belt_path(p, pos, vel)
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


@njit(**JIT)
def mass_matrix_and_forces(q, qd, frame, p, belt_tension, mm, rhs):
    """Array form of the equations of motion: writes mm (3, 3) [kg m^2] and
    rhs (3,) [N m] of M(q) qdd = rhs. frame (4,) = ax, ay, w, wd at the hip."""
    m00, m02, m11, m22, r0, r1, r2 = eom(
        trig(q[0], q[1], q[2]), q[0], q[1], q[2], qd[0], qd[1], qd[2], frame[0], frame[1], frame[2], frame[3],
        p, belt_tension, math.nan)
    mm[:, :] = 0.0
    mm[0, 0], mm[0, 2], mm[2, 0], mm[1, 1], mm[2, 2] = m00, m02, m02, m11, m22
    rhs[0], rhs[1], rhs[2] = r0, r1, r2


@njit(**HOT)
def _locked_ref_length(p, aux):
    """Reference length of the locked belt [m]; NaN while unlocked or without a belt."""
    if p[Param.BELT_ON] != 0.0 and aux[Aux.LOCKED] != 0.0:
        return aux[Aux.BELT_REF_LENGTH]
    return math.nan


@njit(**HOT)
def belt_length(p, tr):
    """Belt path length [m] at the posture whose trigonometry is tr = trig(q)."""
    a = p[Param.STERNUM_DISTANCE]
    c1, s1, cp, sp = tr[0], tr[1], tr[2], tr[3]
    length, _, _ = belt_path(p, (a * c1, a * s1 * cp, a * s1 * sp), (0.0, 0.0, 0.0))
    return length


@njit(**HOT)
def belt_tension_at(p, aux, length, t):
    """Shoulder-belt tension [N] (elastic when locked, plus ERR) and its ERR part; length: the belt path [m]."""
    fe = err_force(p, aux, t)
    if p[Param.BELT_ON] == 0.0:
        return 0.0, 0.0
    tension = fe
    if aux[Aux.LOCKED] != 0.0:
        tension += belt_table_force(p, length - aux[Aux.BELT_REF_LENGTH])
    return tension, fe


@njit(**HOT)
def qdd(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, t, ax, ay, w, wd, p, aux):
    """Generalized accelerations [rad/s^2] at state (q, qd) and time t; tr = trig(q)."""
    m00, m02, m11, m22, r0, r1, r2 = eom(tr, th1, phi, th2, th1_rate, phi_rate, th2_rate, ax, ay, w, wd, p,
                                         err_force(p, aux, t), _locked_ref_length(p, aux))
    det = m00 * m22 - m02 * m02
    return (r0 * m22 - r2 * m02) / det, r1 / m11, (r2 * m00 - r0 * m02) / det


@njit(**HOT)
def hip_frame(p, ax, ay, w, wd):
    """Move sensor acceleration to the hip point by general plane motion (App. A).

    a_hip = a_sensor + wd x r + w x (w x r), r = sensor -> hip, w = (0, 0, w).
    Returns (ax_hip, ay_hip, w, wd).
    """
    rx, ry = p[Param.HIP_X], p[Param.HIP_Y]
    return ax - wd * ry - w * w * rx, ay + wd * rx - w * w * ry, w, wd
