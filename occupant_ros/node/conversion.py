"""Vehicle messages -> model input: sensor_msgs/Imu (REP 145) and geometry_msgs/AccelStamped.

Also the reasons a message is dropped and the exception that carries them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from geometry_msgs.msg import AccelStamped
from sensor_msgs.msg import Imu

from ..errors import InputError
from . import serialized as cdr

NS_PER_S = 1_000_000_000

# reasons a message is dropped (diagnostics keys "rejected.<reason>")
REJECT_NON_FINITE = "non_finite"
REJECT_NO_DATA = "no_data"  # REP 145: covariance[0] == -1 means the field is not provided
REJECT_BAD_STAMP = "bad_stamp"
REJECT_NOT_INCREASING = "stamp_not_increasing"
REJECT_MODEL = "model_refused"  # Stepper raised SampleError (should not happen after the gate)
REJECT_UNDECODABLE = "undecodable"  # serialized bytes that are not a message of the input type
REJECT_REASONS = (REJECT_NON_FINITE, REJECT_NO_DATA, REJECT_BAD_STAMP, REJECT_NOT_INCREASING, REJECT_MODEL,
                  REJECT_UNDECODABLE)

class MessageRejected(InputError):
    """An input message is not integrated; the model state is unchanged."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time -> integer nanoseconds (exact)."""
    return _ns(stamp.sec, stamp.nanosec)


def _ns(sec: int, nanosec: int) -> int:
    if not 0 <= nanosec < NS_PER_S:
        raise MessageRejected(REJECT_BAD_STAMP, f"nanosec {nanosec} is not below 1e9")
    return int(sec) * NS_PER_S + int(nanosec)


def _deserialized(data: bytes, msg_type: Any) -> Any:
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


class ImuConverter:
    """sensor_msgs/Imu -> (stamp ns, ax, ay, yaw_rate) in the vehicle frame.

    REP 145: linear_acceleration is specific force f = a - g. Rotated into the
    (level) vehicle frame, g = (0, 0, -G) has no x/y part, so a_x, a_y are the
    rotated f_x, f_y; the z component (carrying +G) is not used by the model.
    """

    def __init__(self, rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        self.rotation = mounting_rotation(rpy)
        self.identity = all(float(v) == 0.0 for v in rpy)
        # only the rows the model needs: a_x, a_y from f; yaw rate from omega
        self._rx, self._ry, self._rz = (tuple(float(v) for v in row) for row in self.rotation)

    def convert(self, msg: Any) -> tuple[int, float, float, float]:
        """A sensor_msgs/Imu message object."""
        st, f, w = msg.header.stamp, msg.linear_acceleration, msg.angular_velocity
        return self._convert(st.sec, st.nanosec, msg.linear_acceleration_covariance[0],
                             msg.angular_velocity_covariance[0], f.x, f.y, f.z, w.x, w.y, w.z)

    def convert_serialized(self, data: bytes) -> tuple[int, float, float, float]:
        """A serialized Imu (as a raw subscription takes it); the same result as `convert` of the message."""
        fields = cdr.imu_fields(data)
        if fields is None:  # not little-endian CDR: rclpy deserializes it
            return self.convert(_deserialized(data, Imu))
        sec, nanosec, v = fields
        return self._convert(sec, nanosec, v[cdr.IMU_LA_COV0], v[cdr.IMU_AV_COV0], v[cdr.IMU_LA], v[cdr.IMU_LA + 1],
                             v[cdr.IMU_LA + 2], v[cdr.IMU_AV], v[cdr.IMU_AV + 1], v[cdr.IMU_AV + 2])

    def _convert(self, sec: int, nanosec: int, la_cov0: float, av_cov0: float, fx: float, fy: float, fz: float,
                 wx: float, wy: float, wz: float) -> tuple[int, float, float, float]:
        t_ns = _ns(sec, nanosec)
        if la_cov0 == -1.0:
            raise MessageRejected(REJECT_NO_DATA, "linear_acceleration not provided (covariance[0] = -1)")
        if av_cov0 == -1.0:
            raise MessageRejected(REJECT_NO_DATA, "angular_velocity not provided (covariance[0] = -1)")
        if self.identity:
            ax, ay = fx, fy
        else:
            rx, ry, rz = self._rx, self._ry, self._rz
            ax = rx[0] * fx + rx[1] * fy + rx[2] * fz
            ay = ry[0] * fx + ry[1] * fy + ry[2] * fz
            wz = rz[0] * wx + rz[1] * wy + rz[2] * wz
        if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(wz)):
            raise MessageRejected(REJECT_NON_FINITE, "acceleration or yaw rate is not a finite number")
        return t_ns, ax, ay, wz


def accel_fields(msg: Any) -> tuple[int, float, float, float]:
    """geometry_msgs/AccelStamped -> (stamp ns, ax, ay, yaw_acc); accelerations as given."""
    st, lin, ang = msg.header.stamp, msg.accel.linear, msg.accel.angular
    return _accel(st.sec, st.nanosec, lin.x, lin.y, ang.z)


def accel_fields_serialized(data: bytes) -> tuple[int, float, float, float]:
    """A serialized AccelStamped; the same result as `accel_fields` of the message."""
    fields = cdr.accel_fields(data)
    if fields is None:  # not little-endian CDR: rclpy deserializes it
        return accel_fields(_deserialized(data, AccelStamped))
    sec, nanosec, v = fields
    return _accel(sec, nanosec, v[0], v[1], v[5])


def _accel(sec: int, nanosec: int, ax: float, ay: float, wd: float) -> tuple[int, float, float, float]:
    t_ns = _ns(sec, nanosec)
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(wd)):
        raise MessageRejected(REJECT_NON_FINITE, "acceleration or yaw acceleration is not a finite number")
    return t_ns, ax, ay, wd
