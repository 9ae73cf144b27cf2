"""Bad input at the core's entry points: refused cleanly, nothing lost."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from occupant_ros.cli import main
from occupant_ros.cli._csvio import read_samples
from occupant_ros.config import (
    SCHEMA,
    _read_yaml,
    load_model_config,
    parse_model_yaml,
    parse_parameter_sets,
)
from occupant_ros.errors import ConfigError, InputError
from occupant_ros.model import SampleError, Stepper
from occupant_ros.model.manoeuvres import braking
from occupant_ros.paths import config_dir

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@pytest.fixture(scope="module")
def stepper() -> Stepper:
    return Stepper(load_model_config())  # compiled on first use, not at collection


@settings(max_examples=200, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(floats, min_size=6, max_size=6), st.booleans())
def test_stepper_refuses_bad_samples_without_changing_state(stepper: Stepper, row: list[float], started: bool) -> None:
    stepper.reset()
    if started:
        stepper.step([0.0, 0.0, 0.0, 0.0, math.nan, math.nan])
    before_x, before_t = stepper.state, stepper.time
    bad = (not all(math.isfinite(v) for v in row[:4])) or any(math.isinf(v) for v in row[4:]) \
        or not (math.isnan(row[5]) or row[5] in (0.0, 1.0)) \
        or (started and not 0.0 < row[0] <= stepper.max_sample_gap)
    try:
        out = stepper.step(row)
    except SampleError as exc:
        assert bad, exc
        assert "\n" not in str(exc)
        np.testing.assert_array_equal(stepper.state, before_x)
        assert stepper.time == before_t
        return
    assert not bad
    # accepted: outputs finite or flagged diverged (huge but finite inputs)
    assert out.diverged[0] or np.all(np.isfinite(out.head))


def test_stepper_refuses_a_gap_longer_than_the_limit() -> None:
    st_ = Stepper(load_model_config(overrides={"numerics.max_sample_gap": 0.5}))
    st_.step([0.0, 0.0, 0.0, 0.0, math.nan, math.nan])
    with pytest.raises(SampleError, match="gap of 0.6 s .* exceeds numerics.max_sample_gap"):
        st_.step([0.6, 0.0, 0.0, 0.0, math.nan, math.nan])
    assert st_.time == 0.0
    st_.step([0.4, 0.0, 0.0, 0.0, math.nan, math.nan])
    assert st_.time == 0.4


def test_stepper_refuses_time_going_backwards_within_a_block() -> None:
    st_ = Stepper(load_model_config())
    s = braking(length=1.0)
    s[500, 0] = s[499, 0]
    with pytest.raises(SampleError, match="sample 500: time does not increase"):
        st_.run(s)
    assert st_.time is None  # nothing was integrated


cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet="0123456789.-eE+naif, \"x", max_size=8),
)


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(
    header=st.lists(st.sampled_from(["t", "ax", "ay", "yaw_rate", "yaw_acc", "err", "junk", "t"]),
                    min_size=0, max_size=7),
    rows=st.lists(st.lists(cell, min_size=0, max_size=8), max_size=6),
)
def test_csv_reader_only_raises_input_error(tmp_path: Path, header: list[str], rows: list[list[str]]) -> None:
    path = tmp_path / "in.csv"
    path.write_text("\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n", encoding="utf-8")
    try:
        for block in read_samples(path):
            assert np.all(np.isfinite(block[:, :4]))
            assert np.all(np.diff(block[:, 0]) > 0)
    except InputError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)


def test_csv_errors_name_line_and_column(tmp_path: Path) -> None:
    p = tmp_path / "in.csv"
    p.write_text("t,ax,ay,yaw_rate\n0,0,0,0\n0.1,abc,0,0\n")
    with pytest.raises(InputError, match=r"line 3, column 'ax': 'abc' is not a number"):
        list(read_samples(p))
    p.write_text("t,ax,ay,yaw_rate\n0,0,0,0\n0,0,0,0\n")
    with pytest.raises(InputError, match=r"line 3, column 't': time 0.0 does not increase"):
        list(read_samples(p))


@pytest.mark.slow
@settings(max_examples=150)
@given(key=st.sampled_from(sorted(SCHEMA)), value=st.one_of(
    floats, st.booleans(), st.none(), st.text(max_size=5), st.lists(floats, max_size=4)))
def test_overrides_are_validated_or_refused_with_the_key_named(key: str, value: object) -> None:
    try:
        load_model_config(overrides={key: value})
    except ConfigError as exc:
        assert key.split(".")[0] in str(exc) or "belt.force_elongation" in str(exc)
    except Exception as exc:  # an EquilibriumError for absurd but in-range values is fine
        from occupant_ros.model import EquilibriumError

        assert isinstance(exc, EquilibriumError), exc


def _set(path: tuple, value: object):
    def mutate(tree: dict) -> None:
        node = tree
        for key in path[:-1]:
            node = node[key]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return mutate


_DELETE = object()


@pytest.mark.parametrize("mutate, message", [
    (_set(("seat", "colour"), {"value": 1, "unit": "-", "source": "x"}), "seat.colour: unknown key"),
    (_set(("seat", "stiffness", "unit"), "kN/m"), "seat.stiffness: unit must be 'N/m'"),
    (_set(("body", "t1_distance", "value"), 7.0), "body.t1_distance: 7.0 m is outside"),
    (_set(("belt", "unlock_hold"), _DELETE), "belt.unlock_hold: missing"),
    (_set(("gravity", "source"), ""), "gravity: a source is required"),
])
def test_model_yaml_refuses_unknown_keys_wrong_units_and_range(mutate, message: str) -> None:
    tree = _read_yaml(config_dir() / "model.yaml")
    parse_model_yaml(tree)  # the shipped file is valid
    mutate(tree)
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_model_yaml(tree)


@pytest.mark.parametrize("mutate, message", [
    (_set(("units", "k_phi"), "N*m/deg"), "units.k_phi: must be 'N*m/rad'"),
    (_set(("bounds", "double", "c_phi"), _DELETE), "bounds.double.c_phi: missing"),
    (_set(("double", "DD", "k_theta2"), 5000), "double.DD.k_theta2: 5000 is outside the search bounds"),
    (_set(("single", "SA", "k_neck"), 1), "single.SA.k_neck: unknown key"),
])
def test_parameter_sets_refuse_wrong_units_missing_bounds_and_out_of_range(mutate, message: str) -> None:
    tree = _read_yaml(config_dir() / "parameter_sets.yaml")
    parse_parameter_sets(tree)  # the shipped file is valid
    mutate(tree)
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_parameter_sets(tree)


def test_every_shipped_constant_has_unit_and_source() -> None:
    tree = _read_yaml(config_dir() / "model.yaml")

    def leaves(node):
        if "value" in node:
            yield node
        else:
            for v in node.values():
                yield from leaves(v)

    for leaf in leaves(tree):
        assert leaf["unit"] and leaf["source"].strip()
        src = leaf["source"]
        assert src.startswith(("thesis ", "assumed", "ref", "calibrated: ")), src
        if src.startswith("calibrated: "):  # a calibrated value says where its evidence is
            assert "docs/validation/" in src, src


def test_simulate_cli_refuses_bad_input_with_one_line_and_keeps_the_old_output(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out.csv"
    out.write_text("previous result\n")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,ax,ay,yaw_rate\n0,0,0,0\n0.001,1,2\n")
    rc = main(["simulate", "--input", str(bad), "--output", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "line 3: 3 fields" in err
    assert out.read_text() == "previous result\n"
    assert list(tmp_path.iterdir()) == sorted([out, bad]) or set(tmp_path.iterdir()) == {out, bad}


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(args=st.lists(st.sampled_from([
    "--model", "single", "double", "quad", "--belt", "err", "--parameter-set", "DX", "SA", "--set",
    "seat.stiffness=1e9", "nonsense=1", "numerics.dt=0", "--occupant", "driver", "--print-config", "--severity",
    "-1", "nan", "--manoeuvre", "braking", "--rate", "0",
]), max_size=8))
def test_simulate_cli_never_shows_a_traceback(tmp_path: Path, capsys, args: list[str]) -> None:
    out = tmp_path / "o.csv"
    try:
        rc = main(["simulate", *args, "--output", str(out)])
    except SystemExit as exc:  # argparse usage errors
        rc = exc.code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert rc in (0, 2), (rc, err)
    if rc == 2:
        assert len(err.strip().splitlines()) == 1, err


def test_simulate_cli_writes_the_chest_columns(tmp_path: Path) -> None:
    out = tmp_path / "out.csv"
    assert main(["simulate", "--manoeuvre", "braking", "--output", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    expected = Stepper(load_model_config()).run(braking(length=4.0))
    chest = table[:, [header.index(c) for c in ("chest_x", "chest_y", "chest_z")]]
    np.testing.assert_allclose(chest, expected.chest[0], atol=2e-9)
    assert np.max(chest[:, 0]) > 0.02


@pytest.mark.parametrize("key, word", [("neck.reference", "head"), ("belt.lock_sensing", "ball")])
def test_simulate_cli_refuses_an_unknown_model_option_in_one_line(tmp_path: Path, capsys, key: str, word: str) -> None:
    out = tmp_path / "out.csv"
    rc = main(["simulate", "--manoeuvre", "braking", "--set", f"{key}={word}", "--output", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert f"{key}: '{word}' is not one of" in err
    assert not out.exists()
