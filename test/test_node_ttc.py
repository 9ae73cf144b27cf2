"""occupant_node's time-to-collision input over real DDS: generated TTC streams (good, stale, passed,
beyond the horizon, malformed) set the forecast's evaluation time and its stamp; the forecast (peaks
and envelope included) equals Stepper.forecast(..., ttc_s=...) of the same samples; the live outputs
stay bit-identical with the forecast off, on, and on with TTC; bad TTCs are counted, never fatal."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from helpers import braking_signal
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.parameter import Parameter
from ros_helpers import RELIABLE, stamp_ns, wait_for
from sensor_msgs.msg import TimeReference
from std_msgs.msg import Float64
from test_node import BASE_SEC, NS, ros, values  # noqa: F401 (ros: its fixture)

from occupant_ros.config import load_model_config
from occupant_ros.model import Profile, Stepper
from occupant_ros.node import _parameters as P
from occupant_ros.node._forecaster import Ttc, ttc_at, ttc_of

pytestmark = pytest.mark.ros

FAMILY = ["DA", "DD"]
HORIZON = 0.3  # s
TIMEOUT = 0.01  # s: a TTC is current for the forecast of its own chunk only (chunks are 20 ms apart)
CHUNK = 20  # samples (1 ms apart) per forecast at 50 Hz
MS = 1_000_000
FC = "occupant_node/forecast/"
BODIES = ("head", "t1", "chest")
VECTORS = [f"{b}_displacement" for b in BODIES] + ["err/head_displacement"] + [
    f"family/{b}_displacement/{m}" for b in BODIES for m in ("min", "max")]
PEAKS = [f"peak/{b}_excursion" for b in BODIES] + [
    f"family/peak/{b}_excursion/{m}" for b in BODIES for m in ("min", "max")]
PEAK_TIMES = [f"peak/{b}_excursion_time" for b in BODIES]
LIVE = [(f"{s}/{t}", m) for s in FAMILY for t, m in (("head_displacement", Vector3Stamped),
                                                     ("t1_displacement", Vector3Stamped),
                                                     ("belt_force", WrenchStamped))] + [
    ("family/head_displacement/max", Vector3Stamped), ("family/t1_displacement/min", Vector3Stamped)]

# one TTC event per chunk, relative to the chunk's first stamp t0: (kind, decision - t0, collision - t0) [ns]
_H = round(HORIZON * NS)
EVENTS = st.one_of(
    st.tuples(st.just("ttc"), st.integers(-5 * MS, 0), st.integers(1, _H)),  # good
    st.tuples(st.just("ttc"), st.integers(-5 * MS, -2 * MS), st.integers(-MS, 0)),  # passed at t0
    st.tuples(st.just("ttc"), st.integers(-5 * MS, 5 * MS), st.integers(_H + 1, _H + 20 * MS)),  # beyond
    st.tuples(st.just("ttc"), st.integers(-5 * MS, 5 * MS), st.integers(-20 * MS, _H + 20 * MS)),  # any
    st.tuples(st.just("ttc"), st.integers(-200 * MS, -11 * MS), st.integers(1, _H)),  # stale
    st.just(("none", 0, 0)),
    st.tuples(st.just("nanosec"), st.integers(-5 * MS, 0), st.integers(1, _H)),  # malformed stamp
    st.tuples(st.just("unset"), st.just(0), st.integers(1, _H)),  # zero decision stamp
)


def _time(t_ns: int) -> Time:
    return Time(sec=t_ns // NS, nanosec=t_ns % NS)


def _message(kind: str, t0: int, d: int, r: int) -> TimeReference:
    m = TimeReference(source="test")
    m.header.stamp = _time(0) if kind == "unset" else _time(t0 + d)
    m.time_ref = _time(t0 + r)
    if kind == "nanosec":
        m.time_ref.nanosec = 1_500_000_000
    return m


class Expect:
    """What the node's forecast must do with the TTC stream: the rule of docs/node.md, step by step."""

    def __init__(self) -> None:
        self.slot: tuple[int, int] | None = None
        self.refused = self.unusable = self.stale = self.used = 0

    def receive(self, m: TimeReference) -> None:
        d = m.header.stamp.sec * NS + m.header.stamp.nanosec
        c = m.time_ref.sec * NS + m.time_ref.nanosec
        if m.time_ref.nanosec >= NS or d <= 0 or c <= d:
            self.refused += 1
        else:
            self.slot = (d, c)

    def at(self, t0: int) -> tuple[float | None, int]:
        """(ttc_s, stamp of the forecast) for the forecast after the sample at t0."""
        if self.slot is not None:
            d, c = self.slot
            rel = (c - t0) / NS
            if t0 - d > TIMEOUT * NS:
                self.stale += 1
            elif rel <= 0.0 or rel > HORIZON:
                self.unusable += 1
            else:
                self.used += 1
                return rel, c
            self.slot = None
        return None, t0 + round(HORIZON * NS)


class Rig:
    """Three nodes fed the same samples: forecast off, on without TTC, on with the generated TTC stream."""

    def __init__(self, make: Any) -> None:
        fc = [Parameter("forecast_enabled", value=True), Parameter("forecast_horizon_s", value=HORIZON),
              Parameter("forecast_profile", value="ramp"), Parameter("forecast_ttc_timeout_s", value=TIMEOUT)]
        base = [Parameter("family", value=FAMILY)]
        self.off, self.on, self.ttc = make("tt_off", base), make("tt_on", base + fc), make("tt_ttc", base + fc)
        self.live = {h.ns: [h.listen(t, m) for t, m in LIVE] for h in (self.off, self.on, self.ttc)}
        self.fc = {h.ns: {n: h.listen(FC + n, Vector3Stamped) for n in VECTORS} for h in (self.on, self.ttc)}
        for h in (self.on, self.ttc):
            self.fc[h.ns].update({n: h.listen(FC + n, Float64) for n in [*PEAKS, "err_benefit"]})
            self.fc[h.ns].update({n: h.listen(FC + n, Time) for n in PEAK_TIMES})
        self.ttc_pub = self.ttc.tester.create_publisher(TimeReference, "time_to_collision", RELIABLE)
        self.off.wait_connected([t for t, _ in LIVE])
        for h in (self.on, self.ttc):
            h.wait_connected([*(t for t, _ in LIVE), *(FC + n for n in self.fc[h.ns])])
        ttc_sub = next(s for s in self.ttc.node.subscriptions if s.topic_name.endswith("/time_to_collision"))
        assert wait_for(lambda: self.ttc_pub.get_subscription_count() >= 1 and ttc_sub.get_publisher_count() >= 1)
        self.expect = Expect()
        self.examples = itertools.count()

    def forecasters(self) -> list[Any]:
        return [self.on.node.core._forecaster, self.ttc.node.core._forecaster]


_rig: list[Rig] = []


def _reference(sig: np.ndarray, k: int, ttc_s: float | None):
    n = k + 1
    stepper = Stepper([load_model_config(parameter_set=s) for s in FAMILY])
    stepper.run(np.column_stack([sig[:n], np.full(n, np.nan), np.full(n, np.nan)]))
    profile = Profile.ramp(P.DEFAULT_FORECAST_RAMP_DECEL, P.DEFAULT_FORECAST_RAMP_JERK)
    return stepper.forecast([profile], HORIZON, ttc_s=ttc_s)


def _want(res: Any, t0: int) -> dict[str, Any]:
    """What the node publishes of res, computed here from the ForecastResult's arrays."""
    want: dict[str, Any] = {}
    for b in BODIES:
        d = getattr(res, b)[:, 0, 0]
        want[f"{b}_displacement"] = np.median(d, axis=0)
        want[f"family/{b}_displacement/min"], want[f"family/{b}_displacement/max"] = d.min(axis=0), d.max(axis=0)
        pk, at = getattr(res, f"{b}_peak")[:, 0, 0], getattr(res, f"{b}_peak_time")[:, 0, 0]
        want[f"peak/{b}_excursion"] = np.median(pk)
        want[f"family/peak/{b}_excursion/min"], want[f"family/peak/{b}_excursion/max"] = pk.min(), pk.max()
        want[f"peak/{b}_excursion_time"] = t0 + round((np.median(np.where(np.isnan(at), res.t0, at)) - res.t0) * NS)
    want["err/head_displacement"] = np.median(res.head[:, 0, 1], axis=0)
    want["err_benefit"] = np.median(res.err_benefit()[:, 0])
    return want


def _check(box: dict[str, list[Any]], i: int, want: dict[str, Any], stamp: int) -> None:
    for n in VECTORS:
        m = box[n][i]
        assert stamp_ns(m) == stamp, n  # stamped at the time it predicts
        np.testing.assert_allclose([m.vector.x, m.vector.y, m.vector.z], want[n], rtol=0, atol=1e-9, err_msg=n)
    for n in [*PEAKS, "err_benefit"]:
        assert abs(box[n][i].data - want[n]) <= 1e-9, n
    for n in PEAK_TIMES:
        assert abs(box[n][i].sec * NS + box[n][i].nanosec - want[n]) <= 1000, n  # 1 µs: the float time axis


@pytest.mark.slow
@settings(max_examples=15)
@given(events=st.lists(EVENTS, min_size=1, max_size=5), start=st.sampled_from([0, 150, 300]))
def test_generated_ttc_streams_set_the_forecast_and_leave_the_live_outputs_alone(ros, events, start):  # noqa: F811
    if not _rig:
        _rig.append(Rig(ros))
    rig = _rig[0]
    n = len(events) * CHUNK
    sig = braking_signal(start + n)[start:].copy()
    sig[:, 0] = np.arange(n) * 0.001
    # each example 10 s after the last: the stamp gap restarts every node's model, as from rest
    base = (BASE_SEC + 10 * next(rig.examples)) * NS + 123_456_789
    stamps = [base + k * MS for k in range(n)]
    before = {ns: {name: len(b) for name, b in boxes.items()} for ns, boxes in rig.fc.items()}
    live_before = {ns: [len(b) for b in boxes] for ns, boxes in rig.live.items()}
    ttc_fc = rig.ttc.node.core._forecaster
    expected: list[tuple[int, float | None, int]] = []  # (k, ttc_s, stamp) per forecast
    for i, (kind, d, r) in enumerate(events):
        k = i * CHUNK
        if kind != "none":
            got = ttc_fc.ttc_received
            msg = _message(kind, stamps[k], d, r)
            rig.ttc_pub.publish(msg)
            assert wait_for(lambda got=got: ttc_fc.ttc_received > got)
            rig.expect.receive(msg)
        expected.append((k, *rig.expect.at(stamps[k])))
        for h in (rig.off, rig.on, rig.ttc):
            h.publish(stamps[k:k + CHUNK], sig[k:k + CHUNK])
        assert wait_for(lambda k=k: all(len(b) >= before + k + CHUNK for ns, boxes in rig.live.items()
                                    for b, before in zip(boxes, live_before[ns])))
        # this chunk's forecast is out before the next TTC and chunk: each forecast has a known TTC and state
        assert wait_for(lambda i=i: all(len(rig.fc[ns]["err_benefit"]) == before[ns]["err_benefit"] + i + 1
                                    for ns in rig.fc) and not any(f._busy for f in rig.forecasters()))
    for f in rig.forecasters():
        assert f.failed == 0
    assert (ttc_fc.ttc_refused, ttc_fc.ttc_unusable, ttc_fc.ttc_stale, ttc_fc.ttc_used_total) == (
        rig.expect.refused, rig.expect.unusable, rig.expect.stale, rig.expect.used)
    # the forecasts, with and without TTC, equal the offline forecast of the same samples
    assert wait_for(lambda: all(len(b) == before[ns][name] + len(events) for ns, boxes in rig.fc.items()
                                for name, b in boxes.items()))
    for i, (k, ttc_s, stamp) in enumerate(expected):
        res = _reference(sig, k, ttc_s)
        _check({name: b[before["tt_ttc"][name]:] for name, b in rig.fc["tt_ttc"].items()}, i,
               _want(res, stamps[k]), stamp)
        plain = res if ttc_s is None else _reference(sig, k, None)
        _check({name: b[before["tt_on"][name]:] for name, b in rig.fc["tt_on"].items()}, i,
               _want(plain, stamps[k]), stamps[k] + round(HORIZON * NS))
    # the live outputs: bit for bit the same with the forecast off, on, and on with TTC
    for b_off, b_on, b_ttc in zip(*(rig.live[h] for h in ("tt_off", "tt_on", "tt_ttc"))):
        assert b_off == b_on == b_ttc


@pytest.mark.slow
def test_the_diagnostics_count_the_ttc_and_a_ttc_storm_is_harmless(ros):  # noqa: F811 (the fixture of test_node)
    h = ros("tt_diag", [Parameter("forecast_enabled", value=True), Parameter("forecast_horizon_s", value=HORIZON)])
    live = h.listen("head_displacement", Vector3Stamped)
    heads = h.listen(FC + "head_displacement", Vector3Stamped)
    pub = h.tester.create_publisher(TimeReference, "time_to_collision", RELIABLE)
    h.wait_connected(["head_displacement", FC + "head_displacement"])
    fc = h.node.core._forecaster
    base = (BASE_SEC + 5000) * NS
    for k in range(200):  # a storm of malformed ones: counted, logged at most once a second
        pub.publish(_message("nanosec" if k % 2 else "unset", base, 0, MS))
    good = _message("ttc", base, 0, round(0.1 * NS))  # then a good one for the first forecast

    def arrived() -> bool:  # best effort, 10 deep: the storm may push it out; send until one is taken
        if fc._ttc is not None:
            return True
        pub.publish(good)
        return False
    assert wait_for(arrived)
    assert fc.ttc_refused >= 1 and fc.ttc_received > fc.ttc_refused
    got = fc.ttc_received
    sig = braking_signal(100)
    h.publish([base + k * MS for k in range(100)], sig)
    assert wait_for(lambda: len(live) >= 100 and len(heads) >= 1)
    assert stamp_ns(heads[0]) == base + round(0.1 * NS)  # the first forecast predicts the collision time
    assert wait_for(lambda: any(int(values(s).get("forecast.ttc.used", "0")) > 0 for s in h.diagnostics))
    kv = values(h.diagnostics[-1])
    assert int(kv["forecast.ttc.bad_total"]) >= fc.ttc_refused and int(kv["forecast.ttc.received_total"]) > got
    assert int(kv["forecast.ttc.stale_total"]) >= 0
    assert h.node.core.fatal_error is None


def test_ttc_messages_are_read_and_judged_as_documented():
    m = _message("ttc", 10 * NS, -MS, 200 * MS)
    assert ttc_of(m) == Ttc(10 * NS - MS, 10 * NS + 200 * MS)
    for bad in (_message("nanosec", NS, 0, MS), _message("unset", NS, 0, MS), _message("ttc", NS, 5, 5)):
        reason = ttc_of(bad)
        assert isinstance(reason, str) and "\n" not in reason
    s = P.default_settings()
    t = Ttc(NS, NS + round(0.5 * NS))
    assert ttc_at(t, NS, s) == 0.5
    assert ttc_at(t, NS + round(s.forecast_ttc_timeout_s * NS) + 1, s) is None  # stale
    assert isinstance(ttc_at(Ttc(NS, NS + 2 * NS), NS, s), str)  # beyond the 1.5 s horizon
    assert isinstance(ttc_at(Ttc(NS, NS + MS), NS + 2 * MS, s), str)  # passed


@given(timeout=st.one_of(st.floats(), st.integers(-10, 100), st.text(max_size=3)))
def test_generated_ttc_timeouts_are_accepted_in_range_or_refused_in_one_line(timeout):
    from occupant_ros.errors import ConfigError
    if not isinstance(timeout, str) and 0.001 <= timeout <= 10.0:
        assert P.settings_from_values({"forecast_ttc_timeout_s": timeout}).forecast_ttc_timeout_s == float(timeout)
    else:
        with pytest.raises(ConfigError, match=r"^forecast_ttc_timeout_s: [^\n]*$"):
            P.settings_from_values({"forecast_ttc_timeout_s": timeout})


@pytest.mark.slow
def test_the_managed_node_subscribes_the_ttc_from_configure_to_cleanup():
    from lifecycle_msgs.msg import Transition
    from ros_helpers import stop_process
    from test_lifecycle_node import managed

    topic = "/lc/time_to_collision"
    with managed("forecast_enabled:=true") as (p, orch):
        node = orch.node
        assert node.count_subscribers(topic) == 0  # nothing before configure
        for _ in range(2):  # and again after cleanup
            assert orch.transition(Transition.TRANSITION_CONFIGURE)
            assert wait_for(lambda: node.count_subscribers(topic) == 1)
            assert orch.transition(Transition.TRANSITION_CLEANUP)
            assert wait_for(lambda: node.count_subscribers(topic) == 0)
        stop_process(p)
