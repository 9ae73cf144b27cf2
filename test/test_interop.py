"""Our recordings as another ROS 2 tool sees them: rosbags reads every file, field for field.

rosbags (https://gitlab.com/ternaris/rosbags) is an independent implementation of
rosbag2's MCAP storage, the `ros2msg` schema text and CDR; it shares no code
with mcap-ros2-support, which writes and reads the files here. Agreement on
every message of every bundled bag, and of the files `occupant replay` writes,
is the evidence behind "ros2 bag and Foxglove read them" in
docs/recording-convention.md (Foxglove's own decoder: tools/foxglove_decode_check.mjs).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import REPO

from occupant_ros.cli import main as cli_main
from occupant_ros.recording import convention as cv
from occupant_ros.recording._writer import RecordingWriter
from occupant_ros.recording.reader import open_recording

# a test dependency from PyPI (requirements-dev.txt); a colcon workspace may lack it (no rosdep key)
AnyReader = pytest.importorskip("rosbags.highlevel", reason="rosbags is not installed").AnyReader

BUNDLED = sorted((REPO / "bags").glob("*.mcap"))


def flatten(msg: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted field name, leaf value) of a decoded message, following rosbags' field names.

    rosbags messages are dataclasses; mcap-ros2-support's have the same
    attribute names, so one walk over rosbags' fields reads both.
    """
    for name in msg.__dataclass_fields__:
        if name.startswith("__"):  # rosbags' own class attributes (__msgtype__)
            continue
        value = getattr(msg, name)
        if hasattr(value, "__dataclass_fields__"):
            yield from flatten(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", value


def _field(msg: Any, name: str) -> Any:
    for part in name.split("."):
        msg = getattr(msg, part)
    return msg


def same(a: Any, b: Any) -> bool:
    """Equal, NaN equal to NaN, in nested lists, arrays, dicts and messages (a list of messages:
    a MarkerArray's markers; a message's constants, upper-case names, are not fields)."""
    if hasattr(a, "__dataclass_fields__"):
        return all(same(v, _field(b, name)) for name, v in flatten(a) if not name.rpartition(".")[2].isupper())
    if isinstance(a, dict) or isinstance(b, dict):
        return isinstance(a, dict) and isinstance(b, dict) and a.keys() == b.keys() and all(
            same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, (list, tuple, np.ndarray)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return bool(a == b)


def ours(path: Path) -> tuple[dict[str, str], dict[str, list[tuple[int, Any]]]]:
    """Our reader's view of a file: {topic: type} and {topic: [(log time ns, message)]}."""
    out: dict[str, list[tuple[int, Any]]] = {}
    with open_recording(path) as rec:
        for topic, t_ns, msg in rec.messages():
            out.setdefault(topic, []).append((t_ns, msg))
        return rec.topics(), out


def assert_rosbags_reads_the_same(path: Path) -> int:
    types, mine = ours(path)
    checked = 0
    with AnyReader([path]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == types
        counts: dict[str, int] = {}
        for conn, t_ns, raw in reader.messages():
            theirs = reader.deserialize(raw, conn.msgtype)
            k = counts.get(conn.topic, 0)
            counts[conn.topic] = k + 1
            t_mine, msg_mine = mine[conn.topic][k]
            assert t_ns == t_mine, (conn.topic, k)
            for name, value in flatten(theirs):
                got = msg_mine
                for part in name.split("."):
                    got = getattr(got, part)
                assert same(value, got), f"{path.name} {conn.topic}[{k}].{name}: rosbags {value!r}, ours {got!r}"
                checked += 1
        assert counts == {topic: len(v) for topic, v in mine.items()}
    return checked


@pytest.mark.slow
@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_rosbags_reads_every_bundled_bag_field_for_field(path: Path) -> None:
    assert assert_rosbags_reads_the_same(path) > 1000


@pytest.mark.slow
def test_rosbags_reads_what_replay_writes(tmp_path: Path) -> None:
    src = REPO / "bags" / "safer_longitudinal_braking_err.mcap"
    out = tmp_path / "predicted.mcap"
    assert cli_main(["replay", str(src), "--report", str(tmp_path / "report"), "--output-bag", str(out)]) == 0
    assert any(t.startswith("/occupant/") for t in ours(out)[0])
    assert assert_rosbags_reads_the_same(out) > 1000


@pytest.mark.slow
def test_replay_copies_the_input_topics_verbatim(tmp_path: Path) -> None:
    """Fields the model does not read (IMU z on a slope, covariances) survive the output bag."""
    src, out = tmp_path / "tilted.mcap", tmp_path / "predicted.mcap"
    with open_recording(BUNDLED[-1]) as rec:
        meta, messages, types = rec.metadata, list(rec.messages()), rec.topics()
    with RecordingWriter(src, meta) as w:
        for topic, t_ns, msg in messages:
            if topic == cv.IMU_TOPIC:
                msg.linear_acceleration.z = 9.5  # a vehicle on a slope
                msg.linear_acceleration_covariance = [0.01 * (k + 1) for k in range(9)]
            w.write_copy(topic, types[topic], t_ns, msg)
    assert cli_main(["replay", str(src), "--report", str(tmp_path / "report"), "--output-bag", str(out)]) == 0
    before, after = ours(src)[1], ours(out)[1]
    for topic, msgs in before.items():  # same log times, every field equal
        assert [t for t, _ in after[topic]] == [t for t, _ in msgs], topic
        assert all(same(as_tree(x), as_tree(y)) for (_, x), (_, y) in zip(after[topic], msgs)), topic
    assert after[cv.IMU_TOPIC][0][1].linear_acceleration.z == 9.5


def as_tree(msg: Any) -> Any:
    """A decoded mcap-ros2 message as nested dicts (its classes are made per file, so == needs this)."""
    if hasattr(msg, "__slots__"):
        return {name: as_tree(getattr(msg, name)) for name in msg.__slots__}
    if isinstance(msg, (list, tuple)):
        return [as_tree(v) for v in msg]
    return msg


def test_rosbags_reads_every_message_kind_the_writer_has(tmp_path: Path) -> None:
    """Including Vector3Stamped (belt force) and volunteer topics, which no bundled bag carries."""
    with open_recording(BUNDLED[0]) as rec:
        meta = replace(rec.metadata, onset_s=0.1)  # inside the 0.19 s written here
    path = tmp_path / "all_kinds.mcap"
    with RecordingWriter(path, meta) as w:
        for k in range(20):
            t = 0.01 * k
            w.write_imu(t, -1.0 * k, 0.5, 0.01)
            w.write_accel(t, -1.0 * k, 0.5, 0.0)
            w.write_err(t, k % 2 == 0)
            w.write_point(cv.volunteer_topic("v01", "head"), t, 0.01 * k, math.nan, 0.0)
            w.write_vector(cv.BELT_FORCE_TOPICS["mean"], t, 100.0 + k, 0.0, 0.0)
    assert {"std_msgs/msg/Bool", "geometry_msgs/msg/Vector3Stamped"} <= set(ours(path)[0].values())
    assert assert_rosbags_reads_the_same(path) > 100



# --------------------------------------------------------------------------- rosbag2 metadata
def _mcap_view(path: Path) -> tuple[list[tuple[str, str, dict[str, str]]], dict[str, Any]]:
    """(topic, type, channel metadata) in channel order and the parsed `rosbag2` serialized_metadata."""
    import yaml
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = [(c.topic, summary.schemas[c.schema_id].name, dict(c.metadata))
                    for c in sorted(summary.channels.values(), key=lambda c: c.id)]
        (record,) = [m for m in reader.iter_metadata() if m.name == cv.ROSBAG2_METADATA_NAME]
    return channels, yaml.safe_load(record.metadata["serialized_metadata"])


@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_rosbags_sees_the_recorded_qos_offer(path: Path) -> None:
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

    infinite = QosTime(9223372036, 854775807)
    offer = Qos(QosHistory.UNKNOWN, 0, QosReliability.RELIABLE, QosDurability.VOLATILE, infinite, infinite,
                QosLiveliness.AUTOMATIC, infinite, avoid_ros_namespace_conventions=False)
    with AnyReader([path]) as reader:
        assert reader.connections
        for conn in reader.connections:
            assert conn.ext.serialization_format == "cdr"
            assert conn.ext.offered_qos_profiles == [offer], conn.topic


def test_type_hashes_agree_with_rosbags_and_the_installed_packages() -> None:
    """RIHS01 hashes three ways: our constants, rosbags' own computation, the installed .json files."""
    import json
    import os
    import sys

    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    share = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", sys.prefix).split(os.pathsep)]
    assert set(cv.TYPE_HASHES) == set(cv.MESSAGE_DEFINITIONS)
    for type_name, digest in cv.TYPE_HASHES.items():
        assert store.hash_rihs01(type_name) == digest, type_name
        pkg, _, name = type_name.split("/")
        for root in share:
            described = root / pkg / "msg" / f"{name}.json"
            if described.is_file():
                hashes = {h["type_name"]: h["hash_string"] for h in json.loads(described.read_text())["type_hashes"]}
                assert hashes[type_name] == digest, type_name
                break


def test_rosbag2_records_match_what_rosbags_writes(tmp_path: Path) -> None:
    """The same messages through rosbags' rosbag2 MCAP writer give the same channel and bag metadata."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    source = BUNDLED[-1]
    theirs_dir = tmp_path / "theirs"
    with AnyReader([source]) as reader:
        connections = sorted(reader.connections, key=lambda c: c.id)
        with Writer(theirs_dir, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            out = {c.id: writer.add_connection(c.topic, c.msgtype, msgdef=c.msgdef.data,
                                               rihs01=cv.TYPE_HASHES[c.msgtype],
                                               offered_qos_profiles=c.ext.offered_qos_profiles)
                   for c in connections}
            for conn, t_ns, raw in reader.messages():
                writer.write(out[conn.id], t_ns, raw)
    (theirs_file,) = theirs_dir.glob("*.mcap")
    our_channels, our_bag = _mcap_view(source)
    their_channels, their_bag = _mcap_view(theirs_file)

    import yaml

    assert [(t, ty) for t, ty, _ in our_channels] == [(t, ty) for t, ty, _ in their_channels]
    for (_, type_name, ours_meta), (_, _, theirs_meta) in zip(our_channels, their_channels):
        assert yaml.safe_load(ours_meta["offered_qos_profiles"]) == yaml.safe_load(theirs_meta["offered_qos_profiles"])
        assert ours_meta["topic_type_hash"] == cv.TYPE_HASHES[type_name]  # rosbag2 writes it; rosbags does not
    # everything but the file names and the distribution agrees
    for bag, name in ((our_bag, source.name), (their_bag, theirs_file.name)):
        assert bag.pop("relative_file_paths") == [name]
        assert [f.pop("path") for f in bag["files"]] == [name]
        bag.pop("ros_distro")
    assert our_bag == their_bag
    assert our_bag["message_count"] > 1000 and our_bag["version"] == 9
    with open_recording(source) as rec:
        counts = {info.topic: info.message_count for info in rec.topic_info.values()}
    assert {t["topic_metadata"]["name"]: t["message_count"] for t in our_bag["topics_with_message_count"]} == counts
