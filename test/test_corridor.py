"""`occupant corridor` on synthetic runs whose corridor is known, and bad input."""

from __future__ import annotations

from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from helpers import REPO, FullDiskAfter, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from occupant_ros.evaluation.corridor import CorridorError, time_corridor
from occupant_ros.recording import RecordingWriter, open_recording, read_reference_channels
from occupant_ros.recording import convention as cv
from occupant_ros.recording.reader import stamp_seconds

VEHICLE = REPO / "bags" / "safer_longitudinal_braking_standard.mcap"
T = np.arange(401) / 100.0  # s after the first IMU stamp


def base(t: np.ndarray) -> np.ndarray:
    return 0.12 / (1.0 + np.exp(-(t - 1.3) / 0.05))


def spread(t: np.ndarray) -> np.ndarray:
    return 0.01 + 0.02 * np.exp(-0.5 * ((t - 1.6) / 0.3) ** 2)


def write_bag(path: Path, series: dict[tuple[str, str], np.ndarray], t: np.ndarray = T) -> Path:
    """A recording with the vehicle input of a bundled bag and a /volunteer/<id>/<body> series per
    (id, body): (n, 3) points on t."""
    with open_recording(VEHICLE) as rec:
        meta = rec.metadata
        types = rec.topics()
        msgs = list(rec.messages([tp for tp in types if tp.startswith("/vehicle/")]))
    t0 = stamp_seconds(next(m for tp, _, m in msgs if tp == cv.IMU_TOPIC))
    with RecordingWriter(path, meta) as w:
        for topic, log_time, msg in msgs:
            w.write_copy(topic, types[topic], log_time, msg)
        for (vid, body), xyz in series.items():
            for tk, row in zip(t, xyz):
                w.write_point(cv.volunteer_topic(vid, body), t0 + tk, *map(float, row))
    return path


def write_runs(path: Path, offsets: dict[str, float], t: np.ndarray = T, bodies=("head", "t1")) -> Path:
    """One run per id: base + offset * spread (half of it for t1), y = -x / 2."""
    series = {}
    for vid, d in offsets.items():
        for body in bodies:
            y = (1.0 if body == "head" else 0.5) * (base(t) + d * spread(t))
            series[(vid, body)] = np.column_stack((y, -0.5 * y, np.full(t.size, np.nan)))
    return write_bag(path, series, t)


def references(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    with open_recording(path) as rec:
        return read_reference_channels(rec)


@pytest.mark.slow
def test_mean_sd_corridor_of_runs_is_the_known_one(tmp_path: Path) -> None:
    # offsets -1, 0, +1: mean = base, sample SD = spread exactly
    runs = [write_runs(tmp_path / f"run{i}.mcap", {f"P{i}": d}) for i, d in enumerate((-1.0, 0.0, 1.0))]
    out = tmp_path / "ref" / "REF.mcap"
    code, err = run_cli(["corridor", *map(str, runs), "--output", str(out)])
    assert code == 0, err
    assert "[3/3]" in err  # a progress line per input file
    ref = references(out)
    t_abs, mean = ref[cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "mean")]]
    _, lower = ref[cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "lower")]]
    _, upper = ref[cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "upper")]]
    t = t_abs - t_abs[0]
    assert np.allclose(mean[:, 0], base(t), atol=1e-12)
    assert np.allclose(upper[:, 0] - mean[:, 0], spread(t), atol=1e-12)
    assert np.allclose(mean[:, 0] - lower[:, 0], spread(t), atol=1e-12)
    assert np.allclose(mean[:, 1], -0.5 * base(t), atol=1e-12) and np.all(np.isnan(mean[:, 2]))
    with open_recording(out) as rec:
        assert rec.metadata.corridor_definition == "mean_sd" and rec.metadata.subjects.tests == 3
        assert {cv.volunteer_topic(f"P{i}", "head") for i in range(3)} <= set(rec.topics())
    # it replays like the bundled bags
    code, err = run_cli(["replay", str(out), "--report", str(tmp_path / "r")])
    assert code == 0, err


@pytest.mark.slow
def test_quantile_corridor_of_runs_in_one_file(tmp_path: Path) -> None:
    offsets = {f"V{i}": d for i, d in enumerate((-2.0, -1.0, 0.0, 1.0, 2.0))}
    run = write_runs(tmp_path / "lab.mcap", offsets)
    out = tmp_path / "REF.mcap"
    code, err = run_cli(["corridor", str(run), "--method", "median_q16_q84", "--output", str(out)])
    assert code == 0, err
    ref = references(out)
    t_abs, mean = ref[cv.REFERENCE_DISPLACEMENT_TOPICS[("t1", "mean")]]
    _, lower = ref[cv.REFERENCE_DISPLACEMENT_TOPICS[("t1", "lower")]]
    t = t_abs - t_abs[0]
    # linear quantiles of -2..2: the 16 % one sits 0.64 of the way from -2 to -1
    assert np.allclose(mean[:, 0], 0.5 * base(t), atol=1e-12)
    assert np.allclose(lower[:, 0], 0.5 * (base(t) - 1.36 * spread(t)), atol=1e-12)


def test_csv_runs_with_a_vehicle_bag(tmp_path: Path) -> None:
    runs = []
    for i, d in enumerate((-1.0, 1.0)):
        p = tmp_path / f"run{i}.csv"
        y = base(T) + d * spread(T)
        np.savetxt(p, np.column_stack((T, y, -y)), delimiter=",", header="t,head_x,head_y", comments="")
        runs.append(p)
    out = tmp_path / "REF.mcap"
    code, err = run_cli(["corridor", *map(str, runs), "--vehicle", str(VEHICLE), "--output", str(out)])
    assert code == 0, err
    _, upper = references(out)[cv.REFERENCE_DISPLACEMENT_TOPICS[("head", "upper")]]
    assert np.allclose(upper[:, 0], base(T) + np.sqrt(2.0) * spread(T), atol=1e-12)  # SD of +-1 is sqrt(2)
    code, err = run_cli(["corridor", *map(str, runs), "--output", str(tmp_path / "x.mcap")])
    assert code == 2 and "--vehicle" in err


@pytest.mark.slow
def test_arc_length_corridor_of_paths_on_one_line_stays_on_it(tmp_path: Path) -> None:
    # every run moves along y = -x / 2, only the reach differs: the average must stay on that line
    runs = [write_runs(tmp_path / f"run{i}.mcap", {f"P{i}": d}, bodies=("head",)) for i, d in enumerate((-1, 0, 1))]
    out = tmp_path / "REF.mcap"
    code, err = run_cli(["corridor", *map(str, runs), "--arc-length", "--output", str(out)])
    assert code == 0, err
    ref = references(out)
    _, avg = ref["/reference/head_trajectory/mean"]
    # every point of the average lies on the path y = -x / 2 of the runs
    assert np.allclose(avg[:, 1], -0.5 * avg[:, 0], atol=1e-6)
    assert avg[:, 0].max() == pytest.approx((base(T) + 0.0 * spread(T)).max(), rel=0.1)
    _, outer = ref["/reference/head_trajectory/outer"]
    assert outer.shape[0] > 10


# --------------------------------------------------------------------------- bad input
def _refused(tmp_path: Path, argv: list[str], name: str) -> None:
    out = tmp_path / "REF.mcap"
    code, err = run_cli(["corridor", *argv, "--output", str(out)])
    assert code == 2, err
    lines = err.strip().splitlines()
    assert lines[-1].startswith("occupant corridor: error:") and name in lines[-1] and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob("*.partial"))


def test_a_run_with_other_topics_is_refused_naming_the_file(tmp_path: Path) -> None:
    a = write_runs(tmp_path / "a.mcap", {"P1": 0.0})
    b = write_runs(tmp_path / "b.mcap", {"P2": 1.0}, bodies=("head",))
    _refused(tmp_path, [str(a), str(b)], "b.mcap")


def test_runs_of_different_lengths_are_refused_naming_the_file(tmp_path: Path) -> None:
    a = write_runs(tmp_path / "a.mcap", {"P1": 0.0})
    b = write_runs(tmp_path / "short.mcap", {"P2": 1.0}, t=T[:300])
    _refused(tmp_path, [str(a), str(b)], "short.mcap")


def test_a_corridor_from_one_run_is_refused(tmp_path: Path) -> None:
    a = write_runs(tmp_path / "only.mcap", {"P1": 0.0})
    _refused(tmp_path, [str(a)], "only.mcap")
    with pytest.raises(CorridorError):
        time_corridor(T, base(T)[None, :], "mean_sd")


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(runs=st.integers(2, 3), one_file=st.booleans(), at=st.integers(0, 400))
def test_runs_of_one_sample_are_refused(tmp_path_factory, runs: int, one_file: bool, at: int) -> None:
    tmp = tmp_path_factory.mktemp("one")
    offsets = {f"P{k}": 0.1 * k for k in range(runs)}
    if one_file:
        files = [write_runs(tmp / "single.mcap", offsets, t=T[at:at + 1])]
    else:
        files = [write_runs(tmp / f"single{k}.mcap", {vid: d}, t=T[at:at + 1]) for k, (vid, d) in
                 enumerate(offsets.items())]
    out = tmp / "REF.mcap"
    code, err = run_cli(["corridor", *map(str, files), "--output", str(out)])
    assert code == 2, err
    (line,) = err.strip().splitlines()[-1:]
    assert line.startswith("occupant corridor: error:") and "single" in line and "1 sample(s)" in line
    assert "Traceback" not in err and not out.exists() and not list(tmp.glob("*.partial"))


def test_a_recording_without_runs_or_a_bad_csv_is_refused(tmp_path: Path) -> None:
    _refused(tmp_path, [str(VEHICLE), str(VEHICLE)], "volunteer")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,knee_x\n0,1\n0.1,2\n")
    _refused(tmp_path, [str(bad), str(bad)], "bad.csv")


@settings(max_examples=30)
@given(text=st.text(max_size=300), rows=st.integers(0, 5))
def test_generated_bad_csv_runs_exit_2_with_one_line_and_no_output(tmp_path_factory, text: str, rows: int) -> None:
    tmp = tmp_path_factory.mktemp("csv")
    good = tmp / "good.csv"
    np.savetxt(good, np.column_stack((T, base(T))), delimiter=",", header="t,head_x", comments="")
    bad = tmp / "bad.csv"
    lines = text.splitlines()[:rows] if rows else [text]
    bad.write_text("t,head_x\n" + "\n".join(lines) if rows else text, encoding="utf-8")
    out = tmp / "REF.mcap"
    code, err = run_cli(["corridor", str(good), str(bad), "--vehicle", str(VEHICLE), "--output", str(out)])
    assert code == 2, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("occupant corridor: error:")
    assert "bad.csv" in err.strip().splitlines()[-1]
    assert not out.exists() and not list(tmp.glob("*.partial"))


# --------------------------------------------------------------------------- outputs onto inputs, full disk
@pytest.mark.slow
@pytest.mark.parametrize("target", ["run", "vehicle", "csv"])
def test_an_output_onto_one_of_its_inputs_is_refused_and_the_input_kept(tmp_path: Path, target: str) -> None:
    a = write_runs(tmp_path / "a.mcap", {"P1": -1.0})
    b = write_runs(tmp_path / "b.mcap", {"P2": 1.0})
    vehicle = tmp_path / "vehicle.mcap"
    vehicle.write_bytes(VEHICLE.read_bytes())
    csv_run = tmp_path / "c.csv"
    np.savetxt(csv_run, np.column_stack((T, base(T), base(T), base(T), 0.5 * base(T), 0.5 * base(T),
                                         0.5 * base(T))),
               delimiter=",", header="t,head_x,head_y,head_z,t1_x,t1_y,t1_z", comments="")
    output = {"run": b, "vehicle": vehicle, "csv": csv_run}[target]
    before = output.read_bytes()
    code, err = run_cli(["corridor", str(a), str(b), str(csv_run), "--vehicle", str(vehicle),
                         "--output", str(output)])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith("occupant corridor: error:") and "is also an input" in lines[0]
    assert output.read_bytes() == before


@pytest.mark.slow
@settings(max_examples=10)
@given(budget=st.integers(0, 400_000))
def test_a_disk_filling_up_while_the_corridor_is_written_gives_one_line_and_no_output(tmp_path_factory,
                                                                                     budget: int) -> None:
    tmp = tmp_path_factory.mktemp("full")
    runs = [write_runs(tmp / f"r{i}.mcap", {f"P{i}": d}) for i, d in enumerate((-1.0, 1.0))]
    out = tmp / "REF.mcap"
    out.write_bytes(b"the previous reference")
    with mock.patch("occupant_ros.recording._writer.AtomicFile", FullDiskAfter(budget)):
        code, err = run_cli(["corridor", *map(str, runs), "--output", str(out)])
    if code == 0:  # the budget held the whole file
        return
    lines = err.strip().splitlines()
    assert code == 2 and lines[-1].startswith("occupant corridor: error:") and "Traceback" not in err
    assert "No space left on device" in lines[-1] and "REF.mcap" in lines[-1]
    assert out.read_bytes() == b"the previous reference" and not list(tmp.glob(".occupant-tmp-*"))


def write_still_runs(path: Path, positions: list[tuple[float, float]]) -> Path:
    """One run per position, each standing still there (a run without spread over time)."""
    return write_bag(path, {(f"P{k}", "head"): np.tile([x, y, np.nan], (T.size, 1))
                            for k, (x, y) in enumerate(positions)})


@pytest.mark.slow
@settings(max_examples=10)
@given(positions=st.lists(st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2)), min_size=2, max_size=4))
def test_arc_length_corridors_of_runs_that_stand_still_are_refused_in_one_line(tmp_path_factory,
                                                                               positions) -> None:
    tmp = tmp_path_factory.mktemp("still")
    runs = write_still_runs(tmp / "still.mcap", positions)
    out = tmp / "REF.mcap"
    code, err = run_cli(["corridor", str(runs), "--arc-length", "--output", str(out)])
    lines = err.strip().splitlines()
    assert code == 2 and lines[-1].startswith("occupant corridor: error:") and "Traceback" not in err
    assert "does not move" in lines[-1]
    assert not out.exists()


def test_arc_length_over_runs_without_a_y_axis_is_an_error_not_an_empty_output(tmp_path: Path) -> None:
    # runs with x only: no path y over x to build an arc-length corridor of
    runs = [write_bag(tmp_path / f"x{i}.mcap", {(f"P{i}", "head"): np.column_stack(
        (base(T) + d * spread(T), np.full(T.size, np.nan), np.full(T.size, np.nan)))}) for i, d in enumerate((-1, 1))]
    out = tmp_path / "REF.mcap"
    code, err = run_cli(["corridor", *map(str, runs), "--arc-length", "--output", str(out)])
    lines = err.strip().splitlines()
    assert code == 2 and lines[-1].startswith("occupant corridor: error: --arc-length:") and "Traceback" not in err
    assert not out.exists()
    code, err = run_cli(["corridor", *map(str, runs), "--output", str(out)])  # without it: the time corridors
    assert code == 0, err
