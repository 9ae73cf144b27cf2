"""Time stepping: the velocity-Verlet and RK4 steps, the retractor's lock and release between steps, divergence."""

from __future__ import annotations

import math

from numba import njit

from ._dynamics import belt_path, err_force, point, qdd, trig
from ._jit import HOT, JIT, STEP
from .layout import METHOD_VERLET, N_STATE, Aux, Param, State


@njit(**STEP)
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
    qdd1 = qdd(trig(th1, phi, th2), th1, phi, th2, th1_rate, phi_rate, th2_rate, t,
               frame0[0], frame0[1], frame0[2], frame0[3], p, aux)
    hh = 0.5 * h
    qd2 = (th1_rate + hh * qdd1[0], phi_rate + hh * qdd1[1], th2_rate + hh * qdd1[2])
    q2 = (th1 + hh * th1_rate, phi + hh * phi_rate, th2 + hh * th2_rate)
    qdd2 = qdd(trig(q2[0], q2[1], q2[2]), q2[0], q2[1], q2[2], qd2[0], qd2[1], qd2[2],
               t + hh, frame_mid[0], frame_mid[1], frame_mid[2], frame_mid[3], p, aux)
    qd3 = (th1_rate + hh * qdd2[0], phi_rate + hh * qdd2[1], th2_rate + hh * qdd2[2])
    q3 = (th1 + hh * qd2[0], phi + hh * qd2[1], th2 + hh * qd2[2])
    qdd3 = qdd(trig(q3[0], q3[1], q3[2]), q3[0], q3[1], q3[2], qd3[0], qd3[1], qd3[2],
               t + hh, frame_mid[0], frame_mid[1], frame_mid[2], frame_mid[3], p, aux)
    qd4 = (th1_rate + h * qdd3[0], phi_rate + h * qdd3[1], th2_rate + h * qdd3[2])
    q4 = (th1 + h * qd3[0], phi + h * qd3[1], th2 + h * qd3[2])
    qdd4 = qdd(trig(q4[0], q4[1], q4[2]), q4[0], q4[1], q4[2], qd4[0], qd4[1], qd4[2],
               t + h, frame1[0], frame1[1], frame1[2], frame1[3], p, aux)
    h6 = h / 6.0
    x[State.THETA1] = th1 + h6 * (th1_rate + 2.0 * qd2[0] + 2.0 * qd3[0] + qd4[0])
    x[State.PHI] = phi + h6 * (phi_rate + 2.0 * qd2[1] + 2.0 * qd3[1] + qd4[1])
    x[State.THETA2] = th2 + h6 * (th2_rate + 2.0 * qd2[2] + 2.0 * qd3[2] + qd4[2])
    x[State.THETA1_RATE] = th1_rate + h6 * (qdd1[0] + 2.0 * qdd2[0] + 2.0 * qdd3[0] + qdd4[0])
    x[State.PHI_RATE] = phi_rate + h6 * (qdd1[1] + 2.0 * qdd2[1] + 2.0 * qdd3[1] + qdd4[1])
    x[State.THETA2_RATE] = th2_rate + h6 * (qdd1[2] + 2.0 * qdd2[2] + 2.0 * qdd3[2] + qdd4[2])


@njit(**HOT)
def verlet_step(x, t, h, frame0, frame1, p, aux):
    """One velocity-Verlet step of size h from t, in place on x (N_STATE,); returns trig of the new q.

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
        qdd0 = qdd(trig(th1, phi, th2), th1, phi, th2, th1_rate, phi_rate, th2_rate, t,
                   frame0[0], frame0[1], frame0[2], frame0[3], p, aux)
    hh = 0.5 * h
    half = (th1_rate + hh * qdd0[0], phi_rate + hh * qdd0[1], th2_rate + hh * qdd0[2])
    q1 = (th1 + h * half[0], phi + h * half[1], th2 + h * half[2])
    tr = trig(q1[0], q1[1], q1[2])
    qdd1 = qdd(tr, q1[0], q1[1], q1[2], half[0] + hh * qdd0[0], half[1] + hh * qdd0[1], half[2] + hh * qdd0[2],
               t + h, frame1[0], frame1[1], frame1[2], frame1[3], p, aux)
    x[State.THETA1], x[State.PHI], x[State.THETA2] = q1[0], q1[1], q1[2]
    x[State.THETA1_RATE] = half[0] + hh * qdd1[0]
    x[State.PHI_RATE] = half[1] + hh * qdd1[1]
    x[State.THETA2_RATE] = half[2] + hh * qdd1[2]
    aux[Aux.QDD_THETA1], aux[Aux.QDD_PHI], aux[Aux.QDD_THETA2] = qdd1[0], qdd1[1], qdd1[2]
    aux[Aux.QDD_VALID] = 1.0
    return tr


@njit(**HOT)
def scheme_step(x, t, h, frame0, frame1, p, aux):
    """One step of the configured scheme (numerics.method) from t, in place on x; returns trig of the new q."""
    if p[Param.METHOD] == METHOD_VERLET:
        return verlet_step(x, t, h, frame0, frame1, p, aux)
    rk4_step(x, t, h, frame0, frame1, p, aux)
    return trig(x[State.THETA1], x[State.PHI], x[State.THETA2])


@njit(**HOT)
def _acc_trips(p, ax, ay):
    limit = p[Param.LOCK_ACC]
    if p[Param.LOCK_RESULTANT] != 0.0:
        # a ball or pendulum sensor responds to the horizontal acceleration's magnitude
        return ax * ax + ay * ay > limit * limit
    return ax < -limit or abs(ay) > limit


@njit(**HOT)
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


@njit(**HOT)
def update_retractor_at(x, tr, t, h, frame, p, aux, trip):
    """Lock/unlock the retractor after a step (discrete state, held within steps).

    Locks when the hip's deceleration or |lateral acceleration| exceeds the
    limit (LOCK_RESULTANT: when the magnitude of the horizontal acceleration
    does) or the pay-out rate exceeds its limit [thesis §3.1.2]; the film spool then
    pays out SPOOL_SLACK more before the force builds [thesis §2.3] (none if the ERR
    has already wound the spool tight). Unlocks when, for UNLOCK_HOLD, the
    accelerations and pay-out rate are below their limits and the belt is
    slack (assumed release rule, docs/model.md). tr = trig(q); trip: lock
    regardless of the sensor (the step ends where its acceleration crosses the limit).
    Returns the belt path length [m] at the state (NaN without a belt), for the step's output.
    """
    if p[Param.BELT_ON] == 0.0:
        return math.nan
    c1, s1, cp, sp = tr[0], tr[1], tr[2], tr[3]
    pos, _, _, _, vel, _ = point(p[Param.STERNUM_DISTANCE], 0.0, c1, s1, cp, sp, 1.0, 0.0,
                                 x[State.THETA1_RATE], x[State.PHI_RATE], 0.0)
    length, rate, _ = belt_path(p, pos, vel)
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


@njit(**JIT)
def update_retractor(x, t, h, frame, p, aux):
    """update_retractor_at with the state's own trigonometry."""
    update_retractor_at(x, trig(x[State.THETA1], x[State.PHI], x[State.THETA2]), t, h, frame, p, aux, False)


@njit(**HOT)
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
