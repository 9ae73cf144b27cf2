"""The node's output messages: serialized once and refilled per sample."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from geometry_msgs.msg import Point, PointStamped, Vector3Stamped, WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

import occupant_ros.topics as topics

from ..model import ModelConfig, Stepper, body_points, restraint_points
from . import _serialized as serialized

JOINT_NAMES = topics.JOINT_NAMES


def _xyz_setter(target: Any) -> Callable[[Sequence[float]], None]:
    def set_xyz(v: Sequence[float]) -> None:
        target.x, target.y, target.z = v

    return set_xyz


def vector_output(frame_id: str) -> serialized.StampedXYZ:
    """Vector3Stamped as bytes: a displacement is a free vector (tf2 rotates it, never offsets it)."""
    msg = Vector3Stamped()
    msg.header.frame_id = frame_id
    return serialized.StampedXYZ(msg, _xyz_setter(msg.vector))


def point_output(frame_id: str) -> serialized.StampedXYZ:
    """PointStamped as bytes: a position relative to the sensor point, axes of the vehicle frame."""
    msg = PointStamped()
    msg.header.frame_id = frame_id
    return serialized.StampedXYZ(msg, _xyz_setter(msg.point))


def belt_output(frame_id: str) -> serialized.StampedXYZ:
    """WrenchStamped as bytes: the force is the shoulder belt's pull on the sternum (sample_path.Fill.BELT);
    torque = 0 (a point force at the sternum)."""
    msg = WrenchStamped()
    msg.header.frame_id = frame_id
    return serialized.StampedXYZ(msg, _xyz_setter(msg.wrench.force))


def joint_output(frame_id: str) -> serialized.StampedXYZ:
    """JointState as bytes: the three joints (names fixed), their positions [rad] (theta1, phi, theta2) as
    the three values; no velocity, no effort."""
    msg = JointState()
    msg.header.frame_id = frame_id
    msg.name = list(JOINT_NAMES)

    def set_position(v: Sequence[float]) -> None:
        msg.position = [float(x) for x in v]

    return serialized.StampedXYZ(msg, set_position)


@dataclass(frozen=True)
class LaneGeometry:
    """One lane to draw and place: its configuration, fixed belt points and pre-manoeuvre body points [m].

    Vehicle frame with the sensor point at the origin (where the model's input
    accelerations act and ``sensor_to_hip`` starts). A position is the
    pre-manoeuvre point plus the published displacement.
    """

    name: str
    config: ModelConfig
    hip: np.ndarray
    d_ring: np.ndarray
    buckle: np.ndarray
    head0: tuple[float, float, float]
    t1_0: tuple[float, float, float]
    sternum0: tuple[float, float, float]

    @classmethod
    def from_config(cls, name: str, cfg: ModelConfig, q0: np.ndarray | None = None) -> LaneGeometry:
        """q0: the pre-manoeuvre coordinates (Stepper.initial_q row); default the configured posture."""
        fixed = restraint_points(cfg)
        if q0 is None:
            q0 = np.array([cfg.posture.theta1, cfg.posture.phi, cfg.posture.theta2])
        body = body_points(cfg, np.asarray(q0, dtype=float))
        return cls(name, cfg, body.hip, fixed.d_ring, fixed.buckle, tuple(body.head.tolist()),
                   tuple(body.t1.tolist()), tuple(body.sternum.tolist()))

    @classmethod
    def of_stepper(cls, names: Sequence[str], stepper: Stepper) -> list[LaneGeometry]:
        """One per lane of a Stepper built from one config per lane, placed at its static equilibrium."""
        return [cls.from_config(n, c, q) for n, c, q in zip(names, stepper.configs, stepper.initial_q)]


def _set(p: Point, v: np.ndarray) -> None:
    p.x, p.y, p.z = v.tolist()


class MarkerMessage:
    """A MarkerArray as bytes: rods (hip-T1-head), head sphere, belt (D-ring-sternum-buckle) per lane; ns = set name.

    Serialized once per geometry and frame; `fill` writes the stamps and the
    moving points into the bytes (see serialized.Template). Converting a
    MarkerArray object for publishing costs about 0.1 ms of Python and C per
    lane, which the sample that carries the markers would wait for.
    """

    def __init__(self, frame_id: str, lanes: Sequence[LaneGeometry]) -> None:
        self.lanes = list(lanes)
        self.msg = MarkerArray()
        for g in self.lanes:
            rods, sphere, belt = (_marker(g.name, style) for style in (topics.MARKER_RODS, topics.MARKER_HEAD,
                                                                       topics.MARKER_BELT))
            rods.points = [Point(), Point(), Point()]
            _set(rods.points[0], g.hip)
            sphere.scale.y = sphere.scale.z = sphere.scale.x
            belt.points = [Point(), Point(), Point()]
            _set(belt.points[0], g.d_ring)
            _set(belt.points[2], g.buckle)
            for m in (rods, sphere, belt):
                m.pose.orientation.w = 1.0
                self.msg.markers.append(m)
        self.set_frame(frame_id)

    def set_frame(self, frame_id: str) -> None:
        """Relabel the markers (serializes the template again)."""
        for m in self.msg.markers:
            m.header.frame_id = frame_id
        slots: list[serialized.Slot] = []
        ms = self.msg.markers
        for i in range(len(self.lanes)):
            rods, sphere, belt = ms[3 * i], ms[3 * i + 1], ms[3 * i + 2]
            slots += [(serialized.STAMP, _stamp_setter(m)) for m in (rods, sphere, belt)]
            # in fill's order: T1, head (rods), head (sphere), sternum (belt)
            slots += [(serialized.XYZ, _point_setter(p))
                      for p in (rods.points[1], rods.points[2], sphere.pose.position, belt.points[1])]
        self.template = serialized.Template(self.msg, slots)

    def fill(self, sec: int, nanosec: int, q: Sequence[Sequence[float]]) -> bytes:
        """q: per lane (in the order of the geometry) its coordinates (theta1, phi, theta2) [rad], (lanes, 3)."""
        t = self.template
        t.set_stamps(sec, nanosec)
        for i, g in enumerate(self.lanes):
            body = body_points(g.config, q[i])
            t1, head, sternum = body.t1.tolist(), body.head.tolist(), body.sternum.tolist()
            for k, v in enumerate((t1, head, head, sternum)):
                t.set_xyz(4 * i + k, v[0], v[1], v[2])
        return t.data()


def _marker(ns: str, style: tuple) -> Marker:
    """A Marker of one lane in one of the styles of occupant_ros.topics."""
    marker_id, kind, scale, (r, g, b, a) = style
    m = Marker(ns=ns, id=marker_id, type=kind, action=topics.MARKER_ADD)
    m.scale.x = scale
    m.color = ColorRGBA(r=r, g=g, b=b, a=a)
    return m


def _stamp_setter(m: Marker) -> Callable[[Sequence[int]], None]:
    def set_stamp(v: Sequence[int]) -> None:
        m.header.stamp.sec, m.header.stamp.nanosec = v
    return set_stamp


def _point_setter(p: Point) -> Callable[[Sequence[float]], None]:
    def set_point(v: Sequence[float]) -> None:
        p.x, p.y, p.z = v
    return set_point
