"""The prediction's topics, their message types and the markers' look: one definition that the
node's publishers and `occupant replay --output-bag` both use.

Names are relative to the node's namespace (`~/` to the node's own name), as the node creates them.
"""

from __future__ import annotations

from collections.abc import Sequence

NODE_NAME = "occupant_node"
VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
JOINT_STATE = "sensor_msgs/msg/JointState"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"

# The node's default frames: the vectors' frame_id (REP 105's vehicle frame) and the positions' and
# markers' position_frame_id (the sensor point with frame_id's axes, urdf/occupant.urdf's root link).
FRAME_ID = "base_link"
POSITION_FRAME_ID = "occupant_base"
# what places position_frame_id in frame_id: a static transform (the launch file's static_transform_publisher,
# or the prediction bag's own), transient local as tf2's static broadcasters offer it
TF_STATIC_TOPIC = "/tf_static"

# per output group (the top level, or one set in family mode), in publishing order: name -> type
LANE_TOPICS: dict[str, str] = {
    "head_displacement": VECTOR3_STAMPED,  # displacement from the pre-manoeuvre posture [m], a free vector
    "t1_displacement": VECTOR3_STAMPED,
    "belt_force": WRENCH_STAMPED,  # force = the shoulder belt's pull on the sternum [N], torque 0
}
# the top level only (family mode leaves them out per set)
FULL_TOPICS: dict[str, str] = {
    "chest_displacement": VECTOR3_STAMPED,
    "head_position": POINT_STAMPED,  # pre-manoeuvre point + displacement [m]
    "t1_position": POINT_STAMPED,
}
# family mode: per axis the smallest and largest displacement over the sets
ENVELOPE_TOPICS: dict[tuple[str, str], str] = {
    (body, bound): f"family/{body}_displacement/{bound}" for body in ("head", "t1") for bound in ("min", "max")
}
JOINT_STATES_TOPIC = "~/joint_states"  # private: a vehicle's robot_state_publisher has the relative name
# prefixed, so they cannot clash with a vehicle model's joints in a shared robot_state_publisher
JOINT_NAMES = ("occupant_theta1", "occupant_phi", "occupant_theta2")  # positions [rad]: theta1, phi, theta2
MARKERS_TOPIC = "markers"
DIAGNOSTICS_TOPIC = "/diagnostics"
DEFAULT_MARKER_RATE = 30.0  # Hz on the input time axis: enough for RViz and Foxglove, markers are heavy messages

# The markers of one lane (ns = its set name): (id, Marker type, scale x [m], colour r, g, b, a).
# Rods hip-T1-head (LINE_STRIP), the head (SPHERE, an assumed head size), the belt D-ring-sternum-buckle.
MARKER_LINE_STRIP, MARKER_SPHERE, MARKER_ADD = 4, 2, 0  # visualization_msgs/Marker constants
MARKER_RODS = (0, MARKER_LINE_STRIP, 0.02, (0.2, 0.4, 1.0, 1.0))
MARKER_HEAD = (1, MARKER_SPHERE, 0.16, (1.0, 0.8, 0.6, 0.8))
MARKER_BELT = (2, MARKER_LINE_STRIP, 0.01, (0.1, 0.1, 0.1, 1.0))


def due(rate_hz: float, last_ns: int | None, t_ns: int) -> bool:
    """A rate-limited output (markers, thinned joint_states) is due at stamp t_ns [ns]: a period 1/rate_hz
    on the input time axis has passed since the last one (or there was none, or the stamps went back)."""
    return last_ns is None or t_ns - last_ns >= 1_000_000_000 / rate_hz or t_ns < last_ns


def prediction_topics(sets: Sequence[str], node_name: str = NODE_NAME) -> dict[str, str]:
    """Every topic the node publishes a prediction on (not /diagnostics), relative to its namespace,
    with its type: one set publishes LANE_TOPICS, FULL_TOPICS and joint_states at the top level;
    several (family mode) LANE_TOPICS under `<set>/` and the envelope. Both publish the markers."""
    if len(sets) == 1:
        out = {**LANE_TOPICS, **FULL_TOPICS, JOINT_STATES_TOPIC.replace("~", node_name, 1): JOINT_STATE}
    else:
        out = {f"{name}/{topic}": type_name for name in sets for topic, type_name in LANE_TOPICS.items()}
        out.update({topic: VECTOR3_STAMPED for topic in ENVELOPE_TOPICS.values()})
    out[MARKERS_TOPIC] = MARKER_ARRAY
    return out


__all__ = ["NODE_NAME", "due", "ENVELOPE_TOPICS", "FULL_TOPICS", "JOINT_STATES_TOPIC", "LANE_TOPICS", "MARKERS_TOPIC",
           "prediction_topics"]
