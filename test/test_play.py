"""`occupant play`: every message delivered in order over real DDS, ros2 bag play's options, hostile bags.

conftest.py keeps DDS on loopback in a pid-derived domain.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest
import yaml
from helpers import run_cli
from hypothesis import given
from hypothesis import strategies as st
from mcap.writer import Writer as McapWriter
from ros_helpers import ExecutorThread

from occupant_ros.cli._play import PlayError, message_class, parse_remap
from occupant_ros.recording import DatasetMetadata, Provenance, RecordingWriter, Subjects
from occupant_ros.recording import convention as cv

N_IMU = 300
RATE_HZ = 200.0
T_START = 50.0


def _metadata() -> DatasetMetadata:
    prov = {k: Provenance("assumed", "assumed", "test") for k in ("seat_back_angle_deg", "sensor_to_hip_m",
                                                                  "onset_s", "subjects")}
    return DatasetMetadata(
        study="test", dataset_no=None, manoeuvre="braking", occupant="passenger", belt="standard",
        err_settings=None, seat_back_angle_deg=104.0, sensor_to_hip_m=(0.0, 0.0, 0.0), subjects=Subjects(1, 0),
        corridor_definition="mean_sd", onset_s=0.5, sources=("test",), provenance=prov,
    )


@pytest.fixture
def context():
    """A ROS context of the test's own (rclpy imported only by the tests that start ROS)."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    yield ctx
    ctx.try_shutdown()


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("play") / "play.mcap"
    with RecordingWriter(path, _metadata()) as w:
        for i in range(N_IMU):
            t = T_START + i / RATE_HZ
            w.write_imu(t, -0.01 * i, 0.0, 0.0)
            if i % 100 == 50:
                w.write_err(t, i % 200 == 50)
    return path


def _hostile_bag(path: Path, schema_name: str, payloads: list[bytes], channel_metadata: dict[str, str] | None = None,
                 schema_encoding: str = "ros2msg") -> Path:
    """An MCAP file a careless or hostile writer could make: any schema name, any payload, valid CRCs."""
    with open(path, "wb") as stream:
        w = McapWriter(stream, enable_data_crcs=True)
        w.start(profile="ros2", library="test")
        schema = w.register_schema(schema_name, schema_encoding, b"bool data\n")
        channel = w.register_channel("/vehicle/err_command", "cdr", schema, metadata=channel_metadata or {})
        for k, data in enumerate(payloads):
            w.add_message(channel, log_time=1_000_000 * k, data=data, publish_time=1_000_000 * k)
        w.finish()
    return path


BOOL_TRUE = b"\x00\x01\x00\x00\x01"  # CDR little-endian header + bool


# --------------------------------------------------------------------------- names and classes
def test_parse_remap_and_message_class() -> None:
    assert parse_remap("/vehicle/imu:=/imu") == ("/vehicle/imu", "/imu")
    with pytest.raises(PlayError):
        parse_remap("/vehicle/imu=/imu")
    assert message_class("sensor_msgs/msg/Imu").__name__ == "Imu"
    for bad, fragment in [("no_such_pkg/msg/Thing", "not installed"), ("sensor_msgs/msg/NoSuchType", "has no msg"),
                          ("os/path/join", "not pkg/msg/Type"), ("sensor_msgs/Imu", "not pkg/msg/Type"),
                          ("../x/msg/Y", "not pkg/msg/Type"), ("this/msg/Foo", "not installed"),
                          ("os/msg/path", "not installed"), ("sensor_msgs/msg/Imu\n", "not pkg/msg/Type")]:
        with pytest.raises(PlayError, match=fragment):
            message_class(bad)


def test_hostile_schema_names_import_nothing() -> None:
    before = set(sys.modules)
    for name in ("this/msg/Foo", "os/path/join", "antigravity/msg/Fly", "subprocess/msg/Popen"):
        with pytest.raises(PlayError):
            message_class(name)
    assert not {"this", "antigravity"} & (set(sys.modules) - before)


@pytest.mark.ros
@pytest.mark.parametrize("schema_name", ["this/msg/Foo", "os/path/join", "std_msgs/msg/NoSuch"])
def test_play_refuses_a_bag_whose_schema_is_not_an_installed_message(tmp_path: Path, schema_name: str) -> None:
    path = _hostile_bag(tmp_path / "hostile.mcap", schema_name, [BOOL_TRUE])
    loaded = "this" in sys.modules
    code, stderr = run_cli(["play", str(path)])
    (line,) = stderr.strip().splitlines()
    assert code == 2 and "hostile.mcap" in line and "/vehicle/err_command" in line
    assert ("this" in sys.modules) == loaded  # the module a schema names is never imported


@pytest.mark.ros
def test_play_refuses_unknown_encodings_and_changed_type_hash(tmp_path: Path) -> None:
    path = _hostile_bag(tmp_path / "idl.mcap", cv.BOOL_TYPE, [BOOL_TRUE], schema_encoding="jsonschema")
    code, stderr = run_cli(["play", str(path)])
    assert code == 2 and "schema encoding" in stderr and len(stderr.strip().splitlines()) == 1
    path = _hostile_bag(tmp_path / "hash.mcap", cv.BOOL_TYPE, [BOOL_TRUE],
                        {"topic_type_hash": "RIHS01_" + "0" * 64})
    code, stderr = run_cli(["play", str(path)])
    assert code == 2 and "type hash" in stderr and len(stderr.strip().splitlines()) == 1
    path = _hostile_bag(tmp_path / "qos.mcap", cv.BOOL_TYPE, [BOOL_TRUE], {"offered_qos_profiles": "- [unclosed"})
    code, stderr = run_cli(["play", str(path)])
    assert code == 2 and "offered_qos_profiles" in stderr and len(stderr.strip().splitlines()) == 1


@pytest.mark.ros
def test_play_leaves_out_a_topic_whose_type_is_not_installed_unless_named(tmp_path: Path, context) -> None:
    """As ros2 bag play: a prediction bag's /tf_static (tf2_msgs, not among the PyPI wheels) is left out with
    the reason, the rest is played; named with --topics it is refused."""
    import rclpy

    from occupant_ros import topics
    from occupant_ros.cli._play import RecordingPlayer
    from occupant_ros.evaluation._prediction_bag import sensor_frame

    try:
        message_class(topics.TF_MESSAGE)
        pytest.skip("tf2_msgs is installed here: /tf_static is played")
    except PlayError:
        pass
    path = tmp_path / "pred.mcap"
    with RecordingWriter(path, _metadata()) as w:
        w.write_message(topics.TF_STATIC_TOPIC, topics.TF_MESSAGE, T_START, sensor_frame(T_START))
        w.write_imu(T_START, 0.0, 0.0, 0.0)
    node = rclpy.create_node("play_test_uninstalled", context=context)
    player = RecordingPlayer(node, path)
    assert player.topics == [cv.IMU_TOPIC] and list(player.skipped) == [topics.TF_STATIC_TOPIC]
    assert "tf2_msgs/msg/TFMessage is not installed" in player.skipped[topics.TF_STATIC_TOPIC]
    assert player.play() == 1
    with pytest.raises(PlayError, match="/tf_static.*not installed"):
        RecordingPlayer(node, path, topics=[topics.TF_STATIC_TOPIC])
    node.destroy_node()


@pytest.mark.ros
def test_play_does_not_republish_a_payload_that_does_not_decode(tmp_path: Path, context) -> None:
    import rclpy

    from occupant_ros.cli._play import RecordingPlayer

    path = _hostile_bag(tmp_path / "garbled.mcap", cv.BOOL_TYPE, [BOOL_TRUE, b"\x00\x01", BOOL_TRUE])
    node = rclpy.create_node("play_test_garbled", context=context)
    player = RecordingPlayer(node, path)
    with pytest.raises(PlayError, match=r"garbled\.mcap: /vehicle/err_command message at log time 1000000 ns "
                                        r"does not decode as std_msgs/msg/Bool") as info:
        player.play()
    assert "\n" not in str(info.value)
    assert player.published == 1  # the good one before it; nothing after
    code, stderr = run_cli(["play", str(path)])
    assert code == 2 and len(stderr.strip().splitlines()) == 2  # the start line, then one error line
    assert "does not decode" in stderr.strip().splitlines()[-1]


@pytest.mark.ros
def test_play_refuses_garbage_and_unknown_topics(bag: Path, tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 50)
    code, stderr = run_cli(["play", str(garbage)])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "garbage.mcap" in stderr
    code, stderr = run_cli(["play", str(bag), "--topics", "/nope"])
    assert code == 2
    (line,) = stderr.strip().splitlines()
    assert "/nope" in line and "/vehicle/imu" in line  # lists the topics that are there
    for option in (["--rate", "0"], ["--clock", "-1"], ["--delay", "-1"], ["--start-offset", "nan"],
                   ["--wait-for-all-acked", "-5"], ["--remap", "/vehicle/imu"]):
        code, stderr = run_cli(["play", str(bag), *option])
        assert code == 2 and len(stderr.strip().splitlines()) == 1, option
    for ros_args in (["-r", "__node:=not a name"], ["--no-such-flag"], ["-p", "x"]):
        code, stderr = run_cli(["play", str(bag), "--ros-args", *ros_args])
        assert code == 2 and len(stderr.strip().splitlines()) == 1 and "--ros-args" in stderr, ros_args
    code, stderr = run_cli(["play", str(bag), "--remap", "/vehicle/imu:=/not a name"])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "cannot publish" in stderr
    spaced = tmp_path / "spaced.mcap"
    with open(spaced, "wb") as stream:  # a topic name ROS refuses, straight from the file
        w = McapWriter(stream, enable_data_crcs=True)
        w.start(profile="ros2", library="test")
        w.add_message(w.register_channel("/a b", "cdr", w.register_schema(cv.BOOL_TYPE, "ros2msg", b"bool data")),
                      log_time=0, data=BOOL_TRUE, publish_time=0)
        w.finish()
    code, stderr = run_cli(["play", str(spaced)])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "cannot publish" in stderr
    code, stderr = run_cli(["play", str(bag), "--qos-profile-overrides-path", str(tmp_path / "none.yaml")])
    assert code == 2 and "cannot read" in stderr


# --------------------------------------------------------------------------- QoS
@pytest.mark.ros
def test_publishers_use_the_recorded_offer_or_the_overrides(bag: Path, tmp_path: Path, context) -> None:
    import rclpy
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from occupant_ros.cli._play import DEFAULT_QOS_DEPTH, RecordingPlayer, load_qos_overrides

    best_effort = cv.offered_qos_profiles_yaml([dict(cv.OFFERED_QOS, reliability="best_effort",
                                                     durability="transient_local")])
    other = _hostile_bag(tmp_path / "be.mcap", cv.BOOL_TYPE, [BOOL_TRUE], {"offered_qos_profiles": best_effort})
    overrides_file = tmp_path / "overrides.yaml"
    overrides_file.write_text("/vehicle/imu:\n  reliability: best_effort\n  depth: 7\n"
                              "  deadline: {sec: 1, nsec: 5}\n")
    node = rclpy.create_node("play_test_qos", context=context)
    recorded = RecordingPlayer(node, bag)
    assert recorded.qos["/vehicle/imu"].reliability == ReliabilityPolicy.RELIABLE  # the bundled offer
    assert recorded.qos["/vehicle/imu"].durability == DurabilityPolicy.VOLATILE
    assert recorded.qos["/vehicle/imu"].depth == DEFAULT_QOS_DEPTH
    offered = RecordingPlayer(node, other).qos["/vehicle/err_command"]
    assert (offered.reliability, offered.durability) == (ReliabilityPolicy.BEST_EFFORT,
                                                         DurabilityPolicy.TRANSIENT_LOCAL)
    overridden = RecordingPlayer(node, bag, qos_overrides=load_qos_overrides(overrides_file)).qos
    assert overridden["/vehicle/imu"].reliability == ReliabilityPolicy.BEST_EFFORT
    assert overridden["/vehicle/imu"].depth == 7
    assert overridden["/vehicle/err_command"].reliability == ReliabilityPolicy.RELIABLE
    for text, fragment in [("/vehicle/imu: {reliability: sometimes}", "reliability"),
                           ("/vehicle/imu: {depth: -1}", "depth"), ("/vehicle/imu: {colour: red}", "unexpected key"),
                           ("/vehicle/imu: {deadline: 3}", "deadline"), ("[1, 2]", "mapping"), ("a: [", "not valid YAML")]:
        overrides_file.write_text(text)
        with pytest.raises(PlayError, match=fragment) as info:
            load_qos_overrides(overrides_file)
        assert "\n" not in str(info.value)


# --------------------------------------------------------------------------- rclpy arguments and /clock
@pytest.mark.ros
def test_remaps_are_not_global_ros_arguments(bag: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import rclpy

    seen: list[object] = []
    real_init = rclpy.init

    def recording_init(*, args: object = None, **kwargs: object) -> None:
        seen.append(args)
        real_init(args=args, **kwargs)

    monkeypatch.setattr(rclpy, "init", recording_init)
    code, _ = run_cli(["play", str(bag), "--remap", "/vehicle/imu:=/imu", "--rate", "50"])
    assert code == 0 and seen == [[]]
    code, _ = run_cli(["play", str(bag), "-m", "/vehicle/imu:=/imu", "-r", "50",
                        "--ros-args", "-r", "__node:=my_player"])
    assert code == 0 and seen[1] == ["--ros-args", "-r", "__node:=my_player"]


@pytest.mark.ros
def test_clock_only_when_asked(bag: Path, context) -> None:
    import rclpy

    from occupant_ros.cli._play import RecordingPlayer

    def publishers(node: object) -> set[str]:
        return {name for name, _ in node.get_publisher_names_and_types_by_node(node.get_name(), "/")}

    plain = rclpy.create_node("play_test_noclock", context=context)
    RecordingPlayer(plain, bag)
    assert "/clock" not in publishers(plain) and "/vehicle/imu" in publishers(plain)
    clocked = rclpy.create_node("play_test_clock", context=context)
    RecordingPlayer(clocked, bag, clock_hz=40.0)
    assert "/clock" in publishers(clocked)


@pytest.mark.ros
def test_play_delivers_every_message_in_order_with_clock(bag: Path, context) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Bool

    from occupant_ros.cli._play import RecordingPlayer

    sub_node = rclpy.create_node("play_test_subscriber", context=context)
    player_node = rclpy.create_node("play_test_player", context=context)
    qos = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
    got_imu: list[tuple[float, float]] = []
    got_err: list[bool] = []
    got_clock: list[float] = []
    sub_node.create_subscription(
        Imu, "/imu", lambda m: got_imu.append((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                                               m.linear_acceleration.x)), qos)
    sub_node.create_subscription(Bool, "/vehicle/err_command", lambda m: got_err.append(m.data), qos)
    sub_node.create_subscription(Clock, "/clock", lambda m: got_clock.append(m.clock.sec + m.clock.nanosec * 1e-9),
                                 qos)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(sub_node)
    spinner = ExecutorThread(executor)

    player = RecordingPlayer(player_node, bag, rate=4.0, remaps={"/vehicle/imu": "/imu"}, clock_hz=200.0,
                             delay_s=0.2, wait_for_subscribers=["/imu", "/vehicle/err_command"])
    started = time.monotonic()
    count = player.play()
    elapsed = time.monotonic() - started
    deadline = time.monotonic() + 30.0
    while (len(got_imu) < N_IMU or len(got_err) < 3) and time.monotonic() < deadline:
        time.sleep(0.05)
    spinner.stop()

    expected = [(T_START + i / RATE_HZ, -0.01 * i) for i in range(N_IMU)]
    assert count == N_IMU + 3 and len(got_err) == 3
    assert [round(t, 6) for t, _ in got_imu] == [round(t, 6) for t, _ in expected]
    assert [x for _, x in got_imu] == pytest.approx([x for _, x in expected])
    assert got_err == [True, False, True]
    # timing: 1.5 s of recording at 4x = 0.37 s after the delay, never faster
    assert elapsed >= 0.2 + (N_IMU - 1) / RATE_HZ / 4.0
    # /clock carries the recording's time, rising, inside the recording
    assert got_clock and got_clock == sorted(got_clock)
    assert T_START <= got_clock[0] and got_clock[-1] <= T_START + (N_IMU - 1) / RATE_HZ + 1e-9


@pytest.mark.ros
def test_start_offset_skips_the_beginning(bag: Path, context) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from occupant_ros.cli._play import RecordingPlayer

    sub_node = rclpy.create_node("play_test_offset_sub", context=context)
    got: list[float] = []
    sub_node.create_subscription(Imu, "/vehicle/imu", lambda m: got.append(
        m.header.stamp.sec + m.header.stamp.nanosec * 1e-9), QoSProfile(depth=2000,
                                                                       reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(sub_node)
    spinner = ExecutorThread(executor)
    player = RecordingPlayer(rclpy.create_node("play_test_offset", context=context), bag, rate=10.0,
                             topics=["/vehicle/imu"], start_offset_s=1.0, wait_for_subscribers=["/vehicle/imu"])
    count = player.play()
    deadline = time.monotonic() + 30.0
    while len(got) < count and time.monotonic() < deadline:
        time.sleep(0.05)
    spinner.stop()
    expected = [round(T_START + i / RATE_HZ, 6) for i in range(N_IMU) if i / RATE_HZ >= 1.0 - 1e-9]
    assert count == len(expected) == 100
    assert [round(t, 6) for t in got] == expected


# --------------------------------------------------------------------------- generated bad input
_yaml_text = st.one_of(
    st.text(max_size=200),
    st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=10),
                 lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=10), inner, max_size=4),
                 max_leaves=12).map(json.dumps),
)


@given(name=st.one_of(st.text(max_size=60), st.from_regex(r"[a-z_]{1,12}/msg/[A-Za-z]{1,12}", fullmatch=True)))
def test_generated_type_names_give_a_class_or_one_line(name: str) -> None:
    before = set(sys.modules)
    try:
        cls = message_class(name)
    except PlayError as exc:
        assert "\n" not in str(exc)
        assert not {m for m in set(sys.modules) - before if not m.startswith(("ament_index_python", "yaml"))}
    else:
        assert cls.__name__ == name.rsplit("/", 1)[1]


@given(qos=_yaml_text, type_hash=st.text(max_size=80))
def test_generated_channel_metadata_gives_a_profile_or_one_line(qos: str, type_hash: str) -> None:
    from occupant_ros.cli._play import topic_class, topic_qos
    from occupant_ros.recording import TopicInfo

    info = TopicInfo("/vehicle/err_command", cv.BOOL_TYPE, "cdr", "ros2msg",
                     {"offered_qos_profiles": qos, "topic_type_hash": type_hash})
    for check in (topic_class, topic_qos):
        try:
            check(Path("x.mcap"), info)
        except PlayError as exc:
            assert "\n" not in str(exc) and "x.mcap" in str(exc)


_scalar = st.one_of(st.none(), st.booleans(), st.integers(-2, 2**70), st.text(max_size=12),
                    st.sampled_from(["keep_last", "keep_all", "reliable", "best_effort", "volatile",
                                     "transient_local", "automatic", "manual_by_topic", "system_default"]))
_duration = st.fixed_dictionaries({"sec": st.integers(-1, 2**70), "nsec": st.integers(-1, 2**70)})
_profile = st.dictionaries(
    st.sampled_from(["history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
                     "liveliness_lease_duration", "avoid_ros_namespace_conventions", "colour"]),
    st.one_of(_scalar, _duration), max_size=6)
_override_files = st.one_of(_yaml_text, st.dictionaries(st.text(max_size=12), _profile, max_size=3).map(json.dumps))


@given(text=_override_files)
def test_generated_qos_override_files_give_profiles_or_one_line(text: str) -> None:
    import tempfile

    from occupant_ros.cli._play import load_qos_overrides

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "overrides.yaml"
        path.write_text(text, encoding="utf-8")
        try:
            load_qos_overrides(path)
        except PlayError as exc:
            assert "\n" not in str(exc)


@pytest.mark.ros
def test_loop_replays_until_stopped_with_the_delay_before_each_pass(tmp_path: Path, context) -> None:
    import threading

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from occupant_ros.cli._play import RecordingPlayer

    path = tmp_path / "short.mcap"
    with RecordingWriter(path, replace(_metadata(), onset_s=0.0)) as w:
        for i in range(20):
            w.write_imu(T_START + i / RATE_HZ, float(i), 0.0, 0.0)
    sub_node = rclpy.create_node("play_test_loop_sub", context=context)
    got: list[float] = []
    sub_node.create_subscription(Imu, "/vehicle/imu", lambda m: got.append(m.linear_acceleration.x),
                                 QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(sub_node)
    spinner = ExecutorThread(executor)
    player = RecordingPlayer(rclpy.create_node("play_test_loop", context=context), path, rate=20.0, loop=True,
                             delay_s=0.05, wait_for_subscribers=["/vehicle/imu"])
    started = time.monotonic()
    thread = threading.Thread(target=player.play)
    thread.start()
    deadline = time.monotonic() + 60.0
    while len(got) < 60 and time.monotonic() < deadline:
        time.sleep(0.01)
    elapsed = time.monotonic() - started
    player.stop.set()
    thread.join(timeout=30.0)
    spinner.stop()
    assert not thread.is_alive() and player.published >= 60
    assert got[:60] == [float(i) for i in range(20)] * 3  # three whole passes, each in order
    assert elapsed >= 3 * 0.05  # the delay came before each pass


@pytest.mark.ros
@given(cap=st.integers(1, 100), which=st.sampled_from(["--max-chunk-bytes", "--max-message-bytes"]))
def test_play_refuses_a_bag_above_the_size_limits_before_publishing(bag: Path, cap: int, which: str) -> None:
    # the module's bag has chunks and Imu messages larger than 100 bytes
    code, stderr = run_cli(["play", str(bag), which, str(cap)])
    assert code == 2, stderr
    (line,) = stderr.strip().splitlines()
    assert "play.mcap" in line and f"more than {cap} " in line and "size limit" in line


# --------------------------------------------------------------------------- deep and binary documents
def _deep_yaml(depth: int, flow: bool) -> str:
    return "[" * depth + "]" * depth if flow else "- " * depth + "reliability: reliable"


@given(depth=st.integers(65, 30_000), flow=st.booleans())
def test_deeply_nested_recorded_qos_offers_exit_2_in_one_line(tmp_path_factory: pytest.TempPathFactory, depth: int,
                                                              flow: bool) -> None:
    path = _hostile_bag(tmp_path_factory.mktemp("deepqos") / "deep.mcap", cv.BOOL_TYPE, [BOOL_TRUE],
                        {"offered_qos_profiles": _deep_yaml(depth, flow)})
    code, stderr = run_cli(["play", str(path)])
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant play: error:"), stderr
    assert "offered_qos_profiles" in lines[0] and "nest" in lines[0]


@given(kind=st.sampled_from(["flow", "block", "bytes"]), depth=st.integers(65, 30_000),
       data=st.binary(min_size=1, max_size=200))
def test_deep_or_binary_qos_override_files_exit_2_in_one_line(bag: Path, tmp_path_factory: pytest.TempPathFactory,
                                                              kind: str, depth: int, data: bytes) -> None:
    path = tmp_path_factory.mktemp("overrides") / "overrides.yaml"
    if kind == "bytes":
        try:
            if isinstance(yaml.safe_load(data), dict):
                return  # a mapping: overrides to check, not hostile bytes (and play would run)
        except (yaml.YAMLError, RecursionError):
            pass
        path.write_bytes(data)
    else:
        path.write_text("/vehicle/imu:\n  depth: " + ("\n  " if kind == "block" else "")
                        + _deep_yaml(depth, kind == "flow"), encoding="utf-8")
    code, stderr = run_cli(["play", str(bag), "--qos-profile-overrides-path", str(path)])
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant play: error:"), stderr
    assert "--qos-profile-overrides-path" in lines[0]
