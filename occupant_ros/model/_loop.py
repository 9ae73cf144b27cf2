"""The sample loop: one input sample advances a lane by sub-steps and writes its output row; lanes serial or parallel."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._dynamics import belt_length, belt_tension_at, hip_frame, point, trig
from ._integration import acc_lock_fraction, scheme_step, state_diverged, update_retractor_at
from ._jit import HOT, JIT, STEP
from .layout import METHOD_VERLET, Aux, Out, Param, Sample, State


@njit(**HOT)
def write_output(x, tr, p, aux, out):
    """One output row: head, T1 and sternum displacement from the initial posture, belt, q, flags; tr = trig(q)."""
    c1, s1, cp, sp, c2, s2 = tr
    head = point(p[Param.HEAD_A], p[Param.HEAD_B], c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    t1_pos = point(p[Param.T1_DISTANCE], 0.0, c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
    sternum = point(p[Param.STERNUM_DISTANCE], 0.0, c1, s1, cp, sp, c2, s2, 0.0, 0.0, 0.0)[0]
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


@njit(**HOT)
def _yaw_acc(p, aux, dt_s, yaw_rate_new, yaw_acc_new):
    """The sample's yaw acceleration [rad/s^2]: as given, or (NaN) the first-order filtered derivative of
    the yaw rate (time constant YAW_TAU) over the dt_s [s] since the previous sample."""
    if not math.isnan(yaw_acc_new):
        return yaw_acc_new
    yaw_acc_old = aux[Aux.PREV_YAW_ACC]
    raw = (yaw_rate_new - aux[Aux.PREV_YAW_RATE]) / dt_s
    return yaw_acc_old + dt_s / (p[Param.YAW_TAU] + dt_s) * (raw - yaw_acc_old)


@njit(**HOT)
def _frame_at(frame0, frame1, frac):
    """The hip frame (ax, ay, w, wd) the fraction frac of the way from frame0 to frame1."""
    return (frame0[0] + frac * (frame1[0] - frame0[0]), frame0[1] + frac * (frame1[1] - frame0[1]),
            frame0[2] + frac * (frame1[2] - frame0[2]), frame0[3] + frac * (frame1[3] - frame0[3]))


@njit(**HOT)
def _sub_steps(p, dt_s):
    """(number of sub-steps, their size [s]) over dt_s [s]: none longer than DT, nor (Verlet) STABLE_STEP."""
    h_max = p[Param.DT]
    if 0.0 < p[Param.STABLE_STEP] < h_max and p[Param.METHOD] == METHOD_VERLET:
        h_max = p[Param.STABLE_STEP]
    n_sub = int(math.ceil(dt_s / h_max - 1e-9))
    if n_sub < 1:
        n_sub = 1
    return n_sub, dt_s / n_sub


@njit(**HOT)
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


@njit(**HOT)
def _finish_sample(x, tr, p, aux, out, sample, yaw_acc_new, length):
    """After the integration to the sample's time: the ERR trigger, the sample kept as the previous one,
    the belt force and the output row (tr = trig(q), length: the belt path [m])."""
    t_new = sample[Sample.T]
    _err_trigger(p, aux, sample[Sample.ERR], t_new)
    aux[Aux.PREV_T] = t_new
    aux[Aux.PREV_AX] = sample[Sample.AX]
    aux[Aux.PREV_AY] = sample[Sample.AY]
    aux[Aux.PREV_YAW_RATE] = sample[Sample.YAW_RATE]
    aux[Aux.PREV_YAW_ACC] = yaw_acc_new
    tension, fe = belt_tension_at(p, aux, length, t_new)
    aux[Aux.BELT_FORCE] = tension
    aux[Aux.ERR_FORCE] = fe
    write_output(x, tr, p, aux, out)


@njit(**STEP)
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
        tr = trig(x[State.THETA1], x[State.PHI], x[State.THETA2])
        length = belt_length(p, tr)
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
                        tr = trig(x[State.THETA1], x[State.PHI], x[State.THETA2])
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


@njit(**STEP)
def _advance_rows(x, aux, p, samples, out):
    """One lane through samples (T, N_SAMPLE) into out (T, N_OUT). Compiled once for both loops below,
    without reference counting (as advance_lane), so the rows' views per sample cost no atomic operation."""
    for k in range(samples.shape[0]):
        advance_lane(x, aux, p, samples[k], out[k])


@njit(**JIT)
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
