"""`occupant tune`: small PSO runs on short recordings, the objective, the output file, bad input."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import REPO
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros import __version__, tuning
from occupant_ros.cli import main
from occupant_ros.config import PARAMETER_KEYS, parse_parameter_sets
from occupant_ros.errors import TuningError
from occupant_ros.paths import config_dir
from occupant_ros.recording import RecordingWriter, open_recording, read_reference_channels, read_vehicle_samples
from occupant_ros.recording import convention as cv
from occupant_ros.tuning._objective import (
    CHANNELS,
    SPECTRUM,
    THESIS_WEIGHTS,
    TIME,
    evaluate,
    renormalised_weights,
    spectrum,
)
from occupant_ros.tuning._swarm import SwarmSettings

BAGS = REPO / "bags"
TUNING_BAG = BAGS / "safer_lateral_combined_standard.mcap"
SLICE_END_S = 2.6  # onset at 1 s: 1.6 s of the combined manoeuvre is enough to move every channel


def _write_copy(src: Path, dst: Path, end_s: float, *, references: bool = True,
                volunteers: dict[str, tuple[float, float]] | None = None) -> Path:
    """Copy of a recording up to end_s; optionally without references, or with synthetic volunteer runs.

    A volunteer (scale, shift_s) is the reconstructed corridor mean scaled in
    amplitude and shifted in time: plausible traces NOT produced by our model.
    """
    with open_recording(src) as rec:
        meta = rec.metadata
        samples = np.array(list(read_vehicle_samples(rec)))
        refs = read_reference_channels(rec)
    t0 = samples[0, 0]
    events: list[tuple[float, int, str, tuple]] = []
    for s in samples:
        if s[0] - t0 <= end_s:
            events.append((s[0], 0, "imu", (s[1], s[2], s[3])))
            if math.isfinite(s[4]):
                events.append((s[0], 1, "accel", (s[1], s[2], s[4])))
    if references:
        for topic, (t, xyz) in refs.items():
            for ti, v in zip(t, xyz):
                if ti - t0 <= end_s:
                    events.append((ti, 2, topic, tuple(v)))
    for vid, (scale, shift) in (volunteers or {}).items():
        for body in cv.BODIES:
            t, xyz = refs[cv.REFERENCE_DISPLACEMENT_TOPICS[(body, "mean")]]
            for ti in t:
                if ti - t0 <= end_s:
                    v = [scale * np.interp(ti - shift, t, xyz[:, c]) for c in range(2)]
                    events.append((ti, 3, cv.volunteer_topic(vid, body), (v[0], v[1], math.nan)))
    events.sort(key=lambda e: (e[0], e[1]))
    with RecordingWriter(dst, meta) as w:
        for t, _, kind, v in events:
            if kind == "imu":
                w.write_imu(t, *v)
            elif kind == "accel":
                w.write_accel(t, *v)
            else:
                w.write_point(kind, t, *v)
    return dst


@pytest.fixture(scope="module")
def short_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _write_copy(TUNING_BAG, tmp_path_factory.mktemp("tune") / "short.mcap", SLICE_END_S)


@pytest.fixture(scope="module")
def short_rec(short_bag: Path) -> tuning.TuningRecording:
    return tuning.load_recording(short_bag)


def _bounds(model: str) -> dict[str, tuple[float, float]]:
    return tuning.search_bounds(yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text()), model)


# --------------------------------------------------------------------------- CLI end to end
def test_small_tuning_writes_a_valid_file_with_provenance(short_bag: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sets.yaml"
    rc = main(["tune", str(short_bag), "--model", "double", "--particles", "8", "--iterations", "4",
               "--seed", "3", "--target", "mean", "--output", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    tree = yaml.safe_load(out.read_text())
    sets = parse_parameter_sets(tree)  # the schema of config/parameter_sets.yaml
    assert "DM" in sets["double"] and "DD" in sets["double"]  # merged into the shipped sets, default kept
    prov = tree["provenance"]["double"]
    entry = prov["sets"]["DM"]
    run = prov["runs"][entry["run"]]
    assert run["recordings"][0]["file"] == "short.mcap" and len(run["recordings"][0]["sha256"]) == 64
    assert run["target"] == "mean" and run["seed"] == 3 and run["package_version"] == __version__
    assert run["swarm"]["particles"] == 8 and run["swarm"]["iterations"] == 4
    assert run["swarm"]["chi"] == pytest.approx(0.7298, abs=1e-4)
    assert "belt_force" in run["objective"]["dropped_channels"]  # the bags hold no belt force
    assert sum(run["objective"]["weights_used"].values()) == pytest.approx(1.0)
    assert run["date_utc"].endswith("+00:00")
    assert entry["objective"] <= entry["initial_swarm_best"]
    assert set(entry["rmse"]) == {"head_x", "head_y", "t1_x", "t1_y"}
    shipped = yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text())
    assert tree["single"] == shipped["single"]  # the other model's sets are kept as they were
    assert tree["provenance"].get("single") == shipped.get("provenance", {}).get("single")
    # progress on stderr: one line per iteration, and the dropped channel said out loud
    assert sum("iteration" in line for line in err.splitlines()) == 4
    assert any("belt_force" in line and "dropped" in line for line in err.splitlines())


def test_objective_improves_on_the_initial_swarm_and_is_deterministic(short_rec: tuning.TuningRecording) -> None:
    # target = our model's response to the stiffest corner of the box: a random start is far from it,
    # so a few iterations must find something strictly better than the initial swarm
    model = "double"
    keys = PARAMETER_KEYS[model]
    bounds = _bounds(model)
    corner = np.array([[bounds[k][1] for k in keys]])
    sim = tuning.simulate_on_grid(short_rec, model, keys, corner)
    rec = dataclasses.replace(short_rec, mean={ch: sim[ch][0] for ch in short_rec.mean})
    settings = SwarmSettings(particles=8, iterations=4)
    a = tuning.tune([rec], model, "mean", settings, seed=5, bounds=bounds)
    b = tuning.tune([rec], model, "mean", settings, seed=5, bounds=bounds)
    (sa,), (sb,) = a.sets, b.sets
    assert sa.objective < sa.initial_best
    assert all(np.diff(a.history[0]) <= 0)
    assert sa.values == sb.values and sa.objective == sb.objective
    assert all(bounds[k][0] <= v <= bounds[k][1] for k, v in sa.values.items())


def test_corridor_targets_span_the_corridor_from_inner_to_outer(short_rec: tuning.TuningRecording) -> None:
    first = tuning.corridor_fraction_traces(short_rec, 0)
    middle = tuning.corridor_fraction_traces(short_rec, 3)
    last = tuning.corridor_fraction_traces(short_rec, 6)
    for ch in ("head_x", "head_y"):
        peak = np.argmax(np.abs(short_rec.mean[ch]))
        # stiff target (j = 0) moves least, compliant (j = 6) most, the middle one is the mean at the peak
        assert abs(first[ch][peak]) < abs(short_rec.mean[ch][peak]) < abs(last[ch][peak])
        assert middle[ch][peak] == pytest.approx(short_rec.mean[ch][peak], abs=1e-9)
        assert np.all(np.isfinite(first[ch]))


def test_volunteer_runs_give_seven_sets_ordered_stiff_to_compliant(tmp_path: Path) -> None:
    scales = [0.55, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.35, 1.5]
    vols = {f"P{i:02d}": (s, 0.03 * (i % 3 - 1)) for i, s in enumerate(scales)}
    bag = _write_copy(TUNING_BAG, tmp_path / "vol.mcap", SLICE_END_S, references=False, volunteers=vols)
    rec = tuning.load_recording(bag)
    assert sorted(rec.volunteers) == sorted(vols) and not rec.mean
    res = tuning.tune([rec], "single", "volunteers", SwarmSettings(particles=6, iterations=3), seed=1,
                      bounds=_bounds("single"))
    assert res.candidates == len(vols)
    assert [s.name for s in res.sets] == [f"S{c}" for c in "ABCDEFG"]
    peaks = [s.peak_head_x_m for s in res.sets]
    assert peaks == sorted(peaks)
    assert all(s.target.startswith("volunteer P") for s in res.sets)
    assert len({s.target for s in res.sets}) == 7


def test_select_family_prefers_good_fits_and_spreads_the_excursion() -> None:
    mk = lambda i, obj, peak: tuning.TunedSet(f"c{i}", {}, f"t{i}", obj, obj, {}, {}, peak)
    # 14 candidates; the odd ones fit badly (objective 9) and must not be picked
    cands = [mk(i, 9.0 if i % 2 else 0.1 * i, 0.01 * i) for i in range(14)]
    fam = tuning.select_family(cands)
    assert len(fam) == 7 and all(c.objective < 9.0 for c in fam)
    assert [c.peak_head_x_m for c in fam] == sorted(c.peak_head_x_m for c in fam)
    assert fam[0].peak_head_x_m == 0.0 and fam[-1].peak_head_x_m == pytest.approx(0.12)


# --------------------------------------------------------------------------- objective
def test_missing_channel_drops_out_and_weights_renormalise() -> None:
    w = THESIS_WEIGHTS["single"]
    used = renormalised_weights(w, {"head_x", "head_y"})
    assert sum(used.values()) == pytest.approx(1.0)
    assert ("belt_force", TIME) not in used and ("belt_force", SPECTRUM) not in used
    kept = w[("head_x", TIME)] + w[("head_y", TIME)] + w[("head_x", SPECTRUM)] + w[("head_y", SPECTRUM)]
    assert used[("head_x", TIME)] == pytest.approx(w[("head_x", TIME)] / kept)
    n = 64
    ref = np.sin(np.linspace(0, 3, n)) * 0.1
    model = {"head_x": np.stack([ref, ref + 0.01]), "head_y": np.stack([ref, ref]), "belt_force": np.zeros((2, n))}
    val = evaluate(model, {"head_x": ref, "head_y": ref, "belt_force": np.full(n, np.nan)}, w)
    assert val.dropped == {"belt_force": "reference not finite on the whole grid"}
    assert val.total[0] == pytest.approx(0.0, abs=1e-12) and val.total[1] > 0
    # only head x differs by 10 mm: the time term is 0.01 / peak, weighted by the renormalised w1
    assert val.time_rmse["head_x"][1] == pytest.approx(0.01)
    assert val.total[1] >= used[("head_x", TIME)] * 0.01 / 0.1 * 0.99


def test_objective_is_unit_free_and_penalises_diverged_lanes() -> None:
    n = 50
    ref = np.linspace(0, 1, n)
    w = {("head_x", TIME): 0.5, ("belt_force", TIME): 0.5}
    a = evaluate({"head_x": np.stack([ref * 1.1]) * 0.1, "belt_force": np.stack([ref * 1.1]) * 500.0},
                 {"head_x": ref * 0.1, "belt_force": ref * 500.0}, w)
    # the same 10 % error in metres and in newtons contributes the same amount
    assert a.time_rmse["belt_force"][0] / a.time_rmse["head_x"][0] == pytest.approx(5000.0)
    assert a.total[0] == pytest.approx(2 * 0.5 * a.time_rmse["head_x"][0] / 0.1)
    bad = evaluate({"head_x": np.stack([ref, np.full(n, np.inf)]), "belt_force": np.zeros((2, n))},
                   {"head_x": ref, "belt_force": None}, w)
    assert bad.total[1] == math.inf and math.isfinite(bad.total[0])


def test_spectrum_normalisation() -> None:
    x = np.full(128, 0.2)
    s = spectrum(x)
    assert s[0] == pytest.approx(0.2) and np.allclose(s[1:], 0.0)


@given(
    weights=st.dictionaries(
        st.tuples(st.sampled_from(CHANNELS), st.sampled_from((TIME, SPECTRUM))),
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 3)),
        max_size=10,
    ),
    nan_channels=st.sets(st.sampled_from(CHANNELS)),
    nan_lanes=st.lists(st.booleans(), min_size=1, max_size=4),
    seed=st.integers(0, 1000),
)
def test_objective_never_crashes_on_random_weights_and_nan_channels(weights, nan_channels, nan_lanes, seed) -> None:
    rng = np.random.default_rng(seed)
    n, lanes = 32, len(nan_lanes)
    ref = {ch: (np.full(n, np.nan) if ch in nan_channels else rng.normal(size=n)) for ch in CHANNELS}
    model = {ch: rng.normal(size=(lanes, n)) for ch in CHANNELS}
    for ch in model:
        model[ch][np.array(nan_lanes)] = np.nan
    try:
        val = evaluate(model, ref, weights)
    except TuningError:
        return  # a refused weight or nothing left to compare: a clear error, not a crash
    assert val.total.shape == (lanes,)
    assert np.all((val.total >= 0) | np.isinf(val.total))
    assert np.all(np.isinf(val.total[np.array(nan_lanes)]))
    assert sum(val.weights.values()) == pytest.approx(1.0)
    assert not set(val.weights) & {(ch, t) for ch in nan_channels for t in (TIME, SPECTRUM)}


# --------------------------------------------------------------------------- bad input
def _run_bad(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    rc = main(["tune", *args])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("occupant tune: error:"), err
    return lines[0]


def test_bad_inputs_exit_2_with_one_line(short_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.yaml"
    common = ["--model", "single", "--particles", "3", "--iterations", "1", "--output", str(out)]
    assert "missing.mcap" in _run_bad([str(tmp_path / "missing.mcap"), *common], capsys)
    corrupt = tmp_path / "corrupt.mcap"
    corrupt.write_bytes(b"\x89MCAP0\r\n" + b"garbage" * 50)
    assert "corrupt.mcap" in _run_bad([str(corrupt), *common], capsys)
    norefs = _write_copy(TUNING_BAG, tmp_path / "norefs.mcap", 1.5, references=False)
    assert "no reference" in _run_bad([str(norefs), *common], capsys)
    assert "--particles" in _run_bad([str(short_bag), "--model", "single", "--particles", "1",
                                      "--output", str(out)], capsys)
    assert "--iterations" in _run_bad([str(short_bag), "--model", "single", "--iterations", "0",
                                       "--output", str(out)], capsys)
    assert "does not exist" in _run_bad([str(short_bag), "--model", "single",
                                         "--output", str(tmp_path / "nodir" / "o.yaml")], capsys)
    assert "no recording has /volunteer" in _run_bad([str(short_bag), *common, "--target", "volunteers"], capsys)
    assert not out.exists()  # nothing half-written


def test_existing_output_is_left_alone_when_the_run_fails(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.yaml"
    out.write_text("keep me\n")
    _run_bad([str(tmp_path / "missing.mcap"), "--model", "double", "--output", str(out)], capsys)
    assert out.read_text() == "keep me\n"


# --------------------------------------------------------------------------- shipped file
@pytest.mark.parametrize("where", ["", "thesis_protocol"])
def test_shipped_parameter_sets_are_tuned_and_inside_the_search_bounds(where: str) -> None:
    tree = yaml.safe_load((config_dir() / where / "parameter_sets.yaml").read_text())
    parse_parameter_sets(tree)
    assert tree["status"] == ("tuned" if where else "calibrated")
    for model, prefix in (("single", "S"), ("double", "D")):
        bounds = tuning.search_bounds(tree, model)
        assert list(tree[model]) == [f"{prefix}{c}" for c in "ABCDEFG"]
        for name, values in tree[model].items():
            assert set(values) == set(PARAMETER_KEYS[model])
            for key, v in values.items():
                assert bounds[key][0] <= v <= bounds[key][1], (name, key, v)
            if where:  # occupant tune: one run per set
                assert tree["provenance"][model]["sets"][name]["run"], name
        if not where:  # occupant calibrate: one run per family
            assert tree["provenance"][model]["targets"]["file"] == "calibration_targets.yaml"


@pytest.mark.parametrize("model", ["single", "double"])
def test_shipped_family_is_ordered_stiff_to_compliant_in_a_combined_manoeuvre(model: str) -> None:
    from occupant_ros.config import load_model_config, load_parameter_sets
    from occupant_ros.model import Stepper
    from occupant_ros.model.manoeuvres import combined

    sets = load_parameter_sets()[model]
    cfg = load_model_config(model=model)
    res = Stepper([cfg.with_parameters(ps) for ps in sets.values()]).run(combined())
    # horizontal head excursion: the calibrated single family spreads laterally (its k_theta is one
    # value for all seven sets, docs/model.md "Sitting up"), the double one in both directions
    peaks = np.max(np.linalg.norm(res.head[:, :, :2], axis=2), axis=1)
    assert not res.diverged.any()
    assert np.all(np.diff(peaks) > 0), dict(zip(sets, peaks))  # A < B < ... < G


def test_a_value_shared_in_the_provenance_is_written_twice_not_as_an_alias() -> None:
    from occupant_ros.loading import parse_yaml
    from occupant_ros.tuning._sets_file import render_parameter_sets

    shared = {"lo": [1.0, 2.0]}
    text = render_parameter_sets({"status": "tuned", "provenance": {"single": shared, "double": shared}})
    assert "&" not in text and "*" not in text
    assert parse_yaml(text, "sets")["provenance"] == {"single": shared, "double": shared}


# --------------------------------------------------------------------------- --body
@given(name=st.text(max_size=12).filter(lambda s: s not in ("AF05", "AM50", "AM95")))
def test_an_unknown_body_preset_exits_2_with_one_line_before_any_work(name: str, tmp_path_factory) -> None:
    from helpers import run_cli

    out = tmp_path_factory.mktemp("body") / "o.yaml"
    code, err = run_cli(["tune", str(tmp_path_factory.getbasetemp() / "missing.mcap"), "--model", "single",
                         f"--body={name}", "--output", str(out)])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant tune: error: body:"), err
    assert "is not a preset (AF05, AF50, AM50, AM95)" in lines[0] and not out.exists()


def test_tuning_on_a_body_preset_simulates_the_recordings_on_that_body(short_bag: Path, tmp_path: Path,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    from helpers import run_cli

    from occupant_ros.bodies import preset_overrides
    from occupant_ros.cli import _tune as tune_cli
    from occupant_ros.config import load_model_config

    seen: list[tuning.TuningRecording] = []

    def spy(recordings, *args, **kwargs):
        seen.extend(recordings)
        return tuning.tune(recordings, *args, **kwargs)

    monkeypatch.setattr(tune_cli, "tune", spy)
    written = {}
    for body in ("AF05", None):
        out = tmp_path / f"{body}.yaml"
        code, err = run_cli(["tune", str(short_bag), "--model", "double", "--particles", "3", "--iterations", "1",
                             "--target", "mean", "--output", str(out), *(["--body", body] if body else [])])
        assert code == 0, err
        written[body] = yaml.safe_load(out.read_text())["provenance"]["double"]["sets"]["DM"]
    af05, reference = (rec.configs["double"] for rec in seen)
    expected = load_model_config("double", overrides=preset_overrides("AF05"))
    assert af05.body_scale == expected.body_scale != reference.body_scale
    assert af05.body == expected.body != reference.body
    # the recording's own belt, occupant, sensor position and ERR stay
    for field in ("belt_kind", "occupant", "drive", "sensor_to_hip", "err"):
        assert getattr(af05, field) == getattr(reference, field), field
    # the same seed's swarm: the same particles, simulated on another body
    assert written["AF05"]["initial_swarm_best"] != written[None]["initial_swarm_best"]
