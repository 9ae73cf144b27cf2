"""The one object that advances the occupant model by input samples.

The live node calls :meth:`Stepper.step` per message; offline tools call
:meth:`Stepper.run` over a whole manoeuvre. Both go through the same compiled
sample loop (:func:`_loop.run_lanes_serial` / ``_parallel``, which share
``advance_lane``), so the same input stream gives the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..errors import InputError, OccupantError, quote
from . import _loop, _statics, _summaries, validity
from . import layout as L
from ._forecast import VARIANTS, ForecastResult, Profile, run_forecast
from .params import ModelConfig, pack, unit_vector

# lanes from which spreading over the cores pays for the thread start-up
_PARALLEL_FROM = 32
# the compiled functions that building a Stepper and stepping one of fewer than _PARALLEL_FROM lanes
# call from Python (the rest are compiled into these): what a warm-up compiles and a cold-cache check reads
COMPILED_CALLS = (_statics.static_residual, _statics.static_equilibrium, _statics.stable_step,
                  _loop.run_lanes_serial)


class EquilibriumError(OccupantError):
    """The configuration has no static equilibrium against the seat."""


class SampleError(InputError):
    """An input sample was rejected; the stepper's state is unchanged."""


@dataclass(frozen=True)
class _Outputs:
    """Model output arrays, views into the kernel's output rows (layout.Out)."""

    head: np.ndarray
    t1: np.ndarray
    chest: np.ndarray
    belt_force: np.ndarray
    err_force: np.ndarray
    q: np.ndarray
    locked: np.ndarray
    diverged: np.ndarray

    @staticmethod
    def _fields(out: np.ndarray) -> dict[str, np.ndarray]:
        return dict(
            head=out[..., L.HEAD_OUT],
            t1=out[..., L.T1_OUT],
            chest=out[..., L.CHEST_OUT],
            belt_force=out[..., L.Out.BELT_FORCE],
            err_force=out[..., L.Out.ERR_FORCE],
            q=out[..., L.Q_OUT],
            locked=out[..., L.Out.LOCKED] != 0.0,
            diverged=out[..., L.Out.DIVERGED] != 0.0,
        )


@dataclass(frozen=True)
class StepOutput(_Outputs):
    """Model outputs at one sample time t [s], one row per lane.

    head, t1, chest: (N, 3) displacement of the head CoG, T1 and the sternum point
    (where belt and arms act) from the pre-manoeuvre posture [m], vehicle frame.
    belt_force: (N,) shoulder-belt tension [N]; err_force: (N,) ERR part of it [N].
    q: (N, 3) generalized coordinates (theta1, phi, theta2) [rad].
    locked, diverged: (N,) bool.
    """

    t: float = 0.0

    @classmethod
    def from_row(cls, t: float, out: np.ndarray) -> StepOutput:
        """From output rows (N, N_OUT) of one sample."""
        return cls(t=t, **cls._fields(out))


@dataclass(frozen=True)
class SimulationResult(_Outputs):
    """Outputs over a run: t (T,) [s]; other arrays (N, T, ...) as in StepOutput."""

    t: np.ndarray = field(default_factory=lambda: np.empty(0))

    @classmethod
    def from_rows(cls, t: np.ndarray, out: np.ndarray) -> SimulationResult:
        """From output rows (N, T, N_OUT)."""
        return cls(t=t, **cls._fields(out))


def hold_rest_posture(p: np.ndarray) -> np.ndarray:
    """Rest posture (3,) [rad] at which the muscle springs alone hold the initial posture q0.

    The springs' torque is linear, -K (q - rest); gravity's generalized force at q0 is G(q0).
    The muscles hold q0 (seat, belt and arms off, vehicle at rest) when K (q0 - rest) = G(q0).
    Both K and G are read from the kernel's own static residual, so this is the equations of
    motion's rule, not a second copy of it.
    """
    P = L.Param
    q0 = p[L.INIT_POSTURE].copy()
    free = p.copy()
    free[[P.SEAT_ON, P.BELT_ON, P.ARMS_ON]] = 0.0
    free[L.REST_POSTURE] = q0
    springs = free.copy()
    springs[P.GRAVITY] = 0.0
    springs[P.TORSO_TORQUE_LIMIT] = math.inf  # the linear part; the limit is checked below
    free[L.STIFFNESS] = 0.0
    g = np.empty(3)
    _statics.static_residual(q0, free, g)
    base, col = np.empty(3), np.empty(3)
    _statics.static_residual(q0, springs, base)
    k = np.empty((3, 3))
    for j in range(3):  # the springs are linear: a unit step gives each column exactly
        q = q0.copy()
        q[j] += 1.0
        _statics.static_residual(q, springs, col)
        k[:, j] = base - col
    active = [0, 1, 2] if p[P.NDOF] == 3.0 else [0, 1]
    offset = np.zeros(3)
    offset[active] = np.linalg.solve(k[np.ix_(active, active)], g[active])
    if abs(p[P.K_THETA1] * offset[0]) > p[P.TORSO_TORQUE_LIMIT]:
        raise EquilibriumError(
            f"the torso's muscles cannot hold the initial posture: gravity needs {abs(g[0]):.0f} N*m, "
            f"more than muscles.torso_torque_limit ({p[P.TORSO_TORQUE_LIMIT]:g} N*m)")
    return q0 - offset


def initial_state(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibrium against the seat for packed parameters p (N_PARAM,).

    Returns the state (N_STATE,) and p with the muscles' rest posture (when they hold the
    initial posture), the initial head, T1 and sternum positions and the stable step at that
    posture filled in.
    """
    p = p.copy()
    posture = p[L.INIT_POSTURE].copy()
    if p[L.Param.REST_HOLD] != 0.0:
        try:
            p[L.REST_POSTURE] = hold_rest_posture(p)
        except np.linalg.LinAlgError:
            raise EquilibriumError("the muscle springs cannot hold the initial posture (zero stiffness)") from None
    q, ok = _statics.static_equilibrium(p, posture, 1e-9, 100)
    if not ok or not np.all(np.isfinite(q)) or abs(q[0] - posture[0]) > 0.5:
        raise EquilibriumError(
            "no static equilibrium against the seat near the initial posture "
            "(muscle springs too weak for gravity, or the seat is off?)"
        )
    e1 = unit_vector(q[0], q[1])
    e2 = unit_vector(q[2], q[1])
    p[L.HEAD0] = p[L.Param.HEAD_A] * e1 + p[L.Param.HEAD_B] * e2
    p[L.T1_0] = p[L.Param.T1_DISTANCE] * e1
    p[L.STERNUM0] = p[L.Param.STERNUM_DISTANCE] * e1
    p[L.Param.STABLE_STEP] = _statics.stable_step(p, q)
    x = np.zeros(L.N_STATE)
    x[L.Q_STATE] = q
    return x, p


class Stepper:
    """Advance N occupant lanes through vehicle input samples.

    ``configs``: one ModelConfig per lane, or a single one; ``lanes`` repeats a
    single config N times (e.g. N manoeuvres for one occupant). Lanes sharing
    a config share its packed parameters.
    """

    def __init__(self, configs: ModelConfig | Sequence[ModelConfig], lanes: int | None = None) -> None:
        if isinstance(configs, ModelConfig):
            configs = [configs]
        configs = list(configs)
        if not configs:
            raise OccupantError("a Stepper needs at least one configuration")
        if lanes is not None and len(configs) != 1:
            raise OccupantError("lanes= repeats a single configuration; pass one config")
        self.configs: tuple[ModelConfig, ...] = tuple(configs)
        self.n = lanes if lanes is not None else len(configs)
        packed = [initial_state(pack(c)) for c in configs]
        self._x0 = np.array([x for x, _ in packed])
        self._p = np.ascontiguousarray(np.array([p for _, p in packed]))
        if len(configs) == 1 and self.n > 1:
            self._x0 = np.repeat(self._x0, self.n, axis=0)
        self._x = np.empty((self.n, L.N_STATE))
        self._aux = np.empty((self.n, L.N_AUX))
        self.max_sample_gap = min(c.max_sample_gap for c in configs)
        self._one_sample = np.empty((1, 1, L.N_SAMPLE))
        self._one_out = np.empty((self.n, 1, L.N_OUT))
        # step_rows' views of these, and its sample loop, chosen once
        self._sample_row, self._one_rows = self._one_sample[0, 0], self._one_out[:, 0]
        self._loop = (self._x, self._aux, self._p, self._one_sample, self._one_out)  # step_shared's handle
        self._run_one = _loop.run_lanes_parallel if self.n >= _PARALLEL_FROM else _loop.run_lanes_serial
        # load (or compile) the sample loop now, not on the first live sample:
        # numba's first call per process costs ~0.1 s, a burst of late messages
        self.reset()
        warm = np.zeros((1, 2, L.N_SAMPLE))
        warm[0, 1, L.Sample.T] = 1e-3
        warm[:, :, [L.Sample.YAW_ACC, L.Sample.ERR]] = math.nan
        self._run(warm, np.empty((self.n, 2, L.N_OUT)))
        self.reset()

    # -- state ------------------------------------------------------------
    def reset(self) -> None:
        """Back to the static-equilibrium posture; the next sample sets the time origin."""
        self._x[:] = self._x0
        self._aux[:] = _initial_aux(self._p)  # broadcasts a shared row

    @property
    def time(self) -> float | None:
        """Time of the last accepted sample [s], None before the first."""
        return float(self._aux[0, L.Aux.PREV_T]) if self._aux[0, L.Aux.STARTED] else None

    @property
    def state(self) -> np.ndarray:
        """Copy of the continuous state (N, 6): q [rad], qdot [rad/s]."""
        return self._x.copy()

    @property
    def initial_q(self) -> np.ndarray:
        """Static-equilibrium coordinates (N, 3) [rad]."""
        return self._x0[:, L.Q_STATE].copy()

    @property
    def output_rows(self) -> np.ndarray:
        """The buffer `step_rows` returns (N, N_OUT): the last step's output rows, overwritten by the next."""
        return self._one_rows

    @property
    def loop(self) -> tuple[np.ndarray, ...]:
        """The stepper's handle for `step_shared`, for a compiled caller that steps one shared sample in
        its own compiled code (the live node: one compiled call per message). Only this module's
        compiled functions read it; it holds for the stepper's life (reset changes values, not arrays)."""
        return self._loop

    @property
    def last_shared_sample(self) -> np.ndarray:
        """A copy of the last sample `step_rows` or `step_shared` took (layout.Sample order)."""
        return np.array(self._sample_row)

    # -- stepping ---------------------------------------------------------
    def step(self, sample: np.ndarray) -> StepOutput:
        """Advance to one sample: (6,) shared by all lanes, or (N, 6)."""
        s = np.asarray(sample, dtype=float)
        if s.shape == (L.N_SAMPLE,):
            rows = self.step_rows(*s.tolist())
            return StepOutput.from_row(float(s[L.Sample.T]), rows.copy())
        s = s.reshape(s.shape[0], 1, L.N_SAMPLE) if s.ndim == 2 else s.reshape(1, 1, -1)
        return StepOutput.from_row(float(s[0, 0, L.Sample.T]), self._advance(s)[:, 0])

    def step_rows(self, t: float, ax: float, ay: float, yaw_rate: float, yaw_acc: float, err: float) -> np.ndarray:
        """The live path of `step`: one sample shared by all lanes, as Python floats (layout.Sample order).

        Returns the output rows (N, N_OUT) (layout.Out columns), a buffer of the
        stepper's that the next call overwrites: no array is made per call.
        Raises SampleError (state unchanged) as `step` does.
        """
        refusal = take_shared(self._loop, t, ax, ay, yaw_rate, yaw_acc, err, self.max_sample_gap)
        if refusal:
            raise SampleError(self._refusal_message(refusal, (t, ax, ay, yaw_rate, yaw_acc, err)))
        self._run_one(*self._loop)
        return self._one_rows

    def _refusal_message(self, refusal: int, s: tuple[float, ...]) -> str:
        prev = float(self._aux[0, _PREV_T])
        if refusal == REFUSE_NOT_AFTER:
            return f"sample time {quote(s[0])} s is not after the previous sample ({quote(prev)} s)"
        if refusal == REFUSE_GAP:
            return self._gap_message(s[0] - prev)
        return f"sample 0: {validity.refusal_message(refusal, s, prev, self.max_sample_gap)}"

    def run(self, samples: np.ndarray) -> SimulationResult:
        """Advance through samples (T, 6) shared by all lanes, or (N, T, 6)."""
        s = np.asarray(samples, dtype=float)
        if s.ndim == 2:
            s = s[None]
        return SimulationResult.from_rows(s[0, :, L.Sample.T].copy(), self._advance(s))

    def _advance(self, s: np.ndarray) -> np.ndarray:
        """Check samples (1 or N, T, 6), run them; output rows (N, T, N_OUT)."""
        if s.ndim != 3 or s.shape[2] != L.N_SAMPLE or s.shape[0] not in (1, self.n):
            raise SampleError(f"samples must have shape (T, 6) or ({self.n}, T, 6), got {s.shape}")
        self._check(s)
        out = np.empty((self.n, s.shape[1], L.N_OUT))
        self._run(np.ascontiguousarray(s), out)
        return out

    def _run(self, s: np.ndarray, out: np.ndarray) -> None:
        run = _loop.run_lanes_parallel if self.n >= _PARALLEL_FROM else _loop.run_lanes_serial
        run(self._x, self._aux, self._p, s, out)

    def _check(self, s: np.ndarray) -> None:
        """validity's rule for every lane's samples (1 or N, T, 6), continuing after the last sample taken."""
        started = bool(self._aux[0, L.Aux.STARTED])
        for k in range(s.shape[0]):
            prev = float(self._aux[k, L.Aux.PREV_T])
            row, code = validity.first_refusal(s[k], 0, s.shape[1], started, prev, self.max_sample_gap)
            if code == 0:
                continue
            before = float(s[k, row - 1, L.Sample.T]) if row > 0 else prev
            if row == 0 and code in (REFUSE_NOT_AFTER, REFUSE_GAP):
                raise SampleError(self._refusal_message(code, tuple(s[k, 0].tolist())))
            if code == REFUSE_GAP:
                raise SampleError(f"sample {row}: {self._gap_message(float(s[k, row, L.Sample.T]) - before)}")
            raise SampleError(f"sample {row}: {validity.refusal_message(code, s[k, row], before, self.max_sample_gap)}")

    def _gap_message(self, gap: float) -> str:
        return f"{validity.gap_message(gap, self.max_sample_gap)}: split the input or reset"

    def copy_state(self, x: np.ndarray, aux: np.ndarray) -> None:
        """Copy the lanes' state into x (N, N_STATE) and aux (N, N_AUX), no allocation: what `forecast(state=)` takes."""
        np.copyto(x, self._x)
        np.copyto(aux, self._aux)

    def forecast(self, profiles: Sequence[Profile], horizon_s: float, ttc_s: float | None = None,
                 step_s: float | None = None, variants: Sequence[str] = VARIANTS,
                 state: tuple[np.ndarray, np.ndarray] | None = None) -> ForecastResult:
        """Forecast every lane under each vehicle-motion profile for horizon_s [s] from the last sample.

        Runs on copies of the state, through the same compiled sample step as `step`; the
        stepper's state is neither used afterwards nor changed. ttc_s: evaluation (collision)
        time [s after the last sample], in (0, horizon_s]; None: the horizon's end. step_s:
        forecast sample spacing [s] (default: the lanes' smallest numerics.dt). variants: of
        VARIANTS, "no_err" (ERR input left as it is) and "err" (ERR fired at the first forecast
        sample). Raises ForecastError (an InputError) for a bad request. The compiled part
        releases the GIL; a caller that steps on another thread holds its lock while this copies the state,
        or copies it under the lock with `copy_state` and passes the copy as `state` (x, aux): the
        forecast then starts from that copy, which it does not change, and needs no lock.
        """
        step = float(np.min(self._p[:, L.Param.DT])) if step_s is None else step_s
        x, aux = (self._x.copy(), self._aux.copy()) if state is None else state
        return run_forecast(x, aux, self._p, profiles, horizon_s, ttc_s, step,
                            self.max_sample_gap, variants)

    def summarize(self, samples: np.ndarray, bounds: np.ndarray, lane: np.ndarray,
                  crash_time: np.ndarray | None = None, parallel: bool = True) -> np.ndarray:
        """Summaries of independent runs, each from a lane's initial posture.

        samples (S, 6); run i is samples[bounds[i, 0]:bounds[i, 1]] (bounds
        (R, 2); runs may share rows) and starts from lane[i]'s static
        equilibrium with its configuration, as after reset(). crash_time (R,)
        [s], NaN for none. Returns (R, N_SUMMARY) rows, fields
        layout.SUMMARY_FIELDS. Each summary is the reduction of what run()
        gives for the same samples (same compiled sample step); the stepper's
        own state is neither used nor changed. parallel: runs spread over the
        cores (numba threads).
        """
        s = np.ascontiguousarray(samples, dtype=float)
        b = np.ascontiguousarray(bounds, dtype=np.int64).reshape(-1, 2)
        ln = np.ascontiguousarray(lane, dtype=np.int64)
        runs = len(ln)
        crash = np.full(runs, math.nan) if crash_time is None else np.ascontiguousarray(crash_time, dtype=float)
        if s.ndim != 2 or s.shape[1] != L.N_SAMPLE:
            raise SampleError(f"samples must have shape (S, 6), got {s.shape}")
        if b.shape != (runs, 2) or crash.shape != (runs,):
            raise SampleError("bounds (R, 2), lane (R,) and crash_time (R,) must agree")
        if runs and (b.min() < 0 or b.max() > len(s) or np.any(b[:, 1] <= b[:, 0])):
            raise SampleError("every run needs bounds 0 <= start < stop <= len(samples)")
        if runs and (ln.min() < 0 or ln.max() >= self.n):
            raise SampleError(f"lane index out of range 0..{self.n - 1}")
        self._check_runs(s, b)
        x0 = np.ascontiguousarray(self._x0)
        p = np.ascontiguousarray(np.broadcast_to(self._p, (self.n, L.N_PARAM)))
        aux0 = np.ascontiguousarray(_initial_aux(p))
        out = np.empty((runs, L.N_SUMMARY))
        run = _summaries.run_summaries_parallel if parallel else _summaries.run_summaries_serial
        run(x0, aux0, p, ln, s, b, crash, out)
        return out

    def _check_runs(self, s: np.ndarray, b: np.ndarray) -> None:
        """validity's rule for every run, each starting afresh."""
        run, row, code = validity.first_refused_run(s, b, self.max_sample_gap)
        if code == 0:
            return
        start = int(b[run, 0])
        before = float(s[row - 1, L.Sample.T]) if row > start else math.nan
        message = (self._gap_message(float(s[row, L.Sample.T]) - before) if code == REFUSE_GAP
                   else validity.refusal_message(code, s[row], before, self.max_sample_gap))
        raise SampleError(f"run {run}, sample {row - start}: {message}")


# sample_refusal's reasons (0: the sample is taken): validity's
REFUSE_NOT_FINITE, REFUSE_INFINITE, REFUSE_ERR, REFUSE_NOT_AFTER, REFUSE_GAP = (
    validity.NOT_FINITE, validity.INFINITE, validity.ERR_NOT_BINARY, validity.NOT_AFTER, validity.GAP)


@njit(cache=True, error_model="numpy")
def sample_refusal(aux0, t, ax, ay, yaw_rate, yaw_acc, err, max_sample_gap):  # type: ignore[no-untyped-def]
    """validity.refusal of one sample shared by all lanes, after lane 0's last sample (aux0: its
    bookkeeping row): 0 (taken) or a REFUSE_* reason."""
    return validity.refusal(t, ax, ay, yaw_rate, yaw_acc, err, aux0[_STARTED] != 0.0, aux0[_PREV_T],
                            max_sample_gap)


@njit(cache=True, error_model="numpy")
def take_shared(loop, t, ax, ay, yaw_rate, yaw_acc, err, max_sample_gap):  # type: ignore[no-untyped-def]
    """sample_refusal of one shared sample on Stepper.loop; if taken (0), the sample is in the loop's
    sample buffer, for the sample loop to run on."""
    aux, sample = loop[1], loop[3]
    refusal = sample_refusal(aux[0], t, ax, ay, yaw_rate, yaw_acc, err, max_sample_gap)
    if refusal == 0:
        s = sample[0, 0]
        s[0], s[1], s[2], s[3], s[4], s[5] = t, ax, ay, yaw_rate, yaw_acc, err  # layout.Sample order
    return refusal


@njit(cache=True, error_model="numpy")
def step_shared(loop, t, ax, ay, yaw_rate, yaw_acc, err, max_sample_gap):  # type: ignore[no-untyped-def]
    """Stepper.step_rows in compiled code, on Stepper.loop (lanes in series): 0 (stepped; shared_rows(loop)
    holds the output rows) or sample_refusal's reason (nothing changed). The same numbers as step_rows:
    the serial and the parallel sample loop run the same advance_lane per lane."""
    refusal = take_shared(loop, t, ax, ay, yaw_rate, yaw_acc, err, max_sample_gap)
    if refusal == 0:
        x, aux, p, sample, out = loop
        _loop.run_lanes_serial(x, aux, p, sample, out)
    return refusal


@njit(cache=True, error_model="numpy")
def shared_rows(loop):  # type: ignore[no-untyped-def]
    """The output rows (N, N_OUT) of the last step on Stepper.loop (Stepper.output_rows, in compiled code)."""
    return loop[4][:, 0]


def _initial_aux(p: np.ndarray) -> np.ndarray:
    """Bookkeeping state after reset for packed parameters p (N, N_PARAM)."""
    aux = np.zeros((p.shape[0], L.N_AUX))
    # a time trigger is known up front; the input signal may override it
    aux[:, L.Aux.ERR_ON] = p[:, L.Param.ERR_T_ACT]
    aux[:, L.Aux.ERR_OFF] = math.nan
    return aux


# sample_refusal's positions: plain ints, and the sample columns in the order of step_rows' arguments
_STARTED, _PREV_T = int(L.Aux.STARTED), int(L.Aux.PREV_T)
assert [int(c) for c in (L.Sample.T, L.Sample.AX, L.Sample.AY, L.Sample.YAW_RATE, L.Sample.YAW_ACC,
                          L.Sample.ERR)] == list(range(L.N_SAMPLE))
