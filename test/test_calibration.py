"""`occupant calibrate`: the family parametrisation, the search step, the files it writes, Ctrl-C."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from occupant_ros.cli import main
from occupant_ros.config import PARAMETER_KEYS, parse_model_yaml, parse_parameter_sets
from occupant_ros.paths import config_dir
from occupant_ros.tuning import calibration
from occupant_ros.tuning._figures import configured_family
from occupant_ros.tuning.calibrated_files import CalibratedFilesError, edit_model_yaml
from occupant_ros.tuning.calibration import SEARCH_DT, Problem, family_values, make_layout
from occupant_ros.tuning.targets import load_targets

THESIS = config_dir() / "thesis_protocol"


def test_family_sets_lie_geometrically_between_the_ends() -> None:
    bounds = {k: (1.0, 1000.0) for k in PARAMETER_KEYS["double"]}
    from occupant_ros.config import load_model_config
    layout = make_layout("double", bounds, load_model_config("double"))
    n = len(layout.muscle_keys)
    nr = len(calibration.RESTRAINT_KEYS)
    x = np.concatenate([[0.03, 15000.0, 2000.0, 100.0, 300.0, 150.0], np.full(n, 800.0), np.full(n, 200.0)])
    restraint, sets = family_values(layout, x)
    assert restraint["film_spool_slack"] == 0.03 and restraint["torso_torque_limit"] == 150.0 and len(sets) == 7
    k = [s["k_theta1"] for s in sets]
    assert k[0] == pytest.approx(800.0) and k[-1] == pytest.approx(200.0) and k[3] == pytest.approx(400.0)
    assert np.all(np.diff(k) < 0)
    # k_theta1 may not go below 2.5 x gravity's destabilising stiffness: the torso holds itself
    assert layout.lower[nr + layout.muscle_keys.index("k_theta1")] > 2.5 * 180.0


@pytest.mark.slow
def test_search_step_changes_the_figures_by_less_than_a_tenth_of_a_millimetre() -> None:
    targets = load_targets()
    restraint, _, values = configured_family("double")
    fine = Problem(targets, "double").score([(restraint, values)])
    coarse = Problem(targets, "double", dt=SEARCH_DT).score([(restraint, values)])
    for name, f in targets.figures.items():
        if name in fine.per_set:
            tol = 1e-4 if f.unit == "m" else 2e-3
            np.testing.assert_allclose(coarse.per_set[name], fine.per_set[name], atol=tol, err_msg=name)


def test_edit_model_yaml_changes_only_the_named_leaves() -> None:
    text = (THESIS / "model.yaml").read_text()
    out = edit_model_yaml(text, {"belt.film_spool_slack": (0.042, "calibrated: test"),
                                 "arms.stiffness": (5000.0, "calibrated: test"),
                                 "neck.reference": ("torso", "chosen: test")})
    changed = [(a, b) for a, b in zip(text.splitlines(), out.splitlines()) if a != b]
    assert len(changed) == 3 and len(text.splitlines()) == len(out.splitlines())
    v = parse_model_yaml(yaml.safe_load(out))
    assert v["belt.film_spool_slack"] == 0.042 and v["arms.stiffness"] == 5000.0 and v["neck.reference"] == "torso"
    assert v["seat.stiffness"] == parse_model_yaml(yaml.safe_load(text))["seat.stiffness"]
    with pytest.raises(CalibratedFilesError, match="belt.nope"):
        edit_model_yaml(text, {"belt.nope": (1.0, "x")})


def _small(out: Path, *extra: str) -> int:
    return main(["calibrate", "--output-dir", str(out), "--particles", "3", "--iterations", "2", "--seed", "4",
                 *extra])


@pytest.mark.slow
def test_small_calibration_writes_loadable_files_with_provenance_and_is_deterministic(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    assert _small(a, "--neck-reference", "torso") == 0
    err = capsys.readouterr().err
    assert "double: iteration 1/2" in err and "single: iteration 2/2" in err and "wrote" in err
    tree = yaml.safe_load((a / "parameter_sets.yaml").read_text())
    sets = parse_parameter_sets(tree)
    assert list(sets["double"]) == [f"D{c}" for c in "ABCDEFG"] and list(sets["single"]) == [f"S{c}" for c in "ABCDEFG"]
    prov = tree["provenance"]["double"]
    assert prov["targets"]["file"] == "calibration_targets.yaml" and prov["model_options"] == {"neck.reference": "torso"}
    assert set(prov["restraint"]) == set(calibration.RESTRAINT_KEYS)
    values = parse_model_yaml(yaml.safe_load((a / "model.yaml").read_text()))
    assert values["neck.reference"] == "torso"
    # model.yaml keeps 6 significant digits, the provenance 6 decimals (abs 5e-7 for a slack of ~0.03 m)
    assert values["belt.film_spool_slack"] == pytest.approx(prov["restraint"]["film_spool_slack"], rel=1e-5, abs=1e-6)
    assert values["arms.stiffness"] == pytest.approx(prov["restraint"]["arms_stiffness"], rel=1e-5)
    assert _small(b, "--neck-reference", "torso") == 0
    strip = lambda t: [ln for ln in t.splitlines() if "date_utc" not in ln and "wall_time_s" not in ln]
    assert strip((a / "parameter_sets.yaml").read_text()) == strip((b / "parameter_sets.yaml").read_text())
    assert (a / "model.yaml").read_text() == (b / "model.yaml").read_text()


@pytest.mark.slow
def test_ctrl_c_leaves_the_output_untouched(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "model.yaml").write_text("keep model\n")
    (tmp_path / "parameter_sets.yaml").write_text("keep sets\n")
    real = calibration.Problem.score
    calls = {"n": 0}

    def interrupted(self, families, *a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(self, families, *a, **k)

    monkeypatch.setattr(calibration.Problem, "score", interrupted)
    assert _small(tmp_path) == 130
    assert "interrupted" in capsys.readouterr().err
    assert (tmp_path / "model.yaml").read_text() == "keep model\n"
    assert (tmp_path / "parameter_sets.yaml").read_text() == "keep sets\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.yaml", "parameter_sets.yaml"]  # no temporary


def test_a_family_that_cannot_sit_up_scores_infinite() -> None:
    targets = load_targets().only_study("m11")
    restraint, _, values = configured_family("double", THESIS)
    weak = [dict(v, k_theta1=60.0) for v in values]  # below gravity's ~183 N m/rad
    score = Problem(targets, "double", dt=SEARCH_DT).score([(restraint, values), (restraint, weak)])
    assert math.isfinite(score.total[0]) and score.total[1] == math.inf
