"""Input samples lost before the node saw them: from publisher sequence numbers, else from stamp gaps."""

from __future__ import annotations

from dataclasses import dataclass

# a stamp gap above this many nominal periods counts the missing samples (stamp mode)
GAP_PERIODS = 1.5


@dataclass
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
    """

    max_gap_ns: int
    lost: int = 0
    _last_seq: int | None = None
    _last_ns: int | None = None
    _period_ns: int | None = None

    def restart(self) -> None:
        """Forget the stamp history (a time jump); sequence numbers go on."""
        self._last_ns = None
        self._period_ns = None

    def observe(self, seq: int | None, t_ns: int | None, publishers: int = 1) -> int:
        """One received sample (t_ns None: its stamp is unreadable); returns how many were lost before it."""
        if seq is not None and publishers <= 1:
            last = self._last_seq
            missing = seq - last - 1 if last is not None and seq > last else 0
            self._last_seq = seq
            self._track_period(t_ns)
        else:
            self._last_seq = None  # a baseline again once a single publisher numbers the samples
            missing = self._from_stamps(t_ns)
        self.lost += missing
        return missing

    def _track_period(self, t_ns: int | None) -> None:
        if t_ns is None:
            return
        last, self._last_ns = self._last_ns, t_ns
        if last is None or t_ns <= last:
            return
        d = t_ns - last
        if self._period_ns is None or d < GAP_PERIODS * self._period_ns:
            self._period_ns = d

    def _from_stamps(self, t_ns: int | None) -> int:
        last, period = self._last_ns, self._period_ns
        self._track_period(t_ns)
        if t_ns is None or last is None or period is None or t_ns <= last:
            return 0
        d = t_ns - last
        if d <= GAP_PERIODS * period or d > self.max_gap_ns:
            return 0
        return max(0, round(d / period) - 1)
