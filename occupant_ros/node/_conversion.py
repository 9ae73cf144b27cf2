"""Vehicle messages -> model input: sensor_msgs/Imu (REP 145) and geometry_msgs/AccelStamped.

The rules are compiled functions, the only implementation, called for every
message: `read_imu` / `read_accel` read stamp and fields from little-endian CDR
bytes, `stamp_ns` applies the nanosec bound, `imu_sample` REP 145's "not
provided", the mounting rotation and finiteness, `accel_sample` finiteness.
Bytes the readers do not take (another encapsulation, shorter than the type's
layout) are deserialized by rclpy, and the message's fields go through the same
rules. A rule's outcome is a reason code: 0 (taken) or a position in
REJECT_REASONS plus one. The node's sample path calls the rules from compiled
code; `message_sample`, `decoded_sample` and `serialized_sample` are the Python
entry points. Also the exception that carries a reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from geometry_msgs.msg import AccelStamped
from numba import njit, types
from numba.extending import intrinsic
from sensor_msgs.msg import Imu

from ..errors import InputError
from . import _serialized as cdr

NS_PER_S = 1_000_000_000
# the node's rules compile with these options (numba's on-disk cache; numpy's error model: no exceptions)
compiled = njit(cache=True, nogil=False, error_model="numpy")

# reasons a message is dropped (diagnostics keys "rejected.<reason>")
REJECT_NON_FINITE = "non_finite"
REJECT_NO_DATA = "no_data"  # REP 145: covariance[0] == -1 means the field is not provided
REJECT_BAD_STAMP = "bad_stamp"
REJECT_NOT_INCREASING = "stamp_not_increasing"
REJECT_MODEL = "model_refused"  # the stepper's sample checks refused it (should not happen after the gate)
REJECT_UNDECODABLE = "undecodable"  # serialized bytes that are not a message of the input type
REJECT_REASONS = (REJECT_NON_FINITE, REJECT_NO_DATA, REJECT_BAD_STAMP, REJECT_NOT_INCREASING, REJECT_MODEL,
                  REJECT_UNDECODABLE)
# the reasons as the compiled rules return them: REJECT_REASONS[code - 1]; 0 is none
NON_FINITE, NO_DATA, BAD_STAMP, NOT_INCREASING, MODEL_REFUSED, UNDECODABLE = range(1, len(REJECT_REASONS) + 1)
UNREAD = -1  # the byte readers' outcome for bytes they do not take: rclpy deserializes them
_IMU_AV, _IMU_AV_COV0 = cdr.IMU_ANGULAR, cdr.IMU_ANGULAR + 24  # byte offsets after the header
_IMU_LA, _IMU_LA_COV0 = cdr.IMU_ANGULAR + 96, cdr.IMU_ANGULAR + 120


def reason(code: int) -> str:
    """The REJECT_* name of a reason code."""
    return REJECT_REASONS[code - 1]


class MessageRejected(InputError):
    """An input message is not integrated; the model state is unchanged."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


# -- reading little-endian CDR -------------------------------------------------------------------
@intrinsic
def _f64_from_bits(typingctx: Any, bits: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.bitcast(args[0], context.get_value_type(types.float64))
    return types.float64(types.uint64), codegen


@compiled
def _u32(data: Any, at: int) -> int:
    return np.int64(data[at]) | (np.int64(data[at + 1]) << 8) | (np.int64(data[at + 2]) << 16) | \
        (np.int64(data[at + 3]) << 24)


@compiled
def _f64(data: Any, at: int) -> float:
    bits = np.uint64(0)
    for k in range(8):
        bits |= np.uint64(data[at + k]) << np.uint64(8 * k)
    return _f64_from_bits(bits)


@compiled
def _header(data: Any, tail: int) -> tuple[bool, int, int, int]:
    """(taken, sec, nanosec, offset of the first 8-aligned field after the header).

    Taken: little-endian CDR (`00 01`) with `tail` bytes after the header.
    """
    n = len(data)
    if n < cdr.PAYLOAD + 12 or data[0] != 0 or data[1] != 1:
        return False, 0, 0, 0
    sec = _u32(data, 4)
    sec = sec - (np.int64(1) << 32) if sec >= (np.int64(1) << 31) else sec  # int32
    o = cdr.PAYLOAD + ((12 + _u32(data, 12) + 7) & ~np.int64(7))
    return n >= o + tail, sec, _u32(data, 8), o


@compiled
def read_imu(data: Any) -> tuple[bool, int, int, float, float, float, float, float, float, float, float]:
    """Serialized Imu -> (taken, sec, nanosec, linear_acceleration_covariance[0],
    angular_velocity_covariance[0], linear_acceleration x, y, z, angular_velocity x, y, z)."""
    ok, sec, nanosec, o = _header(data, cdr.IMU_TAIL)
    if not ok:
        return False, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return (True, sec, nanosec, _f64(data, o + _IMU_LA_COV0), _f64(data, o + _IMU_AV_COV0),
            _f64(data, o + _IMU_LA), _f64(data, o + _IMU_LA + 8), _f64(data, o + _IMU_LA + 16),
            _f64(data, o + _IMU_AV), _f64(data, o + _IMU_AV + 8), _f64(data, o + _IMU_AV + 16))


@compiled
def read_accel(data: Any) -> tuple[bool, int, int, float, float, float]:
    """Serialized AccelStamped -> (taken, sec, nanosec, accel.linear.x, .y, accel.angular.z)."""
    ok, sec, nanosec, o = _header(data, cdr.ACCEL_TAIL)
    if not ok:
        return False, 0, 0, 0.0, 0.0, 0.0
    return True, sec, nanosec, _f64(data, o), _f64(data, o + 8), _f64(data, o + 40)


# -- the rules -----------------------------------------------------------------------------------
@compiled
def stamp_ns(sec: int, nanosec: int) -> tuple[int, int]:
    """(code, stamp in integer nanoseconds); BAD_STAMP unless 0 <= nanosec < 1e9."""
    if not 0 <= nanosec < NS_PER_S:
        return BAD_STAMP, 0
    return 0, sec * NS_PER_S + nanosec


@compiled
def imu_sample(mount: np.ndarray, sec: int, nanosec: int, la_cov0: float, av_cov0: float, fx: float, fy: float,
               fz: float, wx: float, wy: float, wz: float) -> tuple[int, int, float, float, float]:
    """Imu fields -> (code, t_ns, ax, ay, yaw_rate) in the vehicle frame.

    REP 145: linear_acceleration is specific force f = a - g. Rotated into the
    (level) vehicle frame, g = (0, 0, -G) has no x/y part, so a_x, a_y are the
    rotated f_x, f_y; the z component (carrying +G) is not used by the model.
    mount: [identity flag, the mounting rotation's rows]; level mounting passes
    f_x, f_y and w_z through untouched.
    """
    code, t_ns = stamp_ns(sec, nanosec)
    if code == 0 and (la_cov0 == -1.0 or av_cov0 == -1.0):
        code = NO_DATA
    if code:
        return code, t_ns, 0.0, 0.0, 0.0
    if mount[0] != 0.0:
        ax, ay, third = fx, fy, wz
    else:
        r = mount[1:]
        ax = r[0] * fx + r[1] * fy + r[2] * fz
        ay = r[3] * fx + r[4] * fy + r[5] * fz
        third = r[6] * wx + r[7] * wy + r[8] * wz
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(third)):
        return NON_FINITE, t_ns, 0.0, 0.0, 0.0
    return 0, t_ns, ax, ay, third


@compiled
def accel_sample(sec: int, nanosec: int, ax: float, ay: float, yaw_acc: float) -> tuple[int, int, float, float, float]:
    """AccelStamped fields -> (code, t_ns, ax, ay, yaw_acc), accelerations as given."""
    code, t_ns = stamp_ns(sec, nanosec)
    if code == 0 and not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(yaw_acc)):
        code = NON_FINITE
    if code:
        return code, t_ns, 0.0, 0.0, 0.0
    return 0, t_ns, ax, ay, yaw_acc


@compiled
def imu_from_bytes(mount: np.ndarray, data: Any) -> tuple[int, int, float, float, float]:
    """`imu_sample` of serialized bytes; code UNREAD when `read_imu` does not take them."""
    ok, sec, nanosec, la0, av0, fx, fy, fz, wx, wy, wz = read_imu(data)
    if not ok:
        return UNREAD, 0, 0.0, 0.0, 0.0
    return imu_sample(mount, sec, nanosec, la0, av0, fx, fy, fz, wx, wy, wz)


@compiled
def accel_from_bytes(data: Any) -> tuple[int, int, float, float, float]:
    """`accel_sample` of serialized bytes; code UNREAD when `read_accel` does not take them."""
    ok, sec, nanosec, ax, ay, wd = read_accel(data)
    if not ok:
        return UNREAD, 0, 0.0, 0.0, 0.0
    return accel_sample(sec, nanosec, ax, ay, wd)


# -- messages rclpy decodes -----------------------------------------------------------------------
def deserialized(data: bytes, msg_type: Any) -> Any:
    """rclpy's deserialization of bytes the readers do not take; bytes it refuses are rejected."""
    try:
        return cdr.deserialize(data, msg_type)
    except Exception as exc:  # rclpy raises RMWError (Fast CDR's exception) for malformed bytes
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise MessageRejected(REJECT_UNDECODABLE,
                              f"not a serialized {msg_type.__name__} ({len(data)} bytes): {detail}") from None


def mounting_rotation(rpy: Sequence[float]) -> np.ndarray:
    """R (3, 3) taking IMU-frame vectors to the vehicle frame; rpy = fixed-axis X-Y-Z [rad]."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def mounting(rpy: Sequence[float]) -> np.ndarray:
    """`imu_sample`'s mount argument (10,): 1 if the IMU is mounted level (rpy all 0), else 0; R's rows."""
    identity = all(float(v) == 0.0 for v in rpy)
    return np.concatenate(([1.0 if identity else 0.0], mounting_rotation(rpy).ravel()))


def imu_fields(msg: Any) -> tuple[int, int, float, float, float, float, float, float, float, float]:
    """An Imu message object's fields in `imu_sample`'s order (after mount)."""
    st, f, w = msg.header.stamp, msg.linear_acceleration, msg.angular_velocity
    return (int(st.sec), int(st.nanosec), float(msg.linear_acceleration_covariance[0]),
            float(msg.angular_velocity_covariance[0]), f.x, f.y, f.z, w.x, w.y, w.z)


def accel_fields(msg: Any) -> tuple[int, int, float, float, float]:
    """An AccelStamped message object's fields in `accel_sample`'s order."""
    st, lin, ang = msg.header.stamp, msg.accel.linear, msg.accel.angular
    return int(st.sec), int(st.nanosec), lin.x, lin.y, ang.z


Converted = tuple[int, int, float, float, float]  # the rules' (code, t_ns, ax, ay, yaw rate or acceleration)


def message_sample(msg: Any, mount: np.ndarray) -> Converted:
    """An Imu or AccelStamped message object through `imu_sample` / `accel_sample`."""
    if isinstance(msg, AccelStamped):
        return accel_sample(*accel_fields(msg))
    return imu_sample(mount, *imu_fields(msg))


def decoded_sample(data: bytes, msg_type: Any, mount: np.ndarray) -> Converted:
    """Bytes the readers do not take: rclpy deserializes them (else UNDECODABLE), then `message_sample`."""
    try:
        return message_sample(deserialized(data, msg_type), mount)
    except MessageRejected:
        return UNDECODABLE, 0, 0.0, 0.0, 0.0


def serialized_sample(data: bytes, msg_type: Any, mount: np.ndarray) -> Converted:
    """Serialized bytes as the node converts them: the compiled reader, else rclpy (`decoded_sample`)."""
    got = imu_from_bytes(mount, data) if msg_type is Imu else accel_from_bytes(data)
    return decoded_sample(data, msg_type, mount) if got[0] == UNREAD else got
