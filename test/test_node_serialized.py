"""The node's byte layouts against rclpy's own serialization (no DDS).

Inputs: what the compiled readers `conversion.read_imu` / `read_accel` and the
converters read from `rclpy.serialization.serialize_message` bytes must be what
the message object holds, for generated messages of every field, extreme
values and frame ids of every length around the alignment boundaries; bytes
the readers do not take (big-endian, truncated) are deserialized by rclpy and
go through the same rules. Outputs: what the compiled fill writes into the
templates must deserialize
(`deserialize_message`) to the message with those values.
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, PointStamped, Vector3Stamped, WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import MarkerArray

from occupant_ros.config import load_model_config, load_parameter_sets
from occupant_ros.model import Out, body_points
from occupant_ros.model.layout import N_OUT
from occupant_ros.node import _conversion as conversion
from occupant_ros.node import _messages as messages
from occupant_ros.node import _sample_path as sample_path
from occupant_ros.node import _serialized as serialized

INT32 = st.integers(-(2**31), 2**31 - 1)
UINT32 = st.integers(0, 2**32 - 1)
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=64)
FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
# frame ids: every length from 0 to 40 (all residues of the 8-byte alignment), long ones, multi-byte UTF-8;
# no NUL inside (a C string ends there) and no lone surrogates (not encodable)
FRAME_ID = st.one_of(
    st.integers(0, 40).map(lambda n: "f" * n),
    st.text(alphabet=st.characters(exclude_categories=("Cs",), exclude_characters="\x00"), max_size=300),
)
RPY = st.tuples(*(st.floats(-math.pi, math.pi) for _ in range(3)))


def same(a: float, b: float) -> bool:
    """Bit-equal floats, any NaN equal to any NaN."""
    return (math.isnan(a) and math.isnan(b)) or struct.pack("<d", a) == struct.pack("<d", b)


def as_bytes(data: bytes, msg_type, rpy=(0.0, 0.0, 0.0)) -> tuple:
    """What the node converts serialized bytes to (`conversion.serialized_sample`)."""
    return conversion.serialized_sample(data, msg_type, conversion.mounting(rpy))


def as_message(m, rpy=(0.0, 0.0, 0.0)) -> tuple:
    return conversion.message_sample(m, conversion.mounting(rpy))


def same_result(a, b) -> bool:
    """The same reason code, and for a taken sample the same stamp and bit-equal values."""
    return a[0] == b[0] and (a[0] != 0 or (a[1] == b[1] and all(same(x, y) for x, y in zip(a[2:], b[2:]))))


@st.composite
def imus(draw) -> Imu:
    m = Imu()
    m.header.stamp.sec, m.header.stamp.nanosec = draw(INT32), draw(UINT32)
    m.header.frame_id = draw(FRAME_ID)
    for v in (m.orientation,):
        v.x, v.y, v.z, v.w = (draw(ANY_FLOAT) for _ in range(4))
    for v in (m.angular_velocity, m.linear_acceleration):
        v.x, v.y, v.z = (draw(ANY_FLOAT) for _ in range(3))
    # covariance[0] is -1 ("not provided", REP 145) in some of them
    for name in ("orientation_covariance", "angular_velocity_covariance", "linear_acceleration_covariance"):
        cov = [draw(ANY_FLOAT) for _ in range(9)]
        cov[0] = draw(st.one_of(st.just(-1.0), ANY_FLOAT))
        setattr(m, name, cov)
    return m


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(imus())
def test_imu_fields_read_from_rclpys_bytes_are_the_messages(m):
    taken, sec, nanosec, *v = conversion.read_imu(serialize_message(m))
    assert taken and (sec, nanosec) == (m.header.stamp.sec, m.header.stamp.nanosec)
    av, la = m.angular_velocity, m.linear_acceleration
    want = [m.linear_acceleration_covariance[0], m.angular_velocity_covariance[0], la.x, la.y, la.z,
            av.x, av.y, av.z]
    assert len(v) == len(want) and all(same(a, b) for a, b in zip(v, want))


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(imus(), st.one_of(st.just((0.0, 0.0, 0.0)), RPY))
def test_serialized_imu_converts_as_the_message_does(m, rpy):
    assert same_result(as_bytes(serialize_message(m), Imu, rpy), as_message(m, rpy))


@st.composite
def accels(draw) -> AccelStamped:
    m = AccelStamped()
    m.header.stamp.sec, m.header.stamp.nanosec = draw(INT32), draw(UINT32)
    m.header.frame_id = draw(FRAME_ID)
    for v in (m.accel.linear, m.accel.angular):
        v.x, v.y, v.z = (draw(ANY_FLOAT) for _ in range(3))
    return m


@settings(max_examples=300, deadline=None)
@given(accels())
def test_serialized_accel_reads_and_converts_as_the_message(m):
    taken, sec, nanosec, *v = conversion.read_accel(serialize_message(m))
    lin, ang = m.accel.linear, m.accel.angular
    assert taken and (sec, nanosec) == (m.header.stamp.sec, m.header.stamp.nanosec)
    assert all(same(a, b) for a, b in zip(v, (lin.x, lin.y, ang.z)))
    assert same_result(as_bytes(serialize_message(m), AccelStamped), as_message(m))


def big_endian_imu(m: Imu) -> bytes:
    """The Imu as big-endian CDR (encapsulation 00 00), which rclpy reads and the compiled reader does not."""
    frame = m.header.frame_id.encode() + b"\x00"
    head = struct.pack(">iII", m.header.stamp.sec, m.header.stamp.nanosec, len(frame)) + frame
    o, av, la = m.orientation, m.angular_velocity, m.linear_acceleration
    body = struct.pack(">4d9d3d9d3d9d", o.x, o.y, o.z, o.w, *m.orientation_covariance, av.x, av.y, av.z,
                       *m.angular_velocity_covariance, la.x, la.y, la.z, *m.linear_acceleration_covariance)
    return b"\x00\x00\x00\x00" + head + bytes(-len(head) % 8) + body


@settings(max_examples=100, deadline=None)
@given(imus(), st.one_of(st.just((0.0, 0.0, 0.0)), RPY))
def test_big_endian_bytes_are_decoded_by_rclpy_and_converted_by_the_same_rules(m, rpy):
    data = big_endian_imu(m)
    assert conversion.read_imu(data)[0] is False  # not the reader's
    back = deserialize_message(data, Imu)
    assert back.header == m.header and same(back.linear_acceleration.x, m.linear_acceleration.x)
    assert same_result(as_bytes(data, Imu, rpy), as_message(m, rpy))


def test_bytes_the_reader_does_not_take_go_through_rclpys_deserialization():
    m = Imu()
    m.header.frame_id = "imu_link"
    m.header.stamp.sec, m.header.stamp.nanosec = 5, 7
    m.linear_acceleration.x = -3.0
    data = serialize_message(m)
    assert conversion.read_imu(data[:-8])[0] is False  # truncated
    assert conversion.read_imu(b"\x00\x07" + data[2:])[0] is False  # another encapsulation (XCDR2)
    assert conversion.read_accel(data[:6])[0] is False
    want = (0, 5 * conversion.NS_PER_S + 7, -3.0, 0.0, 0.0)
    assert as_bytes(data, Imu) == as_message(m) == want
    assert as_bytes(big_endian_imu(m), Imu) == want
    a = AccelStamped()
    a.header.stamp.sec, a.accel.linear.y, a.accel.angular.z = 3, 1.5, -0.25
    assert as_bytes(serialize_message(a), AccelStamped) == (0, 3 * conversion.NS_PER_S, 0.0, 1.5, -0.25)


# --------------------------------------------------------------------------- outputs
STAMPED_XYZ = [
    (messages.vector_output, Vector3Stamped, lambda m: m.vector),
    (messages.point_output, PointStamped, lambda m: m.point),
    (messages.belt_output, WrenchStamped, lambda m: m.wrench.force),
]
ROW = st.lists(ANY_FLOAT, min_size=N_OUT, max_size=N_OUT)


def filled(out: serialized.StampedXYZ, rows: list[list[float]], sec: int, nanosec: int,
           kind: sample_path.Fill = sample_path.Fill.VALUES, column: int = 0, index: int = 0,
           geometry: list[float] | None = None) -> bytes:
    """The message as the node's compiled sample path fills it from output rows (lanes, N_OUT)."""
    plan = sample_path.OutputPlan([geometry or [0.0] * sample_path.N_GEOMETRY] * len(rows))
    plan.add(out.buffer, out.stamp_offset, out.xyz_offset, print, kind, 0, column, index)
    plan.fill(np.array(rows, dtype=np.float64).reshape(len(rows), N_OUT), sec, nanosec)
    return bytes(out.buffer)


@pytest.mark.slow
@pytest.mark.parametrize("make, msg_type, xyz_of", STAMPED_XYZ, ids=["Vector3Stamped", "PointStamped", "WrenchStamped"])
@settings(max_examples=150, deadline=None)
@given(frame_id=FRAME_ID, sec=INT32, nanosec=UINT32, row=ROW, column=st.integers(0, N_OUT - 3))
def test_filled_outputs_deserialize_to_the_message(make, msg_type, xyz_of, frame_id, sec, nanosec, row, column):
    out = make(frame_id)
    filled(out, [[1.0] * N_OUT], 0, 0)  # a previous sample leaves nothing behind
    got = deserialize_message(filled(out, [row], sec, nanosec, column=column), msg_type)
    assert got.header.frame_id == frame_id
    assert (got.header.stamp.sec, got.header.stamp.nanosec) == (sec, nanosec)
    v = xyz_of(got)
    assert all(same(a, b) for a, b in zip((v.x, v.y, v.z), row[column:column + 3]))
    if msg_type is WrenchStamped:
        t = got.wrench.torque
        assert (t.x, t.y, t.z) == (0.0, 0.0, 0.0)
    # and rclpy's serialization of that message has the same length and reads back the same
    assert len(serialize_message(got)) == len(out.template.buffer)


@settings(max_examples=150, deadline=None)
@given(frame_id=FRAME_ID, sec=INT32, nanosec=UINT32, row=ROW)
def test_filled_joint_states_deserialize_to_the_message(frame_id, sec, nanosec, row):
    out = messages.joint_output(frame_id)
    got = deserialize_message(filled(out, [row], sec, nanosec, column=int(Out.THETA1)), JointState)
    assert got.header.frame_id == frame_id and (got.header.stamp.sec, got.header.stamp.nanosec) == (sec, nanosec)
    assert list(got.name) == list(messages.JOINT_NAMES)
    q = row[int(Out.THETA1):int(Out.THETA2) + 1]
    assert len(got.position) == 3 and all(same(a, b) for a, b in zip(got.position, q))
    assert len(got.velocity) == 0 and len(got.effort) == 0


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(rows=st.lists(ROW, min_size=1, max_size=4), geometry=st.lists(ANY_FLOAT, min_size=12, max_size=12),
       body=st.sampled_from(["head", "t1"]))
def test_filled_positions_belt_forces_and_envelopes_are_the_python_formulas(rows, geometry, body):
    """Position = pre-manoeuvre point + displacement, the belt's pull (belt_force below), min and max over
    the lanes (the first of equal ones; NaN where a lane has none): bit for bit what the Python formulas give."""
    c = int(Out.HEAD_X) if body == "head" else int(Out.T1_X)
    g0 = sample_path.G_HEAD0 if body == "head" else sample_path.G_T1_0
    r0 = rows[0]

    def values(kind, column=0, index=0, frame=messages.vector_output) -> tuple[float, float, float]:
        got = deserialize_message(filled(frame("f"), rows, 1, 2, kind, column, index, geometry), Vector3Stamped)
        return got.vector.x, got.vector.y, got.vector.z

    F = sample_path.Fill
    want = [geometry[g0 + k] + r0[c + k] for k in range(3)]
    assert all(map(same, values(F.POSITION, c, g0), want))
    cc = int(Out.CHEST_X)
    sternum = [geometry[sample_path.G_STERNUM0 + k] + r0[cc + k] for k in range(3)]
    want = belt_force(r0[int(Out.BELT_FORCE)], sternum, geometry[sample_path.G_DRING:sample_path.G_DRING + 3])
    assert all(map(same, values(F.BELT), want))
    columns = list(zip(*rows))
    for kind, bound in ((F.MIN, min), (F.MAX, max)):
        # a component NaN in any lane (a diverged set) has no envelope: NaN (model.envelope)
        want = [math.nan if any(map(math.isnan, columns[c + k])) else bound(columns[c + k]) for k in range(3)]
        assert all(map(same, values(kind, c), want))


def test_a_plan_refuses_a_slot_outside_its_message():
    plan = sample_path.OutputPlan([[0.0] * sample_path.N_GEOMETRY])
    with pytest.raises(ValueError, match="outside"):
        plan.add(bytearray(16), 0, 8, print, sample_path.Fill.VALUES, 0)
    assert plan.plan.shape == (0, 6) and plan.publishers == []


_CFG = load_model_config()
_SETS = load_parameter_sets()["double"]
LANES = [messages.LaneGeometry.from_config(n, _CFG.with_parameters(_SETS[n])) for n in ("DA", "DD", "DG")]


@settings(max_examples=60, deadline=None)
@given(frame_id=FRAME_ID, sec=INT32, nanosec=UINT32, lanes=st.integers(1, 3),
       q=st.lists(st.tuples(*(st.floats(-4.0, 4.0) for _ in range(3))), min_size=3, max_size=3))
def test_filled_markers_deserialize_to_the_message(frame_id, sec, nanosec, lanes, q):
    """The markers' bytes are the MarkerArray the message API builds with the same points and stamps."""
    geo = LANES[:lanes]
    painter = messages.MarkerMessage(frame_id, geo)
    painter.fill(0, 0, [(0.1, 0.2, 0.3)] * lanes)  # a previous fill leaves nothing behind
    got = deserialize_message(painter.fill(sec, nanosec, q), MarkerArray)
    want = deserialize_message(serialize_message(painter.msg), MarkerArray)
    for i, g in enumerate(geo):
        body = body_points(g.config, q[i])
        rods, sphere, belt = want.markers[3 * i:3 * i + 3]
        for point, v in ((rods.points[1], body.t1), (rods.points[2], body.head), (sphere.pose.position, body.head),
                         (belt.points[1], body.sternum)):
            point.x, point.y, point.z = v.tolist()
        for m in (rods, sphere, belt):
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
            assert m.header.frame_id == frame_id and m.ns == g.name
        assert [rods.points[0].x, rods.points[0].y, rods.points[0].z] == g.hip.tolist()
        assert [belt.points[2].x, belt.points[2].y, belt.points[2].z] == g.buckle.tolist()
    assert got == want and len(got.markers) == 3 * lanes


def test_a_template_refuses_a_slot_it_cannot_find():
    msg = Vector3Stamped()
    with pytest.raises(ValueError, match="no unique byte offset"):
        serialized.Template(msg, [(serialized.XYZ, lambda v: None)])  # the setter writes nothing


def belt_force(tension: float, sternum, d_ring) -> tuple[float, float, float]:
    """The belt's pull on the sternum as the physics says: the tension along the unit vector to the D-ring."""
    dx, dy, dz = d_ring[0] - sternum[0], d_ring[1] - sternum[1], d_ring[2] - sternum[2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    k = tension / length if length > 0.0 else 0.0
    return k * dx, k * dy, k * dz


def test_belt_force_points_from_the_sternum_to_the_d_ring_with_the_tension():
    row = [0.0] * N_OUT
    row[int(Out.BELT_FORCE)] = 300.0
    geometry = [0.0] * sample_path.N_GEOMETRY
    geometry[sample_path.G_STERNUM0:sample_path.G_STERNUM0 + 3] = (0.1, 0.0, 0.4)
    geometry[sample_path.G_DRING:sample_path.G_DRING + 3] = (-0.1, 0.2, 0.6)

    def force() -> tuple[float, float, float]:
        got = deserialize_message(filled(messages.belt_output("f"), [row], 0, 0, sample_path.Fill.BELT,
                                         geometry=geometry), WrenchStamped).wrench.force
        return got.x, got.y, got.z

    fx, fy, fz = force()
    assert math.sqrt(fx * fx + fy * fy + fz * fz) == pytest.approx(300.0)
    assert fx < 0 and fy > 0 and fz > 0
    geometry[sample_path.G_DRING:sample_path.G_DRING + 3] = (0.1, 0.0, 0.4)
    assert force() == (0.0, 0.0, 0.0)


@settings(max_examples=100, deadline=None)
@given(m=imus(), cut=st.integers(1, 400), junk=st.binary(max_size=8))
def test_bytes_rclpy_cannot_deserialize_are_rejected_as_undecodable(m, cut, junk):
    """A cut-off or malformed message (another DDS participant's) is a rejected sample, not an exception."""
    data = serialize_message(m)
    bad = data[:max(0, len(data) - cut)] + junk
    try:
        deserialize_message(bad, Imu)
    except Exception:
        pass
    else:
        return  # still a message (the junk completed it): nothing to refuse
    assert as_bytes(bad, Imu)[0] == conversion.UNDECODABLE
    assert as_bytes(bad[:20], AccelStamped)[0] == conversion.UNDECODABLE  # shorter than any AccelStamped


# --------------------------------------------------------------------------- padding
# rosbags (an independent CDR implementation) writes into a zeroed buffer: its serialization of what
# ours decodes to is the same message with every alignment byte zero, ending at its last field.
# On the wire a payload is a multiple of 4 bytes: the outputs are padded to that with zeros.
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
TEXT = st.text(alphabet=st.characters(exclude_categories=("Cs",), exclude_characters="\x00"), max_size=40)


def type_name(msg) -> str:
    return f"{type(msg).__module__.split('.')[0]}/msg/{type(msg).__name__}"


def zero_padded(data: bytes, name: str) -> bytes:
    """`data` as rosbags serializes the message it decodes to, zero padded to a multiple of 4 bytes (as DDS
    carries a payload)."""
    out = bytes(TYPESTORE.serialize_cdr(TYPESTORE.deserialize_cdr(bytes(data), name), name))
    return out + bytes(-len(out) % 4)


@st.composite
def diagnostic_arrays(draw) -> DiagnosticArray:
    arr = DiagnosticArray()
    arr.header.stamp.sec, arr.header.stamp.nanosec = draw(INT32), draw(UINT32)
    arr.header.frame_id = draw(TEXT)
    for _ in range(draw(st.integers(0, 3))):
        s = DiagnosticStatus(level=bytes([draw(st.integers(0, 3))]), name=draw(TEXT), message=draw(TEXT),
                             hardware_id=draw(TEXT))
        s.values = [KeyValue(key=draw(TEXT), value=draw(TEXT)) for _ in range(draw(st.integers(0, 6)))]
        arr.status.append(s)
    return arr


@st.composite
def joint_states(draw) -> JointState:
    """Any lengths, empty ones included (rclpy's bytes then run on past the last field)."""
    m = JointState()
    m.header.frame_id = draw(TEXT)
    m.name = draw(st.lists(TEXT, max_size=4))
    for field in ("position", "velocity", "effort"):
        setattr(m, field, draw(st.lists(FINITE, max_size=4)))
    return m


@settings(max_examples=100, deadline=None)
@given(frame_id=FRAME_ID, sec=INT32, nanosec=UINT32, row=ROW)
def test_filled_output_bytes_have_zero_padding(frame_id, sec, nanosec, row):
    for make in (messages.vector_output, messages.point_output, messages.belt_output):
        out = make(frame_id)
        data = filled(out, [row], sec, nanosec)
        assert data == zero_padded(data, type_name(out.template.msg_type()))
    out = messages.joint_output(frame_id)
    data = filled(out, [row], sec, nanosec, column=int(Out.THETA1))
    assert data == zero_padded(data, "sensor_msgs/msg/JointState")


@settings(max_examples=40, deadline=None)
@given(frame_id=FRAME_ID, sec=INT32, nanosec=UINT32, lanes=st.integers(1, 3),
       q=st.lists(st.tuples(*(st.floats(-4.0, 4.0) for _ in range(3))), min_size=3, max_size=3))
def test_filled_marker_bytes_have_zero_padding(frame_id, sec, nanosec, lanes, q):
    data = messages.MarkerMessage(frame_id, LANES[:lanes]).fill(sec, nanosec, q)
    assert data == zero_padded(data, "visualization_msgs/msg/MarkerArray")


@settings(max_examples=100, deadline=None)
@given(msg=st.one_of(diagnostic_arrays(), joint_states()))
def test_serialize_zeroes_the_padding_of_any_message(msg):
    """What the diagnostics are published as (unchecked) and the checked path: the same bytes, all padding zero."""
    data = serialized.serialize(msg, check=False)
    assert data == serialized.serialize(msg)
    assert bytes(data) == zero_padded(data, type_name(msg))
    assert deserialize_message(bytes(data), type(msg)) == msg


# Two interpreters whose heaps differ (different strings serialized and freed before, different
# bytes left in freed C memory) serialize the node's outputs for the same values.
TWIN = r"""
import ctypes, sys
from rclpy.serialization import serialize_message
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from occupant_ros.config import load_model_config
from occupant_ros.node import _messages as messages, _serialized as serialized

fill = int(sys.argv[1])
libc = ctypes.CDLL(None)
libc.malloc.restype, libc.free.argtypes = ctypes.c_void_p, [ctypes.c_void_p]
for size in (32, 48, 64, 96, 128, 256, 512, 1024, 2048):
    blocks = [libc.malloc(size) for _ in range(32)]
    for b in blocks:
        ctypes.memset(b, fill, size)
    for b in blocks:
        libc.free(b)
for k in range(50):  # rcutils buffers of strings, freed
    serialize_message(DiagnosticArray(status=[DiagnosticStatus(name=chr(fill % 64 + 48) * (k + 1), message=str(k))]))

out = []
for frame in ("b", "base_link", "vehicle_frame"):
    for make in (messages.vector_output, messages.point_output, messages.belt_output, messages.joint_output):
        out.append(bytes(make(frame).buffer))
geo = messages.LaneGeometry.from_config("DD", load_model_config())
out.append(messages.MarkerMessage("base_link", [geo]).fill(1, 2, [(0.1, 0.2, 0.3)]))
status = DiagnosticStatus(level=b"\x01", name="occupant_node: occupant model", message="no input",
                          hardware_id="/occupant_node", values=[KeyValue(key="k", value="v" * k) for k in range(9)])
out.append(bytes(serialized.serialize(DiagnosticArray(status=[status]), check=False)))
print(" ".join(b.hex() for b in out))
"""


@pytest.mark.slow
def test_equal_messages_are_equal_bytes_in_two_processes():
    import subprocess
    import sys

    from test_node_process import node_env

    runs = [subprocess.run([sys.executable, "-c", TWIN, str(fill)], env=node_env(), capture_output=True, text=True,
                           timeout=600) for fill in (0x5A, 0xA7)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    a, b = (r.stdout.split() for r in runs)
    assert len(a) == 14 and a == b


@pytest.mark.slow
@pytest.mark.ros
def test_two_node_processes_publish_equal_bytes_with_zero_padding():
    """On the wire: two occupant_node processes on the same samples publish the same bytes per output and
    stamp, and every message they publish (outputs, joint states, markers, diagnostics) is zero padded."""
    import subprocess
    import sys

    from ros_helpers import RELIABLE, imu_at, round_trip, spinning_node, stop_process, wait_for
    from test_node_process import node_env

    topics = {"head_displacement": "geometry_msgs/msg/Vector3Stamped",
              "belt_force": "geometry_msgs/msg/WrenchStamped", "head_position": "geometry_msgs/msg/PointStamped",
              "occupant_node/joint_states": "sensor_msgs/msg/JointState",
              "markers": "visualization_msgs/msg/MarkerArray"}
    types = {"geometry_msgs/msg/Vector3Stamped": Vector3Stamped, "geometry_msgs/msg/WrenchStamped": WrenchStamped,
             "geometry_msgs/msg/PointStamped": PointStamped, "sensor_msgs/msg/JointState": JointState,
             "visualization_msgs/msg/MarkerArray": MarkerArray}
    procs = [subprocess.Popen([sys.executable, "-m", "occupant_ros.node", "--ros-args", "-r", f"__ns:=/{ns}",
                               "-p", "frame_id:=ab", "-p", "marker_rate:=1000"],
                              env=node_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for ns in ("p1", "p2")]
    got: dict[tuple[str, str], list[bytes]] = {}
    try:
        with spinning_node("padding_probe") as node:
            for ns in ("p1", "p2"):
                for topic, name in topics.items():
                    got[ns, topic] = []
                    node.create_subscription(types[name], f"/{ns}/{topic}", got[ns, topic].append, RELIABLE, raw=True)
            got["diagnostics", ""] = []
            node.create_subscription(DiagnosticArray, "/diagnostics", got["diagnostics", ""].append, 10, raw=True)
            pubs = [node.create_publisher(Imu, f"/{ns}/imu", RELIABLE) for ns in ("p1", "p2")]
            msg = Imu()
            for pub, ns in zip(pubs, ("p1", "p2")):
                round_trip(lambda k, pub=pub: pub.publish(imu_at(msg, 1_700_000_000 * NS + k * 1_000_000)),
                           lambda ns=ns: bool(got[ns, "head_displacement"]))
            # the same 200 samples to both, after a gap (so both restart from rest at the same stamp)
            base = 1_800_000_000 * NS
            for k in range(200):
                for pub in pubs:
                    pub.publish(imu_at(msg, base + k * 1_000_000, -3.0 if k > 50 else 0.0))

            def run(ns: str) -> dict[int, bytes]:
                return {stamp(b): b for b in got[ns, "head_displacement"] if stamp(b) >= base}
            assert wait_for(lambda: len(run("p1")) == len(run("p2")) == 200)
            assert wait_for(lambda: bool(got["diagnostics", ""]))
        for ns in ("p1", "p2"):
            for topic in topics:
                assert got[ns, topic], (ns, topic)
    finally:
        for p in procs:
            if p.poll() is None:
                stop_process(p)
    assert run("p1") == run("p2")
    for (ns, topic), messages_ in got.items():
        name = "diagnostic_msgs/msg/DiagnosticArray" if ns == "diagnostics" else topics[topic]
        for data in messages_:
            assert data == zero_padded(data, name), (ns, topic)


NS = 1_000_000_000


def stamp(data: bytes) -> int:
    """A little-endian serialized stamped message's header stamp [ns]."""
    sec, nanosec = struct.unpack_from("<iI", data, 4)
    return sec * NS + nanosec
