"""The live model: every input message through the gate, the loss count, the stepper and the counters.

The per-message rules are compiled functions, the only implementation:
conversion's (`conversion.imu_from_bytes`, ...), the loss count
(`loss.observe`), the gate (`gate.decide`, `gate.commit`), the stepper's sample
checks and step (`model.stepper.step_shared`), and here the Accel input's yaw
integration (`yaw_input`), divergence (`diverged`) and the window counters
(`count_accepted`). `take` and `integrate` compose them, `sample_fields` and
`sample_bytes` are one message in one compiled call. A restart, a rejection or
a divergence returns to Python (`LiveModel.settle`), which counts it and, for
a restart, resets the model and integrates the sample (`integrate`).

`LiveModel` owns the state: the gate's and the loss counter's arrays, its own
int and float slots (`Live`, `LiveF`: the window counters, the latched ERR
signal, the yaw state, the IMU mounting, the message in hand), the stepper's
handle (`Stepper.loop`). Nothing here reads a clock: the node passes times in.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import AccelStamped
from sensor_msgs.msg import Imu

from ..model import Out, Stepper
from ..model.stepper import shared_rows, step_shared
from . import _conversion as conversion
from . import _gate as G
from . import _loss as loss
from ._conversion import (
    MODEL_REFUSED,
    NOT_INCREASING,
    NS_PER_S,
    REJECT_REASONS,
    UNREAD,
    MessageRejected,
    compiled,
)
from ._gate import RESTART_DIVERGED, RESTART_PARAMETERS, RESTART_REASONS, Gate
from ._sample_path import N_GEOMETRY, fill_outputs

INPUT_IMU, INPUT_ACCEL = 0, 1
# outcomes of one message: published (outputs filled), diverged (integrated, not published), rejected
# (ints[Live.REASON]: conversion's code), restart needed (ints[Live.REASON]: gate's verdict), bytes not read
OK, DIVERGED, REJECTED, RESTART, NOT_READ = 1, 2, 3, 4, 5
GO = 0  # take's outcome for a message to integrate


class Live(enum.IntEnum):
    """LiveModel.ints' slots."""

    KIND = 0  # INPUT_IMU or INPUT_ACCEL
    ACCEPTED = enum.auto()  # window counters ...
    LOST = enum.auto()
    HAS_FIRST = enum.auto()
    FIRST_NS = enum.auto()
    LAST_NS = enum.auto()
    OUTSIDE = enum.auto()  # samples beyond the validity limit
    FROM_BYTES = enum.auto()  # messages read from their serialized bytes ...
    FROM_RCLPY = enum.auto()  # ... and decoded by rclpy (any other encoding, too short, malformed)
    HAS_ROWS = enum.auto()  # the stepper's output rows are the last published ones
    STAMP_NS = enum.auto()  # stamp of the last sample integrated
    REASON = enum.auto()  # the last REJECTED's reason code, RESTART's verdict
    PENDING_NS = enum.auto()  # the stamp of the message in hand (take -> integrate)


N_INTS = len(Live)
WINDOW_COUNTS = (Live.ACCEPTED, Live.LOST, Live.HAS_FIRST, Live.FIRST_NS, Live.LAST_NS, Live.OUTSIDE,
                 Live.FROM_BYTES, Live.FROM_RCLPY)


class LiveF(enum.IntEnum):
    """LiveModel.floats' slots."""

    ERR = 0  # latched err_command (0/1), NaN until one arrives
    YAW_RATE = enum.auto()  # accel input: the integrated yaw rate [rad/s] ...
    YAW_ACC_PREV = enum.auto()  # ... its last yaw acceleration [rad/s^2] ...
    T_PREV = enum.auto()  # ... at this time [s]
    VALIDITY = enum.auto()  # validity limit of the horizontal acceleration [m/s^2]
    MAX_ACCELERATION = enum.auto()  # window maximum [m/s^2]
    MAX_SAMPLE_GAP = enum.auto()  # the stepper's largest sample spacing [s]
    T = enum.auto()  # the message in hand: t [s] on the time axis, ax, ay [m/s^2], yaw rate or acceleration
    AX = enum.auto()
    AY = enum.auto()
    THIRD = enum.auto()
    MOUNT = enum.auto()  # conversion.mounting: level flag, the mounting rotation's rows (10 values)


N_FLOATS = int(LiveF.MOUNT) + 10
MOUNT = slice(int(LiveF.MOUNT), N_FLOATS)
# the output columns that must be finite for a sample to be published: head, T1, chest, belt force, q
CHECKED = int(Out.THETA2) + 1  # Out.HEAD_X .. Out.THETA2
DIVERGED_COLUMN = int(Out.DIVERGED)


# -- the rules -----------------------------------------------------------------------------------
@compiled
def yaw_input(f: np.ndarray, accel: bool, first: bool, t: float, third: float) -> tuple[float, float]:
    """(yaw rate, yaw acceleration) of the sample at t; third: the message's yaw rate (imu) or acceleration.

    Accel input: the yaw rate is the trapezoidal integral of the yaw
    acceleration from 0 at each (re)start (AccelStamped has no rate). Imu
    input: no yaw acceleration (NaN: the stepper derives it).
    """
    if not accel:
        return third, np.nan
    if first:
        return 0.0, third
    return f[LiveF.YAW_RATE] + 0.5 * (f[LiveF.YAW_ACC_PREV] + third) * (t - f[LiveF.T_PREV]), third


@compiled
def diverged(rows: np.ndarray) -> bool:
    """A lane (row of Out columns) flagged diverged or with a non-finite displacement, belt force or coordinate.

    One sum per lane: it is NaN or infinite when a term is, and otherwise only
    when the terms exceed 1e308, a state no less diverged.
    """
    for i in range(rows.shape[0]):
        total = 0.0
        for c in range(CHECKED):
            total += rows[i, c]
        if rows[i, DIVERGED_COLUMN] != 0.0 or not math.isfinite(total):
            return True
    return False


@compiled
def count_accepted(n: np.ndarray, f: np.ndarray, t_ns: int, ax: float, ay: float) -> bool:
    """Count a published sample in the window; returns whether it is beyond the validity limit."""
    n[Live.ACCEPTED] += 1
    if n[Live.HAS_FIRST] == 0:
        n[Live.FIRST_NS], n[Live.HAS_FIRST] = t_ns, 1
    n[Live.LAST_NS] = t_ns
    a = math.sqrt(ax * ax + ay * ay)
    if a > f[LiveF.MAX_ACCELERATION]:
        f[LiveF.MAX_ACCELERATION] = a
    outside = a > f[LiveF.VALIDITY]
    if outside:
        n[Live.OUTSIDE] += 1
    return outside


# -- one message ---------------------------------------------------------------------------------
@compiled
def take(gs: np.ndarray, ls: np.ndarray, n: np.ndarray, f: np.ndarray, code: int, t_ns: int, ax: float, ay: float,
         third: float, seq: int) -> int:
    """A converted message (code: conversion's) counted for loss and gated: GO, REJECTED or RESTART."""
    n[Live.LOST] += loss.observe(ls, seq, code == 0, t_ns)
    if code != 0:
        n[Live.REASON] = code
        return REJECTED
    verdict, t = G.decide(gs, t_ns)
    if verdict == G.NOT_AFTER:
        n[Live.REASON] = NOT_INCREASING
        return REJECTED
    n[Live.PENDING_NS] = t_ns
    f[LiveF.T], f[LiveF.AX], f[LiveF.AY], f[LiveF.THIRD] = t, ax, ay, third
    if verdict != G.ADMIT:
        n[Live.REASON] = verdict
        return RESTART
    return GO


@compiled
def integrate(gs: np.ndarray, n: np.ndarray, f: np.ndarray, loop: Any, plan: np.ndarray, geometry: np.ndarray) -> int:
    """Step the model by the message in hand and fill the plan's outputs: OK, DIVERGED or REJECTED.

    REJECTED (MODEL_REFUSED): the stepper's checks refuse the sample, nothing changed.
    """
    t_ns, t, ax, ay, third = n[Live.PENDING_NS], f[LiveF.T], f[LiveF.AX], f[LiveF.AY], f[LiveF.THIRD]
    accel = n[Live.KIND] == INPUT_ACCEL
    yaw_rate, yaw_acc = yaw_input(f, accel, gs[Gate.STARTED] == 0, t, third)
    if step_shared(loop, t, ax, ay, yaw_rate, yaw_acc, f[LiveF.ERR], f[LiveF.MAX_SAMPLE_GAP]):
        n[Live.REASON] = MODEL_REFUSED
        return REJECTED
    G.commit(gs, t_ns, False)
    if accel:
        f[LiveF.YAW_RATE], f[LiveF.YAW_ACC_PREV], f[LiveF.T_PREV] = yaw_rate, third, t
    n[Live.STAMP_NS] = t_ns
    rows = shared_rows(loop)
    if diverged(rows):
        return DIVERGED
    count_accepted(n, f, t_ns, ax, ay)
    n[Live.HAS_ROWS] = 1
    sec = t_ns // NS_PER_S  # the input's stamp, exactly
    fill_outputs(plan, geometry, rows, sec, t_ns - sec * NS_PER_S)
    return OK


@compiled
def sample_fields(gs: np.ndarray, ls: np.ndarray, n: np.ndarray, f: np.ndarray, loop: Any, plan: np.ndarray,
                  geometry: np.ndarray, code: int, t_ns: int, ax: float, ay: float, third: float, seq: int) -> int:
    """One converted message (conversion's code and sample; seq -1: none): `take`, then `integrate`."""
    done = take(gs, ls, n, f, code, t_ns, ax, ay, third, seq)
    if done != GO:
        return done
    return integrate(gs, n, f, loop, plan, geometry)


@compiled
def sample_bytes(gs: np.ndarray, ls: np.ndarray, n: np.ndarray, f: np.ndarray, loop: Any, plan: np.ndarray,
                 geometry: np.ndarray, data: Any, seq: int) -> int:
    """One serialized message read by hand, then `sample_fields`; NOT_READ (nothing changed) if not taken."""
    if n[Live.KIND] == INPUT_IMU:
        code, t_ns, ax, ay, third = conversion.imu_from_bytes(f[LiveF.MOUNT:LiveF.MOUNT + 10], data)
    else:
        code, t_ns, ax, ay, third = conversion.accel_from_bytes(data)
    if code == UNREAD:
        return NOT_READ
    n[Live.FROM_BYTES] += 1
    return sample_fields(gs, ls, n, f, loop, plan, geometry, code, t_ns, ax, ay, third, seq)


# -- the owner -----------------------------------------------------------------------------------
class Window:
    """What happened since the last diagnostics report.

    The counters are slots of the live model's int and float arrays while the
    window is current (the compiled rules count into them) and a copy of them
    once `LiveModel.take_window` has closed it.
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
        """Never reached the node (loss.observe)."""
        return self._count(Live.LOST)

    @property
    def from_bytes(self) -> int:
        """Messages read from their serialized bytes by the compiled reader."""
        return self._count(Live.FROM_BYTES)

    @property
    def from_rclpy(self) -> int:
        """Messages rclpy deserialized first (another encoding, bytes too short for the reader, malformed)."""
        return self._count(Live.FROM_RCLPY)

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


_NO_PLAN, _NO_GEOMETRY = np.zeros((0, 6), dtype=np.int64), np.zeros((0, N_GEOMETRY))


class LiveModel:
    """Gate + loss counter + Stepper + counters: one message in, one row of outputs per lane out.

    input_kind "imu" (sensor_msgs/Imu) or "accel" (geometry_msgs/AccelStamped).
    `bind(plan, geometry)` names the output messages `integrate` fills
    (sample_path.OutputPlan); `from_bytes(data, seq)` is one serialized message
    in one compiled call, `settle(outcome)` what follows in Python when that is
    not OK.
    """

    def __init__(self, stepper: Stepper, input_kind: str, max_gap_s: float, max_jump_back_s: float,
                 validity_acceleration: float) -> None:
        self.ints = np.zeros(N_INTS, dtype=np.int64)
        self.floats = np.zeros(N_FLOATS, dtype=np.float64)
        self.input_kind = input_kind
        self.msg_type = AccelStamped if input_kind == "accel" else Imu
        self.ints[Live.KIND] = INPUT_ACCEL if input_kind == "accel" else INPUT_IMU
        self.gate = G.InputGate(max_gap_s, max_jump_back_s)
        self.loss = loss.LossCounter(self.gate.max_gap_ns)
        self.validity_acceleration = validity_acceleration
        self.floats[LiveF.ERR] = math.nan  # latched err_command (0/1); NaN until one arrives
        self.set_mounting((0.0, 0.0, 0.0))
        self.window = Window(self.ints, self.floats)
        self.total_rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.total_restarts = dict.fromkeys(RESTART_REASONS, 0)
        self.diverged_since_report = False
        self.restarted: str | None = None  # the restart reason of the last settle(), if any
        self._plan, self._geometry = _NO_PLAN, _NO_GEOMETRY
        self._set_stepper(stepper)

    def _set_stepper(self, stepper: Stepper) -> None:
        self.stepper = stepper
        self.floats[LiveF.MAX_SAMPLE_GAP] = stepper.max_sample_gap
        self.rows = stepper.output_rows  # what the step writes: the last step's output rows (N, N_OUT)
        self.bind(self._plan, self._geometry)

    def bind(self, plan: np.ndarray, geometry: np.ndarray) -> None:
        """The outputs `integrate` fills: an OutputPlan's plan and geometry (none by default)."""
        self._plan, self._geometry = plan, geometry
        state = (self.gate.state, self.loss.state, self.ints, self.floats)
        loop = self.stepper.loop
        self.from_bytes: Callable[[bytes, int], int] = partial(sample_bytes, *state, loop, plan, geometry)
        self._from_fields = partial(sample_fields, *state, loop, plan, geometry)
        self._integrate = partial(integrate, self.gate.state, self.ints, self.floats, loop, plan, geometry)

    def warm(self) -> None:
        """Load (or compile) every compiled call now, not on the first samples; changes no state."""
        self.from_bytes(b"", -1)  # no bytes: not read
        self._from_fields(conversion.BAD_STAMP, 0, 0.0, 0.0, 0.0, -1)  # rejected before it counts
        pending = self.floats[LiveF.T]
        self.floats[LiveF.T] = math.nan  # a sample the stepper refuses
        self._integrate()
        self.floats[LiveF.T] = pending
        conversion.imu_sample(self.floats[MOUNT], 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        conversion.accel_sample(0, 0, 0.0, 0.0, 0.0)

    def set_mounting(self, rpy: tuple[float, float, float]) -> None:
        """The IMU's mounting (roll, pitch, yaw [rad]) for the next messages."""
        self.floats[MOUNT] = conversion.mounting(rpy)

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

    @property
    def total_lost(self) -> int:
        return self.loss.lost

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

    def reject(self, reason: str) -> None:
        self.total_rejected[reason] += 1
        self.window.rejected[reason] += 1

    def reset_diverged(self, t_ns: int) -> None:
        """The sample at t_ns left the state diverged: reset, nothing published."""
        self.diverged_since_report = True
        self.restart(RESTART_DIVERGED)
        self.window.messages.append(f"state diverged at stamp {t_ns} ns: reset, outputs not published")

    # -- per message -----------------------------------------------------
    def decoded(self, data: bytes, seq: int) -> int:
        """A serialized message the compiled reader does not take: rclpy deserializes it, then the same rules."""
        self.ints[Live.FROM_RCLPY] += 1
        return int(self._from_fields(*conversion.decoded_sample(data, self.msg_type, self.floats[MOUNT]), seq))

    def message(self, msg: Any, seq: int = -1) -> int:
        """A message object (Imu or AccelStamped, as input_kind) through the rules; returns its outcome."""
        return int(self._from_fields(*conversion.message_sample(msg, self.floats[MOUNT]), seq))

    def settle(self, outcome: int) -> int:
        """What follows a compiled call in Python: count a rejection; restart and integrate; reset a divergence.

        Returns OK (the plan's outputs are filled), DIVERGED or REJECTED; `restarted` is the restart's reason.
        """
        self.restarted = None
        if outcome == RESTART:
            self.restarted = RESTART_REASONS[int(self.ints[Live.REASON]) - 1]
            self.restart(self.restarted)
            t_ns = int(self.ints[Live.PENDING_NS])
            self.window.messages.append(f"{self.restarted}: state reset at stamp {t_ns} ns")
            outcome = int(self._integrate())
        if outcome == REJECTED:
            self.reject(conversion.reason(int(self.ints[Live.REASON])))
        elif outcome == DIVERGED:
            self.reset_diverged(int(self.ints[Live.STAMP_NS]))
        return outcome

    def process(self, t_ns: int, ax: float, ay: float, third: float) -> Processed | None:
        """Integrate one converted sample (no sequence number: loss from the stamps); third = yaw rate (imu)
        or yaw acceleration (accel).

        Returns None when the state diverged (the model is reset, nothing to
        publish). Raises MessageRejected (counted) when the message is dropped.
        """
        outside = self.ints[Live.OUTSIDE]
        done = self.settle(int(self._from_fields(0, t_ns, ax, ay, third, -1)))
        if done == REJECTED:
            code = int(self.ints[Live.REASON])
            raise MessageRejected(conversion.reason(code), f"sample at stamp {t_ns} ns")
        if done == DIVERGED:
            return None
        return Processed(self.rows.tolist(), t_ns, float(self.floats[LiveF.T]), self.restarted,
                         bool(self.ints[Live.OUTSIDE] > outside))

    def take_window(self) -> Window:
        """Close the window (held sequence numbers none of which arrived count as lost now) and open the next."""
        self.ints[Live.LOST] += loss.settle(self.loss.state)
        w = self.window
        w.close()
        self.ints[list(WINDOW_COUNTS)] = 0
        self.floats[LiveF.MAX_ACCELERATION] = 0.0
        self.window = Window(self.ints, self.floats)
        return w
