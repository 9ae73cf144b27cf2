"""The node's sample path compiled: one call per input message reads, gates, steps and fills every output.

A sample's Python costs the node more than all else it does (most of its CPU
under a 1 kHz stream, where each wake-up finds the interpreter's caches cold).
`sample_common` does the common case in one compiled call: a little-endian
CDR Imu or AccelStamped with a valid stamp and finite, provided fields, the
next stamp of a running time axis, one publisher numbering its messages, a
sample the stepper takes. It writes the outputs' stamps and values into the
serialized messages at their byte offsets (`fill_outputs`); the caller then
publishes them. Anything else it leaves untouched and returns FALLBACK, and
the node's Python path (conversion, loss, gate, live) handles the message, as
it does every message the compiled path does not. Both paths read and write
the same state arrays, so either can take the next message: the compiled path
is the Python path's common case, tested against it message for message
(test/test_sample_path.py). A rule of conversion, loss counting, the gate or
LiveModel.process that the common case touches is therefore changed in both.

State lives in int64 and float64 arrays: `InputGate` and `LossCounter` keep
theirs (slots `gate.Gate`, `loss.Loss`) in views of `LiveModel.ints`, the
window counters are slots of it too (`Live`, `LiveF` here), and the stepper's
arrays are its own.

Outputs are written through raw addresses of the serialized messages'
bytearrays (`OutputPlan` pins each buffer with a ctypes export, so none can be
resized or freed while its address is in the plan).
"""

from __future__ import annotations

import ctypes
import enum
import math
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

from ..model import Out, kernel
from ..model import layout as L
from .conversion import NS_PER_S
from .gate import Gate
from .loss import GAP_PERIODS, Loss
from .serialized import ACCEL_TAIL, IMU_ANGULAR, IMU_AV, IMU_AV_COV0, IMU_LA, IMU_LA_COV0, IMU_TAIL

GATE_SLOTS = slice(0, len(Gate))
LOSS_SLOTS = slice(len(Gate), len(Gate) + len(Loss))
_LO = len(Gate)  # where the loss counter's slots start in ints (the gate's start at 0)


class Live(enum.IntEnum):
    """LiveModel's own int slots, after the gate's and the loss counter's."""

    KIND = len(Gate) + len(Loss)  # INPUT_IMU or INPUT_ACCEL
    ACCEPTED = enum.auto()  # window counters ...
    LOST = enum.auto()
    HAS_FIRST = enum.auto()
    FIRST_NS = enum.auto()
    LAST_NS = enum.auto()
    OUTSIDE = enum.auto()  # ... samples beyond the validity limit
    HAS_ROWS = enum.auto()  # the stepper's output rows are the last published ones
    STAMP_NS = enum.auto()  # stamp of the last sample the compiled path published


N_INTS = len(Gate) + len(Loss) + len(Live)
WINDOW_COUNTS = (Live.ACCEPTED, Live.LOST, Live.HAS_FIRST, Live.FIRST_NS, Live.LAST_NS, Live.OUTSIDE)


class LiveF(enum.IntEnum):
    """LiveModel's float slots."""

    ERR = 0  # latched err_command (0/1), NaN until one arrives
    YAW_RATE = enum.auto()  # accel input: the integrated yaw rate [rad/s] ...
    YAW_ACC_PREV = enum.auto()  # ... its last yaw acceleration [rad/s^2] ...
    T_PREV = enum.auto()  # ... at this time [s]
    VALIDITY = enum.auto()  # validity limit of the horizontal acceleration [m/s^2]
    MAX_ACCELERATION = enum.auto()  # window maximum [m/s^2]
    MAX_SAMPLE_GAP = enum.auto()  # the stepper's largest sample spacing [s]
    IDENTITY = enum.auto()  # 1: the IMU is mounted level, axes as the vehicle's
    ROTATION = enum.auto()  # the mounting rotation's rows x, y, z (9 values)


N_FLOATS = int(LiveF.ROTATION) + 9
ROTATION = slice(int(LiveF.ROTATION), N_FLOATS)

INPUT_IMU, INPUT_ACCEL = 0, 1
FALLBACK, OK, DIVERGED = 0, 1, 2  # sample_common's outcomes


class Fill(enum.IntEnum):
    """What an output message holds (OutputPlan row: kind, lane, Out column, geometry index, addresses)."""

    VALUES = 0  # the lane's three Out columns from `column`
    POSITION = enum.auto()  # geometry[lane, index:index + 3] + the three columns
    # the shoulder belt's pull on the sternum [N]: |force| = belt tension, from the sternum towards the
    # D-ring, as a load cell on the shoulder belt measures it (the lap side pulls with the same tension
    # towards the buckle; the model applies both); zero if sternum and D-ring coincide
    BELT = enum.auto()
    MIN = enum.auto()  # per column of the three, the smallest over the lanes
    MAX = enum.auto()


# plan columns
P_KIND, P_LANE, P_COLUMN, P_INDEX, P_STAMP, P_XYZ = range(6)
# geometry columns per lane: head0, t1_0, sternum0, d_ring (3 each)
G_HEAD0, G_T1_0, G_STERNUM0, G_DRING = 0, 3, 6, 9
N_GEOMETRY = 12

_EXACT = 1 << 53  # int64 stamp differences below this convert to float64 exactly
# the output columns that must be finite for a sample to be published: head, T1, chest, belt force, q
CHECKED = int(Out.THETA2) + 1  # Out.HEAD_X .. Out.THETA2
DIVERGED_COLUMN = int(Out.DIVERGED)  # plain ints index a list faster than enum members
_BELT, _CHEST_X = int(Out.BELT_FORCE), int(Out.CHEST_X)
_STARTED, _PREV_T = int(L.Aux.STARTED), int(L.Aux.PREV_T)
_S_T, _S_AX, _S_AY, _S_YAW_RATE, _S_YAW_ACC, _S_ERR = (int(L.Sample.T), int(L.Sample.AX), int(L.Sample.AY),
                                                       int(L.Sample.YAW_RATE), int(L.Sample.YAW_ACC),
                                                       int(L.Sample.ERR))
# byte offsets after the header (serialized's layouts): Imu angular_velocity and its covariance[0],
# linear_acceleration and its covariance[0]; AccelStamped linear at +0, angular.z at +40
_IMU_AV, _IMU_AV_COV0 = IMU_ANGULAR + 8 * IMU_AV, IMU_ANGULAR + 8 * IMU_AV_COV0
_IMU_LA, _IMU_LA_COV0 = IMU_ANGULAR + 8 * IMU_LA, IMU_ANGULAR + 8 * IMU_LA_COV0
_JIT = dict(cache=True, nogil=False, error_model="numpy")


# -- raw memory ----------------------------------------------------------------------------------
@intrinsic
def _store_f64(typingctx: Any, address: Any, value: Any) -> Any:
    """Store a float64 at an integer address, unaligned (CDR doubles sit 4 bytes off in a buffer)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        ptr = builder.inttoptr(args[0], context.get_value_type(types.float64).as_pointer())
        builder.store(args[1], ptr, align=1)
        return context.get_dummy_value()
    return types.void(types.int64, types.float64), codegen


@intrinsic
def _store_u32(typingctx: Any, address: Any, value: Any) -> Any:
    """Store the low 32 bits of an int64 at an integer address (int32 sec and uint32 nanosec alike)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        i32 = context.get_value_type(types.int32)
        ptr = builder.inttoptr(args[0], i32.as_pointer())
        builder.store(builder.trunc(args[1], i32), ptr, align=1)
        return context.get_dummy_value()
    return types.void(types.int64, types.int64), codegen


@intrinsic
def _f64_from_bits(typingctx: Any, bits: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.bitcast(args[0], context.get_value_type(types.float64))
    return types.float64(types.uint64), codegen


@njit(**_JIT)
def _u32(data: Any, at: int) -> int:
    return np.int64(data[at]) | (np.int64(data[at + 1]) << 8) | (np.int64(data[at + 2]) << 16) | \
        (np.int64(data[at + 3]) << 24)


@njit(**_JIT)
def _f64(data: Any, at: int) -> float:
    bits = np.uint64(0)
    for k in range(8):
        bits |= np.uint64(data[at + k]) << np.uint64(8 * k)
    return _f64_from_bits(bits)


# -- outputs -------------------------------------------------------------------------------------
@njit(**_JIT)
def fill_outputs(plan: np.ndarray, geometry: np.ndarray, rows: np.ndarray, sec: int, nanosec: int) -> None:
    """Write stamp (sec, nanosec) and values from output rows (N, N_OUT) into every message of the plan."""
    for j in range(plan.shape[0]):
        kind, lane, c, g = plan[j, P_KIND], plan[j, P_LANE], plan[j, P_COLUMN], plan[j, P_INDEX]
        r = rows[lane]
        if kind == Fill.VALUES:
            x, y, z = r[c], r[c + 1], r[c + 2]
        elif kind == Fill.POSITION:
            x, y, z = geometry[lane, g] + r[c], geometry[lane, g + 1] + r[c + 1], geometry[lane, g + 2] + r[c + 2]
        elif kind == Fill.BELT:
            s0 = geometry[lane, G_STERNUM0:G_STERNUM0 + 3]
            d = geometry[lane, G_DRING:G_DRING + 3]
            dx = d[0] - (s0[0] + r[_CHEST_X])
            dy = d[1] - (s0[1] + r[_CHEST_X + 1])
            dz = d[2] - (s0[2] + r[_CHEST_X + 2])
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            k = r[_BELT] / length if length > 0.0 else 0.0
            x, y, z = k * dx, k * dy, k * dz
        else:  # MIN / MAX over the lanes, the first of equal ones kept (as Python's min and max)
            x, y, z = rows[0, c], rows[0, c + 1], rows[0, c + 2]
            for i in range(1, rows.shape[0]):
                if kind == Fill.MIN:
                    x = rows[i, c] if rows[i, c] < x else x
                    y = rows[i, c + 1] if rows[i, c + 1] < y else y
                    z = rows[i, c + 2] if rows[i, c + 2] < z else z
                else:
                    x = rows[i, c] if rows[i, c] > x else x
                    y = rows[i, c + 1] if rows[i, c + 1] > y else y
                    z = rows[i, c + 2] if rows[i, c + 2] > z else z
        _store_u32(plan[j, P_STAMP], sec)
        _store_u32(plan[j, P_STAMP] + 4, nanosec)
        a = plan[j, P_XYZ]
        _store_f64(a, x)
        _store_f64(a + 8, y)
        _store_f64(a + 16, z)


# -- the common case -----------------------------------------------------------------------------
@njit(**_JIT)
def sample_common(ints: np.ndarray, floats: np.ndarray, x: np.ndarray, aux: np.ndarray, p: np.ndarray,
                  sample: np.ndarray, out: np.ndarray, plan: np.ndarray, geometry: np.ndarray,
                  data: Any, seq: int, publishers: int) -> int:
    """One serialized input message through the common case; returns FALLBACK, OK or DIVERGED.

    FALLBACK: nothing changed (the Python path takes the message). OK: the
    sample is integrated and counted, every message of the plan filled with
    its stamp. DIVERGED: the sample was integrated and the state diverged;
    the caller resets as LiveModel.process does. Both set ints[Live.STAMP_NS].
    seq: the publisher's sequence number, -1 if there is none.
    """
    n = len(data)
    if n < 16 or data[0] != 0 or data[1] != 1:  # little-endian CDR
        return FALLBACK
    sec = _u32(data, 4)
    sec = sec - (np.int64(1) << 32) if sec >= (np.int64(1) << 31) else sec  # int32
    nanosec = _u32(data, 8)
    if nanosec >= NS_PER_S:
        return FALLBACK
    o = 4 + ((12 + _u32(data, 12) + 7) & ~np.int64(7))
    if ints[Live.KIND] == INPUT_IMU:
        if n < o + IMU_TAIL:
            return FALLBACK
        if _f64(data, o + _IMU_LA_COV0) == -1.0 or _f64(data, o + _IMU_AV_COV0) == -1.0:
            return FALLBACK  # REP 145: not provided
        fx, fy, fz = _f64(data, o + _IMU_LA), _f64(data, o + _IMU_LA + 8), _f64(data, o + _IMU_LA + 16)
        wx, wy, wz = _f64(data, o + _IMU_AV), _f64(data, o + _IMU_AV + 8), _f64(data, o + _IMU_AV + 16)
        if floats[LiveF.IDENTITY] != 0.0:
            ax, ay, third = fx, fy, wz
        else:  # ImuConverter's rows, in its order of operations
            r = floats[LiveF.ROTATION:LiveF.ROTATION + 9]
            ax = r[0] * fx + r[1] * fy + r[2] * fz
            ay = r[3] * fx + r[4] * fy + r[5] * fz
            third = r[6] * wx + r[7] * wy + r[8] * wz
    else:
        if n < o + ACCEL_TAIL:
            return FALLBACK
        ax, ay, third = _f64(data, o), _f64(data, o + 8), _f64(data, o + 40)
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(third)):
        return FALLBACK
    t_ns = sec * NS_PER_S + nanosec
    if seq < 0 or publishers > 1:  # loss counted from stamps: the Python path
        return FALLBACK
    # the gate's common case: the next stamp of a running axis, no restart
    if ints[Gate.STARTED] == 0:
        return FALLBACK
    d = t_ns - ints[Gate.LAST_NS]
    since = t_ns - ints[Gate.ORIGIN_NS]
    if d <= 0 or d > ints[Gate.MAX_GAP_NS] or not 0 <= since < _EXACT:
        return FALLBACK
    if ints[_LO + Loss.HAS_NS] != 0 and not -_EXACT < t_ns - ints[_LO + Loss.NS] < _EXACT:
        return FALLBACK  # LossCounter compares the gap with a float: exact below 2**53 only
    t = np.float64(since) / NS_PER_S
    # the stepper's own checks (Stepper.step_rows)
    if aux[0, _STARTED] == 0.0 or not t > aux[0, _PREV_T] or t - aux[0, _PREV_T] > floats[LiveF.MAX_SAMPLE_GAP]:
        return FALLBACK
    accel = ints[Live.KIND] == INPUT_ACCEL
    if accel:
        yaw_rate = floats[LiveF.YAW_RATE] + 0.5 * (floats[LiveF.YAW_ACC_PREV] + third) * (t - floats[LiveF.T_PREV])
        if not math.isfinite(yaw_rate):
            return FALLBACK
        yaw_acc = third
    else:
        yaw_rate, yaw_acc = third, np.nan
    # -- from here on the message is taken: LossCounter.observe (sequence numbers), then LiveModel.process
    if ints[_LO + Loss.HAS_SEQ] != 0 and seq > ints[_LO + Loss.SEQ]:
        missing = seq - ints[_LO + Loss.SEQ] - 1
    else:
        missing = 0
    ints[_LO + Loss.SEQ] = seq
    ints[_LO + Loss.HAS_SEQ] = 1
    if ints[_LO + Loss.HAS_NS] == 0:
        ints[_LO + Loss.NS] = t_ns
        ints[_LO + Loss.HAS_NS] = 1
    else:
        last_ns = ints[_LO + Loss.NS]
        ints[_LO + Loss.NS] = t_ns
        if t_ns > last_ns:
            gap = t_ns - last_ns
            if ints[_LO + Loss.HAS_PERIOD] == 0 or gap < GAP_PERIODS * ints[_LO + Loss.PERIOD_NS]:
                ints[_LO + Loss.PERIOD_NS] = gap
                ints[_LO + Loss.HAS_PERIOD] = 1
    ints[_LO + Loss.LOST] += missing
    ints[Live.LOST] += missing
    s = sample[0, 0]
    s[_S_T], s[_S_AX], s[_S_AY], s[_S_YAW_RATE], s[_S_YAW_ACC], s[_S_ERR] = t, ax, ay, yaw_rate, yaw_acc, floats[
        LiveF.ERR]
    kernel.run_lanes_serial(x, aux, p, sample, out)
    ints[Gate.LAST_NS] = t_ns
    ints[Live.STAMP_NS] = t_ns
    if accel:
        floats[LiveF.YAW_RATE], floats[LiveF.YAW_ACC_PREV], floats[LiveF.T_PREV] = yaw_rate, third, t
    rows = out[:, 0]
    for i in range(rows.shape[0]):
        total = 0.0
        for c in range(CHECKED):
            total += rows[i, c]
        if rows[i, DIVERGED_COLUMN] != 0.0 or not math.isfinite(total):
            return DIVERGED
    ints[Live.ACCEPTED] += 1
    if ints[Live.HAS_FIRST] == 0:
        ints[Live.FIRST_NS] = t_ns
        ints[Live.HAS_FIRST] = 1
    ints[Live.LAST_NS] = t_ns
    a = math.sqrt(ax * ax + ay * ay)
    if a > floats[LiveF.VALIDITY]:
        ints[Live.OUTSIDE] += 1
    if a > floats[LiveF.MAX_ACCELERATION]:
        floats[LiveF.MAX_ACCELERATION] = a
    ints[Live.HAS_ROWS] = 1
    fill_outputs(plan, geometry, rows, sec, nanosec)
    return OK


# -- the plan ------------------------------------------------------------------------------------
class OutputPlan:
    """The messages one sample fills and publishes, in publishing order, as `fill_outputs` reads them.

    `add(buffer, stamp_offset, xyz_offset, publish, kind, lane, column, index)`
    appends one; `publishers` are then `publish(buffer)` bound, in that order.
    Each buffer is pinned (a ctypes export: it cannot be resized or freed) for
    as long as the plan lives.
    """

    def __init__(self, geometry: Sequence[Sequence[float]]) -> None:
        self.geometry = np.ascontiguousarray(np.array(geometry, dtype=np.float64).reshape(-1, N_GEOMETRY))
        self._rows: list[tuple[int, int, int, int, int, int]] = []
        self._pins: list[Any] = []
        self.publishers: list[Callable[[], None]] = []
        self.plan = np.zeros((0, 6), dtype=np.int64)

    def add(self, buffer: bytearray, stamp_offset: int, xyz_offset: int, publish: Callable[[bytearray], None],
            kind: Fill, lane: int, column: int = 0, index: int = 0) -> None:
        if not (0 <= stamp_offset <= len(buffer) - 8 and 0 <= xyz_offset <= len(buffer) - 24):
            raise ValueError("an output slot lies outside its message")
        pin = (ctypes.c_char * len(buffer)).from_buffer(buffer)
        base = ctypes.addressof(pin)
        self._pins.append(pin)
        self._rows.append((int(kind), lane, column, index, base + stamp_offset, base + xyz_offset))
        self.plan = np.array(self._rows, dtype=np.int64).reshape(-1, 6)
        self.publishers.append(partial(publish, buffer))  # a C call per publish, no Python frame

    def fill(self, rows: np.ndarray, sec: int, nanosec: int) -> None:
        """Stamp and values of every message from output rows (N, N_OUT)."""
        fill_outputs(self.plan, self.geometry, rows, sec, nanosec)


def geometry_row(head0: Sequence[float], t1_0: Sequence[float], sternum0: Sequence[float],
                 d_ring: Sequence[float]) -> list[float]:
    """One lane's geometry row (G_* columns)."""
    return [*map(float, head0), *map(float, t1_0), *map(float, sternum0), *map(float, d_ring)]
