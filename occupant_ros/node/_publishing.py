"""The node's outputs: the publishers and serialized messages of the prediction, the markers and the
diagnostics, the output plan the compiled sample path fills, and the publishing of one sample.

`Outputs` is built by `configured.Configured` from the settings and the
stepper's geometry, follows parameter changes (`update`) and is released with
it (`destroy`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

import occupant_ros.topics as topics

from ..model import Out, Stepper
from . import _conversion as conversion
from . import _live as live
from . import _messages as messages
from . import _parameters as P
from . import _sample_path as sample_path
from . import _serialized as serialized
from . import warmup

# Outputs: reliable, 1000 deep, so a reliable subscriber (recorder, test) gets every sample.
OUTPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.RELIABLE)
# joint_states is private (~/joint_states): the relative topic is a vehicle's robot_state_publisher's
JOINT_STATES_TOPIC = topics.JOINT_STATES_TOPIC
# the message class of each type name in occupant_ros.topics
MESSAGE_CLASSES = {topics.VECTOR3_STAMPED: Vector3Stamped, topics.POINT_STAMPED: PointStamped,
                   topics.WRENCH_STAMPED: WrenchStamped}
# output-row columns as plain ints
_THETA1, _THETA2 = int(Out.THETA1), int(Out.THETA2)
_HEAD_X, _T1_X, _CHEST_X = int(Out.HEAD_X), int(Out.T1_X), int(Out.CHEST_X)

# one output message: the serialized message, its publish call, what it holds (sample_path.Fill),
# the Out column of its values and, for a position, where the pre-manoeuvre point is in the geometry row
Output = tuple[serialized.StampedXYZ, Callable[[bytearray], None], sample_path.Fill, int, int]


class LaneOutputs:
    """Publishers and serialized messages of one named output group (a parameter set or the top level).

    `full`: also the chest displacement and the head and T1 positions. Family mode leaves them out
    per set: every publish costs CPU and latency of the 1 ms a sample has, and a family has seven sets.
    """

    def __init__(self, node: Node, prefix: str, frames: tuple[str, str], geometry: messages.LaneGeometry,
                 full: bool = True) -> None:
        self.geometry = geometry
        self.head_pub, self.t1_pub, self.belt_pub = (
            node.create_publisher(MESSAGE_CLASSES[type_name], prefix + name, OUTPUT_QOS)
            for name, type_name in topics.LANE_TOPICS.items())
        self.full = full
        if full:
            self.chest_pub, self.head_pos_pub, self.t1_pos_pub = (
                node.create_publisher(MESSAGE_CLASSES[type_name], prefix + name, OUTPUT_QOS)
                for name, type_name in topics.FULL_TOPICS.items())
        self.outputs: list[Output] = []
        self.set_frame(frames)

    def set_frame(self, frames: tuple[str, str]) -> None:
        """frames: (frame_id of the vectors, position_frame_id of the positions)."""
        frame_id, position_frame_id = frames
        raw, F = serialized.raw_publisher, sample_path.Fill
        # in publishing order
        self.outputs = [
            (messages.vector_output(frame_id), raw(self.head_pub), F.VALUES, _HEAD_X, 0),
            (messages.vector_output(frame_id), raw(self.t1_pub), F.VALUES, _T1_X, 0),
            (messages.belt_output(frame_id), raw(self.belt_pub), F.BELT, 0, 0)]
        if self.full:
            self.outputs += [
                (messages.vector_output(frame_id), raw(self.chest_pub), F.VALUES, _CHEST_X, 0),
                (messages.point_output(position_frame_id), raw(self.head_pos_pub), F.POSITION, _HEAD_X,
                 sample_path.G_HEAD0),
                (messages.point_output(position_frame_id), raw(self.t1_pos_pub), F.POSITION, _T1_X,
                 sample_path.G_T1_0)]

    def destroy(self, node: Node) -> None:
        pubs = [self.head_pub, self.t1_pub, self.belt_pub]
        if self.full:
            pubs += [self.chest_pub, self.head_pos_pub, self.t1_pos_pub]
        for pub in pubs:
            node.destroy_publisher(pub)


def frames(s: P.NodeSettings) -> tuple[str, str]:
    return s.frame_id, s.position_frame_id


class Outputs:
    """Every publisher of a configured node: the lanes' outputs, family mode's envelope, ~/joint_states
    (single set), the markers and /diagnostics; the output plan over them (`bind`) and their publishing.

    ~/joint_states is a single-set output (one posture): family mode does not create it.
    """

    def __init__(self, node: Node, s: P.NodeSettings, stepper: Stepper) -> None:
        self.node = node
        self.geometry = messages.LaneGeometry.of_stepper(s.set_names, stepper)
        self.markers = messages.MarkerMessage(s.position_frame_id, self.geometry)
        self.lanes: list[LaneOutputs] = []
        # family mode's envelope outputs, in publishing order: (body, min|max) -> (publisher, message)
        self.env: dict[tuple[str, str], tuple[Any, serialized.StampedXYZ]] = {}
        self.joint_pub: Any = None  # ~/joint_states' publisher, single-set mode only
        self._joint: Callable[[bytearray], None] | None = None
        self.joint_msg = messages.joint_output(s.frame_id)
        self._create_for(s)
        self.plan: sample_path.OutputPlan | None = None
        self._every: list[Callable[[], None]] = []  # publishes every sample, in order
        self._joint_publish: Callable[[], None] | None = None  # joint_states when rate-limited
        self._last_marker_ns: int | None = None
        self._last_joint_ns: int | None = None
        self.marker_pub = node.create_publisher(MarkerArray, topics.MARKERS_TOPIC, MARKER_QOS)
        self._marker = serialized.raw_publisher(self.marker_pub)
        self.diag_pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.diagnostics = serialized.raw_publisher(self.diag_pub)  # serialized here, padding zeroed

    def _destroy_prediction(self) -> None:
        node = self.node
        for out in self.lanes:
            out.destroy(node)
        for pub, _ in self.env.values():
            node.destroy_publisher(pub)
        self.lanes, self.env = [], {}

    def _create_for(self, s: P.NodeSettings) -> None:
        """(Re)create the prediction's publishers for single-set or family mode."""
        node = self.node
        self._destroy_prediction()
        if s.family and self.joint_pub is not None:
            node.destroy_publisher(self.joint_pub)
            self.joint_pub = self._joint = None
        elif not s.family and self.joint_pub is None:
            self.joint_pub = node.create_publisher(JointState, JOINT_STATES_TOPIC, OUTPUT_QOS)
            self._joint = serialized.raw_publisher(self.joint_pub)
        if s.family:
            self.lanes = [LaneOutputs(node, f"{name}/", frames(s), g, full=False)
                          for name, g in zip(s.family, self.geometry)]
            self.env = {
                key: (node.create_publisher(Vector3Stamped, name, OUTPUT_QOS), messages.vector_output(s.frame_id))
                for key, name in topics.ENVELOPE_TOPICS.items()
            }
        else:
            self.lanes = [LaneOutputs(node, "", frames(s), self.geometry[0])]

    def update(self, new: P.NodeSettings, old: P.NodeSettings, stepper: Stepper | None) -> None:
        """Follow a parameter change (stepper: the new model's, None if it stays); `bind` again after it."""
        if stepper is not None:
            self.geometry = messages.LaneGeometry.of_stepper(new.set_names, stepper)
            self.markers = messages.MarkerMessage(new.position_frame_id, self.geometry)
        if new.family != old.family:
            self._create_for(new)
        elif stepper is not None or frames(new) != frames(old):
            for lane, g in zip(self.lanes, self.geometry):
                lane.geometry = g
                lane.set_frame(frames(new))
            self.env = {key: (pub, messages.vector_output(new.frame_id)) for key, (pub, _) in self.env.items()}
        if new.frame_id != old.frame_id:
            self.joint_msg = messages.joint_output(new.frame_id)
        if new.position_frame_id != old.position_frame_id:
            self.markers.set_frame(new.position_frame_id)

    def bind(self, lm: live.LiveModel, s: P.NodeSettings) -> None:
        """The output plan over the current outputs, bound to the live model's compiled sample path.

        Called whenever the outputs or the stepper change, under the lock (or before the input thread
        runs): the plan holds the publish calls, and the input thread must not publish through a
        destroyed publisher.
        """
        F = sample_path.Fill
        plan = warmup.output_plan(self.geometry)
        for lane_index, lane in enumerate(self.lanes):
            for msg, publish, kind, column, index in lane.outputs:
                plan.add(msg.buffer, msg.stamp_offset, msg.xyz_offset, publish, kind, lane_index, column, index)
        first = {"head": _HEAD_X, "t1": _T1_X}
        for (body, bound), (pub, msg) in self.env.items():
            plan.add(msg.buffer, msg.stamp_offset, msg.xyz_offset, serialized.raw_publisher(pub),
                     F.MIN if bound == "min" else F.MAX, 0, first[body])
        self._every = list(plan.publishers)
        self._joint_publish = None
        if not self.env:  # single set: joint_states, every sample or when due
            assert self._joint is not None
            plan.add(self.joint_msg.buffer, self.joint_msg.stamp_offset, self.joint_msg.xyz_offset, self._joint,
                     F.VALUES, 0, _THETA1)
            if s.joint_state_rate == P.EVERY_SAMPLE:
                self._every.append(plan.publishers[-1])
            else:
                self._joint_publish = plan.publishers[-1]
        self.plan = plan
        lm.bind(plan.plan, plan.geometry)
        # load (or compile) the compiled calls now, not on the first samples: a compile takes seconds, a
        # burst of late messages. The buffers are filled again before any publish.
        lm.warm()
        plan.fill(lm.rows, 0, 0)

    def publish_sample(self, s: P.NodeSettings, t_ns: int) -> None:
        """The filled prediction of the sample at t_ns: every sample's outputs, joint_states when due."""
        for publish in self._every:
            publish()
        if self._joint_publish is not None and topics.due(s.joint_state_rate, self._last_joint_ns, t_ns):
            self._last_joint_ns = t_ns
            self._joint_publish()

    def publish_markers(self, s: P.NodeSettings, t_ns: int, rows: Any) -> None:
        """The markers of the output rows at t_ns, at most marker_rate on the input time axis."""
        rate = s.marker_rate
        if rate > 0.0 and topics.due(rate, self._last_marker_ns, t_ns):
            self._last_marker_ns = t_ns
            sec, nanosec = divmod(t_ns, conversion.NS_PER_S)
            self._marker(self.markers.fill(sec, nanosec, rows[:, _THETA1:_THETA2 + 1].tolist()))

    def destroy(self) -> None:
        node = self.node
        self._destroy_prediction()
        if self.joint_pub is not None:
            node.destroy_publisher(self.joint_pub)
            self.joint_pub = self._joint = None
        for pub in (self.marker_pub, self.diag_pub):
            node.destroy_publisher(pub)
        self.plan, self._every, self._joint_publish = None, [], None
