"""The initial posture, separate from the muscles' rest posture (docs/model.md, "Initial posture")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.config import load_model_config
from occupant_ros.errors import OccupantError
from occupant_ros.model import Stepper, gravity_stiffness

OFF = {"seat.enabled": False, "belt.enabled": False}


@pytest.mark.parametrize("model", ["single", "double"])
def test_a_40_degree_posture_is_held_where_it_was_set(model: str) -> None:
    cfg = load_model_config(model, overrides={**OFF, "posture.theta1": 40.0})
    st_ = Stepper(cfg)
    assert st_.initial_q[0, 0] == pytest.approx(math.radians(40.0), abs=1e-9)
    t = np.arange(0.0, 3.0, 0.001)
    s = np.zeros((t.size, 6))
    s[:, 0] = t
    s[:, 4:] = np.nan
    res = st_.run(s)
    assert np.abs(res.q[0, :, 0] - math.radians(40.0)).max() < 1e-6


def test_a_posture_the_torso_muscles_are_too_weak_for_is_refused_in_one_line(tmp_path: Path) -> None:
    # 45 deg from the longitudinal axis needs m g a cos(45 deg) ~ 128 N*m to hold
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--set", "posture.theta1=45", "--set", "muscles.torso_torque_limit=60"])
    assert code == 2
    assert err.count("\n") == 1 and "torso_torque_limit" in err and "Traceback" not in err
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("value", ["39", "151", "nan", "[1, 2]"])
def test_a_posture_outside_its_range_is_refused_in_one_line(value: str, tmp_path: Path) -> None:
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--set", f"posture.theta1={value}"])
    assert code == 2 and err.count("\n") == 1 and "posture.theta1" in err


@given(theta1=st.floats(40.0, 150.0), phi=st.floats(45.0, 135.0), theta2=st.floats(30.0, 150.0),
       limit=st.floats(1.0, 400.0))
def test_any_posture_in_range_starts_there_or_is_refused_as_unreachable(theta1, phi, theta2, limit) -> None:
    # seat off: its back and side wings would push a posture they overlap (that is the seat's job)
    cfg = load_model_config("double", overrides={**OFF, "posture.theta1": theta1, "posture.phi": phi,
                                                 "posture.theta2": theta2, "muscles.torso_torque_limit": limit})
    try:
        st_ = Stepper(cfg)
    except OccupantError as exc:
        assert "\n" not in str(exc)
        return
    q0 = st_.initial_q[0]
    assert np.all(np.isfinite(q0))
    assert q0 == pytest.approx([math.radians(theta1), math.radians(phi), math.radians(theta2)], abs=1e-6)


def test_gravity_stiffness_at_a_forward_posture_is_taken_there() -> None:
    upright = gravity_stiffness(load_model_config("single"))[0]
    forward = gravity_stiffness(load_model_config("single", overrides={"posture.theta1": 60.0}))[0]
    assert forward == pytest.approx(upright * math.sin(math.radians(60.0)) / math.sin(math.radians(104.0)), rel=1e-9)


# -- the node's posture parameters: the same keys, units and ranges as `--set` ---------------------

def test_the_node_posture_parameters_set_the_model_yaml_posture() -> None:
    from occupant_ros.node import _parameters as P
    s = P.settings_from_values({"posture_theta1": 60, "posture_phi": 95.0, "posture_theta2": 70.0})
    (cfg,) = P.build_configs(s)
    ref = load_model_config("double", parameter_set="DD", overrides={
        "posture.theta1": 60.0, "posture.phi": 95.0, "posture.theta2": 70.0})
    assert cfg.posture == ref.posture
    assert P.structural_change(P.default_settings(), s) == ["posture_phi", "posture_theta1", "posture_theta2"]
    # the defaults are model.yaml's: the default node builds the default occupant exactly
    (default,) = P.build_configs(P.default_settings())
    assert default.posture == load_model_config("double").posture


@given(name=st.sampled_from(["posture_theta1", "posture_phi", "posture_theta2"]),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                       st.text(max_size=5), st.booleans(), st.none()))
def test_any_node_posture_value_is_taken_or_refused_in_one_line(name: str, value: object) -> None:
    from occupant_ros.errors import ConfigError
    from occupant_ros.node import _parameters as P
    try:
        s = P.settings_from_values({name: value})
    except ConfigError as exc:
        assert "\n" not in str(exc) and name in str(exc)
        return
    spec = P.SPEC_BY_NAME[name]
    assert spec.lo is not None and spec.hi is not None and spec.lo <= getattr(s, name) <= spec.hi
    try:
        P.build_stepper(s)
    except OccupantError as exc:  # a posture the muscles cannot hold
        assert "\n" not in str(exc)
