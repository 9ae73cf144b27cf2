"""Input samples lost before the node saw them: from publisher sequence numbers, else from stamp gaps."""

from __future__ import annotations

import enum

import numpy as np

# a stamp gap above this many nominal periods counts the missing samples (stamp mode)
GAP_PERIODS = 1.5


class Loss(enum.IntEnum):
    """LossCounter.state's slots (in the node, a view of LiveModel.ints); HAS_* = 0: the value is None."""

    MAX_GAP_NS = 0
    LOST = enum.auto()
    HAS_SEQ = enum.auto()
    SEQ = enum.auto()
    HAS_NS = enum.auto()
    NS = enum.auto()
    HAS_PERIOD = enum.auto()
    PERIOD_NS = enum.auto()


class LossCounter:
    """Counts samples that never reached the node.

    With the publisher's sequence number (Fast DDS gives one per message) a
    jump from n to n + k means k - 1 samples were dropped on the way: the
    middleware's queue overran, or the network lost them. A number that does not
    increase means a new or a second publisher: nothing is counted then, and with
    more than one matched publisher the numbers interleave, so the stamps are
    used instead. Stamp mode: a stamp gap of more than GAP_PERIODS nominal
    periods counts round(gap / period) - 1; the period is the last regular
    spacing. Gaps beyond `max_gap_ns` restart the model and are reported as such,
    not as loss.

    `state`: the int64 slots (`Loss`) to count in, shared with the
    compiled sample path; by default an array of its own.
    """

    def __init__(self, max_gap_ns: int, state: np.ndarray | None = None) -> None:
        self.state = np.zeros(len(Loss), dtype=np.int64) if state is None else state
        self.state[:] = 0
        self.max_gap_ns = max_gap_ns

    def _get(self, has: Loss, value: Loss) -> int | None:
        return int(self.state[value]) if self.state[has] else None

    def _set(self, has: Loss, value: Loss, v: int | None) -> None:
        self.state[has] = v is not None
        if v is not None:
            self.state[value] = v

    @property
    def max_gap_ns(self) -> int:
        return int(self.state[Loss.MAX_GAP_NS])

    @max_gap_ns.setter
    def max_gap_ns(self, v: int) -> None:
        self.state[Loss.MAX_GAP_NS] = v

    @property
    def lost(self) -> int:
        return int(self.state[Loss.LOST])

    def restart(self) -> None:
        """Forget the stamp history (a time jump); sequence numbers go on."""
        self._set(Loss.HAS_NS, Loss.NS, None)
        self._set(Loss.HAS_PERIOD, Loss.PERIOD_NS, None)

    def observe(self, seq: int | None, t_ns: int | None, publishers: int = 1) -> int:
        """One received sample (t_ns None: its stamp is unreadable); returns how many were lost before it."""
        if seq is not None and publishers <= 1:
            last = self._get(Loss.HAS_SEQ, Loss.SEQ)
            missing = seq - last - 1 if last is not None and seq > last else 0
            self._set(Loss.HAS_SEQ, Loss.SEQ, seq)
            self._track_period(t_ns)
        else:
            self._set(Loss.HAS_SEQ, Loss.SEQ, None)  # a baseline again once a single publisher numbers the samples
            missing = self._from_stamps(t_ns)
        self.state[Loss.LOST] += missing
        return missing

    def _track_period(self, t_ns: int | None) -> None:
        if t_ns is None:
            return
        last = self._get(Loss.HAS_NS, Loss.NS)
        self._set(Loss.HAS_NS, Loss.NS, t_ns)
        if last is None or t_ns <= last:
            return
        d = t_ns - last
        period = self._get(Loss.HAS_PERIOD, Loss.PERIOD_NS)
        if period is None or d < GAP_PERIODS * period:
            self._set(Loss.HAS_PERIOD, Loss.PERIOD_NS, d)

    def _from_stamps(self, t_ns: int | None) -> int:
        last, period = self._get(Loss.HAS_NS, Loss.NS), self._get(Loss.HAS_PERIOD, Loss.PERIOD_NS)
        self._track_period(t_ns)
        if t_ns is None or last is None or period is None or t_ns <= last:
            return 0
        d = t_ns - last
        if d <= GAP_PERIODS * period or d > self.max_gap_ns:
            return 0
        return max(0, round(d / period) - 1)
