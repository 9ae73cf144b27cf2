"""config/calibration_targets.yaml: the shipped file loads, and bad input is one line naming the key, exit 2."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml
from helpers import REPO
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.cli import main
from occupant_ros.paths import config_dir
from occupant_ros.tuning.targets import TargetsError, load_targets, parse_targets

SHIPPED = yaml.safe_load((config_dir() / "calibration_targets.yaml").read_text())
FIGURES = sorted(SHIPPED["figures"])
MANOEUVRES = sorted(SHIPPED["manoeuvres"])


def _parse(tree: object) -> None:
    parse_targets(tree, REPO)


def test_shipped_targets_cover_the_published_figures() -> None:
    t = load_targets()
    assert set(t.studies) == {"safer_longitudinal", "safer_lateral", "graz", "m11"}
    values = {(f.quantity, f.point, f.value) for f in t.figures.values()}
    assert ("peak_x", "head", 0.195) in values and ("peak_x", "chest", 0.1096) in values
    assert ("peak_x", "head", 0.111) in values and ("peak_x", "chest", 0.071) in values
    assert {0.066, 0.051, 0.081} <= {f.value for f in t.figures.values() if f.quantity == "reduction"}
    assert {0.09, 0.15, 0.44, 0.46} <= {f.value for f in t.figures.values() if f.unit == "1"}
    assert all(tr.file.is_file() for tr in t.traces.values())
    assert sorted(p.name for p in (REPO / "bags").glob("*.mcap")) == sorted(tr.file.name for tr in t.traces.values())


def test_the_study_manoeuvres_carry_their_seat_back_and_body() -> None:
    m = load_targets().manoeuvres
    # SAFER Longitudinal's passenger seat (thesis §3.3.1); the female figures on the female body
    assert m["braking_1g1"].occupant_overrides() == {"seat.back_angle": 112.0, "posture.theta1": 112.0}
    assert m["braking_1g1_err_female"].body == m["braking_1g1_female"].body == "AF50"
    assert m["braking_1g1_driver"].occupant_overrides() == {}  # the driver's seat back is not published


def test_leaving_a_study_out_keeps_the_others() -> None:
    t = load_targets()
    rest = t.without_study("safer_longitudinal")
    assert rest.figures and all(f.study != "safer_longitudinal" for f in rest.figures.values())
    assert all(tr.study != "safer_longitudinal" for tr in rest.traces.values())
    assert set(rest.traces) | set(t.only_study("safer_longitudinal").traces) == set(t.traces)


# one mutation per case: (path to a mapping, key, new value or DELETE) -> the key the message must name
DELETE = object()
CASES = [
    (("figures", "passenger_head_peak"), "source", DELETE, "figures.passenger_head_peak.source"),
    (("figures", "passenger_head_peak"), "source", "  ", "figures.passenger_head_peak.source"),
    (("figures", "passenger_head_peak"), "unit", "mm", "figures.passenger_head_peak.unit"),
    (("figures", "passenger_driver_head_ratio"), "unit", "m", "figures.passenger_driver_head_ratio.unit"),
    (("figures", "passenger_head_peak"), "weight", 0.0, "figures.passenger_head_peak.weight"),
    (("figures", "passenger_head_peak"), "weight", -1.0, "figures.passenger_head_peak.weight"),
    (("figures", "passenger_head_peak"), "colour", "red", "figures.passenger_head_peak.colour"),
    (("figures", "passenger_head_peak"), "manoeuvre", "nope", "figures.passenger_head_peak.manoeuvre"),
    (("figures", "passenger_driver_head_ratio"), "numerator", "nope", "figures.passenger_driver_head_ratio.numerator"),
    (("manoeuvres", "braking_1g1", "severity"), "unit", "m/s^2", "manoeuvres.braking_1g1.severity.unit"),
    (("manoeuvres", "braking_1g1", "severity"), "source", DELETE, "manoeuvres.braking_1g1.severity.source"),
    (("manoeuvres", "braking_1g1_err", "err", "force"), "value", -170, "manoeuvres.braking_1g1_err.err.force.value"),
    (("manoeuvres", "braking_1g1"), "speed", 3, "manoeuvres.braking_1g1.speed"),
    (("manoeuvres", "braking_1g1", "back_angle"), "unit", "rad", "manoeuvres.braking_1g1.back_angle.unit"),
    (("manoeuvres", "braking_1g1", "back_angle"), "source", DELETE, "manoeuvres.braking_1g1.back_angle.source"),
    (("manoeuvres", "braking_1g1", "back_angle"), "value", 30.0, "seat.back_angle"),  # beyond the seat's range
    (("manoeuvres", "braking_1g1", "back_angle"), "value", 155.0, "seat.back_angle"),
    (("manoeuvres", "braking_1g1_female", "body"), "value", "XL", "manoeuvres.braking_1g1_female.body"),
    (("manoeuvres", "braking_1g1_female", "body"), "value", ["AF50"], "manoeuvres.braking_1g1_female.body: ['AF50']"),
    (("manoeuvres", "braking_1g1_female", "body"), "unit", "kg", "manoeuvres.braking_1g1_female.body.unit"),
    (("manoeuvres", "braking_1g1_female", "body"), "source", "", "manoeuvres.braking_1g1_female.body.source"),
    (("traces", "graz_combined_standard"), "weight", 0, "traces.graz_combined_standard.weight"),
    (("traces", "graz_combined_standard"), "file", "/abs/x.mcap", "traces.graz_combined_standard.file"),
    ((), "extra", 1, "calibration targets.extra"),
    ((), "version", 2, "version"),
]


@pytest.mark.parametrize("path, key, value, named", CASES)
def test_each_bad_value_is_refused_naming_its_key(path: tuple, key: str, value: object, named: str) -> None:
    tree = copy.deepcopy(SHIPPED)
    node = tree
    for p in path:
        node = node[p]
    if value is DELETE:
        del node[key]
    else:
        node[key] = value
    with pytest.raises(TargetsError) as exc:
        _parse(tree)
    msg = str(exc.value)
    assert named in msg and "\n" not in msg, msg


scalars = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=5), st.lists(st.integers(), max_size=2))


@given(where=st.sampled_from(["figure", "manoeuvre", "top"]), name_index=st.integers(0, 100),
       key=st.sampled_from(["quantity", "value", "unit", "source", "study", "weight", "fit", "point", "generator",
                            "occupant", "severity", "hold", "version", "steady_window", "traces", "junk",
                            "back_angle", "body"]),
       value=scalars)
def test_generated_bad_values_give_a_one_line_targets_error_or_load(where: str, name_index: int, key: str,
                                                                    value: object) -> None:
    tree = copy.deepcopy(SHIPPED)
    if where == "figure":
        node = tree["figures"][FIGURES[name_index % len(FIGURES)]]
    elif where == "manoeuvre":
        node = tree["manoeuvres"][MANOEUVRES[name_index % len(MANOEUVRES)]]
    else:
        node = tree
    node[key] = value
    try:
        _parse(tree)
    except TargetsError as exc:
        assert str(exc) and "\n" not in str(exc)


@given(st.one_of(scalars, st.dictionaries(st.text(max_size=4), scalars, max_size=3)))
def test_generated_garbage_trees_are_refused_in_one_line(tree: object) -> None:
    with pytest.raises(TargetsError) as exc:
        _parse(tree)
    assert "\n" not in str(exc.value)


def test_cli_refuses_a_bad_targets_file_with_exit_2_and_leaves_the_output_alone(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = copy.deepcopy(SHIPPED)
    tree["figures"]["driver_head_peak"]["weight"] = 0
    bad = tmp_path / "targets.yaml"
    bad.write_text(yaml.safe_dump(tree))
    out = tmp_path / "out"
    out.mkdir()
    (out / "model.yaml").write_text("keep me\n")
    rc = main(["calibrate", "--targets", str(bad), "--output-dir", str(out), "--particles", "2", "--iterations", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("occupant calibrate: error: ") and "driver_head_peak.weight" in err[0]
    assert (out / "model.yaml").read_text() == "keep me\n"
    assert not (out / "parameter_sets.yaml").exists()
    (tmp_path / "broken.yaml").write_text("figures: [\n")
    rc = main(["calibrate", "--targets", str(tmp_path / "broken.yaml"), "--output-dir", str(out)])
    assert rc == 2 and "not valid YAML" in capsys.readouterr().err
    rc = main(["calibrate", "--output-dir", str(tmp_path / "missing")])
    assert rc == 2 and "not a directory" in capsys.readouterr().err


@given(option=st.sampled_from(["--particles", "--iterations", "--seed", "--exclude-study", "--neck-reference",
                               "--lock-sensing"]),
       number=st.integers(-3, 1), text=st.text(alphabet="abz-_.", min_size=1, max_size=6),
       as_number=st.booleans())
def test_generated_bad_calibrate_options_exit_2_in_one_line(option: str, number: int, text: str,
                                                            as_number: bool) -> None:
    import tempfile

    from helpers import run_cli

    value = str(number) if as_number else text
    if (option == "--seed" and as_number) or (option == "--iterations" and number == 1 and as_number):
        return  # valid values: not this test's business
    with tempfile.TemporaryDirectory() as out:
        code, err = run_cli(["calibrate", "--output-dir", out, option, value])
        assert code == 2, (option, value, err)
        assert err.strip() and len(err.strip().splitlines()) == 1, err
        assert list(Path(out).iterdir()) == []


def _base_copy(tmp: Path) -> Path:
    base = tmp / "base"
    base.mkdir()
    for name in ("model.yaml", "parameter_sets.yaml"):
        (base / name).write_bytes((config_dir() / "thesis_protocol" / name).read_bytes())
    return base


@pytest.mark.parametrize("through_link", [False, True])
def test_an_output_dir_that_is_the_base_dir_is_refused_and_the_base_kept(tmp_path: Path,
                                                                         through_link: bool) -> None:
    from helpers import run_cli

    base = _base_copy(tmp_path)
    before = {p.name: p.read_bytes() for p in base.iterdir()}
    out = base
    if through_link:
        out = tmp_path / "link"
        out.symlink_to(base, target_is_directory=True)
    code, err = run_cli(["calibrate", "--from", str(base), "--output-dir", str(out), "--particles", "2",
                         "--iterations", "1"])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "is also an input" in lines[0], err
    assert {p.name: p.read_bytes() for p in base.iterdir()} == before


def _hostile(kind: str, depth: int, data: bytes) -> bytes:
    if kind == "flow":
        return b"a: " + b"[" * depth + b"]" * depth + b"\n"
    if kind == "block":
        return b"a:\n" + b"- " * depth + b"1\n"
    return data  # any bytes: binary, invalid UTF-8, control characters


@given(which=st.sampled_from(["targets", "model.yaml", "parameter_sets.yaml"]),
       kind=st.sampled_from(["flow", "block", "bytes"]), depth=st.integers(65, 20_000),
       data=st.binary(min_size=1, max_size=200))
def test_deep_or_binary_targets_and_base_files_exit_2_in_one_line(tmp_path_factory: pytest.TempPathFactory,
                                                                  which: str, kind: str, depth: int,
                                                                  data: bytes) -> None:
    from helpers import run_cli

    tmp = tmp_path_factory.mktemp("hostile")
    base = _base_copy(tmp)
    out = tmp / "out"
    out.mkdir()
    hostile = _hostile(kind, depth, data)
    argv = ["calibrate", "--from", str(base), "--output-dir", str(out), "--particles", "2", "--iterations", "1"]
    if which == "targets":
        (tmp / "targets.yaml").write_bytes(hostile)
        argv += ["--targets", str(tmp / "targets.yaml")]
    else:
        (base / which).write_bytes(hostile)
    code, err = run_cli(argv)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant calibrate: error: "), err
    assert list(out.iterdir()) == []
