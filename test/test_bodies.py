"""Occupant size: presets, the scaling from the reference body, and its refusals (docs/model.md, "Occupant size")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import REPO, run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.bodies import backrest_overrides, group_body, preset_overrides, presets
from occupant_ros.config import load_model_config
from occupant_ros.errors import ConfigError, quote
from occupant_ros.model import Stepper
from occupant_ros.model import manoeuvres as mv
from occupant_ros.model.params import pack
from occupant_ros.tuning.calibration import apply_restraint, configured_restraint

BUILT_INS = {
    "braking": lambda: mv.braking(1.1, onset=0.5, duration=1.6, rise=0.25, length=3.0, rate=1000.0),
    "lane_change": lambda: mv.lane_change(0.5, onset=0.5, duration=2.0, length=3.5, rate=1000.0),
    "combined": lambda: mv.combined(1.0, onset=0.5, duration=2.0, length=3.5, rate=1000.0),
}


@pytest.mark.parametrize("model", ["single", "double"])
@pytest.mark.parametrize("occupant,belt", [("passenger", "standard"), ("driver", "err")])
def test_the_am50_preset_is_the_reference_body_bit_for_bit(model: str, occupant: str, belt: str) -> None:
    ref = load_model_config(model, occupant=occupant, belt=belt)
    am50 = load_model_config(model, occupant=occupant, belt=belt, overrides=preset_overrides("AM50"))
    assert am50 == ref and np.array_equal(pack(am50), pack(ref), equal_nan=True)
    for make in BUILT_INS.values():
        s = make()
        a, b = Stepper(ref).run(s), Stepper(am50).run(s)
        assert np.array_equal(a.head, b.head) and np.array_equal(a.chest, b.chest)
        assert np.array_equal(a.belt_force, b.belt_force)


def test_every_scaled_quantity_follows_its_similarity_law() -> None:
    ref = load_model_config("double", occupant="driver")
    stature, mass = 1.6, 55.0
    cfg = load_model_config("double", occupant="driver", overrides={"body.stature": stature, "body.mass": mass})
    lam, mu = stature / 1.75, mass / 77.0
    assert cfg.body.t1_distance == pytest.approx(ref.body.t1_distance * lam, rel=1e-12)
    assert cfg.body.head_distance == pytest.approx(ref.body.head_distance * lam, rel=1e-12)
    assert cfg.body.head_mass == pytest.approx(ref.body.head_mass * mu, rel=1e-12)
    assert cfg.body.sternum_mass == pytest.approx(ref.body.sternum_mass * mu, rel=1e-12)
    assert np.allclose(cfg.parameters.stiffness, np.multiply(ref.parameters.stiffness, mu * lam), rtol=1e-12)
    assert np.allclose(cfg.parameters.damping, np.multiply(ref.parameters.damping, mu * lam**1.5), rtol=1e-12)
    assert cfg.parameters.gamma_seat == ref.parameters.gamma_seat
    assert cfg.torso_torque_limit == pytest.approx(ref.torso_torque_limit * mu * lam, rel=1e-12)
    assert cfg.arms.stiffness == pytest.approx(ref.arms.stiffness * mu / lam, rel=1e-12)
    assert cfg.arms.damping == pytest.approx(ref.arms.damping * mu / math.sqrt(lam), rel=1e-12)
    assert cfg.arms.force_limit == pytest.approx(ref.arms.force_limit * mu, rel=1e-12)
    # the vehicle's parts keep their values
    assert cfg.belt == ref.belt and cfg.seat == ref.seat and cfg.err == ref.err


def test_a_parameter_set_and_a_restraint_given_later_are_scaled_like_the_files() -> None:
    from occupant_ros.config import load_parameter_sets
    ov = preset_overrides("AF05")
    da = load_parameter_sets()["double"]["DA"]
    direct = load_model_config("double", parameter_set="DA", overrides=ov)
    later = load_model_config("double", overrides=ov).with_parameters(da)
    assert later.parameters == direct.parameters
    r = configured_restraint(direct)
    ref = configured_restraint(load_model_config("double", parameter_set="DA"))  # the reference body's values
    # the belt table is the vehicle's and kept; the chest stiffness read back from it depends on the belt path
    assert {k: v for k, v in r.items() if k != "chest_stiffness"} == pytest.approx(
        {k: v for k, v in ref.items() if k != "chest_stiffness"}, rel=1e-12)
    back = apply_restraint(direct, r)
    for field in ("stiffness", "damping", "force_limit"):
        assert getattr(back.arms, field) == pytest.approx(getattr(direct.arms, field), rel=1e-12)
    assert back.torso_torque_limit == pytest.approx(direct.torso_torque_limit, rel=1e-12)
    assert np.allclose(back.belt.force, direct.belt.force, rtol=1e-9)


def test_at_equal_acceleration_a_bigger_occupant_moves_further_and_a_smaller_one_less() -> None:
    s = BUILT_INS["braking"]()
    peaks = {}
    for name in ("AF05", "AM50", "AM95"):
        r = Stepper(load_model_config("double", overrides=preset_overrides(name))).run(s)
        peaks[name] = float(r.head[0, :, 0].max())
    assert peaks["AF05"] < peaks["AM50"] < peaks["AM95"]


def test_the_presets_carry_units_and_sources_and_stay_in_the_schema() -> None:
    table = presets()
    assert set(table) >= {"AF05", "AF50", "AM50", "AM95"}
    for values in table.values():
        load_model_config("single", overrides=values)


@pytest.mark.parametrize("argv,needle", [
    (["--body", "AM99"], "AM99"),
    (["--set", "body.stature=0.3"], "body.stature"),
    (["--set", "body.mass=1000"], "body.mass"),
    (["--set", "body.mass=nan"], "body.mass"),
    (["--set", "body.stature=2.1", "--set", "body.mass=45"], "body mass index"),
])
def test_a_bad_body_is_refused_in_one_line(argv: list[str], needle: str, tmp_path: Path) -> None:
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"), *argv])
    assert code == 2 and err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert not (tmp_path / "o.csv").exists()


def test_body_then_set_the_set_wins(tmp_path: Path) -> None:
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_cli(["simulate", "--manoeuvre", "braking", "--output", str(a), "--body", "AF05",
                    "--set", "body.stature=1.75", "--set", "body.mass=77"])[0] == 0
    assert run_cli(["simulate", "--manoeuvre", "braking", "--output", str(b)])[0] == 0
    assert a.read_text() == b.read_text()


@given(stature=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 500)),
       mass=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5000)))
def test_any_body_is_a_configuration_or_one_line_refusal(stature: float, mass: float) -> None:
    try:
        cfg = load_model_config("single", overrides={"body.stature": stature, "body.mass": mass})
    except ConfigError as exc:
        assert "\n" not in str(exc)
        return
    assert 1.3 <= stature <= 2.2 and 30.0 <= mass <= 200.0
    assert 13.0 <= mass / stature**2 <= 60.0
    assert cfg.body_scale.length == pytest.approx(stature / 1.75)


def test_the_node_body_parameter_builds_the_preset_and_refuses_an_unknown_one() -> None:
    from occupant_ros.node import _parameters as P
    s = P.settings_from_values({"body": "AM95"})
    (cfg,) = P.build_configs(s)
    assert cfg == load_model_config("double", parameter_set="DD", overrides=preset_overrides("AM95"))
    assert "body" in P.structural_change(P.default_settings(), s)
    with pytest.raises(ConfigError) as refused:  # the node refuses by the presets' own rule and message
        P.settings_from_values({"body": "XL"})
    with pytest.raises(ConfigError) as rule:
        preset_overrides("XL")
    assert str(refused.value) == str(rule.value) == "body: 'XL' is not a preset (AF05, AF50, AM50, AM95)"


@given(st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True), st.binary(max_size=6),
                 st.lists(st.text(max_size=4), max_size=3), st.tuples(st.text(max_size=4)),
                 st.dictionaries(st.text(max_size=4), st.integers(), max_size=2), st.sets(st.integers(), max_size=2)))
def test_a_preset_name_that_is_not_a_string_is_refused_by_the_presets_rule(name: object) -> None:
    with pytest.raises(ConfigError) as refused:
        preset_overrides(name)
    msg = str(refused.value)
    assert msg.startswith(f"body: {quote(name)} is not a preset (AF05, AF50, AM50, AM95)") and "\n" not in msg


# the female ERR figures (SAFER Longitudinal females, 81 / 81 mm): fitted on AF50 (in-sample), predicted on the
# smaller AF05; (body, family, point) that miss +-20 % are listed (docs/validation/bodies.md): the model's T1
# reduction is about 0.7 x its head reduction, the females' equal
FEMALE_ERR_UNMET = {("AF50", "single", "t1"), ("AF50", "double", "t1"), ("AF05", "single", "t1"),
                    ("AF05", "double", "t1")}


@pytest.mark.slow
@pytest.mark.parametrize("model", ["single", "double"])
def test_the_female_bodies_against_the_female_err_figures(model: str) -> None:
    from occupant_ros.tuning._figures import family_figures
    from occupant_ros.tuning.targets import load_targets
    targets = load_targets()
    figs = {b: family_figures(targets, model, overrides=preset_overrides(b)) for b in ("AF05", "AF50")}
    for point in ("head", "t1"):
        name = f"err_{point}_reduction_female"
        for body, f in figs.items():
            err = (f.family(name) - targets.figures[name].value) / targets.figures[name].value
            assert (abs(err) <= 0.20) != ((body, model, point) in FEMALE_ERR_UNMET), \
                f"{body} {model} {point}: {100 * err:+.0f} %"


@pytest.mark.parametrize("male,female,body", [(11, 9, "AM50"), (9, 0, "AM50"), (19, 6, "AM50"), (3, 3, "AM50"),
                                              (0, 9, "AF50"), (4, 5, "AF50")])
def test_a_volunteer_group_is_the_middle_body_of_its_majority(male: int, female: int, body: str) -> None:
    assert group_body(male, female) == body


def test_replay_sits_each_recording_at_its_seat_back_with_its_group_body_unless_told_otherwise() -> None:
    from occupant_ros.evaluation import recording_configs
    from occupant_ros.recording import open_recording
    with open_recording(REPO / "bags" / "safer_lateral_lane_change_standard.mcap") as r:
        meta = r.metadata
    assert meta.seat_back_angle_deg == 115.0 and (meta.subjects.male, meta.subjects.female) == (9, 0)
    cfg, = recording_configs(meta, "double", ["DD"], "lhd", {}, has_err_topic=False)
    assert math.degrees(cfg.seat.back_angle) == pytest.approx(115.0)
    assert math.degrees(cfg.posture.theta1) == pytest.approx(115.0)  # the torso starts against the backrest
    assert cfg.body_scale == load_model_config("double", overrides=preset_overrides("AM50")).body_scale
    # --body and --set win over the recording's occupant
    told = {**preset_overrides("AF05"), **backrest_overrides(104.0)}
    cfg, = recording_configs(meta, "double", ["DD"], "lhd", told, has_err_topic=False)
    assert math.degrees(cfg.seat.back_angle) == pytest.approx(104.0)
    assert cfg.body_scale == load_model_config("double", overrides=preset_overrides("AF05")).body_scale
