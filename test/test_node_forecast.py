"""occupant_node's forecast over real DDS: the live outputs unchanged by it, the published forecast equal
to Stepper.forecast from the same state, its diagnostics, and bad forecast parameters refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from helpers import braking_signal
from hypothesis import given
from hypothesis import strategies as st
from rclpy.parameter import Parameter
from ros_helpers import wait_for
from std_msgs.msg import Float64
from test_node import BASE_SEC, NS, head_by_stamp, ros, values  # noqa: F401 (ros: its fixture)

from occupant_ros.config import load_model_config
from occupant_ros.errors import ConfigError
from occupant_ros.model import Profile, Stepper
from occupant_ros.node import _parameters as P

pytestmark = pytest.mark.ros

FC = "occupant_node/forecast/"


def _stamps(n: int) -> list[int]:
    base = BASE_SEC * NS + 987_654_321
    return [base + k * 1_000_000 for k in range(n)]


@pytest.mark.slow
def test_live_outputs_are_bit_identical_with_the_forecast_on_and_off(ros):  # noqa: F811 (the fixture of test_node)
    off = ros("fc_off")
    on = ros("fc_on", [Parameter("forecast_enabled", value=True), Parameter("forecast_rate_hz", value=1000.0),
                       Parameter("forecast_horizon_s", value=0.2)])
    topics = ["head_displacement", "t1_displacement", "chest_displacement", "belt_force"]
    types = [Vector3Stamped, Vector3Stamped, Vector3Stamped, WrenchStamped]
    boxes = {h.ns: [h.listen(t, m) for t, m in zip(topics, types)] for h in (off, on)}
    forecasts = on.listen(FC + "head_displacement", Vector3Stamped)
    off.wait_connected(topics)
    on.wait_connected([*topics, FC + "head_displacement"])
    sig = braking_signal(1000)
    stamps = _stamps(len(sig))
    off.publish(stamps, sig)
    on.publish(stamps, sig)
    assert wait_for(lambda: all(len(b) >= len(sig) for bs in boxes.values() for b in bs))
    assert wait_for(lambda: len(forecasts) > 0)  # the forecast ran alongside
    for b_off, b_on in zip(boxes["fc_off"], boxes["fc_on"]):
        assert [m.header.stamp for m in b_off] == [m.header.stamp for m in b_on]
        assert b_off == b_on  # every field, bit for bit
    head = head_by_stamp(boxes["fc_on"][0])
    assert abs(head[stamps[-1]][0]) > 0.02  # over a real excursion


def _reference(configs: list, sig: np.ndarray, k: int, profile: Profile, horizon: float):
    """Stepper.forecast after the samples 0..k, offline."""
    n = k + 1
    stepper = Stepper(configs)
    stepper.run(np.column_stack([sig[:n], np.full(n, np.nan), np.full(n, np.nan)]))
    return stepper.forecast([profile], horizon)


@pytest.mark.slow
def test_a_family_forecast_equals_stepper_forecast_from_the_same_state_and_is_diagnosed(ros):  # noqa: F811 (the fixture of test_node)
    horizon, family = 0.3, ["DA", "DD"]
    h = ros("fc_eq", [Parameter("forecast_enabled", value=True), Parameter("forecast_horizon_s", value=horizon),
                      Parameter("forecast_profile", value="ramp"), Parameter("family", value=family)])
    names = ["head_displacement", "t1_displacement", "chest_displacement", "err/head_displacement",
             "family/head_displacement/min", "family/head_displacement/max", "family/chest_displacement/max"]
    boxes = {n: h.listen(FC + n, Vector3Stamped) for n in names}
    benefit = h.listen(FC + "err_benefit", Float64)
    live = h.listen("DA/head_displacement", Vector3Stamped)
    h.wait_connected([*(FC + n for n in names), FC + "err_benefit", "DA/head_displacement"])
    sig = braking_signal(1000)
    stamps = _stamps(len(sig))
    h.publish(stamps, sig)
    assert wait_for(lambda: len(live) >= len(sig))
    late = stamps[600] + round(horizon * NS)  # a forecast from well into the braking
    assert wait_for(lambda: any(m.header.stamp.sec * NS + m.header.stamp.nanosec >= late
                                for m in boxes["head_displacement"]))
    fc = h.node.core._forecaster
    assert wait_for(lambda: not fc._busy)  # the last forecast is published
    assert wait_for(lambda: len(benefit) == fc.published_total == len(boxes["head_displacement"])
                    and all(len(b) == len(benefit) for b in boxes.values()))
    heads = boxes["head_displacement"]
    assert all(m.header.frame_id == "base_link" for m in heads)
    configs = [load_model_config(parameter_set=s) for s in family]
    profile = Profile.ramp(P.DEFAULT_FORECAST_RAMP_DECEL, P.DEFAULT_FORECAST_RAMP_JERK)
    checked = 0
    for i, m in enumerate(heads):
        stamp = m.header.stamp.sec * NS + m.header.stamp.nanosec
        k = (stamp - round(horizon * NS) - stamps[0]) // 1_000_000
        assert stamps[k] + round(horizon * NS) == stamp  # stamped at the time it predicts
        if k < 500 and i != len(heads) - 1:
            continue  # the reference is an offline run per forecast: a few are enough
        res = _reference(configs, sig, k, profile, horizon)
        want = {
            "head_displacement": np.median(res.head[:, 0, 0], axis=0),
            "t1_displacement": np.median(res.t1[:, 0, 0], axis=0),
            "chest_displacement": np.median(res.chest[:, 0, 0], axis=0),
            "err/head_displacement": np.median(res.head[:, 0, 1], axis=0),
            "family/head_displacement/min": res.head[:, 0, 0].min(axis=0),
            "family/head_displacement/max": res.head[:, 0, 0].max(axis=0),
            "family/chest_displacement/max": res.chest[:, 0, 0].max(axis=0),
        }
        for n in names:
            v = boxes[n][i].vector
            np.testing.assert_allclose([v.x, v.y, v.z], want[n], rtol=0, atol=1e-9, err_msg=n)
        assert abs(benefit[i].data - float(np.median(res.err_benefit()[:, 0]))) <= 1e-9
        assert abs(want["head_displacement"][0]) > 0.02  # a real excursion ahead
        checked += 1
    assert checked >= 2
    # the diagnostics report the forecasts: how many, how late, how many skipped
    assert wait_for(lambda: any(int(values(s).get("forecast.published", "0")) > 0 for s in h.diagnostics))
    kv = next(values(s) for s in h.diagnostics if int(values(s).get("forecast.published", "0")) > 0)
    assert math.isfinite(float(kv["forecast.latency.median_s"]))
    assert int(kv["forecast.skipped"]) >= 0 and int(kv["forecast.skipped_total"]) >= int(kv["forecast.skipped"])


def test_bad_forecast_parameters_are_refused_at_the_node_in_one_line(ros):  # noqa: F811 (the fixture of test_node)
    h = ros("fc_bad", [Parameter("forecast_enabled", value=True)])
    for p in (Parameter("forecast_rate_hz", value=2000.0), Parameter("forecast_rate_hz", value=0.0),
              Parameter("forecast_horizon_s", value=-1.0), Parameter("forecast_profile", value="brake"),
              Parameter("forecast_ramp_jerk", value=0.0), Parameter("forecast_enabled", value=False)):
        (r,) = h.set_params([p])
        assert not r.successful and r.reason and "\n" not in r.reason, p.name
    (r,) = h.set_params([Parameter("forecast_profile", value="ramp")])
    assert r.successful and h.node.core.settings.forecast_profile == "ramp"


def test_forecast_parameter_defaults():
    d = P.default_settings()
    assert (d.forecast_enabled, d.forecast_rate_hz, d.forecast_horizon_s, d.forecast_profile) == (
        False, 50.0, 1.5, "hold")


@given(name=st.sampled_from(["forecast_rate_hz", "forecast_horizon_s", "forecast_ramp_decel", "forecast_ramp_jerk"]),
       value=st.one_of(st.floats(), st.integers(-2**63, 2**63 - 1), st.booleans(), st.text(max_size=5)))
def test_generated_forecast_values_are_accepted_in_range_or_refused_in_one_line(name, value):
    spec = P.SPEC_BY_NAME[name]
    ok = (not isinstance(value, (bool, str)) and math.isfinite(value) and spec.lo <= value <= spec.hi)
    if ok:
        assert getattr(P.settings_from_values({name: value}), name) == float(value)
    else:
        with pytest.raises(ConfigError, match=rf"^{name}: [^\n]*$"):
            P.settings_from_values({name: value})


@given(value=st.one_of(st.text(max_size=8), st.integers(-2**63, 2**63 - 1), st.none()))
def test_generated_profiles_and_switches_are_refused_unless_known(value):
    if value in P.FORECAST_PROFILES:
        assert P.settings_from_values({"forecast_profile": value}).forecast_profile == value
    else:
        with pytest.raises(ConfigError, match=r"^forecast_profile: [^\n]*$"):
            P.settings_from_values({"forecast_profile": value})
    with pytest.raises(ConfigError, match=r"^forecast_enabled: [^\n]*$"):
        P.settings_from_values({"forecast_enabled": value})


@pytest.mark.slow
def test_the_managed_node_starts_and_stops_the_forecast_with_its_transitions():
    from lifecycle_msgs.msg import Transition
    from ros_helpers import RELIABLE, braking_through_node, stop_process
    from sensor_msgs.msg import Imu
    from test_lifecycle_node import managed

    topic = "/lc/occupant_node/forecast/head_displacement"
    with managed("forecast_enabled:=true", "forecast_horizon_s:=0.2") as (p, orch):
        node = orch.node
        heads: list[Vector3Stamped] = []
        forecasts: list[Vector3Stamped] = []
        node.create_subscription(Vector3Stamped, "head_displacement", heads.append, RELIABLE)
        node.create_subscription(Vector3Stamped, topic, forecasts.append, RELIABLE)
        imu_pub = node.create_publisher(Imu, "imu", RELIABLE)
        assert node.count_publishers(topic) == 0  # nothing before configure
        for _ in range(2):  # and again after cleanup
            assert orch.transition(Transition.TRANSITION_CONFIGURE)
            assert wait_for(lambda: node.count_publishers(topic) == 1)
            assert orch.transition(Transition.TRANSITION_ACTIVATE)
            heads.clear()
            forecasts.clear()
            braking_through_node(imu_pub, heads, 300)
            assert wait_for(lambda: len(forecasts) > 0)
            assert orch.transition(Transition.TRANSITION_DEACTIVATE)
            assert orch.transition(Transition.TRANSITION_CLEANUP)
            assert wait_for(lambda: node.count_publishers(topic) == 0)
        stop_process(p)
