"""`replay --output-bag` carries exactly the node's prediction topics and types, and the same values
the node would publish: the belt's pull towards the D-ring, positions, joint states, markers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from helpers import REPO
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from ros_helpers import RELIABLE, ExecutorThread, imu_at, round_trip, wait_for
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import MarkerArray

from occupant_ros import topics
from occupant_ros.evaluation import replay_recording
from occupant_ros.model import body_points, restraint_points
from occupant_ros.node import OccupantNode
from occupant_ros.recording import open_recording

BAG = REPO / "bags" / "safer_longitudinal_braking_err.mcap"
NAMESPACE = "/occupant"
NOT_PREDICTIONS = {"/diagnostics", "/rosout", "/parameter_events"}
BASE_NS = 1_700_000_000 * 1_000_000_000


MESSAGE_CLASSES = {topics.VECTOR3_STAMPED: Vector3Stamped, topics.POINT_STAMPED: PointStamped,
                   topics.WRENCH_STAMPED: WrenchStamped, topics.JOINT_STATE: JointState,
                   topics.MARKER_ARRAY: MarkerArray}


def _frames_of(msg: Any) -> set[str]:
    """The frame ids a prediction message is stamped in (a MarkerArray: its markers')."""
    return {m.header.frame_id for m in msg.markers} if hasattr(msg, "markers") else {msg.header.frame_id}


def _running_node(overrides: list[Parameter]) -> tuple[dict[str, str], dict[str, set[str]]]:
    """A configured node in NAMESPACE with its default frames: topic -> type of every prediction publisher
    (over the graph), and topic -> the frame ids of what it publishes on it, from IMU samples sent to it."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = OccupantNode(context=ctx, namespace=NAMESPACE, parameter_overrides=overrides)
        tester = rclpy.create_node("bag_tester", context=ctx, namespace=NAMESPACE)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        executor.add_node(tester)
        spinner = ExecutorThread(executor)
        try:
            found: dict[str, str] = {}

            def listed() -> bool:
                found.clear()
                for name, types in node.get_publisher_names_and_types_by_node(topics.NODE_NAME, NAMESPACE):
                    if name not in NOT_PREDICTIONS:
                        found[name] = types[0]
                return "/occupant/markers" in found

            assert wait_for(listed)
            frames: dict[str, set[str]] = {name: set() for name in found}
            for name, type_name in found.items():
                tester.create_subscription(MESSAGE_CLASSES[type_name], name,
                                           lambda m, name=name: frames[name].update(_frames_of(m)), RELIABLE)
            imu_pub = tester.create_publisher(Imu, "imu", RELIABLE)
            msg = Imu()
            round_trip(lambda k: imu_pub.publish(imu_at(msg, BASE_NS + k * 1_000_000)),
                       lambda: all(frames.values()))
            return dict(found), {name: set(f) for name, f in frames.items()}
        finally:
            spinner.stop()
            tester.destroy_node()
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def _bag_predictions(path: Path) -> dict[str, str]:
    with open_recording(path) as rec:
        return {t: ty for t, ty in rec.topics().items() if t.startswith(NAMESPACE + "/")}


def _bag_frames(path: Path) -> dict[str, set[str]]:
    with open_recording(path) as rec:
        frames: dict[str, set[str]] = {t: set() for t in _bag_predictions(path)}
        for topic, _, msg in rec.messages(sorted(frames)):
            frames[topic] |= _frames_of(msg)
    return frames


def _static_parents(path: Path) -> dict[str, tuple[str, list[float], list[float]]]:
    """/tf_static as child frame -> (parent frame, translation, rotation x y z w)."""
    with open_recording(path) as rec:
        assert rec.topics()[topics.TF_STATIC_TOPIC] == topics.TF_MESSAGE
        out = {}
        for _, _, msg in rec.messages([topics.TF_STATIC_TOPIC]):
            for tf in msg.transforms:
                tr, rot = tf.transform.translation, tf.transform.rotation
                out[tf.child_frame_id] = (tf.header.frame_id, [tr.x, tr.y, tr.z], [rot.x, rot.y, rot.z, rot.w])
    return out


@pytest.mark.ros
@pytest.mark.parametrize("sets", [["DD"], ["DA", "DD", "DG"]])
def test_the_bag_carries_exactly_the_nodes_topics_types_and_frames(sets: list[str], tmp_path: Path) -> None:
    out = tmp_path / "pred.mcap"
    replay_recording(BAG, "double", sets, output_bag=out)
    overrides = [Parameter("parameter_set", value=sets[0])] if len(sets) == 1 else [Parameter("family", value=sets)]
    node, node_frames = _running_node(overrides)
    assert _bag_predictions(out) == node
    assert ("/occupant/belt_force" in node) == ("/occupant/occupant_node/joint_states" in node) == (len(sets) == 1)
    # every prediction in the frames the node stamps it in: the vectors in base_link, positions and markers
    # in occupant_base (the sensor point), one frame per topic
    assert _bag_frames(out) == node_frames
    assert set().union(*node_frames.values()) == {topics.FRAME_ID, topics.POSITION_FRAME_ID}
    assert node_frames["/occupant/markers"] == {topics.POSITION_FRAME_ID}
    # and the bag places occupant_base in base_link, as the launch file's static transform does by default
    assert _static_parents(out) == {topics.POSITION_FRAME_ID: (topics.FRAME_ID, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])}


def test_the_bag_holds_the_belt_pull_positions_joints_and_markers(tmp_path: Path) -> None:
    out = tmp_path / "pred.mcap"
    result = replay_recording(BAG, "double", ["DD"], output_bag=out)
    cfg = result.configs[0]
    d_ring = restraint_points(cfg).d_ring
    with open_recording(out) as rec:
        msgs = {t: [m for _, _, m in rec.messages([t])] for t in _bag_predictions(out)}
    belt = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z] for m in msgs["/occupant/belt_force"]])
    chest = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in msgs["/occupant/chest_displacement"]])
    joints = np.array([m.position for m in msgs["/occupant/occupant_node/joint_states"]])
    assert list(msgs["/occupant/occupant_node/joint_states"][0].name) == list(topics.JOINT_NAMES)
    # the model's sternum from the joint angles is the pre-manoeuvre sternum plus the chest displacement
    sternum = body_points(cfg, joints).sternum
    assert np.allclose(sternum - chest, (sternum - chest)[0], atol=1e-9) and np.ptp(chest[:, 0]) > 0.01
    pull = d_ring - sternum
    tension = np.linalg.norm(belt, axis=1)
    assert tension.max() > 100.0  # the belt is loaded in this braking
    loaded = tension > 1.0
    cos = np.sum(belt[loaded] * pull[loaded], axis=1) / (tension[loaded] * np.linalg.norm(pull[loaded], axis=1))
    assert np.allclose(cos, 1.0, atol=1e-9)  # from the sternum towards the D-ring
    head = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in msgs["/occupant/head_displacement"]])
    head_pos = np.array([[m.point.x, m.point.y, m.point.z] for m in msgs["/occupant/head_position"]])
    head0 = body_points(cfg, joints).head - head
    assert np.allclose(head_pos - head, head0[0], atol=1e-9) and np.allclose(head0, head0[0], atol=1e-9)
    markers = msgs["/occupant/markers"]
    stamps = [m.markers[0].header.stamp.sec + m.markers[0].header.stamp.nanosec * 1e-9 for m in markers]
    gaps = np.diff(stamps)  # at the node's marker rate on the 100 Hz input: the first sample a period later
    assert np.all(gaps >= 1.0 / topics.DEFAULT_MARKER_RATE - 1e-6) and np.all(gaps <= 1.0 / topics.DEFAULT_MARKER_RATE + 0.0101)
    assert [(k.ns, k.id, k.type) for k in markers[0].markers] == [("DD", 0, 4), ("DD", 1, 2), ("DD", 2, 4)]


def _panels(tree) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    return _panels(tree["first"]) + _panels(tree["second"])


def test_the_foxglove_layout_shows_what_a_bundled_bags_prediction_holds(tmp_path: Path) -> None:
    import json

    layout = json.loads((REPO / "config" / "foxglove" / "occupant_replay.json").read_text())
    assert sorted(_panels(layout["layout"])) == sorted(layout["configById"])
    out = tmp_path / "pred.mcap"
    replay_recording(REPO / "bags" / "safer_lateral_combined_standard.mcap", "double", ["DD"], output_bag=out)
    with open_recording(out) as rec:
        types = rec.topics()
        first = {t: next(m for _, _, m in rec.messages([t])) for t in types}
    plotted = set()
    for panel, cfg in layout["configById"].items():
        if panel.startswith("Plot!"):
            for p in cfg["paths"]:
                topic = max((t for t in types if p["value"].startswith(t + ".")), key=len)
                value = first[topic]
                for name in p["value"][len(topic) + 1:].split("."):
                    value = getattr(value, name)
                assert isinstance(value, float), p["value"]
                plotted.add(topic)
        else:
            assert panel.startswith("3D!") and types[next(iter(cfg["topics"]))] == topics.MARKER_ARRAY
            # the markers' frame resolves to the frame the panel follows through the bag's own /tf_static
            parents = _static_parents(out)
            for frame in _bag_frames(out)["/occupant/markers"]:
                while frame != cfg["followTf"]:
                    frame = parents[frame][0]
    # input, model and reference with its corridor for head and T1
    assert {"/vehicle/imu", "/occupant/head_displacement", "/occupant/t1_displacement",
            "/reference/head_displacement/mean", "/reference/head_displacement/lower",
            "/reference/t1_displacement/upper"} <= plotted


def test_a_diverged_lanes_envelope_is_nan_where_the_lane_has_no_value(tmp_path: Path, monkeypatch) -> None:
    """The envelope's one rule (model.envelope, as the node's compiled outputs): NaN in a component where a
    set has no value, else the smallest and largest over the sets; the diverged set's own topics are NaN."""
    from occupant_ros.evaluation import _replay as replay_module
    from occupant_ros.model import Stepper

    class DivergingStepper(Stepper):
        """The second lane diverges from 2 s on: no value (NaN) and flagged, as a run leaves a diverged lane."""

        def run(self, samples):
            res = super().run(samples)
            late = res.t >= 2.0
            for field in (res.head, res.t1, res.chest, res.belt_force, res.q):
                field[1, late] = np.nan
            res.diverged[1, late] = True
            return res

    monkeypatch.setattr(replay_module, "Stepper", DivergingStepper)
    out = tmp_path / "pred.mcap"
    sets = ["DA", "DD", "DG"]
    replay_recording(BAG, "double", sets, output_bag=out)
    with open_recording(out) as rec:
        def series(topic: str) -> np.ndarray:
            return np.array([[m.vector.x, m.vector.y, m.vector.z] for _, _, m in rec.messages([topic])])

        for body in ("head", "t1"):
            stack = np.stack([series(f"/occupant/{name}/{body}_displacement") for name in sets])
            gone = np.isnan(stack[1, :, 0])
            assert gone.any() and not gone.all() and not np.isnan(stack[[0, 2]]).any()
            lo, hi = (series(f"/occupant/family/{body}_displacement/{bound}") for bound in ("min", "max"))
            assert np.isnan(lo[gone]).all() and np.isnan(hi[gone]).all()
            np.testing.assert_array_equal(lo[~gone], stack[:, ~gone].min(axis=0))
            np.testing.assert_array_equal(hi[~gone], stack[:, ~gone].max(axis=0))
            assert np.any(hi[~gone] > lo[~gone])
        drawn = [{m.ns for m in msg.markers} for _, _, msg in rec.messages(["/occupant/markers"])]
    assert drawn[0] == set(sets) and drawn[-1] == {"DA", "DG"}  # a diverged set is not drawn
