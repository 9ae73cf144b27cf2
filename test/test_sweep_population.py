"""occupant sweep over a population: occupant factors, drawn bodies by seed, the population summary."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from helpers import run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.bodies import preset_overrides, preset_sex
from occupant_ros.errors import ConfigError
from occupant_ros.sweep import DesignSource, Plan, Progress, execute, make_settings, parse_design
from occupant_ros.sweep._population import parse_populations, population
from occupant_ros.sweep._results import POPULATION_FILE

# two manoeuvre cases x six drawn occupants (both sexes), short and coarse
DRAWN = {"seed": 1, "length": 1.2, "rate": 500.0,
         "fixed": {"manoeuvre": "braking", "onset": 0.2, "rise": 0.1},
         "grid": {"severity_g": [0.6, 1.1]},
         "random": {"draws": 6, "sex": {"choice": ["female", "male"]}, "body": {"population": "ansur2"},
                    "back_angle": {"uniform": [100.0, 115.0]}}}
PRESETS = {"length": 1.2, "rate": 500.0, "fixed": {"manoeuvre": "braking", "onset": 0.2, "rise": 0.1},
           "grid": {"severity_g": [0.6, 1.1], "body": ["AF05", "AM50", "AM95"]}}


def settings():
    return make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"], {})


def sweep(tmp_path: Path, design: dict, name: str = "out", partition: int = 4):
    out = tmp_path / name
    execute(Plan(DesignSource(parse_design(design)), settings(), partition), out,
            progress=Progress(len(parse_design(design)), io.StringIO()))
    return out, pq.read_table(out / "results.parquet")


def test_the_shipped_population_loads_and_its_draws_have_its_moments() -> None:
    pop = population("ansur2")
    z = pop.normals(np.random.default_rng(0), 40000)
    assert np.all(np.einsum("ij,ij->i", z, z) <= pop.truncation_radius ** 2)
    for sex, size in pop.sexes.items():
        stature, mass = pop.bodies(z, np.array([sex] * len(z), dtype=object))
        assert abs(stature.mean() - size.stature_mean) < 0.002, sex
        assert abs(stature.std() - size.stature_sd) < 0.002, sex
        assert abs(np.median(mass) - size.mass_median) < 0.5, sex
        assert abs(np.corrcoef(stature, np.log(mass))[0, 1] - size.correlation) < 0.02, sex


def test_a_population_reaching_outside_the_model_is_refused() -> None:
    tree = yaml.safe_load((Path(__file__).parents[1] / "config" / "population.yaml").read_text())
    tree["ansur2"]["male"]["stature_sd"]["value"] = 0.2  # 3.5 SD reaches 2.46 m
    with pytest.raises(ConfigError, match="male: the truncation ellipse reaches stature"):
        parse_populations(tree)


def test_drawn_bodies_depend_on_the_seed_and_the_index_only() -> None:
    design = parse_design({"seed": 4, "grid": {"severity_g": [0.5, 0.9]},
                           "random": {"draws": 2500, "sex": {"choice": ["female", "male"]},
                                      "body": {"population": "ansur2"}}})
    whole = design.columns(0, len(design))
    pieces = [design.columns(a, min(a + 700, len(design))) for a in range(0, len(design), 700)]
    for name in ("stature", "mass", "sex"):
        assert np.array_equal(whole[name], np.concatenate([p[name] for p in pieces])), name
    # draw d is the same pair of normals at every grid point: the same woman, the same man
    n = design.draws
    same_sex = whole["sex"][:n] == whole["sex"][n:]
    assert np.array_equal(whole["stature"][:n][same_sex], whole["stature"][n:][same_sex])
    other = parse_design({"seed": 5, "grid": {"severity_g": [0.5, 0.9]},
                          "random": {"draws": 2500, "sex": {"choice": ["female", "male"]},
                                     "body": {"population": "ansur2"}}})
    assert not np.array_equal(other.columns(0, 100)["stature"], whole["stature"][:100])


@pytest.mark.slow
def test_a_preset_grid_runs_each_preset_and_am50_is_the_default_body(tmp_path: Path) -> None:
    _, table = sweep(tmp_path, PRESETS)
    rows = table.to_pylist()
    for r in rows:
        assert (r["stature"], r["mass"]) == (preset_overrides(r["body"])["body.stature"],
                                             preset_overrides(r["body"])["body.mass"])
        assert r["sex"] == preset_sex(r["body"])
    plain = {k: v for k, v in PRESETS.items() if k != "grid"} | {"grid": {"severity_g": [0.6, 1.1]}}
    _, default = sweep(tmp_path, plain, "default")
    am50 = [r for r in rows if r["body"] == "AM50"]
    for r, d in zip(am50, default.to_pylist()):
        assert r["head_excursion"] == d["head_excursion"] and r["head_xy_peak"] == d["head_xy_peak"]
    small = {r["severity_g"]: r["head_xy_peak"] for r in rows if r["body"] == "AF05"}
    big = {r["severity_g"]: r["head_xy_peak"] for r in rows if r["body"] == "AM95"}
    assert all(small[s] < big[s] for s in small)  # a bigger occupant moves further at equal acceleration


@pytest.mark.slow
def test_a_drawn_case_equals_simulate_with_its_stature_mass_and_backrest(tmp_path: Path) -> None:
    out, table = sweep(tmp_path, DRAWN)
    design = parse_design(DRAWN)
    row = table.to_pylist()[7]
    case = design.case(row["case_index"], 2)
    inp = tmp_path / "case.csv"
    names = ["t", "ax", "ay", "yaw_rate", "yaw_acc", "err"]
    keep = [k for k in range(len(names)) if np.isfinite(case.samples[:, k]).all()]
    with inp.open("w") as fh:
        fh.write(",".join(names[k] for k in keep) + "\n")
        for s in case.samples:
            fh.write(",".join(repr(float(s[k])) for k in keep) + "\n")
    sim = tmp_path / "sim.csv"
    code, err = run_cli(["simulate", "--input", str(inp), "--output", str(sim),
                         "--set", f"body.stature={row['stature']!r}", "--set", f"body.mass={row['mass']!r}",
                         "--set", f"seat.back_angle={row['back_angle']!r}",
                         "--set", f"posture.theta1={row['back_angle']!r}"])
    assert code == 0, err
    traj = np.genfromtxt(sim, delimiter=",", names=True)
    head_xy = np.hypot(traj["head_x"], traj["head_y"])
    assert row["head_xy_peak"] == pytest.approx(head_xy.max(), rel=1e-7, abs=1e-9)
    assert row["head_x_peak"] == pytest.approx(traj["head_x"][np.argmax(np.abs(traj["head_x"]))], rel=1e-7,
                                               abs=1e-9)
    # and the configuration is simulate's own, bit for bit
    from occupant_ros.config import load_model_config
    from occupant_ros.sweep import Variant

    body = (("body.mass", row["mass"]), ("body.stature", row["stature"]),
            ("posture.theta1", row["back_angle"]), ("seat.back_angle", row["back_angle"]))
    assert settings().config(Variant("DD", "passenger", "standard", "lhd", body)) == load_model_config(
        "double", overrides=dict(body))


POSTURES = {"length": 1.2, "rate": 500.0, "fixed": {"manoeuvre": "braking", "onset": 0.2, "rise": 0.1},
            "grid": {"severity_g": [1.0], "lean": [60.0, 104.0], "lean_side": [90.0, 95.0],
                     "head_angle": [100.0], "back_angle": [104.0, 112.0]}}


def test_posture_factors_set_the_initial_posture_as_simulate_does(tmp_path: Path) -> None:
    from occupant_ros.config import load_model_config
    from occupant_ros.sweep import Variant

    _, table = sweep(tmp_path, POSTURES)
    rows = table.to_pylist()
    assert len(rows) == 8 and {(r["lean"], r["lean_side"], r["back_angle"]) for r in rows} == {
        (a, b, c) for a in (60.0, 104.0) for b in (90.0, 95.0) for c in (104.0, 112.0)}
    for row in rows:  # a lean sets the torso's angle; the backrest moves the seat back only
        keys = (("posture.phi", row["lean_side"]), ("posture.theta1", row["lean"]),
                ("posture.theta2", row["head_angle"]), ("seat.back_angle", row["back_angle"]))
        assert settings().config(Variant("DD", "passenger", "standard", "lhd", keys)) == load_model_config(
            "double", overrides=dict(keys))
    leaning = {r["lean"]: r["head_excursion"] for r in rows if r["lean_side"] == 90.0 and r["back_angle"] == 104.0}
    assert leaning[60.0] != leaning[104.0]  # the posture reaches the model


@pytest.mark.slow
def test_the_population_summary_is_the_quantiles_of_the_results(tmp_path: Path) -> None:
    out, table = sweep(tmp_path, DRAWN)
    import csv

    with (out / POPULATION_FILE).open() as fh:
        groups = list(csv.DictReader(fh))
    assert len(groups) == 2
    for g in groups:
        exc = np.array([r["head_excursion"] for r in table.to_pylist() if r["severity_g"] == float(g["severity_g"])])
        assert len(exc) == int(g["runs"]) == 6
        for q, name in ((0.05, "p5"), (0.5, "p50"), (0.95, "p95")):
            assert float(g[f"head_excursion_{name}"]) == np.quantile(exc, q)
        assert float(g["share_above_threshold"]) == np.mean(exc > 0.15)
    summary = (out / "summary.txt").read_text()
    share = np.mean(table.column("head_excursion").to_numpy() > 0.15)
    assert f"share of the population above 0.15 m: {100 * share:.1f} % of 12 runs" in summary
    assert "P5 / P50 / P95" in summary


@pytest.mark.slow
def test_the_results_carry_the_occupant_columns_with_units(tmp_path: Path) -> None:
    import json

    out, table = sweep(tmp_path, DRAWN)
    units = json.loads(table.schema.metadata[b"occupant_ros.sweep"])["units"]
    assert {k: units[k] for k in ("sex", "body", "stature", "mass", "back_angle")} == \
        {"sex": "-", "body": "-", "stature": "m", "mass": "kg", "back_angle": "deg"}
    assert set(table.column("sex").to_pylist()) == {"female", "male"}


BAD_FACTORS = st.one_of(
    st.tuples(st.just("stature"), st.one_of(st.floats(2.2001, 1e6), st.floats(-1e6, 1.2999), st.just(math.nan),
                                             st.just("tall"), st.booleans())),
    st.tuples(st.just("mass"), st.one_of(st.floats(200.001, 1e9), st.floats(-1e3, 29.999), st.just(math.inf))),
    st.tuples(st.just("bmi"), st.one_of(st.floats(60.001, 1e4), st.floats(-10, 12.999))),
    st.tuples(st.just("back_angle"), st.one_of(st.floats(150.001, 1e4), st.floats(-1e4, 59.999),
                                                st.just(-math.inf))),
    st.tuples(st.just("lean"), st.one_of(st.floats(150.001, 1e4), st.floats(-1e4, 39.999), st.just(math.nan))),
    st.tuples(st.just("lean_side"), st.one_of(st.floats(135.001, 1e4), st.floats(-1e4, 44.999))),
    st.tuples(st.just("head_angle"), st.one_of(st.floats(150.001, 1e4), st.floats(-1e4, 29.999), st.just("up"))),
    st.tuples(st.just("body"), st.one_of(st.text(min_size=1, max_size=8).filter(
        lambda s: s not in ("AF05", "AF50", "AM50", "AM95")), st.integers(), st.booleans(), st.none(),
        st.lists(st.sampled_from(["AF05", "AM50"]), min_size=1, max_size=2))),
    st.tuples(st.just("sex"), st.text(max_size=8).filter(lambda s: s not in ("female", "male"))),
)


@given(bad=BAD_FACTORS, section=st.sampled_from(["fixed", "grid"]))
def test_bad_occupant_factors_are_one_line_exit_2_before_any_work(bad, section, tmp_path_factory) -> None:
    tmp = tmp_path_factory.mktemp("bad")
    name, value = bad
    sized = {"stature": 1.7, "mass": 70.0} if name == "sex" else {"stature": 1.7} if name == "bmi" else {}
    factors = {**{k: v for k, v in sized.items() if k != name}, name: value}
    tree = {"length": 0.5, "rate": 200.0,
            section: {k: ([v] if section == "grid" else v) for k, v in factors.items()}}
    path = tmp / "design.yaml"
    path.write_text(yaml.safe_dump(tree, allow_unicode=True))
    code, err = run_cli(["sweep", "--design", str(path), "--output", str(tmp / "out")])
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp / "out").exists()


@pytest.mark.parametrize("tree,needle", [
    ({"fixed": {"stature": 2.1, "mass": 40.0}}, "body mass index of 9.1"),
    ({"grid": {"stature": [1.3, 2.0], "bmi": [13.0, 60.0]}}, "body.mass"),
    ({"fixed": {"body": 5}}, "body: 5 is not a preset (AF05, AF50, AM50, AM95)"),  # the presets' own rule
    ({"fixed": {"body": "AF05", "stature": 1.6}}, "body sets stature and mass"),
    ({"fixed": {"body": "AF05", "sex": "male"}}, "own sex"),
    ({"fixed": {"mass": 70.0, "bmi": 22.0, "stature": 1.7}}, "mass and bmi"),
    ({"fixed": {"bmi": 22.0}}, "bmi needs a stature"),
    ({"fixed": {"sex": "female"}}, "sex alone changes nothing"),
    ({"grid": {"lean": [60.0, 150.0], "back_angle": [100.0]}}, "posture.theta1 150, seat.back_angle 100) is refused"),
    ({"seed": 1, "random": {"draws": 2, "body": {"population": "ansur2"}}}, "add a sex factor"),
    ({"seed": 1, "random": {"draws": 2, "sex": {"choice": ["male"]}, "body": {"population": "nhanes"}}},
     "'nhanes' is not in config/population.yaml"),
    ({"seed": 1, "random": {"draws": 2, "stature": {"population": "ansur2"}}}, "expected {uniform"),
])
def test_bad_occupant_designs_are_refused_in_one_line(tree, needle, tmp_path: Path) -> None:
    path = tmp_path / "design.yaml"
    path.write_text(yaml.safe_dump({"length": 0.5, "rate": 200.0, **tree}))
    code, err = run_cli(["sweep", "--design", str(path), "--output", str(tmp_path / "out")])
    assert code == 2 and err.count("\n") == 1 and needle in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv", [["--body", "AM95"], ["--set", "body.stature=1.8"],
                                  ["--set", "seat.back_angle=110"]])
def test_the_command_line_and_the_design_setting_one_key_is_refused(argv, tmp_path: Path) -> None:
    path = tmp_path / "design.yaml"
    path.write_text(yaml.safe_dump({"length": 0.5, "rate": 200.0,
                                    "grid": {"body": ["AF05", "AM95"], "back_angle": [100.0, 110.0]}}))
    code, err = run_cli(["sweep", "--design", str(path), "--output", str(tmp_path / "out"), *argv])
    assert code == 2 and err.count("\n") == 1 and "drop one" in err, err
