"""The live model: input gate + Stepper + the counters the diagnostics report.

Nothing here reads a clock: the node passes times in.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..model import SampleError, Stepper
from .conversion import REJECT_MODEL, REJECT_REASONS, MessageRejected
from .gate import RESTART_DIVERGED, RESTART_PARAMETERS, RESTART_REASONS, InputGate
from .loss import LossCounter
from .sample_path import (
    CHECKED,
    DIVERGED_COLUMN,
    GATE_SLOTS,
    INPUT_ACCEL,
    INPUT_IMU,
    LOSS_SLOTS,
    N_FLOATS,
    N_INTS,
    WINDOW_COUNTS,
    Live,
    LiveF,
)


class Window:
    """What happened since the last diagnostics report.

    The counters are slots of the live model's int and float arrays while the
    window is current (the compiled sample path counts into them) and a copy
    of them once `LiveModel.take_window` has closed it.
    """

    def __init__(self, ints: np.ndarray, floats: np.ndarray) -> None:
        self._ints, self._floats = ints, floats
        self.rejected: dict[str, int] = dict.fromkeys(REJECT_REASONS, 0)
        self.restarts: dict[str, int] = dict.fromkeys(RESTART_REASONS, 0)
        self.latency_s: list[float] = []
        self.processing_s: list[float] = []
        self.messages: list[str] = []  # one-line events (restart reasons)

    @classmethod
    def counted(cls, accepted: int = 0, lost: int = 0, first_ns: int | None = None, last_ns: int | None = None,
                out_of_validity: int = 0, max_acceleration: float = 0.0, latency_s: list[float] | None = None) -> Window:
        """A closed window with these counts (what diagnostics reports from)."""
        ints, floats = np.zeros(N_INTS, dtype=np.int64), np.zeros(N_FLOATS)
        ints[Live.ACCEPTED], ints[Live.LOST], ints[Live.OUTSIDE] = accepted, lost, out_of_validity
        if first_ns is not None and last_ns is not None:
            ints[Live.HAS_FIRST], ints[Live.FIRST_NS], ints[Live.LAST_NS] = 1, first_ns, last_ns
        floats[LiveF.MAX_ACCELERATION] = max_acceleration
        w = cls(ints, floats)
        w.latency_s = list(latency_s or [])
        return w

    def close(self) -> None:
        """Keep the counters as they stand, apart from the arrays they were counted in."""
        self._ints, self._floats = self._ints.copy(), self._floats.copy()

    def _count(self, slot: Live) -> int:
        return int(self._ints[slot])

    @property
    def accepted(self) -> int:
        return self._count(Live.ACCEPTED)

    @property
    def lost(self) -> int:
        """Never reached the node (LossCounter)."""
        return self._count(Live.LOST)

    @property
    def first_ns(self) -> int | None:
        return self._count(Live.FIRST_NS) if self._ints[Live.HAS_FIRST] else None

    @property
    def last_ns(self) -> int | None:
        return self._count(Live.LAST_NS) if self._ints[Live.HAS_FIRST] else None

    @property
    def out_of_validity(self) -> int:
        return self._count(Live.OUTSIDE)

    @property
    def max_acceleration(self) -> float:
        return float(self._floats[LiveF.MAX_ACCELERATION])


class Processed(NamedTuple):
    """One integrated message. rows: per lane, the model outputs as Python floats in layout.Out columns."""

    rows: list[list[float]]
    stamp_ns: int
    t: float
    restart: str | None
    out_of_validity: bool




def diverged(rows: list[list[float]]) -> bool:
    """A lane flagged diverged or with a non-finite displacement, belt force or coordinate.

    One sum per lane: it is NaN or infinite when a term is, and otherwise only
    when the terms exceed 1e308, a state no less diverged.
    """
    isfinite = math.isfinite
    for r in rows:
        if r[DIVERGED_COLUMN] != 0.0 or not isfinite(sum(r[:CHECKED])):
            return True
    return False


class LiveModel:
    """Input gate + Stepper + counters: one accepted message in, one row of outputs per lane out.

    input_kind "imu": samples carry the yaw rate, yaw_acc = NaN (stepper derives it).
    input_kind "accel": samples carry the yaw acceleration; the yaw rate is its
    trapezoidal integral from 0 at each (re)start (AccelStamped has no rate).

    The state the compiled sample path shares (sample_path.sample_common) is in
    `ints` and `floats`: the gate's and the loss counter's slots are views of
    `ints`, the window counters and the accel input's yaw state are slots.
    """

    def __init__(self, stepper: Stepper, input_kind: str, max_gap_s: float, max_jump_back_s: float,
                 validity_acceleration: float) -> None:
        self.ints = np.zeros(N_INTS, dtype=np.int64)
        self.floats = np.zeros(N_FLOATS, dtype=np.float64)
        self.input_kind = input_kind
        self.ints[Live.KIND] = INPUT_ACCEL if input_kind == "accel" else INPUT_IMU
        self.gate = InputGate(max_gap_s, max_jump_back_s, state=self.ints[GATE_SLOTS])
        self.loss = LossCounter(self.gate.max_gap_ns, state=self.ints[LOSS_SLOTS])
        self.validity_acceleration = validity_acceleration
        self.floats[LiveF.ERR] = math.nan  # latched err_command (0/1); NaN until one arrives
        self.window = Window(self.ints, self.floats)
        self.total_rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.total_restarts = dict.fromkeys(RESTART_REASONS, 0)
        self.diverged_since_report = False
        self._set_stepper(stepper)

    def _set_stepper(self, stepper: Stepper) -> None:
        self.stepper = stepper
        self.floats[LiveF.MAX_SAMPLE_GAP] = stepper.max_sample_gap
        self.rows = stepper.output_rows  # what step_rows returns: the last step's output rows (N, N_OUT)

    @property
    def err_signal(self) -> float:
        return float(self.floats[LiveF.ERR])

    @property
    def validity_acceleration(self) -> float:
        return float(self.floats[LiveF.VALIDITY])

    @validity_acceleration.setter
    def validity_acceleration(self, v: float) -> None:
        self.floats[LiveF.VALIDITY] = v

    @property
    def last(self) -> list[list[float]] | None:
        """The last published rows (Processed.rows), None since a restart."""
        return self.rows.tolist() if self.ints[Live.HAS_ROWS] else None

    # -- state changes ---------------------------------------------------
    def restart(self, reason: str) -> None:
        """Back to the initial posture; the next sample starts a new time axis."""
        self.stepper.reset()
        self.gate.restart()
        self.floats[LiveF.YAW_RATE] = 0.0
        self.ints[Live.HAS_ROWS] = 0
        self.total_restarts[reason] += 1
        self.window.restarts[reason] += 1

    def replace_stepper(self, stepper: Stepper, what: str) -> None:
        self._set_stepper(stepper)
        self.restart(RESTART_PARAMETERS)
        self.window.messages.append(f"parameter change ({what}): state reset")

    def set_err(self, on: bool) -> None:
        self.floats[LiveF.ERR] = 1.0 if on else 0.0

    def received(self, seq: int | None, t_ns: int | None, publishers: int) -> int:
        """Count the samples lost before this one (see LossCounter); returns how many."""
        missing = self.loss.observe(seq, t_ns, publishers)
        self.ints[Live.LOST] += missing
        return missing

    @property
    def total_lost(self) -> int:
        return self.loss.lost

    def reject(self, reason: str) -> None:
        self.total_rejected[reason] += 1
        self.window.rejected[reason] += 1

    def reset_diverged(self, t_ns: int) -> None:
        """The sample at t_ns left the state diverged: reset, nothing published."""
        self.diverged_since_report = True
        self.restart(RESTART_DIVERGED)
        self.window.messages.append(f"state diverged at stamp {t_ns} ns: reset, outputs not published")

    # -- per message -----------------------------------------------------
    def process(self, t_ns: int, ax: float, ay: float, third: float) -> Processed | None:
        """Integrate one converted message; third = yaw rate (imu) or yaw acceleration (accel).

        Returns None when the state diverged (the model is reset, nothing to
        publish). Raises MessageRejected (counted) when the message is dropped.
        """
        try:
            adm = self.gate.decide(t_ns)
        except MessageRejected as exc:
            self.reject(exc.reason)
            raise
        if adm.restart is not None:
            self.restart(adm.restart)
            self.window.messages.append(f"{adm.restart}: state reset at stamp {t_ns} ns")
        f = self.floats
        if self.input_kind == "accel":
            first = self.gate.last_ns is None or adm.restart is not None
            yaw_rate = 0.0 if first else float(f[LiveF.YAW_RATE] + 0.5 * (f[LiveF.YAW_ACC_PREV] + third)
                                                * (adm.t - f[LiveF.T_PREV]))
            s = (adm.t, ax, ay, yaw_rate, third, self.err_signal)
        else:
            s = (adm.t, ax, ay, third, math.nan, self.err_signal)
        try:
            # Python floats in, the stepper's reused output buffer out: no array per message
            rows = self.stepper.step_rows(*s).tolist()
        except SampleError as exc:
            self.reject(REJECT_MODEL)
            raise MessageRejected(REJECT_MODEL, str(exc)) from None
        self.gate.commit(adm)
        if self.input_kind == "accel":
            f[LiveF.YAW_RATE], f[LiveF.YAW_ACC_PREV], f[LiveF.T_PREV] = s[3], third, adm.t
        if diverged(rows):
            self.reset_diverged(t_ns)
            return None
        n = self.ints
        n[Live.ACCEPTED] += 1
        if not n[Live.HAS_FIRST]:
            n[Live.FIRST_NS], n[Live.HAS_FIRST] = t_ns, 1
        n[Live.LAST_NS] = t_ns
        # not math.hypot: the compiled path computes the same expression (hypot's last bit differs)
        a = math.sqrt(ax * ax + ay * ay)
        outside = a > f[LiveF.VALIDITY]
        if outside:
            n[Live.OUTSIDE] += 1
        if a > f[LiveF.MAX_ACCELERATION]:
            f[LiveF.MAX_ACCELERATION] = a
        n[Live.HAS_ROWS] = 1
        return Processed(rows, t_ns, adm.t, adm.restart, bool(outside))

    def take_window(self) -> Window:
        w = self.window
        w.close()
        self.ints[list(WINDOW_COUNTS)] = 0
        self.floats[LiveF.MAX_ACCELERATION] = 0.0
        self.window = Window(self.ints, self.floats)
        return w
