"""occupant_node's pure parts: message conversion, input gate, LiveModel, builders, parameters (no DDS)."""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from helpers import braking_signal
from hypothesis import given
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from visualization_msgs.msg import MarkerArray

from occupant_ros import config as C
from occupant_ros.errors import ConfigError, one_line
from occupant_ros.model import Out, Sample, Stepper
from occupant_ros.node import _conversion as conversion
from occupant_ros.node import _diagnostics as diagnostics
from occupant_ros.node import _gate as gate
from occupant_ros.node import _live as live
from occupant_ros.node import _messages as messages
from occupant_ros.node import _parameters as P
from occupant_ros.paths import config_dir

G = 9.81


@pytest.fixture(scope="module")
def default_cfg():
    return C.load_model_config()


def imu(sec: int, nsec: int, fx: float = 0.0, fy: float = 0.0, fz: float = G, wz: float = 0.0) -> Imu:
    m = Imu()
    m.header.stamp = Time(sec=sec, nanosec=nsec)
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = fx, fy, fz
    m.angular_velocity.z = wz
    return m


# --------------------------------------------------------------------------- conversion
def convert(m: Imu, rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[int, int, float, float, float]:
    """(code, t_ns, ax, ay, yaw rate) of an Imu mounted at rpy."""
    return conversion.message_sample(m, conversion.mounting(rpy))


def test_identity_mounting_passes_xy_specific_force_through_exactly():
    assert convert(imu(12, 345, fx=-7.3, fy=1.25, wz=0.3)) == (0, 12 * conversion.NS_PER_S + 345, -7.3, 1.25, 0.3)


def test_yawed_mounting_rotates_into_the_vehicle_frame():
    # IMU x axis points along vehicle +y (yaw +90 deg): an IMU-x reading is vehicle lateral
    _, _, ax, ay, wz = convert(imu(0, 0, fx=2.0, wz=0.5), (0.0, 0.0, math.pi / 2))
    assert ax == pytest.approx(0.0, abs=1e-12) and ay == pytest.approx(2.0) and wz == pytest.approx(0.5)


def test_pitched_mounting_at_rest_gives_zero_acceleration():
    # REP 145: an IMU pitched by p on a level vehicle at rest reads gravity's reaction in its own axes
    p = 0.3
    f_imu = (-G * math.sin(p), 0.0, G * math.cos(p))  # R^T (0, 0, G) for a pitch rotation
    _, _, ax, ay, _ = convert(imu(0, 0, *f_imu), (0.0, p, 0.0))
    assert ax == pytest.approx(0.0, abs=1e-12) and ay == pytest.approx(0.0, abs=1e-12)


def test_rotation_matrix_is_orthonormal():
    r = conversion.mounting_rotation((0.4, -0.2, 2.0))
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


@pytest.mark.parametrize("field", ["linear_acceleration_covariance", "angular_velocity_covariance"])
def test_field_not_provided_is_rejected(field):
    m = imu(0, 0)
    cov = list(getattr(m, field))
    cov[0] = -1.0
    setattr(m, field, cov)
    assert convert(m)[0] == conversion.NO_DATA and conversion.reason(conversion.NO_DATA) == conversion.REJECT_NO_DATA


def test_non_finite_imu_and_accel_are_rejected():
    assert convert(imu(0, 0, fx=math.nan))[0] == conversion.NON_FINITE
    a = AccelStamped()
    a.accel.angular.z = math.inf
    assert conversion.message_sample(a, conversion.mounting((0.0, 0.0, 0.0)))[0] == conversion.NON_FINITE


# --------------------------------------------------------------------------- live model
def live_model(cfg, kind: str = "imu") -> live.LiveModel:
    return live.LiveModel(Stepper([cfg]), kind, 0.1, 1.0, 15.0)


def test_live_model_equals_offline_run(default_cfg):
    lm = live_model(default_cfg)
    sig = braking_signal(600)
    base = 1_700_000_123 * conversion.NS_PER_S
    heads = []
    for k, (_t, ax, ay, w) in enumerate(sig):
        heads.append(lm.process(base + k * 1_000_000, ax, ay, w).rows[0][Out.HEAD_X:Out.HEAD_Z + 1])
    samples = np.column_stack([sig, np.full(len(sig), np.nan), np.full(len(sig), np.nan)])
    ref = Stepper([default_cfg]).run(samples)
    np.testing.assert_allclose(np.array(heads), ref.head[0], atol=1e-12, rtol=0)
    assert abs(ref.head[0, -1, 0]) > 0.01  # the manoeuvre actually moved the head


def last_sample(lm: live.LiveModel) -> np.ndarray:
    """The sample the stepper was last given (layout.Sample order)."""
    return lm.stepper.last_shared_sample


def test_accel_input_integrates_the_yaw_rate(default_cfg):
    lm = live_model(default_cfg, "accel")
    for k in range(11):
        lm.process(k * 10_000_000, 0.0, 0.0, 2.0)  # 2 rad/s^2 for 0.1 s
    sample = last_sample(lm)
    assert sample[Sample.YAW_RATE] == pytest.approx(0.2) and sample[Sample.YAW_ACC] == 2.0


def test_err_signal_is_latched_into_the_samples(default_cfg):
    lm = live_model(default_cfg)
    lm.process(0, 0.0, 0.0, 0.0)
    assert math.isnan(last_sample(lm)[Sample.ERR])
    lm.set_err(True)
    lm.process(1_000_000, 0.0, 0.0, 0.0)
    assert last_sample(lm)[Sample.ERR] == 1.0


def test_divergence_resets_and_publishes_nothing(default_cfg):
    lm = live_model(default_cfg)
    lm.process(0, 0.0, 0.0, 0.0)
    assert lm.process(1_000_000, -1e6, 0.0, 0.0) is None
    assert lm.total_restarts[gate.RESTART_DIVERGED] == 1 and lm.diverged_since_report
    np.testing.assert_array_equal(lm.stepper.state, Stepper([default_cfg]).state)


def test_a_message_allocates_no_arrays_or_result_objects(default_cfg):
    """The hot path writes into buffers it keeps: per message, only the Python floats of its rows.

    The bound is what a message may allocate for a moment (tracemalloc's peak above the memory
    in use before it): one lane's row as a list of floats and the small tuples around it. A
    result object with array views per message, as Stepper.step returns, is several times that.
    """
    lm = live_model(default_cfg)
    sig = braking_signal(400)
    for k in range(200):
        lm.process(k * 1_000_000, float(sig[k, 1]), float(sig[k, 2]), 0.0)
    peaks = []
    tracemalloc.start()
    try:
        for k in range(200, 400):
            tracemalloc.reset_peak()
            before = tracemalloc.get_traced_memory()[0]
            done = lm.process(k * 1_000_000, float(sig[k, 1]), float(sig[k, 2]), 0.0)
            peaks.append(tracemalloc.get_traced_memory()[1] - before)
            del done
        stepper_peak = []
        t0 = lm.stepper.time
        for k in range(1, 21):
            tracemalloc.reset_peak()
            before = tracemalloc.get_traced_memory()[0]
            lm.stepper.step([t0 + k * 1e-3, 0.0, 0.0, 0.0, math.nan, math.nan])
            stepper_peak.append(tracemalloc.get_traced_memory()[1] - before)
    finally:
        tracemalloc.stop()
    per_message = sorted(peaks)[len(peaks) // 2]
    assert per_message <= 1024, per_message
    assert sorted(stepper_peak)[10] > 2 * per_message  # the bound tells the two apart


def test_diverged_rows_are_flagged_or_not_finite():
    def diverged(*rows: list[float]) -> bool:
        return live.diverged(np.array(rows, dtype=float))

    ok = [0.0] * len(Out)
    assert not diverged(ok, ok)
    for col in (Out.HEAD_X, Out.T1_Z, Out.CHEST_Y, Out.BELT_FORCE, Out.THETA2):
        for bad in (math.nan, math.inf, -math.inf):
            r = list(ok)
            r[col] = bad
            assert diverged(ok, r)
    assert diverged([*ok[:-1], 1.0])  # the kernel's own flag
    r = list(ok)
    r[Out.ERR_FORCE] = math.nan  # not a published value
    assert not diverged(r)


def test_out_of_validity_is_flagged_but_integrated(default_cfg):
    lm = live_model(default_cfg)
    lm.process(0, 0.0, 0.0, 0.0)
    done = lm.process(1_000_000, -16.0, 0.0, 0.0)
    assert done is not None and done.out_of_validity and lm.window.out_of_validity == 1


finite_or_not = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -9.0, 1e308, -1e308, math.nan, math.inf]),
)


@given(st.lists(st.tuples(
    st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1), finite_or_not, finite_or_not, finite_or_not,
    finite_or_not, st.booleans(),
), min_size=1, max_size=25))
def test_generated_bad_imu_messages_never_raise_else_and_never_output_nan(default_cfg, msgs):
    messages = []
    for sec, nsec, fx, fy, fz, wz, no_gyro in msgs:
        m = imu(sec, nsec, fx, fy, fz, wz)
        if no_gyro:
            cov = list(m.angular_velocity_covariance)
            cov[0] = -1.0
            m.angular_velocity_covariance = cov
        messages.append(m)
    lm = live_model(default_cfg)
    lm.set_mounting((0.1, -0.05, 0.2))
    feed_and_check(lm, messages)


def feed_and_check(lm: live.LiveModel, messages) -> None:
    """Each message through the rules: a rejection changes no state, an output is never NaN."""
    outcomes = []
    for m in messages:
        before = lm.stepper.state
        outcomes.append(lm.settle(lm.message(m)))
        if outcomes[-1] == live.REJECTED:
            np.testing.assert_array_equal(lm.stepper.state, before)  # loses nothing, changes nothing
        elif outcomes[-1] == live.OK:
            assert np.isfinite(lm.rows[:, Out.HEAD_X:Out.THETA2 + 1]).all()
    # each message published, dropped under a reason, or a divergence reset
    assert outcomes.count(live.OK) == lm.window.accepted
    assert outcomes.count(live.REJECTED) == sum(lm.total_rejected.values())
    assert outcomes.count(live.DIVERGED) == lm.total_restarts[gate.RESTART_DIVERGED]
    assert np.isfinite(lm.stepper.state).all()


@given(st.lists(st.tuples(
    st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1), finite_or_not, finite_or_not, finite_or_not,
), min_size=1, max_size=25))
def test_generated_bad_accel_messages_never_raise_else_and_never_output_nan(default_cfg, msgs):
    """The `input: accel` path: AccelStamped with any stamp and any (non-finite) values."""
    messages = []
    for sec, nsec, ax, ay, yaw_acc in msgs:
        m = AccelStamped()
        m.header.stamp = Time(sec=sec, nanosec=nsec)
        m.accel.linear.x, m.accel.linear.y, m.accel.angular.z = ax, ay, yaw_acc
        messages.append(m)
    feed_and_check(live_model(default_cfg, "accel"), messages)


# --------------------------------------------------------------------------- builders
def test_marker_head_moves_by_the_published_displacement(default_cfg):
    st_ = Stepper([default_cfg])
    geo = [messages.LaneGeometry.from_config("DD", default_cfg)]
    q0 = st_.initial_q
    res = st_.run(np.column_stack([braking_signal(400), np.full(400, np.nan), np.full(400, np.nan)]))
    painter = messages.MarkerMessage("base_link", geo)

    def head(q):
        arr = deserialize_message(painter.fill(0, 0, [q]), MarkerArray)
        sphere = [m for m in arr.markers if m.type == m.SPHERE][0].pose.position
        return np.array([sphere.x, sphere.y, sphere.z])
    np.testing.assert_allclose(head(res.q[0, -1]) - head(q0[0]), res.head[0, -1], atol=1e-12)
    # reuse moves the points: back at q0 the marker is where a fresh one puts it
    # (as messages: rclpy leaves the CDR padding bytes as they were in memory)
    fresh = deserialize_message(messages.MarkerMessage("base_link", geo).fill(0, 0, q0), MarkerArray)
    assert deserialize_message(painter.fill(0, 0, q0), MarkerArray) == fresh
    many = deserialize_message(messages.MarkerMessage("base_link", geo * 3).fill(0, 0, np.repeat(q0, 3, axis=0)),
                               MarkerArray)
    assert len(many.markers) == 9


# --------------------------------------------------------------------------- parameters
def test_defaults_are_occupant_simulates():
    d = P.default_settings()
    assert (d.model, d.occupant, d.drive, d.belt) == (C.DEFAULT_MODEL, C.DEFAULT_OCCUPANT, C.DEFAULT_DRIVE, C.DEFAULT_BELT)
    assert d.set_names == (C.DEFAULT_PARAMETER_SET[C.DEFAULT_MODEL],)
    assert P.build_configs(d) == [C.load_model_config()]


def test_node_yaml_lists_every_parameter_with_its_default():
    tree = yaml.safe_load((config_dir() / "occupant_node.yaml").read_text())
    assert list(tree) == ["/**"]  # any namespace and node name
    params = tree["/**"]["ros__parameters"]
    assert params == P.default_values()
    assert set(params) == set(P.SPEC_BY_NAME)


def test_integers_for_doubles_become_doubles_and_ranges_hold():
    from rclpy.parameter import Parameter

    got = P.numbers_as_doubles([Parameter("marker_rate", value=10), Parameter("sensor_to_hip", value=[1, 0]),
                                Parameter("model", value="single"), Parameter("err_duration", value=True)])
    assert [(p.type_, p.value) for p in got[:2]] == [(Parameter.Type.DOUBLE, 10.0),
                                                     (Parameter.Type.DOUBLE_ARRAY, [1.0, 0.0])]
    assert got[2].value == "single" and got[3].value is True  # not numbers: left to the validation
    assert P.settings_from_values({"err_peak_force": 200}).err_peak_force == 200.0
    with pytest.raises(ConfigError, match=r"^err_peak_force: 5000 is outside \[1, 1000\] N$"):
        P.settings_from_values({"err_peak_force": 5000})
    with pytest.raises(ConfigError, match="err_duration"):
        P.settings_from_values({"err_duration": True})


def test_overrides_reach_the_config():
    s = P.settings_from_values({"sensor_to_hip": [0.5, -0.2], "err_peak_force": 200.0, "err_activation_time": 0.25,
                                "belt": "err"})
    cfg = P.build_configs(s)[0]
    assert cfg.sensor_to_hip == (0.5, -0.2) and cfg.err.peak_force == 200.0 and cfg.err.activation_time == 0.25
    assert math.isnan(P.build_configs(P.default_settings())[0].err.activation_time)


@pytest.mark.parametrize("values, key", [
    ({"model": "triple"}, "model"), ({"input": "gps"}, "input"), ({"sensor_to_hip": [1.0]}, "sensor_to_hip"),
    ({"family": ["DA", "DA"]}, "family"), ({"frame_id": ""}, "frame_id"),
])
def test_bad_settings_name_the_parameter(values, key):
    with pytest.raises(ConfigError, match=key):
        P.settings_from_values(values)


any_value = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12), st.sampled_from(["double", "single", "DA", "SA", "err", "rhd", "imu", "accel", ""]),
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.text(max_size=4),
                       st.booleans()), max_size=5),
    st.binary(max_size=4),
)


@given(st.dictionaries(st.sampled_from(sorted(P.SPEC_BY_NAME)), any_value, min_size=1, max_size=4))
def test_generated_parameter_values_are_refused_with_one_line_naming_the_parameter(values):
    """What the node's validation callback does: any refusal is a ConfigError that names a parameter."""
    try:
        s = P.settings_from_values(values, base=P.default_settings())
    except ConfigError as exc:
        reason = one_line(exc)
        assert "\n" not in reason and any(reason.startswith(f"{name}:") for name in values), reason
        return
    try:
        P.build_configs(s)
    except ConfigError as exc:
        assert "\n" not in one_line(exc)


def test_family_of_wrong_model_is_refused_by_the_config():
    with pytest.raises(ConfigError, match="SA"):
        P.build_configs(P.settings_from_values({"family": ["DA", "SA"]}))


def test_joint_state_rate_defaults_to_every_sample_and_is_range_checked():
    assert P.default_settings().joint_state_rate == P.EVERY_SAMPLE == 0.0
    assert P.settings_from_values({"joint_state_rate": 100}).joint_state_rate == 100.0
    with pytest.raises(ConfigError, match=r"^joint_state_rate: -1 is outside \[0, 10000\] Hz$"):
        P.settings_from_values({"joint_state_rate": -1.0})
    with pytest.raises(ConfigError, match=r"^joint_state_rate: 'fast' is not a number$"):
        P.settings_from_values({"joint_state_rate": "fast"})
    assert "joint_state_rate" not in P.STRUCTURAL  # a change applies from the next sample, no reset


def test_structural_change_lists_names():
    a = P.default_settings()
    b = P.settings_from_values({"parameter_set": "DA", "frame_id": "x"}, base=a)
    assert P.structural_change(a, b) == ["parameter_set"] and set(P.changed(a, b)) == {"parameter_set", "frame_id"}


# --------------------------------------------------------------------------- lost input
def test_loss_from_sequence_numbers_counts_the_missing_ones():
    from occupant_ros.node._loss import LossCounter

    c = LossCounter(max_gap_ns=100_000_000)
    ms = 1_000_000
    for seq in (1, 2, 3, 7, 8, 20):
        c.observe(seq, seq * ms)
    # held until none of them arrived by the settle after next (or 50 messages on)
    assert c.lost == 0 and c.settle() == 0 and c.settle() == 14 and c.lost == 14
    # a new publisher starts again at 1: nothing counted, it numbers on its own
    assert c.observe(1, 21 * ms) == 0 and c.observe(3, 23 * ms) == 0
    c.settle()
    assert c.settle() == 1 and c.lost == 15


def test_loss_from_stamps_without_sequence_numbers():
    from occupant_ros.node._loss import LossCounter

    c = LossCounter(max_gap_ns=100_000_000)
    ms = 1_000_000
    stamps = [0, 1, 2, 3, 6, 7, 8, 9, 10, 60, 61, 261, 262]  # 2 missing at 4-5, 49 at 11-59; 261: a reset gap
    got = [c.observe(None, t * ms) for t in stamps]
    assert got[4] == 2 and got[9] == 49 and got[11] == 0 and c.lost == 51
    # a 1.4-period jitter is no loss
    c2 = LossCounter(max_gap_ns=100_000_000)
    assert sum(c2.observe(None, t) for t in (0, 1_000_000, 2_400_000, 3_400_000)) == 0


def test_diagnostics_warn_on_loss_and_latency_above_their_limits():
    w = live.Window.counted(accepted=990, lost=10, latency_s=[0.001] * 98 + [0.05, 0.05])
    base = dict(name="n", hardware_id="/n", period_s=1.0, set_names=["DD"], belt="standard", diverged=False,
                locked=None, err_force=None, err_signal=math.nan,
                total_rejected=dict.fromkeys(conversion.REJECT_REASONS, 0),
                total_restarts=dict.fromkeys(gate.RESTART_REASONS, 0), validity_acceleration=15.0, total_lost=12)
    st = diagnostics.diagnostic_status(w, diagnostics.ReportContext(**base, max_input_loss=0.001,
                                                                   max_latency_p99=0.01))
    kv = {k.key: k.value for k in st.values}
    assert st.level == DiagnosticStatus.WARN and kv["input.lost"] == "10" and kv["input.lost_total"] == "12"
    assert "10 input samples lost before the node (of 1000)" in st.message and "latency p99 50 ms" in st.message
    quiet = diagnostics.diagnostic_status(w, diagnostics.ReportContext(**base, max_input_loss=0.02,
                                                                      max_latency_p99=0.1))
    assert quiet.level == DiagnosticStatus.OK, quiet.message


# --------------------------------------------------------------------------- command line
_ARG = st.one_of(st.sampled_from(["--ros-args", "-p", "-r", "--params-file", "--help", "-h", "--", "--log-level",
                                  "model:=double", "__ns:=/car", "x:=", ":=", "--remap", "-e"]),
                 st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12))


@given(st.lists(_ARG, max_size=6))
def test_generated_command_lines_are_run_help_or_one_line_exit_2(args):
    import contextlib
    import io

    from occupant_ros.node._occupant_node import USAGE, parse_command_line

    out_buf, err_buf = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out_buf), contextlib.redirect_stderr(err_buf):
        try:
            parse_command_line("occupant_node", USAGE, args)
            code = None
        except SystemExit as exc:
            code = exc.code
    out, err = out_buf.getvalue(), err_buf.getvalue()
    if code == 2:
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("occupant_node: error: "), err
    else:
        assert code in (None, 0) and err == ""
        assert (code == 0) == out.startswith("usage: occupant_node")
