"""Which header stamps are integrated, dropped, or restart the model."""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np

from .conversion import NS_PER_S, REJECT_NOT_INCREASING, MessageRejected

# reasons the model restarts from the initial posture (diagnostics keys "resets.<reason>")
RESTART_GAP = "input_gap"
RESTART_JUMP_BACK = "time_jump_back"
RESTART_DIVERGED = "diverged"
RESTART_SERVICE = "reset_service"
RESTART_PARAMETERS = "parameter_change"
RESTART_REASONS = (RESTART_GAP, RESTART_JUMP_BACK, RESTART_DIVERGED, RESTART_SERVICE, RESTART_PARAMETERS)


class Gate(enum.IntEnum):
    """InputGate.state's slots (in the node, a view of LiveModel.ints)."""

    STARTED = 0  # 0: the next stamp starts a time axis (origin and last undefined)
    ORIGIN_NS = enum.auto()
    LAST_NS = enum.auto()
    MAX_GAP_NS = enum.auto()
    MAX_JUMP_BACK_NS = enum.auto()


class Admission(NamedTuple):
    """A stamp the gate lets through: t [s] on the model's time axis, restart reason or None."""

    t: float
    stamp_ns: int
    restart: str | None


class InputGate:
    """Decides per header stamp: integrate, drop, or restart the model there.

    The model's time axis is seconds since the first sample after a (re)start
    (exact integer-ns differences: epoch stamps in float64 would lose ~0.2 µs).
    `state`: the int64 slots (`Gate`) to keep the gate in, shared with
    the compiled sample path; by default an array of its own.
    """

    def __init__(self, max_gap_s: float, max_jump_back_s: float, state: np.ndarray | None = None) -> None:
        self.state = np.zeros(len(Gate), dtype=np.int64) if state is None else state
        self.set_limits(max_gap_s, max_jump_back_s)
        self.restart()

    def set_limits(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.state[Gate.MAX_GAP_NS] = int(round(max_gap_s * NS_PER_S))
        self.state[Gate.MAX_JUMP_BACK_NS] = int(round(max_jump_back_s * NS_PER_S))

    @property
    def max_gap_ns(self) -> int:
        return int(self.state[Gate.MAX_GAP_NS])

    @property
    def max_jump_back_ns(self) -> int:
        return int(self.state[Gate.MAX_JUMP_BACK_NS])

    @property
    def origin_ns(self) -> int | None:
        return int(self.state[Gate.ORIGIN_NS]) if self.state[Gate.STARTED] else None

    @property
    def last_ns(self) -> int | None:
        return int(self.state[Gate.LAST_NS]) if self.state[Gate.STARTED] else None

    def restart(self) -> None:
        """The next stamp starts a new time axis."""
        self.state[Gate.STARTED] = 0

    def decide(self, t_ns: int) -> Admission:
        """Admission for t_ns, or MessageRejected; does not change the gate."""
        last = self.last_ns
        if last is None:
            return Admission(0.0, t_ns, None)
        d = t_ns - last
        if d > self.max_gap_ns:
            return Admission(0.0, t_ns, RESTART_GAP)
        if d > 0:
            origin = self.origin_ns
            assert origin is not None
            return Admission((t_ns - origin) / NS_PER_S, t_ns, None)
        if -d > self.max_jump_back_ns:
            return Admission(0.0, t_ns, RESTART_JUMP_BACK)
        raise MessageRejected(REJECT_NOT_INCREASING, f"stamp {t_ns} ns is not after the previous ({last} ns)")

    def commit(self, adm: Admission) -> None:
        st = self.state
        if not st[Gate.STARTED] or adm.restart is not None:
            st[Gate.ORIGIN_NS] = adm.stamp_ns
        st[Gate.LAST_NS] = adm.stamp_ns
        st[Gate.STARTED] = 1
