"""Recording convention, MCAP writer and streaming reader."""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import REPO
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap_ros2.writer import Writer as Ros2McapWriter

from occupant_ros.errors import RecordingError
from occupant_ros.recording import (
    DatasetMetadata,
    ErrSettings,
    Provenance,
    RecordingWriter,
    Subjects,
    open_recording,
    read_reference_channels,
    read_vehicle_samples,
)
from occupant_ros.recording import convention as cv

HEAD_MEAN = cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "mean")]
BELT_MEAN = cv.BELT_FORCE_TOPICS["mean"]


def _metadata(**changes: object) -> DatasetMetadata:
    provenance = {
        "seat_back_angle_deg": Provenance("published", "S 3.3.1"),
        "sensor_to_hip_m": Provenance("assumed", "assumed", "tunnel-mounted IMU"),
        "onset_s": Provenance("assumed", "assumed", "1 s lead-in"),
        "subjects": Provenance("published", "S 3.3.1; O13"),
        "err_settings.force_N": Provenance("published", "O13"),
        "err_settings.trigger_before_onset_s": Provenance("published", "O13"),
        "err_settings.release_after_onset_s": Provenance("assumed", "assumed", "after standstill"),
    }
    fields: dict[str, object] = dict(
        study="safer_longitudinal",
        dataset_no=None,
        manoeuvre="braking",
        occupant="passenger",
        belt="err",
        err_settings=ErrSettings(170.0, 0.2, 2.5),
        seat_back_angle_deg=112.0,
        sensor_to_hip_m=(-0.1, -0.37, 0.25),
        subjects=Subjects(11, 9),
        corridor_definition="mean_sd",
        onset_s=0.0,  # inside even a one-sample file
        sources=("S", "O13"),
        provenance=provenance,
        reconstruction=True,
        generator="test",
    )
    fields.update(changes)
    return DatasetMetadata(**fields)


def _write_sample_file(path: Path, n: int = 50, with_err: bool = True, with_accel: bool = True) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    data = {
        "t": 10.0 + np.arange(n) * 0.01,  # non-zero start: the reader must return absolute stamps
        "ax": rng.normal(0, 5, n),
        "ay": rng.normal(0, 3, n),
        "yaw_rate": rng.normal(0, 0.3, n),
        "yaw_acc": rng.normal(0, 1, n),
        "head": rng.normal(0, 0.1, (n, 3)),
        "belt": rng.uniform(0, 300, n),
    }
    data["head"][:, 2] = np.nan  # a component the study did not record
    with RecordingWriter(path, _metadata()) as writer:
        for i in range(n):
            t = float(data["t"][i])
            if with_err and i == 10:
                writer.write_err(t, True)
            if with_err and i == 40:
                writer.write_err(t, False)
            writer.write_imu(t, data["ax"][i], data["ay"][i], data["yaw_rate"][i])
            if with_accel:
                writer.write_accel(t, data["ax"][i], data["ay"][i], data["yaw_acc"][i])
            writer.write_point(HEAD_MEAN, t, *data["head"][i])
            writer.write_vector(BELT_MEAN, t, data["belt"][i], 0.0, 0.0)
    return data


def _read_everything(path: Path) -> None:
    """Drive every reading entry point over a file."""
    with open_recording(path) as rec:
        rec.topics()
        for _ in rec.messages():
            pass
        for _ in read_vehicle_samples(rec):
            pass
        read_reference_channels(rec)


# --------------------------------------------------------------------------- round trip
def test_round_trip_values_metadata_and_samples(tmp_path: Path) -> None:
    path = tmp_path / "rt.mcap"
    data = _write_sample_file(path)
    with open_recording(path) as rec:
        assert rec.metadata == _metadata()
        assert rec.topics() == {
            cv.IMU_TOPIC: cv.IMU_TYPE,
            cv.ACCEL_TOPIC: cv.ACCEL_TYPE,
            cv.ERR_TOPIC: cv.BOOL_TYPE,
            HEAD_MEAN: cv.POINT_TYPE,
            BELT_MEAN: cv.VECTOR_TYPE,
        }
        samples = np.array(list(read_vehicle_samples(rec)))
        refs = read_reference_channels(rec)
    assert samples.shape == (50, 6)
    np.testing.assert_allclose(samples[:, 0], data["t"], rtol=0, atol=1e-9)  # ns-rounded stamps
    np.testing.assert_array_equal(samples[:, 1], data["ax"])
    np.testing.assert_array_equal(samples[:, 2], data["ay"])
    np.testing.assert_array_equal(samples[:, 3], data["yaw_rate"])
    np.testing.assert_array_equal(samples[:, 4], data["yaw_acc"])
    expected_err = np.zeros(50)
    expected_err[10:40] = 1.0
    np.testing.assert_array_equal(samples[:, 5], expected_err)
    t_head, head = refs[HEAD_MEAN]
    np.testing.assert_allclose(t_head, data["t"], atol=1e-9)
    np.testing.assert_array_equal(head[:, :2], data["head"][:, :2])
    assert np.isnan(head[:, 2]).all()
    np.testing.assert_array_equal(refs[BELT_MEAN][1][:, 0], data["belt"])


def test_imu_follows_rep145_and_frames(tmp_path: Path) -> None:
    path = tmp_path / "imu.mcap"
    with RecordingWriter(path, _metadata()) as writer:
        writer.write_imu(0.5, -3.0, 1.5, 0.2)
        writer.write_point("/occupant/head_displacement", 0.5, 0.1, 0.0, 0.0)
    with open_recording(path) as rec:
        messages = {topic: (log_time, msg) for topic, log_time, msg in rec.messages()}
    log_time, imu = messages[cv.IMU_TOPIC]
    assert log_time == 500_000_000
    assert (imu.header.stamp.sec, imu.header.stamp.nanosec) == (0, 500_000_000)
    assert imu.header.frame_id == "imu_link"
    assert imu.linear_acceleration.z == pytest.approx(9.81)  # specific force of a level car
    assert (imu.linear_acceleration.x, imu.linear_acceleration.y) == (-3.0, 1.5)
    assert imu.angular_velocity.z == 0.2
    assert imu.orientation_covariance[0] == -1.0  # orientation unknown
    assert messages["/occupant/head_displacement"][1].header.frame_id == "base_link"


def test_samples_without_err_or_accel_topics_are_nan(tmp_path: Path) -> None:
    path = tmp_path / "bare.mcap"
    _write_sample_file(path, n=5, with_err=False, with_accel=False)
    with open_recording(path) as rec:
        samples = np.array(list(read_vehicle_samples(rec)))
    assert samples.shape == (5, 6)
    assert np.isnan(samples[:, 4]).all() and np.isnan(samples[:, 5]).all()


def test_err_command_at_same_log_time_applies_regardless_of_file_order(tmp_path: Path) -> None:
    path = tmp_path / "tie.mcap"
    with RecordingWriter(path, _metadata()) as writer:
        writer.write_imu(0.0, 0.0, 0.0, 0.0)
        writer.write_imu(0.01, 0.0, 0.0, 0.0)
        writer.write_err(0.01, True)  # written after the IMU sample with the same stamp
        writer.write_imu(0.02, 0.0, 0.0, 0.0)
    with open_recording(path) as rec:
        err = [s[5] for s in read_vehicle_samples(rec)]
    assert err == [0.0, 1.0, 1.0]


def test_message_definitions_match_installed_msg_files() -> None:
    share = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", sys.prefix).split(os.pathsep)]
    checked = 0
    for full_name, definition in cv.MESSAGE_DEFINITIONS.items():
        sections = re.split(r"^={80}\nMSG: (\S+)\n", definition, flags=re.MULTILINE)
        names = [full_name] + [f"{n.split('/')[0]}/msg/{n.split('/')[1]}" for n in sections[1::2]]
        for name, text in zip(names, sections[0::2]):
            pkg, _, msg = name.split("/")
            files = [root / pkg / "msg" / f"{msg}.msg" for root in share if (root / pkg / "msg" / f"{msg}.msg").is_file()]
            if not files:
                continue
            installed = [
                line.split("#")[0].rstrip() for line in files[0].read_text().splitlines() if line.split("#")[0].strip()
            ]
            assert text.strip().splitlines() == installed, name
            checked += 1
    if checked == 0:
        pytest.skip("no ROS 2 .msg files installed")
    assert "MSG: builtin_interfaces/Time" in cv.IMU_DEFINITION
    assert "MSG: geometry_msgs/Vector3" in cv.ACCEL_DEFINITION


# --------------------------------------------------------------------------- bad files
def test_truncated_file_is_refused_with_one_line_error(tmp_path: Path) -> None:
    path = tmp_path / "cut.mcap"
    _write_sample_file(path)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(RecordingError) as info:
        _read_everything(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message


def test_garbage_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "garbage.mcap"
    path.write_bytes(b"this is not an mcap file at all" * 10)
    with pytest.raises(RecordingError, match="not a readable MCAP file"):
        _read_everything(path)


def test_missing_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="cannot open"):
        _read_everything(tmp_path / "nope.mcap")


def test_file_without_dataset_record_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "nometa.mcap"
    with Ros2McapWriter(str(path)) as writer:
        schema = writer.register_msgdef(cv.BOOL_TYPE, cv.BOOL_DEFINITION)
        writer.write_message(cv.ERR_TOPIC, schema, {"data": True}, log_time=1)
    with pytest.raises(RecordingError, match=r"nometa\.mcap: no 'dataset' metadata record"):
        _read_everything(path)


def test_invalid_dataset_record_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "badmeta.mcap"
    record = _metadata().to_record()
    record["sensor_to_hip_m"] = "[1, 2]"
    with Ros2McapWriter(str(path)) as writer:
        writer.add_metadata(cv.METADATA_NAME, record)
    with pytest.raises(RecordingError, match="sensor_to_hip_m"):
        _read_everything(path)


def test_a_bad_message_schema_is_one_error_naming_the_file(tmp_path: Path) -> None:
    # mcap_ros2's bundled msg parser prints its own diagnostic line to stderr before it raises; beside
    # that line the user sees one RecordingError
    from mcap.writer import Writer as McapWriter

    path = tmp_path / "badschema.mcap"
    with path.open("wb") as f:
        w = McapWriter(f)
        w.start(profile="ros2")
        w.add_metadata(cv.METADATA_NAME, _metadata().to_record())
        schema = w.register_schema(cv.BOOL_TYPE, "ros2msg", b"bool\n")  # a field without a name
        w.add_message(w.register_channel(cv.ERR_TOPIC, "cdr", schema), log_time=1, data=b"\0\1\0\0\1",
                      publish_time=1)
        w.finish()
    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(RecordingError) as info:
        _read_everything(path)
    assert len(err.getvalue().splitlines()) <= 1
    assert "badschema.mcap" in str(info.value) and "\n" not in str(info.value)


def test_opening_a_recording_leaves_the_process_stderr_alone(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # recordings are opened on threads side by side: a sys.stderr swapped during the open would
    # swallow what other threads print, and two overlapping swaps can leave one behind
    from mcap_ros2.decoder import DecoderFactory

    path = tmp_path / "sample.mcap"
    _write_sample_file(path)
    seen: list[object] = []
    original = DecoderFactory.decoder_for

    def recording_stderr(self: DecoderFactory, *args: object) -> object:
        seen.append(sys.stderr)
        return original(self, *args)

    monkeypatch.setattr(DecoderFactory, "decoder_for", recording_stderr)
    before = sys.stderr
    _read_everything(path)
    assert seen and all(s is before for s in seen) and sys.stderr is before


def test_missing_required_topic_lists_present_topics(tmp_path: Path) -> None:
    path = tmp_path / "noimu.mcap"
    with RecordingWriter(path, _metadata()) as writer:
        writer.write_point(HEAD_MEAN, 0.0, 0.0, 0.0, 0.0)
        writer.write_err(0.0, True)
    with open_recording(path) as rec:
        with pytest.raises(RecordingError) as info:
            list(read_vehicle_samples(rec))
        with pytest.raises(RecordingError, match="missing required topic /nope"):
            list(rec.messages(["/nope"]))
    message = str(info.value)
    assert "/vehicle/imu" in message and HEAD_MEAN in message and cv.ERR_TOPIC in message


def test_non_increasing_imu_stamps_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "back.mcap"
    with RecordingWriter(path, _metadata()) as writer:
        writer.write_imu(1.0, 0.0, 0.0, 0.0)
        writer.write_imu(1.0, 0.0, 0.0, 0.0)  # duplicate stamp (log-time order cannot fix it)
    with open_recording(path) as rec:
        with pytest.raises(RecordingError, match="not strictly increasing"):
            list(read_vehicle_samples(rec))


# --------------------------------------------------------------------------- metadata validation
@pytest.mark.parametrize(
    ("changes", "fragment"),
    [
        ({"manoeuvre": "drifting"}, "manoeuvre"),
        ({"belt": "standard"}, "err_settings must be given exactly when belt is 'err'"),
        ({"err_settings": None}, "err_settings must be given exactly when belt is 'err'"),
        ({"corridor_definition": "max"}, "corridor_definition"),
        ({"seat_back_angle_deg": math.nan}, "seat_back_angle_deg"),
        ({"subjects": Subjects(0, 0)}, "at least one volunteer"),
        ({"provenance": {}}, "provenance lacks"),
    ],
)
def test_invalid_metadata_is_refused(changes: dict[str, object], fragment: str) -> None:
    with pytest.raises(RecordingError, match=re.escape(fragment)):
        _metadata(**changes)


def test_published_provenance_needs_a_source() -> None:
    meta = _metadata()
    provenance = dict(meta.provenance)
    provenance["seat_back_angle_deg"] = Provenance("published", " ")
    with pytest.raises(RecordingError, match="names no source"):
        replace(meta, provenance=provenance)


def test_record_parse_errors_are_recording_errors() -> None:
    record = _metadata().to_record()
    assert DatasetMetadata.from_record(record) == _metadata()
    for key, bad in [("err_settings", "{not json"), ("onset_s", "soon"), ("reconstruction", "yes"), ("dataset_no", "1.5")]:
        broken = dict(record, **{key: bad})
        with pytest.raises(RecordingError, match=key):
            DatasetMetadata.from_record(broken, where="x.mcap")
    del record["study"]
    with pytest.raises(RecordingError, match="lacks study"):
        DatasetMetadata.from_record(record)


# --------------------------------------------------------------------------- writer refusals
def test_writer_refuses_bad_values_and_keeps_existing_file(tmp_path: Path) -> None:
    path = tmp_path / "keep.mcap"
    _write_sample_file(path, n=3)
    before = path.read_bytes()
    with pytest.raises(RecordingError):
        with RecordingWriter(path, _metadata()) as writer:
            writer.write_imu(0.0, 1.0, 0.0, 0.0)
            writer.write_imu(math.nan, 1.0, 0.0, 0.0)
    assert path.read_bytes() == before  # the failed write replaced nothing
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.mcap"]  # no temporary left
    with RecordingWriter(tmp_path / "x.mcap", _metadata()) as writer:
        with pytest.raises(RecordingError, match="must be a finite number"):
            writer.write_imu(0.0, math.inf, 0.0, 0.0)
        with pytest.raises(RecordingError, match="must be a number or NaN"):
            writer.write_point(HEAD_MEAN, 0.0, math.inf, 0.0, 0.0)
        with pytest.raises(RecordingError, match="must be a bool"):
            writer.write_err(0.0, 1)
        writer.write_point("/occupant/x", 0.0, 0.0, 0.0, 0.0)
        with pytest.raises(RecordingError, match="already carries"):
            writer.write_vector("/occupant/x", 0.0, 0.0, 0.0, 0.0)
        with pytest.raises(RecordingError, match="starting with '/'"):
            writer.write_point("occupant", 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(RecordingError, match="DatasetMetadata"):
        RecordingWriter(tmp_path / "y.mcap", {"study": "x"})


# --------------------------------------------------------------------------- generated bad input
_VALID_FILE: bytes | None = None


def _valid_file_bytes() -> bytes:
    global _VALID_FILE
    if _VALID_FILE is None:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "valid.mcap"
            _write_sample_file(path, n=30)
            _VALID_FILE = path.read_bytes()
    return _VALID_FILE


def _only_recording_errors(content: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "generated.mcap"
        path.write_bytes(content)
        try:
            _read_everything(path)
        except RecordingError as exc:
            assert "\n" not in str(exc) and str(path) in str(exc)


@given(st.binary(max_size=2048))
def test_random_bytes_raise_only_recording_error(content: bytes) -> None:
    _only_recording_errors(content)


@given(st.binary(max_size=64))
def test_random_bytes_after_mcap_magic_raise_only_recording_error(tail: bytes) -> None:
    _only_recording_errors(_valid_file_bytes()[:8] + tail)


@given(st.floats(min_value=0.0, max_value=1.0, exclude_max=True))
def test_random_truncation_raises_only_recording_error(fraction: float) -> None:
    valid = _valid_file_bytes()
    cut = valid[: int(fraction * len(valid))]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cut.mcap"
        path.write_bytes(cut)
        with pytest.raises(RecordingError):  # every proper prefix lacks the footer
            _read_everything(path)


@given(st.integers(min_value=0), st.integers(min_value=1, max_value=255))
def test_random_byte_corruption_raises_only_recording_error(position: int, flip: int) -> None:
    valid = bytearray(_valid_file_bytes())
    valid[position % len(valid)] ^= flip
    _only_recording_errors(bytes(valid))


@pytest.mark.parametrize("topic, type_name, log_time, fragment", [
    ("/vehicle/imu", "sensor_msgs/msg/Range", 0, "not a convention type"),
    ("/vehicle/imu", cv.IMU_TYPE, -1, "log time"),
    ("/vehicle/imu", cv.IMU_TYPE, True, "log time"),
    ("/vehicle/imu", cv.IMU_TYPE, 1.5, "log time"),
    ("vehicle/imu", cv.IMU_TYPE, 0, "must be a string starting with '/'"),
])
def test_write_copy_refuses_with_one_line_and_writes_nothing(tmp_path: Path, topic: str, type_name: str,
                                                             log_time: object, fragment: str) -> None:
    path = tmp_path / "copy.mcap"
    with RecordingWriter(path, _metadata()) as w:
        with pytest.raises(RecordingError, match=fragment) as exc:
            w.write_copy(topic, type_name, log_time, {"data": True})
        assert "\n" not in str(exc.value)
    with open_recording(path) as rec:
        assert list(rec.messages()) == []


# --------------------------------------------------------------------------- integrity (CRCs)
def _metadata_record_span(path: Path, name: str) -> tuple[int, int]:
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    (index,) = [m for m in summary.metadata_indexes if m.name == name]
    return index.offset, index.offset + index.length


def test_a_flipped_byte_in_the_dataset_record_is_detected(tmp_path: Path) -> None:
    path = tmp_path / "flip.mcap"
    _write_sample_file(path, n=30)
    raw = bytearray(path.read_bytes())
    start, end = _metadata_record_span(path, cv.METADATA_NAME)
    at = raw.index(b'"assumed"', start, end) + 1  # inside the provenance JSON
    raw[at] ^= 0x20  # "assumed" -> "Assumed": still valid JSON, a different provenance status
    path.write_bytes(bytes(raw))
    with pytest.raises(RecordingError, match="data section CRC mismatch") as info:
        _read_everything(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)


def test_a_flipped_byte_in_the_summary_is_detected(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / "summary.mcap"
    _write_sample_file(path, n=30)
    raw = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        make_reader(f).get_summary()
        f.seek(-8 - 29, os.SEEK_END)
        footer = f.read(29)
    summary_start = int.from_bytes(footer[9:17], "little")
    raw[summary_start + 20] ^= 0x01
    path.write_bytes(bytes(raw))
    with pytest.raises(RecordingError, match="summary CRC mismatch"):
        _read_everything(path)


def test_files_without_crcs_are_read_and_their_changes_go_unseen(tmp_path: Path) -> None:
    """The documented limit: CRC 0 means 'not written', so nothing can be checked."""
    from mcap.writer import Writer as McapWriter

    path = tmp_path / "nocrc.mcap"
    with open(path, "wb") as f:
        w = McapWriter(f, enable_crcs=False, enable_data_crcs=False)
        w.start(profile="ros2", library="test")
        record = _metadata(onset_s=0.0).to_record()
        w.add_metadata(cv.METADATA_NAME, record)
        w.finish()
    with open_recording(path) as rec:
        assert rec.metadata == _metadata(onset_s=0.0)


def test_bundled_and_written_files_carry_every_crc() -> None:
    from mcap.reader import make_reader
    from mcap.records import DataEnd
    from mcap.stream_reader import StreamReader

    for path in sorted((REPO / "bags").glob("*.mcap")):
        with open(path, "rb") as f:
            records = list(StreamReader(f, validate_crcs=True).records)
            f.seek(0)
            summary = make_reader(f).get_summary()
        (data_end,) = [r for r in records if isinstance(r, DataEnd)]
        assert data_end.data_section_crc != 0, path.name
        footer = records[-1]
        assert footer.summary_crc != 0 and summary.chunk_indexes, path.name


# --------------------------------------------------------------------------- onset
def test_onset_after_the_recording_is_refused(tmp_path: Path) -> None:
    from occupant_ros.cli import main as cli_main

    path = tmp_path / "late.mcap"
    with RecordingWriter(path, _metadata(onset_s=1e300)) as writer:
        for i in range(20):
            writer.write_imu(0.01 * i, 0.0, 0.0, 0.0)
    with pytest.raises(RecordingError, match="onset_s 1e\\+300 s lies after the end of the recording"):
        _read_everything(path)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = cli_main(["replay", str(path), "--report", str(tmp_path / "report")])
    (line,) = err.getvalue().strip().splitlines()
    assert code == 2 and "onset_s" in line and str(path) in line
    assert not (tmp_path / "report").exists()


def test_onset_after_the_last_imu_sample_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "late_imu.mcap"
    with RecordingWriter(path, _metadata(onset_s=0.5)) as writer:
        for i in range(20):  # IMU over 0.19 s, a reference over 1 s: the onset is inside the file only
            writer.write_imu(0.01 * i, 0.0, 0.0, 0.0)
        for i in range(11):
            writer.write_point(HEAD_MEAN, 0.1 * i, 0.0, 0.0, 0.0)
    with open_recording(path) as rec:
        with pytest.raises(RecordingError, match=r"onset_s 0.5 s lies after the last /vehicle/imu sample"):
            list(read_vehicle_samples(rec))


# --------------------------------------------------------------------------- generated corruption of bundled bags
BUNDLED = sorted((REPO / "bags").glob("*.mcap"))


def _replay(paths: list[Path], report: Path) -> tuple[int, str]:
    from occupant_ros.cli import main as cli_main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = cli_main(["replay", *map(str, paths), "--report", str(report)])
    return code, err.getvalue()


def _provenance_view(metrics: dict) -> dict[str, object]:
    """What a report says about each recording's provenance: its metadata and the assumed reference values."""
    view: dict[str, object] = {rec["recording"]: rec["metadata"] for rec in metrics["recordings"]}
    for entry in metrics["results"]:
        view[f"{entry['recording']}/{entry['channel']}"] = entry["assumed_reference_values"]
    return view


@pytest.fixture(scope="module")
def original_provenance(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    report = tmp_path_factory.mktemp("original") / "report"
    code, stderr = _replay(BUNDLED, report)
    assert code == 0, stderr
    return _provenance_view(json.loads((report / "metrics.json").read_text()))


def _play_scan(path: Path) -> None:
    """Everything `occupant play` reads before and while publishing, without a ROS context."""
    from rclpy.serialization import deserialize_message

    from occupant_ros.cli._play import topic_class, topic_qos
    from occupant_ros.recording import open_mcap

    with open_mcap(path) as source:
        classes = {t: topic_class(path, info) for t, info in source.topic_info.items()}
        for info in source.topic_info.values():
            topic_qos(path, info)
        for topic, _, data in source.raw_messages():
            deserialize_message(data, classes[topic])


@pytest.mark.slow
@pytest.mark.parametrize("bag", BUNDLED, ids=[p.stem for p in BUNDLED])
@settings(max_examples=25)
@given(data=st.data())
def test_corrupted_bundled_bags_are_refused_or_read_unchanged(
    bag: Path, data: st.DataObject, original_provenance: dict[str, object]
) -> None:
    raw = bytearray(bag.read_bytes())
    if data.draw(st.booleans(), label="truncate"):
        raw = raw[: data.draw(st.integers(0, len(raw) - 1), label="length")]
    else:
        for _ in range(data.draw(st.integers(1, 3), label="flips")):
            raw[data.draw(st.integers(0, len(raw) - 1), label="at")] ^= 1 << data.draw(st.integers(0, 7), label="bit")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / bag.name
        path.write_bytes(bytes(raw))
        code, stderr = _replay([path], Path(tmp) / "report")
        lines = stderr.strip().splitlines()
        assert "Traceback" not in stderr
        if code == 0:  # accepted: the report must say exactly what the original's says
            view = _provenance_view(json.loads((Path(tmp) / "report" / "metrics.json").read_text()))
            assert view == {k: v for k, v in original_provenance.items() if k.split("/")[0] == bag.stem}
        else:
            errors = [line for line in lines if ": error: " in line]
            assert code == 2 and len(errors) == 1 and str(path) in errors[0]
        try:
            _play_scan(path)
        except RecordingError as exc:
            assert "\n" not in str(exc) and str(path) in str(exc)


# --------------------------------------------------------------------------- size limits
def _one_message_bag(path: Path, payload: bytes, compression: str, chunk_size: int = 1 << 30,
                     crcs: bool = True) -> Path:
    """One sensor_msgs/Imu channel whose single message is `payload`, in one chunk of `compression`."""
    from mcap.writer import CompressionType
    from mcap.writer import Writer as McapWriter

    kind = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "": CompressionType.NONE}[compression]
    with open(path, "wb") as f:
        w = McapWriter(f, compression=kind, chunk_size=chunk_size, enable_crcs=crcs, enable_data_crcs=crcs)
        w.start(profile="ros2", library="test")
        schema = w.register_schema(cv.IMU_TYPE, "ros2msg", cv.MESSAGE_DEFINITIONS[cv.IMU_TYPE].encode())
        channel = w.register_channel(cv.IMU_TOPIC, "cdr", schema)
        w.add_message(channel, log_time=0, data=payload, publish_time=0)
        w.finish()
    return path


def _chunk_sizes(path: Path) -> list[int]:
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as f:
        return [r.uncompressed_size for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]


def test_the_default_size_limits_are_the_documented_numbers() -> None:
    from occupant_ros.recording import CHUNK_BYTES, DEFAULT_LIMITS, MESSAGE_BYTES

    assert CHUNK_BYTES == 256 * 2**20 and MESSAGE_BYTES == 64 * 2**20  # docs/security.md
    assert (DEFAULT_LIMITS.chunk_bytes, DEFAULT_LIMITS.message_bytes) == (CHUNK_BYTES, MESSAGE_BYTES)


@settings(max_examples=30, deadline=None)
@given(size=st.integers(0, 6000), compression=st.sampled_from(["zstd", "lz4", ""]),
       zeros=st.booleans(), cap=st.integers(100, 5000))
def test_chunks_and_messages_above_their_limits_are_refused(size: int, compression: str, zeros: bool,
                                                            cap: int) -> None:
    from occupant_ros.recording import SizeLimits, open_mcap

    payload = bytes(size) if zeros else np.random.default_rng(size).integers(0, 256, size, dtype=np.uint8).tobytes()
    with tempfile.TemporaryDirectory() as tmp:
        path = _one_message_bag(Path(tmp) / "big.mcap", payload, compression)
        (chunk,) = _chunk_sizes(path)
        for limits, too_big, what in ((SizeLimits(chunk_bytes=cap, message_bytes=1 << 30), chunk > cap, "chunk"),
                                      (SizeLimits(chunk_bytes=1 << 30, message_bytes=cap), size > cap, "message")):
            if too_big:
                with pytest.raises(RecordingError, match=f"big.mcap: .*more than {cap} \\(the {what} size limit\\)"):
                    with open_mcap(path, limits):
                        pass
            else:
                with open_mcap(path, limits) as source:
                    assert [data for _, _, data in source.raw_messages()] == [payload]


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
def test_a_chunk_that_understates_its_size_is_measured(tmp_path: Path, compression: str) -> None:
    # the chunk record says 100 bytes; its frame holds 20 kB of zeros
    path = _one_message_bag(tmp_path / "liar.mcap", bytes(20_000), compression, crcs=False)
    raw = bytearray(path.read_bytes())
    (declared,) = _chunk_sizes(path)
    at = raw.index(declared.to_bytes(8, "little"))
    raw[at:at + 8] = (100).to_bytes(8, "little")
    path.write_bytes(bytes(raw))
    assert _chunk_sizes(path) == [100]
    from occupant_ros.recording import SizeLimits, open_mcap

    with pytest.raises(RecordingError, match="chunk size limit"):
        with open_mcap(path, SizeLimits(chunk_bytes=10_000)):
            pass


def _zstd_bomb(path: Path, payload_bytes: int) -> Path:
    """An MCAP without a summary: one zstd chunk whose one Imu message is `payload_bytes` zeros, built streaming."""
    import struct

    import zstandard
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    tiny = _one_message_bag(path.with_suffix(".tiny"), b"", "", crcs=False)
    raw = tiny.read_bytes()
    with open(tiny, "rb") as f:
        (chunk,) = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    header_end = 8 + 9 + int.from_bytes(raw[9:17], "little")  # magic, then the Header record
    records = bytearray(chunk.data)  # schema, channel, then the message record (22 bytes, no payload)
    assert records[-31] == 0x05 and int.from_bytes(records[-30:-22], "little") == 22
    records[-30:-22] = (22 + payload_bytes).to_bytes(8, "little")
    size = len(records) + payload_bytes
    z = zstandard.ZstdCompressor().compressobj(size=size)
    parts, block, left = [z.compress(bytes(records))], bytes(1 << 24), payload_bytes
    while left:
        parts.append(z.compress(block[:min(left, len(block))]))
        left -= min(left, len(block))
    data = b"".join(parts) + z.flush()
    body = struct.pack("<QQQI", 0, 0, size, 0) + struct.pack("<I", 4) + b"zstd" + struct.pack("<Q", len(data)) + data
    with open(path, "wb") as f:
        f.write(raw[:header_end])
        f.write(struct.pack("<BQ", 0x06, len(body)) + body)
        f.write(struct.pack("<BQI", 0x0F, 4, 0))  # DataEnd, no CRC
        f.write(struct.pack("<BQQQI", 0x02, 20, 0, 0, 0) + raw[:8])  # Footer without a summary, magic
    return path


def test_a_gibibyte_of_zeros_is_refused_before_it_is_decompressed(tmp_path: Path) -> None:
    # 1 GiB of zeros in about 40 kB of zstd, opened in a child whose peak memory is measured
    import subprocess

    from occupant_ros.recording import open_mcap

    small = _zstd_bomb(tmp_path / "small.mcap", 1000)
    with open_mcap(small) as source:  # the construction itself reads back
        assert [len(data) for _, _, data in source.raw_messages()] == [1000]
    bomb = _zstd_bomb(tmp_path / "bomb.mcap", 1 << 30)
    assert bomb.stat().st_size < 1 << 20
    code = (
        "import resource, sys\n"
        "from occupant_ros.errors import RecordingError\n"
        "from occupant_ros.recording import open_mcap\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)\n"
        "try:\n"
        "    with open_mcap(sys.argv[1]):\n"
        "        pass\n"
        "except RecordingError as exc:\n"
        "    print(exc)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(bomb)], capture_output=True, text=True, check=True)
    before, error, peak = out.stdout.strip().splitlines()
    assert "bomb.mcap" in error and "chunk size limit" in error
    assert int(peak) - int(before) < 16 * 2**20  # decompressing the chunk would take 1 GiB
