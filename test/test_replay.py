"""`occupant replay`: metrics end to end, report files, output bag, bad files, bounded memory.

Reference channels are analytic shapes (raised-cosine lobes), never model output,
except in the one test labelled self-consistency, which checks the replay
pipeline's time alignment and metrics, not the model.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import REPO, dataset_metadata, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap_ros2.writer import Writer as Ros2McapWriter

from occupant_ros.bodies import backrest_overrides, preset_overrides
from occupant_ros.config import load_model_config
from occupant_ros.evaluation import OUTPUT_COLUMNS, recording_configs, recording_occupant, replay_recording
from occupant_ros.model import Stepper
from occupant_ros.paths import CONFIG_DIR_ENV, shipped_config_dir
from occupant_ros.recording import RecordingWriter, Subjects, open_recording
from occupant_ros.recording import convention as cv
from occupant_ros.recording.convention import DatasetMetadata

G = 9.81
ONSET = 1.0
T0 = 100.0  # first IMU stamp [s]: a non-zero clock origin, to check time alignment


def braking(t_rel: np.ndarray) -> np.ndarray:
    """Braking of 0.8 g with a 0.3 s smoothstep ramp from the onset [m/s²]."""
    s = np.clip((t_rel - ONSET) / 0.3, 0.0, 1.0)
    return -0.8 * G * s * s * (3 - 2 * s)


def lobe(t_rel: np.ndarray, start: float, length: float, height: float) -> np.ndarray:
    """Raised-cosine lobe: an analytic reference shape."""
    u = np.clip((t_rel - start) / length, 0.0, 1.0)
    return height * 0.5 * (1 - np.cos(2 * np.pi * u)) * ((u > 0) & (u < 1))


def write_recording(
    path: Path, duration: float = 4.0, rate: float = 100.0, ref_rate: float = 100.0,
    ref_span: float | None = None, head_x: np.ndarray | None = None, t1: bool = True,
    with_imu: bool = True, ref_times: np.ndarray | None = None, chest: bool = False,
    metadata: DatasetMetadata | None = None,
) -> Path:
    """A braking recording; references: raised-cosine lobes (or the given head_x mean on ref_times).

    chest: also the optional chest references (x a lobe, y and z NaN).
    """
    n = int(round(duration * rate)) + 1
    t_rel = np.arange(n) / rate
    ax = braking(t_rel)
    if ref_times is None:
        span = duration if ref_span is None else ref_span
        ref_times = np.arange(int(round(span * ref_rate)) + 1) / ref_rate
    if head_x is None:
        head_x = lobe(ref_times, ONSET + 0.1, 1.5, 0.15)
    t1_x = lobe(ref_times, ONSET + 0.1, 1.4, 0.08)
    chest_x = lobe(ref_times, ONSET + 0.1, 1.4, 0.10)
    refs = [(ref_times[i], i) for i in range(ref_times.size)]
    with RecordingWriter(path, metadata or dataset_metadata()) as w:
        j = 0
        for i in range(n):
            while j < len(refs) and refs[j][0] <= t_rel[i]:
                k = refs[j][1]
                tr = T0 + ref_times[k]
                for bound, off in (("mean", 0.0), ("lower", -0.02), ("upper", 0.02)):
                    w.write_point(cv.REFERENCE_DISPLACEMENT_TOPICS[("head", bound)], tr,
                                  head_x[k] + off, math.nan, math.nan)
                    if t1:
                        w.write_point(cv.REFERENCE_DISPLACEMENT_TOPICS[("t1", bound)], tr,
                                      t1_x[k] + off, math.nan, math.nan)
                    if chest:
                        w.write_point(cv.REFERENCE_DISPLACEMENT_TOPICS[("chest", bound)], tr,
                                      chest_x[k] + off, math.nan, math.nan)
                j += 1
            if with_imu:
                w.write_imu(T0 + t_rel[i], float(ax[i]), 0.0, 0.0)
            else:
                w.write_accel(T0 + t_rel[i], float(ax[i]), 0.0, 0.0)
    return path


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "error" in line]


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("bags") / "braking.mcap")


def own_braking_response(rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and the model's own head x [m] for the test braking input (metric checks only), in the
    test recording's seat and body (recording_occupant)."""
    t_rel = np.arange(401) / rate
    cfg = load_model_config(model="double", parameter_set="DD", occupant="passenger", belt="standard",
                            overrides={"vehicle.sensor_to_hip_x": 0.0, "vehicle.sensor_to_hip_y": 0.0,
                                       **recording_occupant(dataset_metadata())})
    samples = np.column_stack((t_rel, braking(t_rel), np.zeros_like(t_rel), np.zeros_like(t_rel),
                               np.full_like(t_rel, np.nan), np.full_like(t_rel, np.nan)))
    return t_rel, Stepper([cfg]).run(samples).head[0, :, 0]


# --------------------------------------------------------------------------- metrics end to end
def test_self_consistency_reference_equal_to_model_output_scores_one(tmp_path: Path) -> None:
    """Self-consistency of replay + metrics (NOT a model check): the reference is the model's own output.

    The model is run here on the same input with its time origin at the first IMU stamp;
    a replay that mis-aligned times or channels would not score 1.0 / RMSE 0.
    """
    rate = 100.0
    t_rel, own = own_braking_response(rate)
    path = write_recording(tmp_path / "self.mcap", head_x=own, ref_times=t_rel, t1=False)
    result = replay_recording(path, "double", ["DD"])
    m = result.metrics[("DD", "head_x")]
    assert m.rmse == pytest.approx(0.0, abs=1e-12)
    assert m.iso is not None and m.iso.overall == pytest.approx(1.0)
    assert m.peak_error == pytest.approx(0.0, abs=1e-4)  # model peak from the finer plot grid
    assert m.corridor_share == 1.0


def test_shifted_reference_scores_lower_by_the_iso_phase_formula(tmp_path: Path) -> None:
    # Self-consistency variant with a known time shift of k reference samples: the ISO
    # phase score must be (0.2 N - lag) / (0.2 N) over the N samples of the window, both
    # counted at the 10 kHz the curves are rated at (lag = 100 k for 100 Hz samples).
    rate = 100.0
    t_rel, own = own_braking_response(rate)
    k = 8
    shifted = np.concatenate((np.full(k, own[0]), own[:-k]))  # the same curve k samples later
    path = write_recording(tmp_path / "shifted.mcap", head_x=shifted, ref_times=t_rel, t1=False)
    m = replay_recording(path, "double", ["DD"]).metrics[("DD", "head_x")]
    n = (int(np.sum(t_rel >= ONSET)) - 1) * 100 + 1
    assert m.iso is not None
    assert m.iso.phase == pytest.approx((0.2 * n - 100 * k) / (0.2 * n), abs=1e-9)
    assert m.iso.overall < 1.0
    assert m.rmse > 0.0
    # model peak minus reference peak (-k/rate when the peak is inside the window; the
    # model's own peak time comes from the finer 1 ms plot grid, hence the tolerance)
    expected = t_rel[np.argmax(np.abs(own))] - t_rel[np.argmax(np.abs(shifted))]
    assert m.time_of_peak_error_s == pytest.approx(expected, abs=0.011)


def test_family_replay_writes_report_plots_and_output_bag(bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "pred.mcap"
    code, stderr = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--family", "--output-bag", str(out)])
    assert code == 0, stderr
    assert "braking.mcap" in stderr
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    sets = ["DA", "DB", "DC", "DD", "DE", "DF", "DG"]
    pairs = {(e["parameter_set"], e["channel"]) for e in doc["results"]}
    assert pairs == {(s, c) for s in sets for c in ("head_x", "t1_x")}
    entry = next(e for e in doc["results"] if e["parameter_set"] == "DD" and e["channel"] == "head_x")
    for key in ("rmse", "peak_error", "time_of_peak_error_s", "corridor_share"):
        assert isinstance(entry["metrics"][key], float)
    assert set(entry["metrics"]["iso"]) == {"corridor", "phase", "magnitude", "slope", "overall"}
    assert entry["assumed_reference_values"] == ["reference.head.x.peak_m"]
    rec = doc["recordings"][0]
    assert rec["metadata"]["seat_back_angle_deg"] == 112.0 and rec["metadata"]["model_seat_back_angle_deg"] == 112.0
    assert doc["generator"]["occupant_ros"]
    md = (tmp_path / "r" / "report.md").read_text()
    assert "Reference data: reconstructed from published figures" in md
    assert "reference.head.x.peak_m" in md and "†" in md
    assert r"![braking\_head](braking_head.png)" in md
    for body in ("head", "t1"):
        assert (tmp_path / "r" / f"braking_{body}.png").stat().st_size > 10_000
    # softer sets move the head further: the family is really seven different models
    peaks = [next(e for e in doc["results"] if e["parameter_set"] == s and e["channel"] == "head_x")
             ["metrics"]["peak_model"] for s in sets]
    assert len(set(peaks)) == 7

    with open_recording(out) as rec_out:
        topics = rec_out.topics()
        for s in sets:
            assert topics[f"/occupant/{s}/head_displacement"] == cv.VECTOR_TYPE  # as the node publishes them
            assert topics[f"/occupant/{s}/belt_force"] == "geometry_msgs/msg/WrenchStamped"
        assert topics[cv.IMU_TOPIC] == cv.IMU_TYPE
        assert cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "upper")] in topics
        n_pred = sum(1 for _ in rec_out.messages(["/occupant/DD/head_displacement"]))
        n_imu = sum(1 for _ in rec_out.messages([cv.IMU_TOPIC]))
    assert n_pred == n_imu == 401


def test_single_set_output_bag_uses_the_node_topic_names(bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "one.mcap"
    code, stderr = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--parameter-set", "DC",
                            "--output-bag", str(out)])
    assert code == 0, stderr
    with open_recording(out) as rec:
        assert {"/occupant/head_displacement", "/occupant/t1_displacement", "/occupant/belt_force"} <= set(rec.topics())
        last = None
        for _, _, msg in rec.messages(["/occupant/head_displacement"]):
            last = msg
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    # the last predicted x equals the replay's model value at the last reference time (4 s)
    assert last is not None and last.header.stamp.sec == int(T0 + 4)
    assert {e["parameter_set"] for e in doc["results"]} == {"DC"}


def test_chest_references_are_rated_and_the_output_bag_carries_the_chest(tmp_path: Path) -> None:
    path = write_recording(tmp_path / "with_chest.mcap", chest=True)
    out = tmp_path / "pred.mcap"
    code, stderr = run_cli(["replay", str(path), "--report", str(tmp_path / "r"), "--parameter-set", "DC",
                            "--output-bag", str(out)])
    assert code == 0, stderr
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert doc["recordings"][0]["channels"] == ["head_x", "t1_x", "chest_x"]
    entry = next(e for e in doc["results"] if e["channel"] == "chest_x")
    assert entry["reference_topic"] == "/reference/chest_displacement/mean"
    assert entry["metrics"]["iso"]["overall"] is not None and entry["metrics"]["rmse"] > 0.0
    assert (tmp_path / "r" / "with_chest_chest.png").stat().st_size > 10_000
    assert "chest_x" in (tmp_path / "r" / "report.md").read_text()
    result = replay_recording(path, "double", ["DC"])
    chest_peak = result.metrics[("DC", "chest_x")].peak_model
    # the sternum point moves forward in braking, between the hip and the head, and not like T1
    assert 0.0 < chest_peak < result.metrics[("DC", "head_x")].peak_model
    assert chest_peak != pytest.approx(result.metrics[("DC", "t1_x")].peak_model, rel=1e-3)
    with open_recording(out) as rec:
        assert rec.topics()["/occupant/chest_displacement"] == cv.VECTOR_TYPE
        assert cv.REFERENCE_DISPLACEMENT_TOPICS[("chest", "mean")] in rec.topics()
        xs = np.array([msg.vector.x for _, _, msg in rec.messages(["/occupant/chest_displacement"])])
    assert xs.size == 401 and np.max(xs) == pytest.approx(chest_peak, abs=2e-3)


def test_recording_without_chest_references_has_no_chest_channel_but_predicts_it(bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "pred.mcap"
    result = replay_recording(bag, "double", ["DC"], output_bag=out)
    assert [c.name for c in result.channels] == ["head_x", "t1_x"]
    assert not any(name.startswith("chest") for _, name in result.metrics)
    chest = result.plot_values[0, :, OUTPUT_COLUMNS.index("chest_x")]
    assert np.all(np.isfinite(chest)) and np.max(chest) > 0.01  # predicted, for the overview plot
    with open_recording(out) as rec:
        assert rec.topics()["/occupant/chest_displacement"] == cv.VECTOR_TYPE
        assert not any(t.startswith("/reference/chest") for t in rec.topics())


def test_output_bag_in_a_fresh_tree_creates_its_folder(bag: Path, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    # the documented example, relative to an empty working directory
    monkeypatch.chdir(tmp_path)
    code, stderr = run_cli(["replay", str(bag), "--report", "report/", "--output-bag", "report/pred.mcap"])
    assert code == 0, stderr
    assert (tmp_path / "report" / "metrics.json").is_file() and (tmp_path / "report" / "report.md").is_file()
    with open_recording(tmp_path / "report" / "pred.mcap") as rec:
        assert "/occupant/head_displacement" in rec.topics()


def test_output_bag_that_is_a_directory_is_refused_before_any_work(bag: Path, tmp_path: Path) -> None:
    (tmp_path / "out.mcap").mkdir()
    code, stderr = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--output-bag",
                            str(tmp_path / "out.mcap")])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "is a directory" in stderr
    assert not (tmp_path / "r").exists()


# --------------------------------------------------------------------------- the recording's occupant, the user's model.yaml
WOMEN = dataset_metadata(subjects=Subjects(0, 5))  # a 112 deg seat back and a female group: AF50
BACK = {"seat.back_angle": 100.0, "posture.theta1": 100.0}
BODY = {"body.stature": 1.6, "body.mass": 60.0}


def config_dir_with(tmp_path: Path, values: dict[str, float]) -> Path:
    """A copy of the shipped config directory whose model.yaml holds `values` (dotted key -> value in its unit)."""
    mine = Path(shutil.copytree(shipped_config_dir(), tmp_path / "config"))
    tree = yaml.safe_load((mine / "model.yaml").read_text())
    for key, v in values.items():
        section, leaf = key.split(".")
        tree[section][leaf]["value"] = v
    (mine / "model.yaml").write_text(yaml.safe_dump(tree, sort_keys=False))
    return mine


@pytest.mark.parametrize("chosen", [{}, BACK, BODY, {**BACK, **BODY}], ids=["shipped", "back", "body", "both"])
def test_a_seat_back_or_body_of_the_users_model_yaml_wins_over_the_recordings(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, chosen: dict[str, float]) -> None:
    if chosen:
        monkeypatch.setenv(CONFIG_DIR_ENV, str(config_dir_with(tmp_path, chosen)))
    cfg, = recording_configs(WOMEN, "double", ["DD"], "lhd", {}, has_err_topic=False)
    back = chosen.get("seat.back_angle", 112.0)  # the shipped model.yaml's 104 deg gives way to the recording's
    assert (math.degrees(cfg.seat.back_angle), math.degrees(cfg.posture.theta1)) == pytest.approx((back, back))
    body = {} if "body.stature" in chosen else preset_overrides("AF50")  # {}: the model.yaml's own
    assert cfg.body_scale == load_model_config("double", overrides=body).body_scale
    assert cfg.body_scale != load_model_config("double", overrides=preset_overrides("AM50" if body else "AF50")).body_scale
    # --body and --set still win over both
    cfg, = recording_configs(WOMEN, "double", ["DD"], "lhd", {**backrest_overrides(108.0), **preset_overrides("AM95")},
                             has_err_topic=False)
    assert math.degrees(cfg.seat.back_angle) == pytest.approx(108.0)
    assert cfg.body_scale == load_model_config("double", overrides=preset_overrides("AM95")).body_scale


def test_replay_and_the_tuning_recordings_keep_the_seat_back_of_the_users_model_yaml(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from occupant_ros.tuning import load_recording
    path = write_recording(tmp_path / "women.mcap", metadata=WOMEN)
    mine = config_dir_with(tmp_path, BACK)
    assert math.degrees(load_recording(path).configs["double"].seat.back_angle) == pytest.approx(112.0)
    # a model file given by path (occupant calibrate --from DIR)
    assert math.degrees(load_recording(path, model_yaml=mine / "model.yaml").configs["double"].seat.back_angle) \
        == pytest.approx(100.0)
    assert replay_recording(path, "double", ["DD"]).configured_back_angle_deg == pytest.approx(112.0)
    monkeypatch.setenv(CONFIG_DIR_ENV, str(mine))  # the config directory the user points the package at
    assert replay_recording(path, "double", ["DD"]).configured_back_angle_deg == pytest.approx(100.0)


# --------------------------------------------------------------------------- bad input
def test_corrupt_file_is_refused_with_one_line(bag: Path, tmp_path: Path) -> None:
    bad = tmp_path / "corrupt.mcap"
    data = bytearray(bag.read_bytes())
    with open(bag, "rb") as f:  # overwrite compressed message data (not an unread index record)
        chunk = make_reader(f).get_summary().chunk_indexes[2]
    middle = chunk.chunk_start_offset + chunk.chunk_length // 2
    data[middle: middle + 64] = b"\xff" * 64
    bad.write_bytes(bytes(data))
    code, stderr = run_cli(["replay", str(bad), "--report", str(tmp_path / "r")])
    assert code == 2
    assert len(stderr.strip().splitlines()) == 1 and "corrupt.mcap" in stderr
    assert "Traceback" not in stderr
    assert not (tmp_path / "r" / "metrics.json").exists()


def test_truncated_file_is_refused(bag: Path, tmp_path: Path) -> None:
    bad = tmp_path / "truncated.mcap"
    bad.write_bytes(bag.read_bytes()[: bag.stat().st_size * 2 // 3])
    code, stderr = run_cli(["replay", str(bad), "--report", str(tmp_path / "r")])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "truncated.mcap" in stderr


def test_missing_imu_topic_lists_the_topics_present(tmp_path: Path) -> None:
    path = write_recording(tmp_path / "noimu.mcap", with_imu=False)
    code, stderr = run_cli(["replay", str(path), "--report", str(tmp_path / "r")])
    assert code == 2
    (line,) = stderr.strip().splitlines()
    assert "/vehicle/imu" in line and "/vehicle/accel" in line and "/reference/head_displacement/mean" in line


def test_recording_without_metadata_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "nometa.mcap"
    with open(path, "wb") as f:
        w = Ros2McapWriter(f)
        schema = w.register_msgdef(cv.IMU_TYPE, cv.IMU_DEFINITION)
        w.write_message(cv.IMU_TOPIC, schema, {"header": {"stamp": {"sec": 1, "nanosec": 0}, "frame_id": "imu_link"}},
                        log_time=10**9, publish_time=10**9)
        w.finish()
    code, stderr = run_cli(["replay", str(path), "--report", str(tmp_path / "r")])
    assert code == 2
    (line,) = stderr.strip().splitlines()
    assert "metadata" in line


def test_good_recordings_are_processed_when_one_is_bad(bag: Path, tmp_path: Path) -> None:
    bad = tmp_path / "garbage.mcap"
    bad.write_bytes(b"not an mcap file at all")
    code, stderr = run_cli(["replay", str(bad), str(bag), "--report", str(tmp_path / "r")])
    assert code == 2
    assert len(error_lines(stderr)) == 1 and "garbage.mcap" in error_lines(stderr)[0]
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert [r["recording"] for r in doc["recordings"]] == ["braking"]
    assert doc["failed"][0]["path"].endswith("garbage.mcap")
    assert "garbage.mcap" in (tmp_path / "r" / "report.md").read_text()


def test_recordings_replayed_side_by_side_report_in_command_line_order(bag: Path, tmp_path: Path) -> None:
    # two recordings are in flight at a time; lines and results still follow the command line
    second = tmp_path / "second.mcap"
    shutil.copyfile(bag, second)
    bad = tmp_path / "garbage.mcap"
    bad.write_bytes(b"not an mcap file at all")
    code, stderr = run_cli(["replay", str(second), str(bad), str(bag), "--report", str(tmp_path / "r")])
    assert code == 2, stderr
    done = [line for line in stderr.splitlines() if "] " in line and " samples, " in line]
    assert [line.split("] ")[1].split(":")[0] for line in done] == ["second.mcap", "braking.mcap"], stderr
    assert [line.split("[")[1].split("]")[0] for line in done] == ["1/3", "3/3"]
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert [r["recording"] for r in doc["recordings"]] == ["second", "braking"]
    assert [r["metrics"]["iso"] for r in doc["results"] if r["recording"] == "second"] == \
        [r["metrics"]["iso"] for r in doc["results"] if r["recording"] == "braking"]


def test_unknown_parameter_set_fails_before_reading(bag: Path, tmp_path: Path) -> None:
    code, stderr = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--parameter-set", "XX"])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "XX" in stderr


_GOOD_BYTES: bytes | None = None


def _good_bytes(tmp: Path) -> bytes:
    global _GOOD_BYTES
    if _GOOD_BYTES is None:
        _GOOD_BYTES = write_recording(tmp / "good.mcap", duration=2.0).read_bytes()
    return _GOOD_BYTES


@settings(max_examples=25)
@given(
    garbage=st.one_of(
        st.binary(max_size=2000),
        st.binary(max_size=200).map(lambda b: b"\x89MCAP0\r\n" + b),
    ),
    cut=st.floats(0.0, 0.999),
    use_cut=st.booleans(),
)
def test_garbage_and_truncations_exit_2_with_one_line(tmp_path_factory: pytest.TempPathFactory,
                                                      garbage: bytes, cut: float, use_cut: bool) -> None:
    tmp = tmp_path_factory.mktemp("fuzz")
    good = _good_bytes(tmp)
    data = good[: int(len(good) * cut)] if use_cut else garbage
    path = tmp / "fuzz.mcap"
    path.write_bytes(data)
    code, stderr = run_cli(["replay", str(path), "--report", str(tmp / "r")])
    assert code == 2
    assert "Traceback" not in stderr
    assert len(stderr.strip().splitlines()) == 1
    shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------- memory
def _peak_replay_memory(path: Path) -> int:
    tracemalloc.start()
    try:
        replay_recording(path, "double", ["DD"], chunk_samples=MEMORY_CHUNK)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


MEMORY_CHUNK = 200  # samples per model chunk: small, so a short recording already shows the bound


def test_memory_stays_bounded_on_long_recordings(tmp_path: Path) -> None:
    # 1 kHz IMU; the same 4 s of reference in both, so only the vehicle stream grows.
    short = write_recording(tmp_path / "short.mcap", duration=6.0, rate=1000.0, ref_span=4.0)
    long = write_recording(tmp_path / "long.mcap", duration=18.0, rate=1000.0, ref_span=4.0)
    replay_recording(short, "double", ["DD"], chunk_samples=MEMORY_CHUNK)  # compile and import outside the measurement
    peak_short = _peak_replay_memory(short)
    peak_long = _peak_replay_memory(long)
    # Keeping the 18 s stream (18k samples x 6 floats = 864 kB input alone) would break the first bound.
    assert peak_long < 1.25 * peak_short + 256 * 1024, (peak_short, peak_long)
    # what is left is the ISO/TS 18571 rating's DTW: 2 bits per band cell of a window of
    # at most 4 s at 10 kHz (n = 40 001, band half width 4000)
    n, w = 40001, 4000
    assert peak_long < 16 * 1024 * 1024 + (2 * n - 1) * ((w + 1 + 3) // 4)


def test_recording_text_cannot_break_the_report_tables_or_add_markup(tmp_path: Path) -> None:
    hostile = "A | B *bold* <img src=x> [link](http://x) `tick`\nnext line"
    bag = write_recording(tmp_path / "odd|name.mcap", duration=2.0,
                          metadata=dataset_metadata(study=hostile, generator=hostile))
    code, stderr = run_cli(["replay", str(bag), "--report", str(tmp_path / "r")])
    assert code == 0, stderr
    md = (tmp_path / "r" / "report.md").read_text()
    for markup in ("<img", "*bold", "](http", "`tick"):  # present only escaped
        assert not re.search(r"(?<!\\)" + re.escape(markup), md), markup
    assert "\\<img" in md
    unescaped_pipe = re.compile(r"(?<!\\)\|")
    rows = [line for line in md.splitlines() if line.startswith(("| study / dataset |", "| reconstruction |"))]
    assert len(rows) == 2
    for row in rows:  # a two-column row: three cell borders, whatever the text held
        assert len(unescaped_pipe.findall(row)) == 3, row
    for line in md.splitlines():  # every table row of the report keeps its header's column count
        if line.startswith("| recording | ") and "sha256" in line:
            assert len(unescaped_pipe.findall(line)) == 3, line


@settings(max_examples=8, deadline=None)
@given(cap=st.integers(1, 100), which=st.sampled_from(["--max-chunk-bytes", "--max-message-bytes"]))
def test_replay_refuses_a_recording_above_the_size_limits_in_one_line(tmp_path_factory, cap: int,
                                                                      which: str) -> None:
    # every chunk and every message of the bundled bags is larger than 100 bytes
    tmp = tmp_path_factory.mktemp("limits")
    bag = REPO / "bags" / "safer_longitudinal_braking_standard.mcap"
    code, err = run_cli(["replay", str(bag), "--report", str(tmp / "r"), which, str(cap)])
    assert code == 2, err
    (line,) = err.strip().splitlines()[-1:]
    assert line.startswith("occupant replay: error:") and bag.name in line and "size limit" in line
    assert f"more than {cap} " in line and "Traceback" not in err
    code, err = run_cli(["replay", str(bag), "--report", str(tmp / "r"), which, "0"])
    assert code == 2 and len(err.strip().splitlines()) == 1


@given(field=st.sampled_from(["sources", "provenance", "subjects", "err_settings", "sensor_to_hip_m"]),
       depth=st.integers(65, 50_000), opener=st.sampled_from("[{"))
def test_deeply_nested_json_in_the_dataset_record_exits_2_in_one_line(tmp_path_factory: pytest.TempPathFactory,
                                                                      field: str, depth: int, opener: str) -> None:
    from mcap.writer import Writer as McapWriter

    record = dataset_metadata().to_record()
    inner = "[" * depth + "]" * depth if opener == "[" else '{"a": ' * depth + "1" + "}" * depth
    record[field] = inner
    path = tmp_path_factory.mktemp("deepjson") / "deep.mcap"
    with open(path, "wb") as f:
        w = McapWriter(f)
        w.start(profile=cv.PROFILE, library="test")
        w.add_metadata(cv.METADATA_NAME, record)
        w.finish()
    report = path.parent / "r"
    code, stderr = run_cli(["replay", str(path), "--report", str(report)])
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant replay: error:"), stderr
    assert "deep.mcap" in lines[0] and field in lines[0] and "nested deeper than" in lines[0]
    assert not (report / "metrics.json").exists()


@settings(max_examples=10)
@given(budget=st.integers(0, 200_000))
def test_a_disk_filling_up_while_the_output_bag_is_written_gives_one_line_and_keeps_the_old_bag(
        bag: Path, tmp_path_factory: pytest.TempPathFactory, budget: int) -> None:
    from unittest import mock

    from helpers import FullDiskAfter

    tmp = tmp_path_factory.mktemp("full")
    out = tmp / "pred.mcap"
    out.write_bytes(b"the previous prediction")
    with mock.patch("occupant_ros.recording._writer.AtomicFile", FullDiskAfter(budget)):
        code, stderr = run_cli(["replay", str(bag), "--report", str(tmp / "r"), "--parameter-set", "DD",
                                "--output-bag", str(out)])
    if code == 0:  # the budget held the whole file
        return
    lines = stderr.strip().splitlines()
    assert code == 2 and "Traceback" not in stderr, stderr
    assert [line for line in lines if "error:" in line] == [lines[-1]] and "No space left on device" in lines[-1]
    assert out.read_bytes() == b"the previous prediction" and not list(tmp.glob(".occupant-tmp-*"))
