"""The live model: input gate + Stepper + the counters the diagnostics report.

Nothing here reads a clock: the node passes times in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from ..model import Out, SampleError, Stepper
from .conversion import REJECT_MODEL, REJECT_REASONS, MessageRejected
from .gate import RESTART_DIVERGED, RESTART_PARAMETERS, RESTART_REASONS, InputGate
from .loss import LossCounter


@dataclass
class Window:
    """What happened since the last diagnostics report."""

    accepted: int = 0
    lost: int = 0  # never reached the node (LossCounter)
    first_ns: int | None = None
    last_ns: int | None = None
    rejected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REJECT_REASONS, 0))
    restarts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(RESTART_REASONS, 0))
    out_of_validity: int = 0
    max_acceleration: float = 0.0
    latency_s: list[float] = field(default_factory=list)
    processing_s: list[float] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)  # one-line events (restart reasons)


class Processed(NamedTuple):
    """One integrated message. rows: per lane, the model outputs as Python floats in layout.Out columns."""

    rows: list[list[float]]
    stamp_ns: int
    t: float
    restart: str | None
    out_of_validity: bool


# the output columns that must be finite for a sample to be published: head, T1, chest, belt force, q
_CHECKED = int(Out.THETA2) + 1  # Out.HEAD_X .. Out.THETA2
_DIVERGED = int(Out.DIVERGED)  # plain ints index a list faster than enum members


def diverged(rows: list[list[float]]) -> bool:
    """A lane flagged diverged or with a non-finite displacement, belt force or coordinate.

    One sum per lane: it is NaN or infinite when a term is, and otherwise only
    when the terms exceed 1e308, a state no less diverged.
    """
    isfinite = math.isfinite
    for r in rows:
        if r[_DIVERGED] != 0.0 or not isfinite(sum(r[:_CHECKED])):
            return True
    return False


class LiveModel:
    """Input gate + Stepper + counters: one accepted message in, one row of outputs per lane out.

    input_kind "imu": samples carry the yaw rate, yaw_acc = NaN (stepper derives it).
    input_kind "accel": samples carry the yaw acceleration; the yaw rate is its
    trapezoidal integral from 0 at each (re)start (AccelStamped has no rate).
    """

    def __init__(self, stepper: Stepper, input_kind: str, max_gap_s: float, max_jump_back_s: float,
                 validity_acceleration: float) -> None:
        self.stepper = stepper
        self.input_kind = input_kind
        self.gate = InputGate(max_gap_s, max_jump_back_s)
        self.validity_acceleration = validity_acceleration
        self.err_signal = math.nan  # latched err_command (0/1); NaN until one arrives
        self.window = Window()
        self.total_rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.total_restarts = dict.fromkeys(RESTART_REASONS, 0)
        self.loss = LossCounter(int(round(max_gap_s * 1e9)))
        self.last: list[list[float]] | None = None  # the last published rows (Processed.rows)
        self.diverged_since_report = False
        self._yaw_rate = 0.0
        self._yaw_acc_prev = 0.0
        self._t_prev = 0.0
        self._sample: tuple[float, ...] = ()  # the last sample given to the stepper (layout.Sample order)

    # -- state changes ---------------------------------------------------
    def restart(self, reason: str) -> None:
        """Back to the initial posture; the next sample starts a new time axis."""
        self.stepper.reset()
        self.gate.restart()
        self._yaw_rate = 0.0
        self.last = None
        self.total_restarts[reason] += 1
        self.window.restarts[reason] += 1

    def replace_stepper(self, stepper: Stepper, what: str) -> None:
        self.stepper = stepper
        self.restart(RESTART_PARAMETERS)
        self.window.messages.append(f"parameter change ({what}): state reset")

    def set_err(self, on: bool) -> None:
        self.err_signal = 1.0 if on else 0.0

    def received(self, seq: int | None, t_ns: int | None, publishers: int) -> int:
        """Count the samples lost before this one (see LossCounter); returns how many."""
        missing = self.loss.observe(seq, t_ns, publishers)
        self.window.lost += missing
        return missing

    @property
    def total_lost(self) -> int:
        return self.loss.lost

    def reject(self, reason: str) -> None:
        self.total_rejected[reason] += 1
        self.window.rejected[reason] += 1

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
        if self.input_kind == "accel":
            first = self.gate.last_ns is None or adm.restart is not None
            yaw_rate = 0.0 if first else self._yaw_rate + 0.5 * (self._yaw_acc_prev + third) * (adm.t - self._t_prev)
            s = (adm.t, ax, ay, yaw_rate, third, self.err_signal)
        else:
            s = (adm.t, ax, ay, third, math.nan, self.err_signal)
        self._sample = s
        try:
            # Python floats in, the stepper's reused output buffer out: no array per message
            rows = self.stepper.step_rows(*s).tolist()
        except SampleError as exc:
            self.reject(REJECT_MODEL)
            raise MessageRejected(REJECT_MODEL, str(exc)) from None
        self.gate.commit(adm)
        if self.input_kind == "accel":
            self._yaw_rate, self._yaw_acc_prev, self._t_prev = s[3], third, adm.t
        if diverged(rows):
            self.diverged_since_report = True
            self.restart(RESTART_DIVERGED)
            self.window.messages.append(f"state diverged at stamp {t_ns} ns: reset, outputs not published")
            return None
        w = self.window
        w.accepted += 1
        if w.first_ns is None:
            w.first_ns = t_ns
        w.last_ns = t_ns
        a = math.hypot(ax, ay)
        outside = a > self.validity_acceleration
        if outside:
            w.out_of_validity += 1
        if a > w.max_acceleration:
            w.max_acceleration = a
        self.last = rows
        return Processed(rows, t_ns, adm.t, adm.restart, outside)

    def take_window(self) -> Window:
        w, self.window = self.window, Window()
        return w
