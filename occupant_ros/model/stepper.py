"""The one object that advances the occupant model by input samples.

The live node calls :meth:`Stepper.step` per message; offline tools call
:meth:`Stepper.run` over a whole manoeuvre. Both go through the same compiled
sample loop (:func:`kernel.run_lanes_serial` / ``_parallel``, which share
``advance_lane``), so the same input stream gives the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, OccupantError
from . import kernel
from . import layout as L
from .params import ModelConfig, pack, unit_vector

# lanes from which spreading over the cores pays for the thread start-up
_PARALLEL_FROM = 32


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


def initial_state(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibrium against the seat for packed parameters p (N_PARAM,).

    Returns the state (N_STATE,) and p with the initial head, T1 and sternum positions filled in.
    """
    rest = p[L.REST_POSTURE].copy()
    q, ok = kernel.static_equilibrium(p, rest, 1e-9, 100)
    if not ok or not np.all(np.isfinite(q)) or abs(q[0] - rest[0]) > 0.5:
        raise EquilibriumError(
            "no static equilibrium against the seat near the initial posture "
            "(muscle springs too weak for gravity, or the seat is off?)"
        )
    p = p.copy()
    e1 = unit_vector(q[0], q[1])
    e2 = unit_vector(q[2], q[1])
    p[L.HEAD0] = p[L.Param.HEAD_A] * e1 + p[L.Param.HEAD_B] * e2
    p[L.T1_0] = p[L.Param.T1_DISTANCE] * e1
    p[L.STERNUM0] = p[L.Param.STERNUM_DISTANCE] * e1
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
        self._aux[:] = 0.0
        # a time trigger is known up front; the input signal may override it
        self._aux[:, L.Aux.ERR_ON] = self._p[:, L.Param.ERR_T_ACT]  # broadcasts a shared row
        self._aux[:, L.Aux.ERR_OFF] = math.nan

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

    # -- stepping ---------------------------------------------------------
    def step(self, sample: np.ndarray) -> StepOutput:
        """Advance to one sample: (6,) shared by all lanes, or (N, 6)."""
        s = np.asarray(sample, dtype=float)
        if s.shape == (L.N_SAMPLE,):
            # the live path: scalar checks and reused buffers keep a call ~10 us
            self._check_one(s)
            self._one_sample[0, 0] = s
            self._run(self._one_sample, self._one_out)
            return StepOutput.from_row(float(s[L.Sample.T]), self._one_out[:, 0].copy())
        s = s.reshape(s.shape[0], 1, L.N_SAMPLE) if s.ndim == 2 else s.reshape(1, 1, -1)
        return StepOutput.from_row(float(s[0, 0, L.Sample.T]), self._advance(s)[:, 0])

    def _check_one(self, s: np.ndarray) -> None:
        for col in range(_REQUIRED.start, _REQUIRED.stop):
            if not math.isfinite(s[col]):
                raise SampleError(f"sample 0: {_FIELD[col]} is not a finite number")
        for col in (L.Sample.YAW_ACC, L.Sample.ERR):
            if math.isinf(s[col]):
                raise SampleError(f"sample 0: {_FIELD[col]} is infinite")
        t = float(s[L.Sample.T])
        if self._aux[0, L.Aux.STARTED]:
            if t <= self._aux[0, L.Aux.PREV_T]:
                raise SampleError(f"sample time {t!r} s is not after the previous sample ({self._aux[0, L.Aux.PREV_T]!r} s)")
            if t - self._aux[0, L.Aux.PREV_T] > self.max_sample_gap:
                raise SampleError(self._gap_message(t - self._aux[0, L.Aux.PREV_T]))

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
        run = kernel.run_lanes_parallel if self.n >= _PARALLEL_FROM else kernel.run_lanes_serial
        run(self._x, self._aux, self._p, s, out)

    def _check(self, s: np.ndarray) -> None:
        core = s[:, :, _REQUIRED]
        if not np.all(np.isfinite(core)):
            lane, row, col = np.argwhere(~np.isfinite(core))[0]
            raise SampleError(f"sample {row}: {_FIELD[_REQUIRED.start + col]} is not a finite number")
        for col in (L.Sample.YAW_ACC, L.Sample.ERR):
            bad = np.isinf(s[:, :, col])
            if bad.any():
                raise SampleError(f"sample {np.argwhere(bad)[0][1]}: {_FIELD[col]} is infinite")
        t = s[:, :, L.Sample.T]
        if s.shape[1] > 1:
            dt = np.diff(t, axis=1)
            if np.any(dt <= 0.0):
                raise SampleError(f"sample {int(np.argwhere(dt <= 0.0)[0][1]) + 1}: time does not increase")
            if np.any(dt > self.max_sample_gap):
                row = int(np.argwhere(dt > self.max_sample_gap)[0][1]) + 1
                raise SampleError(f"sample {row}: {self._gap_message(float(dt.max()))}")
        if self._aux[0, L.Aux.STARTED]:
            if np.any(t[:, 0] <= self._aux[:, L.Aux.PREV_T]):
                raise SampleError(
                    f"sample time {t[0, 0]!r} s is not after the previous sample ({self._aux[0, L.Aux.PREV_T]!r} s)"
                )
            if np.any(t[:, 0] - self._aux[:, L.Aux.PREV_T] > self.max_sample_gap):
                raise SampleError(self._gap_message(float(np.max(t[:, 0] - self._aux[:, L.Aux.PREV_T]))))

    def _gap_message(self, gap: float) -> str:
        return (f"gap of {gap:.6g} s since the previous sample exceeds numerics.max_sample_gap "
                f"({self.max_sample_gap:g} s): split the input or reset")


_FIELD = L.SAMPLE_FIELDS
# the sample columns that must be finite (yaw acceleration and ERR signal may be NaN)
_REQUIRED = L.span(L.Sample.T, L.Sample.YAW_RATE)
