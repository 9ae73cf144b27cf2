"""Which header stamps are integrated, dropped, or restart the model."""

from __future__ import annotations

from typing import NamedTuple

from .conversion import NS_PER_S, REJECT_NOT_INCREASING, MessageRejected

# reasons the model restarts from the initial posture (diagnostics keys "resets.<reason>")
RESTART_GAP = "input_gap"
RESTART_JUMP_BACK = "time_jump_back"
RESTART_DIVERGED = "diverged"
RESTART_SERVICE = "reset_service"
RESTART_PARAMETERS = "parameter_change"
RESTART_REASONS = (RESTART_GAP, RESTART_JUMP_BACK, RESTART_DIVERGED, RESTART_SERVICE, RESTART_PARAMETERS)

class Admission(NamedTuple):
    """A stamp the gate lets through: t [s] on the model's time axis, restart reason or None."""

    t: float
    stamp_ns: int
    restart: str | None


class InputGate:
    """Decides per header stamp: integrate, drop, or restart the model there.

    The model's time axis is seconds since the first sample after a (re)start
    (exact integer-ns differences: epoch stamps in float64 would lose ~0.2 µs).
    """

    def __init__(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.set_limits(max_gap_s, max_jump_back_s)
        self.origin_ns: int | None = None
        self.last_ns: int | None = None

    def set_limits(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.max_gap_ns = int(round(max_gap_s * NS_PER_S))
        self.max_jump_back_ns = int(round(max_jump_back_s * NS_PER_S))

    def restart(self) -> None:
        """The next stamp starts a new time axis."""
        self.origin_ns = None
        self.last_ns = None

    def decide(self, t_ns: int) -> Admission:
        """Admission for t_ns, or MessageRejected; does not change the gate."""
        if self.last_ns is None:
            return Admission(0.0, t_ns, None)
        d = t_ns - self.last_ns
        if d > self.max_gap_ns:
            return Admission(0.0, t_ns, RESTART_GAP)
        if d > 0:
            assert self.origin_ns is not None
            return Admission((t_ns - self.origin_ns) / NS_PER_S, t_ns, None)
        if -d > self.max_jump_back_ns:
            return Admission(0.0, t_ns, RESTART_JUMP_BACK)
        raise MessageRejected(REJECT_NOT_INCREASING, f"stamp {t_ns} ns is not after the previous ({self.last_ns} ns)")

    def commit(self, adm: Admission) -> None:
        if self.last_ns is None or adm.restart is not None:
            self.origin_ns = adm.stamp_ns
        self.last_ns = adm.stamp_ns
