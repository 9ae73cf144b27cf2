"""Input samples lost before the node saw them: from publisher sequence numbers, else from stamp gaps.

The rule is compiled (`observe`), the only implementation: the node's sample
path calls it from compiled code for every message it takes. `LossCounter`
owns the state (an int64 array, slots `Loss`, then one `Stream` record per
numbering) and offers the rule to Python.

Sequence numbers (Fast DDS numbers every publisher's messages from 1). The
message info carries no publisher id, so the numberings are told apart from
the numbers themselves. A message one above a numbering's last number
continues it. Any other number starts a numbering of its own (a new,
restarted or second publisher, or a loss); when it lies above the nearest
numbering's last number n, the numbers between, n + 1 .. k - 1, are held as
possibly lost. If any of them arrives later, they were another publisher's and
nothing is counted; if none has arrived SETTLE_MESSAGES messages later, or by
the second `settle` after they were held (the node settles at every
diagnostics report), they are lost. So a second publisher joining, and leaving
again, counts nothing, while every publisher's own gaps count, whatever its
stamps do. A publisher that stops and is replaced by one numbering higher
counts the numbers between: nothing tells the two apart. STREAMS numberings
are kept; a new one replaces the one unused longest (its held count stands).

Without a usable sequence number, the stamps alone count: a gap of more than
GAP_PERIODS nominal periods is round(gap / period) - 1 lost, unless it is above
max_gap (the model restarts there: reported as such, not as loss).
"""

from __future__ import annotations

import enum

import numpy as np

from ._conversion import compiled

# a stamp gap above this many nominal periods counts the missing samples
GAP_PERIODS = 1.5
STREAMS = 8  # sequence numberings (publishers) told apart at once
SETTLE_MESSAGES = 50  # held numbers none of which arrived in this many messages are lost


class Track(enum.IntEnum):
    """A stamp history: the last stamp and the regular spacing (0: none yet)."""

    HAS_NS = 0
    NS = enum.auto()
    PERIOD_NS = enum.auto()


class Loss(enum.IntEnum):
    """LossCounter.state's fixed slots; the numberings' records follow at STREAM0."""

    MAX_GAP_NS = 0
    LOST = enum.auto()
    TICK = enum.auto()  # messages with a sequence number so far
    SETTLED = enum.auto()  # TICK at the last `settle`
    STAMPS = enum.auto()  # where the Track of the stamps starts (counting without sequence numbers)


class Stream(enum.IntEnum):
    """One numbering's record (USED 0: a free record)."""

    SEQ = 0  # its last number
    USED = enum.auto()  # TICK of its last message
    LO = enum.auto()  # the numbers held as possibly lost, LO .. HI ...
    HI = enum.auto()
    HELD = enum.auto()  # ... how many (0: none)
    BORN = enum.auto()  # TICK when they were held


STREAM0 = Loss.STAMPS + len(Track)
STREAM_SIZE = len(Stream)
N_SLOTS = STREAM0 + STREAMS * STREAM_SIZE


@compiled
def _gap(state: np.ndarray, at: int, t_ns: int) -> tuple[int, int]:
    """(stamp gap [ns] since the Track at `at`, 0 if none or not increasing; its period, 0 if none)."""
    gap = t_ns - state[at + Track.NS] if state[at + Track.HAS_NS] else 0
    return (gap if gap > 0 else 0), state[at + Track.PERIOD_NS]


@compiled
def _move(state: np.ndarray, at: int, t_ns: int) -> tuple[int, int]:
    """The Track at `at` moves to t_ns (a regular spacing becomes its period); returns `_gap` before the move."""
    gap, period = _gap(state, at, t_ns)
    state[at + Track.HAS_NS], state[at + Track.NS] = 1, t_ns
    if gap > 0 and (period == 0 or gap < GAP_PERIODS * period):
        state[at + Track.PERIOD_NS] = gap
    return gap, period


@compiled
def missing_in_gap(gap: int, period: int) -> int:
    """Samples missing in a stamp gap: round(gap / period) - 1 above GAP_PERIODS periods, else 0."""
    if period <= 0 or gap <= GAP_PERIODS * period:
        return 0
    return max(0, round(gap / period) - 1)


@compiled
def _release(state: np.ndarray, at: int) -> int:
    """The record at `at`'s held numbers are lost: returns how many (and holds none)."""
    held = state[at + Stream.HELD]
    state[at + Stream.HELD] = 0
    return held


@compiled
def _from_sequence(state: np.ndarray, seq: int) -> int:
    tick = state[Loss.TICK] + 1
    state[Loss.TICK] = tick
    lost, best, oldest = 0, -1, STREAM0
    for k in range(STREAMS):
        at = STREAM0 + k * STREAM_SIZE
        if state[at + Stream.HELD] > 0:
            if state[at + Stream.LO] <= seq <= state[at + Stream.HI]:
                state[at + Stream.HELD] = 0  # one of them arrived: another publisher's numbers
            elif tick - state[at + Stream.BORN] >= SETTLE_MESSAGES:
                lost += _release(state, at)
        if state[at + Stream.USED] < state[oldest + Stream.USED]:
            oldest = at
        if state[at + Stream.USED] != 0 and state[at + Stream.SEQ] < seq and (
                best < 0 or state[at + Stream.SEQ] > state[best + Stream.SEQ]):
            best = at
    if best >= 0 and seq == state[best + Stream.SEQ] + 1:
        state[best + Stream.SEQ], state[best + Stream.USED] = seq, tick
        return lost
    lost += _release(state, oldest)  # a numbering of its own, in the free record or the one unused longest
    state[oldest:oldest + STREAM_SIZE] = 0
    state[oldest + Stream.SEQ], state[oldest + Stream.USED] = seq, tick
    if best >= 0:  # above another numbering's last: the numbers between are held
        last = state[best + Stream.SEQ]
        state[oldest + Stream.LO], state[oldest + Stream.HI] = last + 1, seq - 1
        state[oldest + Stream.HELD], state[oldest + Stream.BORN] = seq - last - 1, tick
    return lost


@compiled
def observe(state: np.ndarray, seq: int, has_t: bool, t_ns: int) -> int:
    """One message taken (seq -1: no usable sequence number; has_t False: no readable stamp).

    Returns how many samples are counted lost now (also into state[Loss.LOST]).
    """
    lost = 0
    if seq >= 0:
        lost = _from_sequence(state, seq)
    if has_t:
        gap, period = _move(state, Loss.STAMPS, t_ns)
        if seq < 0 and gap <= state[Loss.MAX_GAP_NS]:
            lost = missing_in_gap(gap, period)
    state[Loss.LOST] += lost
    return lost


@compiled
def settle(state: np.ndarray) -> int:
    """Numbers held since before the last settle are lost (none of them arrived since); returns how many."""
    lost = 0
    for k in range(STREAMS):
        at = STREAM0 + k * STREAM_SIZE
        if state[at + Stream.HELD] > 0 and state[at + Stream.BORN] <= state[Loss.SETTLED]:
            lost += _release(state, at)
    state[Loss.SETTLED] = state[Loss.TICK]
    state[Loss.LOST] += lost
    return lost


class LossCounter:
    """Counts samples that never reached the node (`observe`); owns the state and max_gap_ns."""

    def __init__(self, max_gap_ns: int) -> None:
        self.state = np.zeros(N_SLOTS, dtype=np.int64)
        self.max_gap_ns = max_gap_ns

    @property
    def max_gap_ns(self) -> int:
        return int(self.state[Loss.MAX_GAP_NS])

    @max_gap_ns.setter
    def max_gap_ns(self, v: int) -> None:
        self.state[Loss.MAX_GAP_NS] = v

    @property
    def lost(self) -> int:
        return int(self.state[Loss.LOST])

    def observe(self, seq: int | None, t_ns: int | None) -> int:
        """One received sample (seq None: not numbered; t_ns None: its stamp is unreadable); returns the lost."""
        return int(observe(self.state, -1 if seq is None else seq, t_ns is not None, 0 if t_ns is None else t_ns))

    def settle(self) -> int:
        """Count what is held since the last settle (`settle`); returns how many are lost."""
        return int(settle(self.state))
