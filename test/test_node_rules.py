"""The node's per-message rules, called directly: each compiled function against what it is specified to do.

conversion (nanosec bound, REP 145 "not provided", mounting, finiteness), the
gate, the loss count (one publisher, several interleaved, joining and leaving),
the Accel yaw integration, the window counters, and their composition in
LiveModel for bytes read by hand and bytes rclpy decodes first.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu
from test_node_serialized import big_endian_imu

from occupant_ros.config import load_model_config
from occupant_ros.model import Stepper
from occupant_ros.node import _conversion as C
from occupant_ros.node import _gate as G
from occupant_ros.node import _live as live
from occupant_ros.node._loss import SETTLE_MESSAGES, LossCounter

NS = C.NS_PER_S
MS = 1_000_000
ANY = st.floats(allow_nan=True, allow_infinity=True)
FINITE = st.floats(-1e6, 1e6)
LEVEL = C.mounting((0.0, 0.0, 0.0))


# -- conversion ------------------------------------------------------------------------------------
@given(sec=st.integers(-(2**31), 2**31 - 1), nanosec=st.integers(0, 2**32 - 1))
def test_stamp_is_integer_nanoseconds_and_nanosec_below_1e9(sec, nanosec):
    code, t_ns = C.stamp_ns(sec, nanosec)
    if nanosec >= NS:
        assert code == C.BAD_STAMP
    else:
        assert code == 0 and t_ns == sec * NS + nanosec


@given(cov=st.tuples(st.sampled_from([-1.0, 0.0, 0.5]), st.sampled_from([-1.0, 0.0])),
       f=st.tuples(ANY, ANY, ANY), w=st.tuples(ANY, ANY, ANY),
       rpy=st.one_of(st.just((0.0, 0.0, 0.0)), st.tuples(*[st.floats(-3.2, 3.2)] * 3)))
def test_imu_sample_rejects_not_provided_and_non_finite_and_rotates(cov, f, w, rpy):
    mount = C.mounting(rpy)
    code, t_ns, ax, ay, yaw_rate = C.imu_sample(mount, 1, 5, *cov, *f, *w)
    if -1.0 in cov:
        assert code == C.NO_DATA
        return
    level = rpy == (0.0, 0.0, 0.0)
    r = C.mounting_rotation(rpy)
    with np.errstate(all="ignore"):
        want = (f[0], f[1], w[2]) if level else (r[0] @ f, r[1] @ f, r[2] @ w)
    if not all(math.isfinite(v) for v in want):
        assert code == C.NON_FINITE
        return
    assert code == 0 and t_ns == NS + 5
    if level:  # passed through untouched (no arithmetic)
        assert (ax, ay, yaw_rate) == want
    else:
        np.testing.assert_allclose((ax, ay, yaw_rate), want, rtol=1e-12, atol=1e-9 * max(1.0, *map(abs, f + w)))


@given(values=st.tuples(ANY, ANY, ANY), nanosec=st.sampled_from([0, NS - 1, NS]))
def test_accel_sample_passes_finite_values_through(values, nanosec):
    code, t_ns, ax, ay, yaw_acc = C.accel_sample(2, nanosec, *values)
    if nanosec >= NS:
        assert code == C.BAD_STAMP
    elif not all(map(math.isfinite, values)):
        assert code == C.NON_FINITE
    else:
        assert (code, t_ns, ax, ay, yaw_acc) == (0, 2 * NS + nanosec, *values)


# -- the gate --------------------------------------------------------------------------------------
@given(steps=st.lists(st.one_of(st.integers(-3 * NS, 3 * NS), st.sampled_from([0, 1, 100 * MS, 100 * MS + 1])),
                      min_size=1, max_size=40))
def test_gate_decides_by_the_spacing_of_stamps(steps):
    g = G.InputGate(0.1, 1.0)
    t_ns, origin, last = 1_700_000_000 * NS, None, None
    for step in steps:
        t_ns += step
        verdict, t = G.decide(g.state, t_ns)
        if last is None:
            want = G.ADMIT
        elif t_ns - last > 100 * MS:
            want = G.GAP
        elif t_ns > last:
            want = G.ADMIT
        else:
            want = G.JUMP_BACK if last - t_ns > NS else G.NOT_AFTER
        assert verdict == want
        if verdict == G.NOT_AFTER:
            continue
        if verdict != G.ADMIT or last is None:
            origin = t_ns
        assert t == (t_ns - origin) / NS  # exact: integer ns, one rounding
        G.commit(g.state, t_ns, verdict != G.ADMIT)
        last = t_ns


# -- lost input ------------------------------------------------------------------------------------
def interleaved(streams: list[list[tuple[int, int]]]) -> list[tuple[int, int]]:
    """Messages (seq, t_ns) of several publishers in stamp order."""
    return sorted((m for s in streams for m in s), key=lambda m: m[1])


def publisher(first_seq: int, start_ns: int, n: int, dropped: set[int] = frozenset(), period: int = MS,
              offset: int = 0) -> list[tuple[int, int]]:
    """n messages numbered from first_seq, one per period; the ones at positions in `dropped` never arrive."""
    return [(first_seq + k, start_ns + offset + k * period) for k in range(n) if k not in dropped]


def settled(c: LossCounter) -> int:
    """All held numbers settled: the first settle marks them, the next counts those still missing."""
    c.settle()
    c.settle()
    return c.lost


@given(drops=st.sets(st.integers(1, 298), max_size=40), first=st.integers(1, 10**9),
       stamps=st.sampled_from(["regular", "alternating", "constant"]))
def test_one_publisher_counts_every_missing_number_whatever_its_stamps(drops, first, stamps):
    c = LossCounter(100 * MS)
    for seq, t in publisher(first, 0, 300, drops):
        c.observe(seq, {"regular": t, "alternating": t % (2 * MS) * 1000, "constant": 0}[stamps])
    assert settled(c) == len(drops)


def test_a_loss_counts_once_no_number_of_it_arrived_in_settle_messages():
    c = LossCounter(100 * MS)
    counted = [c.observe(seq, seq * MS) for seq in [1, 2, 5, *range(6, 6 + SETTLE_MESSAGES)]]
    assert counted[:-1] == [0] * (len(counted) - 1) and counted[-1] == 2 and settled(c) == 2


# Each publisher joins while the others publish (one that has left cannot show that the numbers between its
# last and a newcomer's first were not its own)
@given(n=st.integers(2, 4), firsts=st.lists(st.integers(1, 10**6), min_size=4, max_size=4),
       offsets=st.lists(st.integers(-MS, MS), min_size=4, max_size=4),
       joins=st.lists(st.integers(0, 100), min_size=4, max_size=4))
def test_interleaved_publishers_count_nothing_when_nothing_is_lost(n, firsts, offsets, joins):
    streams = [publisher(firsts[i], joins[i] * MS, 200, offset=offsets[i]) for i in range(n)]
    c = LossCounter(100 * MS)
    for seq, t in interleaved(streams):
        c.observe(seq, t)
    assert settled(c) == 0


@pytest.mark.parametrize("b_first", [1, 9_000, 50_000])  # B numbers from 1, or was publishing before it matched
def test_one_then_two_then_one_publisher_counts_only_what_was_lost(b_first):
    """A publishes 3000 samples at 1 kHz; B joins at 1 s and leaves at 2 s; A loses 3, B loses 2."""
    a = publisher(1, 0, 3000, dropped={500, 1500, 1501})
    b = publisher(b_first, 1000 * MS, 1000, dropped={400, 700}, offset=MS // 2)
    c = LossCounter(100 * MS)
    for seq, t in interleaved([a, b]):
        c.observe(seq, t)
    assert settled(c) == 5


def test_without_sequence_numbers_the_stamp_gaps_count():
    c = LossCounter(100 * MS)
    for t in [0, 1, 2, 3, 6, 7, 8, 9, 10, 60, 61, 261, 262]:  # 2 missing at 4-5, 49 at 11-59; 261: a reset gap
        c.observe(None, t * MS)
    assert c.lost == 51


# -- live rules ------------------------------------------------------------------------------------
@given(steps=st.lists(st.tuples(st.floats(1e-4, 1e-2), FINITE), min_size=1, max_size=30))
def test_accel_yaw_rate_is_the_trapezoidal_integral_from_zero(steps):
    f = np.zeros(live.N_FLOATS)
    t, rate, acc_prev = 0.0, 0.0, steps[0][1]
    got = live.yaw_input(f, True, True, 0.0, acc_prev)
    assert got == (0.0, acc_prev)
    f[live.LiveF.YAW_RATE], f[live.LiveF.YAW_ACC_PREV], f[live.LiveF.T_PREV] = 0.0, acc_prev, 0.0
    for dt, acc in steps[1:]:
        rate += 0.5 * (acc_prev + acc) * dt
        got_rate, got_acc = live.yaw_input(f, True, False, t + dt, acc)
        assert got_acc == acc and got_rate == pytest.approx(rate, rel=1e-9, abs=1e-9)
        t, acc_prev = t + dt, acc
        f[live.LiveF.YAW_RATE], f[live.LiveF.YAW_ACC_PREV], f[live.LiveF.T_PREV] = got_rate, acc, t
    rate_imu, acc_imu = live.yaw_input(f, False, False, 1.0, 0.25)
    assert rate_imu == 0.25 and math.isnan(acc_imu)


@given(samples=st.lists(st.tuples(st.integers(0, 10**12), FINITE, FINITE), min_size=1, max_size=30))
def test_window_counts_accepted_span_maximum_and_validity(samples):
    n, f = np.zeros(live.N_INTS, dtype=np.int64), np.zeros(live.N_FLOATS)
    f[live.LiveF.VALIDITY] = 15.0
    outside = [live.count_accepted(n, f, t, ax, ay) for t, ax, ay in samples]
    a = [math.sqrt(ax * ax + ay * ay) for _, ax, ay in samples]
    assert n[live.Live.ACCEPTED] == len(samples) and outside == [v > 15.0 for v in a]
    assert n[live.Live.OUTSIDE] == sum(outside) and f[live.LiveF.MAX_ACCELERATION] == max(a)
    assert (n[live.Live.FIRST_NS], n[live.Live.LAST_NS]) == (samples[0][0], samples[-1][0])


# -- the composition -------------------------------------------------------------------------------
def imu_bytes(t_ns: int, fx: float, wz: float = 0.0) -> tuple[bytes, Imu]:
    m = Imu()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, NS)
    m.header.frame_id = "imu_link"
    m.linear_acceleration.x, m.linear_acceleration.z, m.angular_velocity.z = fx, 9.81, wz
    return serialize_message(m), m


def feed(lm: live.LiveModel, data: bytes, seq: int) -> int:
    done = lm.from_bytes(data, seq)
    return done if done == live.OK else lm.settle(done if done != live.NOT_READ else lm.decoded(data, seq))


@pytest.fixture(scope="module")
def stepper_config():
    return load_model_config()


def test_bytes_decoded_by_rclpy_take_the_same_rules_and_are_counted(stepper_config):
    """The same stream as little-endian bytes (read by hand) and big-endian (decoded by rclpy): same rows."""
    fast = live.LiveModel(Stepper([stepper_config]), "imu", 0.1, 1.0, 15.0)
    slow = live.LiveModel(Stepper([stepper_config]), "imu", 0.1, 1.0, 15.0)
    base = 1_700_000_000 * NS
    stamps = [base + k * MS for k in range(60)] + [base + 59 * MS, base + 300 * MS, base + 301 * MS]
    for seq, t_ns in enumerate(stamps, start=1):
        data, m = imu_bytes(t_ns, -6.0 if seq > 10 else 0.0, 0.1)
        got = feed(fast, data, seq), feed(slow, big_endian_imu(m), seq)
        assert got[0] == got[1]
        np.testing.assert_array_equal(fast.rows, slow.rows)
    assert feed(slow, b"\x00\x01" + bytes(20), 99) == live.REJECTED  # rclpy refuses it: undecodable
    for lm in (fast, slow):
        assert lm.total_rejected[C.REJECT_NOT_INCREASING] == 1 and lm.total_restarts[G.RESTART_GAP] == 1
        assert lm.window.accepted == len(stamps) - 1
    assert (fast.window.from_bytes, fast.window.from_rclpy) == (len(stamps), 0)
    assert (slow.window.from_bytes, slow.window.from_rclpy) == (0, len(stamps) + 1)
    assert slow.total_rejected[C.REJECT_UNDECODABLE] == 1


def test_a_second_publisher_joining_and_leaving_is_no_loss(stepper_config):
    """Serialized messages of 1 -> 2 -> 1 publishers into the live model: only the dropped ones are lost."""
    lm = live.LiveModel(Stepper([stepper_config]), "imu", 0.1, 1.0, 15.0)
    base = 1_700_000_000 * NS
    a = publisher(1, base, 600, dropped={100, 450})
    b = publisher(40_000, base + 200 * MS, 200, dropped={50}, offset=MS // 3)
    for seq, t_ns in interleaved([a, b]):
        feed(lm, imu_bytes(t_ns, -2.0)[0], seq)
    windows = [lm.take_window().lost, lm.take_window().lost]  # the second settles what the first held
    assert sum(windows) == lm.total_lost == 3
