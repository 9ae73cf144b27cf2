"""`occupant sweep --case-table` with occupant columns: the design factors' names, rules and results."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from helpers import run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.model.manoeuvres import braking, lane_change
from occupant_ros.sweep._factors import RANGES
from occupant_ros.sweep._occupants import BODY_FACTORS

SUMMARY = ("head_excursion", "head_x_peak", "head_y_peak", "t1_x_peak", "belt_force_peak")


def _cases(folder: Path) -> Path:
    """Two short manoeuvres as case CSVs (occupant simulate's input format)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, s in (("brake", braking(severity_g=0.8, onset=0.1, duration=0.5, length=0.8, rate=500.0)),
                    ("lane", lane_change(severity_g=0.5, onset=0.1, duration=0.6, length=0.8, rate=500.0))):
        lines = ["t,ax,ay,yaw_rate"] + [",".join(repr(float(v)) for v in row[:4]) for row in s]
        (folder / f"{name}.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


def _sweep(cases: Path, out: Path, *options: str) -> dict[str, dict]:
    """`occupant sweep --cases CASES OPTIONS...`: its result rows by case id."""
    code, err = run_cli(["sweep", "--cases", str(cases), *options, "--output", str(out)])
    assert code == 0, err
    return {r["case_id"]: r for r in pq.read_table(out / "results.parquet").to_pylist()}


def test_occupant_columns_run_each_case_on_its_body_as_the_command_line_would(tmp_path: Path) -> None:
    cases = _cases(tmp_path / "cases")
    table = tmp_path / "table.csv"
    table.write_text("case_id,body,back_angle,test_id\nbrake,AF05,110,7\nlane,AM95,100,8\n", encoding="utf-8")
    rows = _sweep(cases, tmp_path / "o", "--case-table", str(table))
    assert rows["brake"]["body"] == "AF05" and rows["brake"]["sex"] == "female" and rows["brake"]["back_angle"] == 110
    assert rows["lane"]["sex"] == "male" and rows["lane"]["test_id"] == 8.0
    assert rows["brake"]["stature"] == 1.501 and rows["lane"]["stature"] == 1.88  # config/bodies.yaml's presets
    units = json.loads((tmp_path / "o" / "sweep.json").read_text())["units"]
    assert (units["stature"], units["mass"], units["back_angle"], units["sex"], units["test_id"]) == \
        ("m", "kg", "deg", "-", "?")
    for case, body, angle in (("brake", "AF05", 110), ("lane", "AM95", 100)):
        one = tmp_path / f"one-{case}"
        _cases(one)
        (one / ("lane.csv" if case == "brake" else "brake.csv")).unlink()
        alone = _sweep(one, tmp_path / f"o-{case}", "--body", body, "--set", f"seat.back_angle={angle}",
                       "--set", f"posture.theta1={angle}")[case]
        assert {k: alone[k] for k in SUMMARY} == {k: rows[case][k] for k in SUMMARY}, case
    assert _sweep(cases, tmp_path / "o-ref")["brake"]["head_excursion"] != rows["brake"]["head_excursion"]


def test_a_bmi_column_gives_the_mass_and_a_case_missing_from_the_table_keeps_the_configured_body(tmp_path):
    cases = _cases(tmp_path / "cases")
    table = tmp_path / "table.csv"
    table.write_text("case_id,stature,bmi\nbrake,1.6,22\n", encoding="utf-8")
    rows = _sweep(cases, tmp_path / "o", "--case-table", str(table))
    assert rows["brake"]["mass"] == pytest.approx(22 * 1.6**2) and rows["brake"]["bmi"] == 22.0
    assert math.isnan(rows["lane"]["stature"]) and rows["lane"]["error"] is None
    assert _sweep(cases, tmp_path / "o-ref")["lane"]["head_excursion"] == rows["lane"]["head_excursion"]


def _outside(name: str) -> st.SearchStrategy:
    lo, hi = RANGES[name]
    return st.floats(max_value=lo, exclude_max=True) | st.floats(min_value=hi, exclude_min=True)


_TEXT = st.text(st.characters(blacklist_categories=("Cs", "Cc")), min_size=1, max_size=8).filter(
    lambda s: s.strip() == s and "," not in s and '"' not in s)
_NUMERIC = ("stature", "mass", "bmi", "back_angle", "lean", "lean_side", "head_angle")
_BAD = st.one_of(
    st.tuples(st.just("body"), _TEXT.filter(lambda s: s not in ("AF05", "AF50", "AM50", "AM95"))),
    st.tuples(st.just("sex"), _TEXT.filter(lambda s: s not in ("female", "male"))),
    st.tuples(st.sampled_from(_NUMERIC), st.sampled_from(["nan", "inf", "-inf", "abc", "true", ""])),
    *(st.tuples(st.just(n), _outside(n).map(repr)) for n in _NUMERIC),
)
_GOOD = {"body": "AM50", "sex": "female", "stature": "1.7", "mass": "70", "bmi": "24", "back_angle": "110",
         "lean": "80", "lean_side": "92", "head_angle": "100"}
# the columns a bad value of each factor is given in, the others good, so only the bad value is wrong
_WITH = {"body": ("body", "back_angle"), "sex": ("sex", "stature", "mass"), "stature": ("stature", "mass"),
         "mass": ("stature", "mass"), "bmi": ("stature", "bmi"), "back_angle": ("back_angle",),
         "lean": ("back_angle", "lean"), "lean_side": ("lean_side",), "head_angle": ("head_angle",)}


@given(bad=_BAD, row=st.integers(0, 1))
def test_a_bad_occupant_value_in_a_case_table_is_one_line_and_exit_2_before_any_work(tmp_path_factory, bad, row):
    name, text = bad
    d = tmp_path_factory.mktemp("bad")
    cases = _cases(d / "cases")
    columns = _WITH[name]
    lines = ["case_id," + ",".join(columns)]
    for i, case in enumerate(("brake", "lane")):
        lines.append(",".join([case, *(text if (c == name and i == row) else _GOOD[c] for c in columns)]))
    (d / "t.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    code, err = run_cli(["sweep", "--cases", str(cases), "--case-table", str(d / "t.csv"), "--output", str(d / "o")])
    out = err.strip().splitlines()
    assert code == 2 and len(out) == 1 and out[0].startswith("occupant sweep: error:"), err
    assert "t.csv" in out[0] and not (d / "o").exists()


@pytest.mark.parametrize("columns, values, said", [
    (("body", "stature"), ("AF05", "1.6"), "body sets stature and mass"),
    (("body", "sex"), ("AF05", "male"), "a body preset has its own sex"),
    (("mass", "bmi", "stature"), ("70", "24", "1.7"), "mass and bmi both set the body mass"),
    (("bmi",), ("24",), "bmi needs a stature"),
    (("sex",), ("female",), "sex alone changes nothing"),
    (("stature", "mass"), ("1.4", "150"), "body mass index of 76.5"),
])
def test_occupant_columns_follow_the_design_factors_rules(tmp_path, columns, values, said) -> None:
    cases = _cases(tmp_path / "cases")
    (tmp_path / "t.csv").write_text(f"case_id,{','.join(columns)}\nbrake,{','.join(values)}\n", encoding="utf-8")
    code, err = run_cli(["sweep", "--cases", str(cases), "--case-table", str(tmp_path / "t.csv"),
                         "--output", str(tmp_path / "o")])
    assert code == 2 and len(err.strip().splitlines()) == 1 and said in err, err


def test_a_key_the_table_sets_may_not_be_set_on_the_command_line_too(tmp_path: Path) -> None:
    cases = _cases(tmp_path / "cases")
    (tmp_path / "t.csv").write_text("case_id,back_angle\nbrake,110\n", encoding="utf-8")
    code, err = run_cli(["sweep", "--cases", str(cases), "--case-table", str(tmp_path / "t.csv"),
                         "--set", "seat.back_angle=105", "--output", str(tmp_path / "o")])
    assert code == 2 and "seat.back_angle" in err and "drop one" in err, err


def test_the_occupant_columns_are_the_design_factors() -> None:
    assert set(BODY_FACTORS) == set(_WITH) == set(_GOOD)


@pytest.mark.slow
def test_a_case_table_with_occupants_gives_the_same_results_on_workers(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    import io

    from test_sweep import same_bits

    from occupant_ros.cli._csvio import read_samples
    from occupant_ros.sweep import Plan, Progress, execute, make_settings, open_cases

    cases = _cases(tmp_path / "cases")
    (tmp_path / "t.csv").write_text("case_id,stature,mass,back_angle\nbrake,1.6,55,112\nlane,1.9,95,104\n",
                                    encoding="utf-8")
    settings = make_settings("double", None, False, ["passenger", "driver"], ["standard"], ["lhd"], {})
    tables = []
    for name, how in (("embedded", {}), ("workers", {"workers": 2})):
        source = open_cases(cases, read_samples, tmp_path / "t.csv")
        execute(Plan(source, settings, 1), tmp_path / name, progress=Progress(2, io.StringIO()), **how)
        tables.append(pq.read_table(tmp_path / name / "results.parquet"))
    same_bits(*tables)
    assert sorted(set(tables[0].column("stature").to_pylist())) == [1.6, 1.9]
