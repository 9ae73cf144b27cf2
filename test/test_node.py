"""occupant_node in-process over real DDS: node + test node in one executor (spinning in a thread).

Checks the live outputs against an offline Stepper.run, parameter changes
through the parameter service, bad input, diagnostics, the reset service and
family mode.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from helpers import braking_signal
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from ros_helpers import RELIABLE, ExecutorThread, stamp_ns, wait_for
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from occupant_ros.config import load_model_config
from occupant_ros.model import SimulationResult, Stepper, body_points, restraint_points
from occupant_ros.node import OccupantNode

pytestmark = pytest.mark.ros

NS = 1_000_000_000
BASE_SEC = 1_700_000_000


def offline_result(signal: np.ndarray, **cfg_kw: Any) -> SimulationResult:
    n = len(signal)
    samples = np.column_stack([signal, np.full(n, np.nan), np.full(n, np.nan)])
    return Stepper([load_model_config(**cfg_kw)]).run(samples)


def offline(signal: np.ndarray, **cfg_kw: Any) -> np.ndarray:
    return offline_result(signal, **cfg_kw).head[0]


class Harness:
    """A test node talking to one OccupantNode in namespace ns."""

    def __init__(self, ctx: Any, executor: SingleThreadedExecutor, ns: str, overrides: list[Parameter]) -> None:
        self.ns = ns
        self.node = OccupantNode(context=ctx, namespace=ns, parameter_overrides=overrides)
        self.tester = rclpy.create_node(f"tester_{ns}", context=ctx, namespace=ns)
        self.imu_pub = self.tester.create_publisher(Imu, "imu", RELIABLE)
        self.received: dict[str, list[Any]] = {}
        self.subscriptions: dict[str, Any] = {}
        self.lock = threading.Lock()
        self.diagnostics: list[DiagnosticStatus] = []
        self.tester.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 100)
        self.param_client = self.tester.create_client(SetParameters, f"/{ns}/occupant_node/set_parameters")
        self.reset_client = self.tester.create_client(Trigger, f"/{ns}/occupant_node/reset")
        executor.add_node(self.node)
        executor.add_node(self.tester)

    def listen(self, topic: str, msg_type: Any) -> list[Any]:
        box: list[Any] = []
        self.received[topic] = box

        def cb(msg: Any) -> None:
            with self.lock:
                box.append(msg)
        self.subscriptions[topic] = self.tester.create_subscription(msg_type, topic, cb, RELIABLE)
        return box

    def _on_diag(self, arr: DiagnosticArray) -> None:
        for st in arr.status:
            if st.hardware_id == f"/{self.ns}/occupant_node":
                self.diagnostics.append(st)

    def wait_connected(self, box_topics: list[str]) -> None:
        """Until both ends of the input and of each listened output have matched each other.

        Reliable, volatile: a sample sent before the reader and the writer have both
        matched can be lost. The node runs in this process, so its own ends are asked.
        """
        def matched(pub: Any, sub: Any) -> bool:
            return pub is not None and sub is not None and pub.get_subscription_count() >= 1 \
                and sub.get_publisher_count() >= 1

        def connected() -> bool:
            node_pubs = {p.topic_name: p for p in self.node.publishers}
            node_subs = {s.topic_name: s for s in self.node.subscriptions}
            return matched(self.imu_pub, node_subs.get(self.imu_pub.topic_name)) and all(
                matched(node_pubs.get(f"/{self.ns}/{topic}"), self.subscriptions[topic]) for topic in box_topics)
        assert wait_for(connected), "the node's input or outputs never matched the tester's"

    def publish(self, stamps_ns: list[int] | None, signal: np.ndarray, fz: float = 9.81) -> None:
        """Publish at about 1 kHz (10 messages every 10 ms); stamps None = the clock at publication."""
        m = Imu()
        m.linear_acceleration.z = fz
        t_next = time.monotonic()
        clock = self.tester.get_clock()
        for k, row in enumerate(signal):
            t_ns = clock.now().nanoseconds if stamps_ns is None else stamps_ns[k]
            m.header.stamp = Time(sec=t_ns // NS, nanosec=t_ns % NS)
            m.linear_acceleration.x, m.linear_acceleration.y, m.angular_velocity.z = (
                float(row[1]), float(row[2]), float(row[3]))
            self.imu_pub.publish(m)
            if k % 10 == 9:
                t_next += 0.01
                time.sleep(max(0.0, t_next - time.monotonic()))

    def set_params(self, params: list[Parameter]) -> list[Any]:
        assert self.param_client.wait_for_service(timeout_sec=120.0)
        req = SetParameters.Request(parameters=[p.to_parameter_msg() for p in params])
        fut = self.param_client.call_async(req)
        assert wait_for(fut.done)
        return fut.result().results

    def next_diagnostic(self, after: float | None = None) -> DiagnosticStatus:
        n = len(self.diagnostics)
        assert wait_for(lambda: len(self.diagnostics) > n), "no diagnostics"
        return self.diagnostics[-1]


@pytest.fixture(scope="module")
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    harnesses: list[Harness] = []

    def make(ns: str, overrides: list[Parameter] | None = None) -> Harness:
        h = Harness(ctx, ex, ns, overrides or [])
        harnesses.append(h)
        return h
    spinner = ExecutorThread(ex)
    yield make
    spinner.stop()  # before anything is destroyed
    for h in harnesses:
        h.node.destroy_node()
        h.tester.destroy_node()
    rclpy.shutdown(context=ctx)


def values(st: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in st.values}


def head_by_stamp(box: list[Any]) -> dict[int, np.ndarray]:
    """Vector3Stamped (displacements) or PointStamped (positions) by stamp."""
    return {m.header.stamp.sec * NS + m.header.stamp.nanosec:
            np.array(_xyz(m.vector if hasattr(m, "vector") else m.point)) for m in box}


def _xyz(v: Any) -> list[float]:
    return [v.x, v.y, v.z]


@pytest.mark.slow
def test_braking_at_1khz_equals_the_offline_run(ros):
    h = ros("live")
    heads = h.listen("head_displacement", Vector3Stamped)
    chests = h.listen("chest_displacement", Vector3Stamped)
    head_pos = h.listen("head_position", PointStamped)
    t1_pos = h.listen("t1_position", PointStamped)
    belts = h.listen("belt_force", WrenchStamped)
    joints = h.listen("occupant_node/joint_states", JointState)
    marks = h.listen("markers", MarkerArray)
    topics = ["head_displacement", "chest_displacement", "head_position", "t1_position", "belt_force",
              "occupant_node/joint_states", "markers"]
    h.wait_connected(topics)
    sig = braking_signal(2000)
    base = BASE_SEC * NS + 123_456_789
    stamps = [base + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    boxes = [heads, chests, head_pos, t1_pos, belts, joints]
    assert wait_for(lambda: all(len(b) >= len(sig) for b in boxes)), [len(b) for b in boxes]
    got = head_by_stamp(heads)
    assert sorted(got) == stamps
    cfg = load_model_config()
    res = offline_result(sig)
    ref = res.head[0]
    err = max(float(np.max(np.abs(got[s] - ref[k]))) for k, s in enumerate(stamps))
    assert err <= 1e-9
    assert abs(ref[-1, 0]) > 0.02  # the comparison is over a real head excursion
    chest = head_by_stamp(chests)
    assert max(float(np.max(np.abs(chest[s] - res.chest[0, k]))) for k, s in enumerate(stamps)) <= 1e-9
    assert heads[0].header.frame_id == "base_link" and isinstance(heads[0], Vector3Stamped)
    # positions: where the model's geometry puts the points for the offline coordinates (sensor at the origin)
    body = body_points(cfg, res.q[0])
    for box, points in ((head_pos, body.head), (t1_pos, body.t1)):
        pos = head_by_stamp(box)
        assert max(float(np.max(np.abs(pos[s] - points[k]))) for k, s in enumerate(stamps)) <= 1e-9
    assert body.head[0, 2] > 0.4  # a real offset: the head sits well above the hip and the sensor
    # belt force: tension along sternum -> D-ring, vehicle frame
    d_ring = restraint_points(cfg).d_ring
    force = {m.header.stamp.sec * NS + m.header.stamp.nanosec: m.wrench for m in belts}
    for k, s in enumerate(stamps[::50]):
        k *= 50
        f = np.array(_xyz(force[s].force))
        assert abs(np.linalg.norm(f) - res.belt_force[0, k]) <= 1e-6 * max(1.0, res.belt_force[0, k])
        if res.belt_force[0, k] > 1.0:
            u = (d_ring - body.sternum[k]) / np.linalg.norm(d_ring - body.sternum[k])
            np.testing.assert_allclose(f / np.linalg.norm(f), u, atol=1e-9)
        assert _xyz(force[s].torque) == [0.0, 0.0, 0.0]
    assert max(res.belt_force[0]) > 10.0  # the belt was loaded
    assert list(joints[-1].name) == ["occupant_theta1", "occupant_phi", "occupant_theta2"]
    np.testing.assert_allclose(joints[-1].position, res.q[0, -1], atol=1e-12)
    assert h.tester.count_publishers("/live/joint_states") == 0  # not where robot_state_publisher listens
    # markers decimated to ~30 Hz on the input time axis (2 s of input), the head sphere where the head is
    assert 50 <= len(marks) <= 70 and len(marks[0].markers) == 3
    last = marks[-1]
    k_last = stamps.index(last.markers[1].header.stamp.sec * NS + last.markers[1].header.stamp.nanosec)
    np.testing.assert_allclose(_xyz(last.markers[1].pose.position), body.head[k_last], atol=1e-9)


def test_100hz_input_is_sub_stepped_like_the_offline_run(ros):
    """10 ms between stamps: the node sub-steps to the model's 1 ms, as Stepper.run does offline."""
    h = ros("rate100")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    sig = braking_signal(150, dt=0.01)  # 1.5 s at 100 Hz
    base = BASE_SEC * NS
    stamps = [base + k * 10_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    assert wait_for(lambda: len(heads) >= len(sig))
    got = head_by_stamp(heads)
    ref = offline(sig)
    assert max(float(np.max(np.abs(got[s] - ref[k]))) for k, s in enumerate(stamps)) <= 1e-9
    # and sub-stepping is physics, not bookkeeping: the 1 kHz run of the same manoeuvre agrees
    fine = offline(braking_signal(1491))
    assert np.max(np.abs(ref[:, 0] - fine[::10, 0])) < 1e-5 and np.max(np.abs(fine[:, 0])) > 0.05


def test_parameter_changes_refused_and_accepted(ros):
    h = ros("params")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    refused = h.set_params([Parameter("model", value="triple")])[0]
    assert not refused.successful and "triple" in refused.reason and "\n" not in refused.reason
    assert h.node.get_parameter("model").value == "double"
    ro = h.set_params([Parameter("input", value="accel")])[0]
    assert not ro.successful and "read-only" in ro.reason
    wrong_set = h.set_params([Parameter("parameter_set", value="SA")])[0]
    assert not wrong_set.successful and "SA" in wrong_set.reason
    assert h.node.get_parameter("parameter_set").value == "DD"
    body = h.set_params([Parameter("body", value="XL")])[0]  # the presets' own rule and message, one line
    assert not body.successful and body.reason.startswith("body: 'XL' is not a preset (AF05") and "\n" not in body.reason
    assert h.node.get_parameter("body").value == ""
    # arrays arrive through the service as rclpy builds them (array.array)
    rpy = h.set_params([Parameter("mounting_rpy", value=[0.0, 0.0, 0.1])])[0]
    assert rpy.successful, rpy.reason
    short = h.set_params([Parameter("mounting_rpy", value=[0.0, 0.1])])[0]
    assert not short.successful and "mounting_rpy" in short.reason
    assert list(h.node.get_parameter("mounting_rpy").value) == [0.0, 0.0, 0.1]
    assert h.set_params([Parameter("mounting_rpy", value=[0.0, 0.0, 0.0])])[0].successful
    # an integer for a double is that double (ros2 param set marker_rate 10); a string is no number
    as_int = h.set_params([Parameter("marker_rate", value=10)])[0]
    assert as_int.successful, as_int.reason
    assert h.node.get_parameter("marker_rate").value == 10.0
    assert h.node.get_parameter("marker_rate").type_ == Parameter.Type.DOUBLE
    text = h.set_params([Parameter("marker_rate", value="fast")])[0]
    assert not text.successful and "marker_rate" in text.reason and h.node.get_parameter("marker_rate").value == 10.0
    # dynamic typing would let a NOT_SET value undeclare the parameter: the validation refuses it
    unset = h.set_params([Parameter("marker_rate"), Parameter("sensor_to_hip")])
    assert not any(r.successful for r in unset) and h.node.has_parameter("marker_rate")
    assert list(h.node.get_parameter("sensor_to_hip").value) == [0.0, 0.0]
    too_big = h.set_params([Parameter("err_peak_force", value=5000)])[0]
    assert not too_big.successful and h.node.get_parameter("err_peak_force").value == 170.0
    assert h.set_params([Parameter("marker_rate", value=30.0)])[0].successful
    ok = h.set_params([Parameter("parameter_set", value="DA")])[0]
    assert ok.successful
    st = h.next_diagnostic()
    st = st if values(st)["parameter_sets"] == "DA" else h.next_diagnostic()
    v = values(st)
    assert v["parameter_sets"] == "DA" and int(v["resets_total.parameter_change"]) == 1
    assert "parameter change (parameter_set)" in v["events"] or int(v["resets.parameter_change"]) == 1
    # the new set is what integrates now
    sig = braking_signal(400)
    stamps = [BASE_SEC * NS + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    assert wait_for(lambda: len(heads) >= len(sig))
    got = head_by_stamp(heads)
    ref_da, ref_dd = offline(sig, parameter_set="DA"), offline(sig)
    err = max(float(np.max(np.abs(got[s] - ref_da[k]))) for k, s in enumerate(stamps))
    assert err <= 1e-9 and np.max(np.abs(ref_da - ref_dd)) > 1e-4


def test_a_posture_change_resets_to_the_new_posture_and_an_out_of_range_one_is_refused(ros):
    h = ros("posture")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    low = h.set_params([Parameter("posture_theta1", value=39.0)])[0]
    assert not low.successful and h.node.get_parameter("posture_theta1").value == 104.0
    lean = h.set_params([Parameter("posture_theta1", value=60)])[0]
    assert lean.successful, lean.reason
    sig = braking_signal(300)
    stamps = [BASE_SEC * NS + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    assert wait_for(lambda: len(heads) >= len(sig))
    got = head_by_stamp(heads)
    ref = offline(sig, overrides={"posture.theta1": 60.0})
    assert max(float(np.max(np.abs(got[s] - ref[k]))) for k, s in enumerate(stamps)) <= 1e-9
    assert np.max(np.abs(ref - offline(sig))) > 1e-4


def test_bad_input_is_counted_time_jumps_reset_and_no_nan_is_published(ros):
    h = ros("bad")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    base = BASE_SEC * NS
    ms = 1_000_000
    # good, NaN, good, repeat, small step back, gap (0.5 s), jump back (5 s), good, good (the last)
    plan = [(0, 0.0), (1 * ms, math.nan), (2 * ms, -1.0), (2 * ms, -1.0), (1 * ms, -1.0),
            (502 * ms, -1.0), (-4500 * ms, -1.0), (-4499 * ms, -1.0), (-4498 * ms, -1.0)]
    sig = np.array([[0.0, ax, 0.0, 0.0] for _, ax in plan])
    h.publish([base + dt for dt, _ in plan], sig)
    # outputs arrive in input order, so once the last sample's is here every earlier one is too
    last = base - 4498 * ms
    assert wait_for(lambda: any(stamp_ns(m) == last for m in heads))
    assert len(heads) == 6  # 9 sent - NaN - repeat - step back
    assert stamp_ns(heads[-1]) == last
    assert all(np.isfinite([m.vector.x, m.vector.y, m.vector.z]).all() for m in heads)
    # the samples that restarted the model show the initial posture
    got = head_by_stamp(heads)
    for restart in (base + 502 * ms, base - 4500 * ms):
        np.testing.assert_allclose(got[restart], 0.0, atol=1e-12)
    st = h.next_diagnostic()
    v = values(st)
    if v["rejected_total.non_finite"] == "0":
        v = values(h.next_diagnostic())
    assert v["rejected_total.non_finite"] == "1"
    assert v["rejected_total.stamp_not_increasing"] == "2"
    assert v["resets_total.input_gap"] == "1" and v["resets_total.time_jump_back"] == "1"


@pytest.mark.slow
def test_diagnostics_report_rates_latency_and_validity(ros):
    h = ros("diag")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    h.next_diagnostic()  # a fresh window
    first = len(h.diagnostics)
    sig = braking_signal(600)
    sig[300:310, 1] = -20.0  # beyond the 15 m/s^2 validity limit
    h.publish(None, sig)  # stamped with the clock at publication
    assert wait_for(lambda: len(heads) >= len(sig))

    def windows() -> list[dict[str, str]]:
        return [values(r) for r in h.diagnostics[first:]]
    assert wait_for(lambda: sum(int(v["input.accepted"]) for v in windows()) >= len(sig))
    reports = h.diagnostics[first:]
    by_key = [values(r) for r in reports]
    assert sum(int(v["input.accepted"]) for v in by_key) == len(sig)
    busy = max(by_key, key=lambda v: int(v["input.accepted"]))
    # wall-clock stamps: their rate depends on how fast this machine published (rates are unit-tested
    # exactly in test_node_io), so only that one was measured
    assert float(busy["input.stamp_rate_hz"]) > 0.0
    assert 0.0 < float(busy["processing.median_s"]) <= float(busy["processing.max_s"])
    # stamped "now" on the same (system) clock: stamp-to-publish latency is positive
    assert 0.0 < float(busy["latency.median_s"]) <= float(busy["latency.max_s"])
    assert sum(int(v["validity.samples_outside"]) for v in by_key) == 10
    warned = [r for r in reports if values(r)["validity.samples_outside"] != "0"]
    assert warned[0].level == DiagnosticStatus.WARN and "validity" in warned[0].message
    assert busy["belt.locked"] in ("true", "false") and busy["err.signal"] == "none"
    # the input topic after namespacing, and the one test publisher matched with it
    assert busy["input.topic"] == "/diag/imu" and busy["input.publishers"] == "1"
    # rclpy's little-endian CDR: every message read from its bytes, none deserialized by rclpy
    assert sum(int(v["input.from_bytes"]) for v in by_key) == len(sig)
    assert all(v["input.from_rclpy"] == "0" for v in by_key)


@pytest.mark.slow
def test_reset_service_returns_to_the_initial_posture(ros):
    h = ros("reset")
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    sig = braking_signal(500)
    base = BASE_SEC * NS
    h.publish([base + k * 1_000_000 for k in range(len(sig))], sig)
    assert wait_for(lambda: len(heads) >= len(sig))
    assert abs(heads[-1].vector.x) > 0.005
    assert h.reset_client.wait_for_service(timeout_sec=120.0)
    fut = h.reset_client.call_async(Trigger.Request())
    assert wait_for(fut.done) and fut.result().success
    assert h.node.live.stepper.time is None
    np.testing.assert_array_equal(h.node.live.stepper.state, Stepper([load_model_config()]).state)
    # the next sample (only 1 ms later, no gap) starts a new time axis at the initial posture
    h.publish([base + len(sig) * 1_000_000], sig[-1:])
    assert wait_for(lambda: len(heads) >= len(sig) + 1)
    np.testing.assert_allclose([heads[-1].vector.x, heads[-1].vector.y, heads[-1].vector.z], 0.0, atol=1e-12)


def test_joint_states_are_a_single_set_output_only(ros):
    """~/joint_states (one posture) has no publisher in family mode; a change to and from it removes and
    brings back the publisher, which publishes again."""
    h = ros("modes")
    joints = h.listen("occupant_node/joint_states", JointState)
    topic = "/modes/occupant_node/joint_states"

    def published() -> set[str]:
        return {p.topic_name for p in h.node.publishers}
    assert topic in published()
    assert h.set_params([Parameter("family", value=["DA", "DD"])])[0].successful
    assert topic not in published() and "/modes/DA/head_displacement" in published()
    assert h.set_params([Parameter("family", Parameter.Type.STRING_ARRAY, [])])[0].successful
    assert topic in published() and "/modes/DA/head_displacement" not in published()
    h.wait_connected(["occupant_node/joint_states"])
    h.publish([BASE_SEC * NS], braking_signal(1))
    assert wait_for(lambda: len(joints) >= 1)


@pytest.mark.slow
def test_family_mode_envelope(ros):
    names = ["DA", "DD", "DG"]
    h = ros("fam", [Parameter("family", value=names), Parameter("marker_rate", value=0.0)])
    sets = {n: h.listen(f"{n}/head_displacement", Vector3Stamped) for n in names}
    lo = h.listen("family/head_displacement/min", Vector3Stamped)
    hi = h.listen("family/head_displacement/max", Vector3Stamped)
    t1_hi = h.listen("family/t1_displacement/max", Vector3Stamped)
    belts = {n: h.listen(f"{n}/belt_force", WrenchStamped) for n in names}
    h.wait_connected([f"{n}/head_displacement" for n in names] + ["family/head_displacement/min",
                                                                  "family/head_displacement/max"])
    sig = braking_signal(600)
    stamps = [BASE_SEC * NS + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    assert wait_for(lambda: all(len(b) >= len(sig) for b in [*sets.values(), *belts.values(), lo, hi, t1_hi]))
    per_set = {n: head_by_stamp(b) for n, b in sets.items()}
    lo_s, hi_s = head_by_stamp(lo), head_by_stamp(hi)
    for s in stamps:
        stack = np.array([per_set[n][s] for n in names])
        assert np.all(lo_s[s] <= stack) and np.all(stack <= hi_s[s])
        np.testing.assert_array_equal(lo_s[s], stack.min(axis=0))
        np.testing.assert_array_equal(hi_s[s], stack.max(axis=0))
    # each lane equals its own offline run, and the sets really differ
    peak_belt = []
    for n in names:
        res = offline_result(sig, parameter_set=n)
        ref = res.head[0]
        assert max(float(np.max(np.abs(per_set[n][s] - ref[k]))) for k, s in enumerate(stamps)) <= 1e-9
        # each set's belt force is published live too: |force| = that set's tension
        tension = {m.header.stamp.sec * NS + m.header.stamp.nanosec: float(np.linalg.norm(_xyz(m.wrench.force)))
                   for m in belts[n]}
        assert max(abs(tension[s] - res.belt_force[0, k]) for k, s in enumerate(stamps)) <= 1e-6
        peak_belt.append(max(res.belt_force[0]))
    assert max(peak_belt) > 10.0  # the compliant sets load the belt (the stiffest may stay inside its slack)
    assert np.max(np.abs(per_set["DA"][stamps[-1]] - per_set["DG"][stamps[-1]])) > 1e-3


@pytest.mark.slow
def test_joint_state_rate_thins_the_joint_states_only(ros):
    """joint_state_rate = 100 Hz at 1 kHz input: every 10th sample's coordinates; the rest at full rate."""
    h = ros("joints", [Parameter("joint_state_rate", value=100), Parameter("marker_rate", value=0.0)])
    heads = h.listen("head_displacement", Vector3Stamped)
    joints = h.listen("occupant_node/joint_states", JointState)
    h.wait_connected(["head_displacement", "occupant_node/joint_states"])
    sig = braking_signal(1000)
    stamps = [BASE_SEC * NS + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps, sig)
    assert wait_for(lambda: len(heads) >= len(sig) and len(joints) >= len(sig) // 10)
    assert sorted(head_by_stamp(heads)) == stamps
    got = {m.header.stamp.sec * NS + m.header.stamp.nanosec: np.array(m.position) for m in joints}
    assert sorted(got) == stamps[::10]  # the first sample, then one per 10 ms of stamps
    q = offline_result(sig).q[0]
    assert max(float(np.max(np.abs(got[s] - q[10 * k]))) for k, s in enumerate(stamps[::10])) <= 1e-9
    # a bad value is refused and changes nothing; 0 is every sample again
    refused = h.set_params([Parameter("joint_state_rate", value=-5.0), Parameter("joint_state_rate", value="fast")])
    assert not any(r.successful for r in refused) and all("joint_state_rate" in r.reason for r in refused)
    assert "\n" not in refused[1].reason and refused[1].reason.startswith("joint_state_rate:")
    assert h.node.get_parameter("joint_state_rate").value == 100.0
    assert h.set_params([Parameter("joint_state_rate", value=0.0)])[0].successful
    more = [stamps[-1] + (k + 1) * 1_000_000 for k in range(20)]
    h.publish(more, braking_signal(20))
    assert wait_for(lambda: len(joints) >= len(sig) // 10 + len(more))
    assert sorted(m.header.stamp.sec * NS + m.header.stamp.nanosec for m in joints)[-len(more):] == more


def test_use_sim_time_drives_diagnostics_and_latency(ros):
    from rosgraph_msgs.msg import Clock
    h = ros("sim", [Parameter("use_sim_time", value=True)])
    heads = h.listen("head_displacement", Vector3Stamped)
    clock_pub = h.tester.create_publisher(Clock, "/clock", 10)
    h.wait_connected(["head_displacement"])
    assert wait_for(lambda: clock_pub.get_subscription_count() >= 1)
    sim = 500 * NS
    clock_pub.publish(Clock(clock=Time(sec=sim // NS)))
    assert wait_for(lambda: h.node.get_clock().now().nanoseconds == sim)
    sig = braking_signal(50)
    h.publish([sim - 250_000_000 + k * 1_000_000 for k in range(len(sig))], sig)  # stamps 0.25 s..0.2 s old
    assert wait_for(lambda: len(heads) >= len(sig))
    def busy() -> list[dict[str, str]]:
        return [v for v in map(values, h.diagnostics) if v["input.accepted"] != "0"]
    for step in range(1, 100):  # sim time advances -> the 1 Hz diagnostics timer fires (no wall-clock timer)
        clock_pub.publish(Clock(clock=Time(sec=sim // NS + step)))
        if wait_for(lambda: bool(busy()), timeout=1.0):
            break
    assert busy(), "diagnostics did not follow /clock"
    v = busy()[0]
    assert int(v["input.accepted"]) == len(sig)
    assert 0.2 <= float(v["latency.median_s"]) <= 0.25  # sim now - stamp, not wall time


@pytest.mark.slow
def test_a_burst_that_overruns_the_input_queue_shows_as_lost(ros):
    """The input thread held up while 3000 samples arrive: the 1000-deep queue keeps the newest, the rest are lost."""
    h = ros("burst", [Parameter("marker_rate", value=0.0)])
    heads = h.listen("head_displacement", Vector3Stamped)
    h.wait_connected(["head_displacement"])
    base = BASE_SEC * NS
    sig = braking_signal(3001)
    h.publish([base], sig[:1])  # the baseline sequence number
    assert wait_for(lambda: len(heads) == 1)
    n = len(sig) - 1
    m = Imu()
    m.linear_acceleration.z = 9.81
    with h.node.core._lock:  # the input thread cannot take anything meanwhile
        for k in range(1, n + 1):
            m.header.stamp = Time(sec=(base + k * 1_000_000) // NS, nanosec=(base + k * 1_000_000) % NS)
            m.linear_acceleration.x = float(sig[k, 1])
            h.imu_pub.publish(m)

    def totals() -> tuple[int, int]:
        vs = [values(st) for st in h.diagnostics]
        return sum(int(v["input.accepted"]) for v in vs), sum(int(v["input.lost"]) for v in vs)
    # every sample published is either handled or counted as lost, and the diagnostics say so
    assert wait_for(lambda: sum(totals()) == n + 1), totals()
    accepted, lost = totals()
    assert lost >= n - 1000 - 1  # at most the queue depth (+1 being taken) survived
    assert wait_for(lambda: len(heads) == accepted)  # and each one handled was published
    warned = [st for st in h.diagnostics if values(st)["input.lost"] != "0"]
    assert warned and warned[0].level == DiagnosticStatus.WARN and "lost before the node" in warned[0].message
    assert values(h.diagnostics[-1])["input.lost_total"] == str(lost)


def test_a_second_publisher_joining_and_leaving_is_no_loss(ros):
    """1 -> 2 -> 1 publishers on the input, their sequence numbers interleaved from the first message on."""
    h = ros("two_pubs", [Parameter("marker_rate", value=0.0)])
    h.wait_connected([])
    # a node of its own that no executor spins, so its publisher can be destroyed while the others run
    other = rclpy.create_node("second_publisher", context=h.tester.context, namespace="two_pubs")
    second = other.create_publisher(Imu, "imu", RELIABLE)
    node_sub = next(s for s in h.node.subscriptions if s.topic_name == "/two_pubs/imu")
    assert wait_for(lambda: node_sub.get_publisher_count() == 2 and second.get_subscription_count() == 1)
    m = Imu()
    m.linear_acceleration.z = 9.81
    base, sent = BASE_SEC * NS, 0
    t_next = time.monotonic()
    for k in range(700):  # A alone, then A and B (B's stamps half a period later), then A alone
        pubs = [(h.imu_pub, 0)] + ([(second, 500_000)] if 300 <= k < 500 else [])
        for pub, offset in pubs:
            t_ns = base + k * 1_000_000 + offset
            m.header.stamp = Time(sec=t_ns // NS, nanosec=t_ns % NS)
            pub.publish(m)
            sent += 1
        if k == 500:
            other.destroy_node()  # the second publisher leaves
        if k % 10 == 9:  # about 1 kHz: the node's 1000-deep input queue never overruns
            t_next += 0.01
            time.sleep(max(0.0, t_next - time.monotonic()))

    def totals() -> tuple[int, int, int]:
        vs = [values(st) for st in h.diagnostics]
        return (sum(int(v["input.accepted"]) for v in vs), sum(int(v["rejected.stamp_not_increasing"]) for v in vs),
                sum(int(v["input.lost"]) for v in vs))
    # two writers' samples may arrive out of stamp order: those are dropped as not increasing, not lost
    assert wait_for(lambda: sum(totals()[:2]) == sent), totals()
    assert totals()[2] == 0 and values(h.diagnostics[-1])["input.lost_total"] == "0"
    assert not any("lost before the node" in st.message for st in h.diagnostics)


@pytest.mark.slow
def test_latency_above_its_limit_warns(ros):
    """Stamps 20 ms old: the p99 is above 5 ms by construction, so diagnostics warn; a 10 s limit does not."""
    strict = ros("lat_strict", [Parameter("max_latency_p99", value=0.005)])
    loose = ros("lat_loose", [Parameter("max_latency_p99", value=10)])  # an integer for a double
    for h in (strict, loose):
        heads = h.listen("head_displacement", Vector3Stamped)
        h.wait_connected(["head_displacement"])
        now = h.tester.get_clock().now().nanoseconds - 20_000_000
        sig = braking_signal(200)
        h.publish([now + k * 1_000_000 for k in range(len(sig))], sig)
        assert wait_for(lambda heads=heads: len(heads) >= 200)
        assert wait_for(lambda h=h: any(values(st)["input.accepted"] != "0" for st in h.diagnostics))
    busy = [st for st in strict.diagnostics if values(st)["input.accepted"] != "0"]
    assert float(values(busy[0])["latency.p99_s"]) > 0.005
    assert busy[0].level == DiagnosticStatus.WARN and "latency p99" in busy[0].message
    calm = [st for st in loose.diagnostics if values(st)["input.accepted"] != "0"]
    assert "latency" not in calm[0].message and loose.node.get_parameter("max_latency_p99").value == 10.0


@pytest.mark.slow
def test_a_frame_id_change_relabels_every_output_without_a_reset(ros):
    # the outputs are serialized templates: a frame_id of another length moves every value's offset
    h = ros("frame")
    topics = {"head_displacement": Vector3Stamped, "head_position": PointStamped, "belt_force": WrenchStamped,
              "occupant_node/joint_states": JointState}
    boxes = {t: h.listen(t, mt) for t, mt in topics.items()}
    h.wait_connected(list(topics))
    sig = braking_signal(400)
    stamps = [BASE_SEC * NS + k * 1_000_000 for k in range(len(sig))]
    h.publish(stamps[:200], sig[:200])
    assert wait_for(lambda: all(len(b) >= 200 for b in boxes.values()))
    assert all(r.successful for r in h.set_params([Parameter("frame_id", value="vehicle/rear_axle_1"),
                                                   Parameter("position_frame_id", value="seat_2/imu_point")]))
    h.publish(stamps[200:], sig[200:])
    assert wait_for(lambda: all(len(b) >= len(sig) for b in boxes.values()))
    for topic, box in boxes.items():
        # positions are in the sensor-point frame (the URDF's root), the rest in the vehicle frame
        before, after = (("occupant_base", "seat_2/imu_point") if topic == "head_position"
                         else ("base_link", "vehicle/rear_axle_1"))
        assert [m.header.frame_id for m in box] == [before] * 200 + [after] * 200, topic
    got = head_by_stamp(boxes["head_displacement"])
    assert sorted(got) == stamps
    ref = offline(sig)  # no reset: one run over all 400 samples
    assert max(float(np.max(np.abs(got[s] - ref[k]))) for k, s in enumerate(stamps)) <= 1e-9
