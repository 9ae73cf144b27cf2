"""The node's output messages, built once and refilled per sample (publish serialises at once)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PointStamped, Vector3Stamped
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ..model import ModelConfig, body_points, restraint_points

JOINT_NAMES = ("theta1", "phi", "theta2")

def envelope(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Component-wise (min, max) over lanes of (N, 3)."""
    return values.min(axis=0), values.max(axis=0)


class PointMessage:
    """A reused PointStamped (publish serialises at once, so reuse is safe and saves allocations)."""

    def __init__(self, frame_id: str) -> None:
        self.msg = PointStamped()
        self.msg.header.frame_id = frame_id

    def fill(self, stamp: Time, xyz: Sequence[float]) -> PointStamped:
        """xyz: three Python floats (ndarray.tolist() is cheaper than float() per element)."""
        m = self.msg
        m.header.stamp = stamp
        p = m.point
        p.x, p.y, p.z = xyz
        return m


class BeltMessage:
    """Vector3Stamped: x = belt tension [N]; y, z = 0 (ERR part on its own in diagnostics)."""

    def __init__(self, frame_id: str) -> None:
        self.msg = Vector3Stamped()
        self.msg.header.frame_id = frame_id

    def fill(self, stamp: Time, tension: float) -> Vector3Stamped:
        self.msg.header.stamp = stamp
        self.msg.vector.x = float(tension)
        return self.msg


class JointMessage:
    def __init__(self, frame_id: str) -> None:
        self.msg = JointState()
        self.msg.header.frame_id = frame_id
        self.msg.name = list(JOINT_NAMES)

    def fill(self, stamp: Time, q: np.ndarray) -> JointState:
        self.msg.header.stamp = stamp
        self.msg.position = [float(q[0]), float(q[1]), float(q[2])]
        return self.msg


@dataclass(frozen=True)
class LaneGeometry:
    """One lane to draw: its configuration and fixed belt points [m], vehicle frame with the sensor at the origin."""

    name: str
    config: ModelConfig
    hip: np.ndarray
    d_ring: np.ndarray
    buckle: np.ndarray

    @classmethod
    def from_config(cls, name: str, cfg: ModelConfig) -> LaneGeometry:
        fixed = restraint_points(cfg)
        hip = body_points(cfg, np.array([cfg.posture.theta1, cfg.posture.phi, cfg.posture.theta2])).hip
        return cls(name, cfg, hip, fixed.d_ring, fixed.buckle)


def _set(p: Point, v: np.ndarray) -> None:
    p.x, p.y, p.z = v.tolist()


class MarkerMessage:
    """A reused MarkerArray: rods (hip-T1-head), head sphere, belt (D-ring-sternum-buckle) per lane; ns = set name.

    Built once per geometry; `fill` moves the points in place. Constructing
    Marker messages costs a few hundred µs, which at 30 Hz would delay the
    following input samples.
    """

    def __init__(self, frame_id: str, lanes: Sequence[LaneGeometry]) -> None:
        self.lanes = list(lanes)
        self.msg = MarkerArray()
        for g in self.lanes:
            base = dict(ns=g.name, action=Marker.ADD)
            rods = Marker(id=0, type=Marker.LINE_STRIP, **base)
            rods.scale.x = 0.02
            rods.color = ColorRGBA(r=0.2, g=0.4, b=1.0, a=1.0)
            rods.points = [Point(), Point(), Point()]
            _set(rods.points[0], g.hip)
            sphere = Marker(id=1, type=Marker.SPHERE, **base)
            sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.16  # assumed head size [m]
            sphere.color = ColorRGBA(r=1.0, g=0.8, b=0.6, a=0.8)
            belt = Marker(id=2, type=Marker.LINE_STRIP, **base)
            belt.scale.x = 0.01
            belt.color = ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0)
            belt.points = [Point(), Point(), Point()]
            _set(belt.points[0], g.d_ring)
            _set(belt.points[2], g.buckle)
            for m in (rods, sphere, belt):
                m.header.frame_id = frame_id
                m.pose.orientation.w = 1.0
                self.msg.markers.append(m)

    def set_frame(self, frame_id: str) -> None:
        for m in self.msg.markers:
            m.header.frame_id = frame_id

    def fill(self, stamp: Time, q: np.ndarray) -> MarkerArray:
        """q: (lanes, 3) generalized coordinates [rad], lanes in the order of the geometry."""
        ms = self.msg.markers
        for i, g in enumerate(self.lanes):
            body = body_points(g.config, q[i])
            rods, sphere, belt = ms[3 * i], ms[3 * i + 1], ms[3 * i + 2]
            _set(rods.points[1], body.t1)
            _set(rods.points[2], body.head)
            _set(sphere.pose.position, body.head)
            _set(belt.points[1], body.sternum)
            for m in (rods, sphere, belt):
                m.header.stamp = stamp
        return self.msg
