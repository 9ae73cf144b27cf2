"""Which header stamps are integrated, dropped, or restart the model.

The rule is compiled (`decide`, `commit`), the only implementation: the node's
sample path calls it from compiled code. `InputGate` owns the state (the
`Gate` slots of an int64 array) and the limits.
"""

from __future__ import annotations

import enum

import numpy as np

from ._conversion import NS_PER_S, compiled

# reasons the model restarts from the initial posture (diagnostics keys "resets.<reason>")
RESTART_GAP = "input_gap"
RESTART_JUMP_BACK = "time_jump_back"
RESTART_DIVERGED = "diverged"
RESTART_SERVICE = "reset_service"
RESTART_PARAMETERS = "parameter_change"
RESTART_REASONS = (RESTART_GAP, RESTART_JUMP_BACK, RESTART_DIVERGED, RESTART_SERVICE, RESTART_PARAMETERS)
# decide's verdicts: admit; restart there (RESTART_REASONS[verdict - 1]); not after the last stamp
ADMIT, GAP, JUMP_BACK, NOT_AFTER = 0, 1, 2, -1


class Gate(enum.IntEnum):
    """InputGate.state's slots."""

    STARTED = 0  # 0: the next stamp starts a time axis (origin and last undefined)
    ORIGIN_NS = enum.auto()
    LAST_NS = enum.auto()
    MAX_GAP_NS = enum.auto()
    MAX_JUMP_BACK_NS = enum.auto()


@compiled
def decide(state: np.ndarray, t_ns: int) -> tuple[int, float]:
    """(verdict, t [s] on the time axis) for the stamp t_ns; changes nothing.

    The time axis is seconds since the first stamp after a (re)start, from the
    integer-ns difference (epoch stamps in float64 would lose ~0.2 µs). A
    first stamp or a restart is t = 0. A gap above max_gap restarts; a stamp
    that does not increase is NOT_AFTER unless it goes back by more than
    max_jump_back, which restarts.
    """
    if state[Gate.STARTED] == 0:
        return ADMIT, 0.0
    d = t_ns - state[Gate.LAST_NS]
    if d > state[Gate.MAX_GAP_NS]:
        return GAP, 0.0
    if d > 0:
        return ADMIT, np.float64(t_ns - state[Gate.ORIGIN_NS]) / NS_PER_S
    if -d > state[Gate.MAX_JUMP_BACK_NS]:
        return JUMP_BACK, 0.0
    return NOT_AFTER, 0.0


@compiled
def commit(state: np.ndarray, t_ns: int, restart: bool) -> None:
    """t_ns was integrated: it is the last stamp, and the origin of a new axis after a start or restart."""
    if state[Gate.STARTED] == 0 or restart:
        state[Gate.ORIGIN_NS] = t_ns
    state[Gate.LAST_NS] = t_ns
    state[Gate.STARTED] = 1


class InputGate:
    """The gate's state (slots `Gate`) and limits; `decide` and `commit` are the rule."""

    def __init__(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.state = np.zeros(len(Gate), dtype=np.int64)
        self.set_limits(max_gap_s, max_jump_back_s)
        self.restart()

    def set_limits(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.state[Gate.MAX_GAP_NS] = int(round(max_gap_s * NS_PER_S))
        self.state[Gate.MAX_JUMP_BACK_NS] = int(round(max_jump_back_s * NS_PER_S))

    @property
    def max_gap_ns(self) -> int:
        return int(self.state[Gate.MAX_GAP_NS])

    def restart(self) -> None:
        """The next stamp starts a new time axis."""
        self.state[Gate.STARTED] = 0
