"""The shipped families against the published figures, computed by the model now.

Requirements (docs/validation/calibration.md): 1.1 g braking head, chest and
driver figures, the passenger/driver ratio, the ERR reductions, the lateral
ISO ratings; and every set sits up by its muscles and returns to its posture.
Expected values are the published figures of config/calibration_targets.yaml
with the stated tolerances, never model outputs. Requirements the calibrated
families cannot meet are listed in KNOWN_UNMET with the reason, and checked to
be still unmet (so the list cannot go stale).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from occupant_ros.config import load_model_config, load_parameter_sets
from occupant_ros.model import Stepper, posture_stiffness, returns_to_posture
from occupant_ros.paths import config_dir
from occupant_ros.tuning.calibration import manoeuvre_end, manoeuvre_samples
from occupant_ros.tuning.figures import family_figures, lateral_iso, requirements
from occupant_ros.tuning.targets import load_targets

REPO = Path(__file__).resolve().parents[1]
# (model, requirement text) -> why it is not met (docs/validation/calibration.md)
KNOWN_UNMET: dict[tuple[str, str], str] = {}


@pytest.fixture(scope="module")
def targets():
    return load_targets()


@pytest.mark.parametrize("model", ["single", "double"])
def test_shipped_family_meets_the_published_figures(model: str, targets) -> None:
    figs = family_figures(targets, model)
    thesis = lateral_iso(model, targets, config_dir() / "thesis_protocol")
    reqs = requirements(figs, lateral_iso(model, targets), thesis)
    assert len(reqs) >= 8
    for r in reqs:
        known = KNOWN_UNMET.get((model, r.what))
        if known:
            assert not r.met, f"{model}: {r.what} is met now ({r.value}): drop it from KNOWN_UNMET"
        else:
            assert r.met, f"{model}: {r.what}: model {r.value}, required {r.required}"


@pytest.mark.parametrize("model", ["single", "double"])
def test_every_shipped_set_sits_up_by_its_muscles(model: str) -> None:
    for name in load_parameter_sets()[model]:
        ps = posture_stiffness(load_model_config(model, name))
        assert ps.holds, f"{name}: stiffness margin {ps.margin:.1f} N m/rad"


@pytest.mark.parametrize("model", ["single", "double"])
def test_every_shipped_set_returns_to_its_posture_within_2_s_of_each_manoeuvre(model: str, targets) -> None:
    names = list(load_parameter_sets()[model])
    for m in targets.manoeuvres.values():
        s, t_err, _ = manoeuvre_samples(m, after_end=2.5)
        ov = {"err.activation_time": t_err, "err.peak_force": m.err_force} if m.err_force else {}
        configs = [load_model_config(model, n, occupant=m.occupant, belt=m.belt, overrides=ov) for n in names]
        res = Stepper(configs).run(s)
        ok = returns_to_posture(res, manoeuvre_end(m), within=2.0, tolerance=0.015)
        assert ok.all(), f"{m.name}: {[n for n, k in zip(names, ok) if not k]} not back within 15 mm in 2 s"
