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

import numpy as np
import pytest
from helpers import SLOW_TO_RETURN

from occupant_ros.config import load_model_config, load_parameter_sets
from occupant_ros.model import N_SAMPLE, Sample, Stepper, posture_stiffness, returns_to_posture
from occupant_ros.paths import config_dir
from occupant_ros.tuning._figures import family_figures, lateral_iso, requirements
from occupant_ros.tuning.calibration import manoeuvre_end, manoeuvre_samples
from occupant_ros.tuning.targets import load_targets

# (model, requirement text) -> why it is not met (docs/validation/calibration.md)
_CHEST = ("the double pendulum's chest rides on the lower rod below the belt's shoulder point: with the head "
          "figure met its chest stays about 35 % short (head / chest 2.3 against the published 1.78)")
KNOWN_UNMET: dict[tuple[str, str], str] = {
    ("single", "No. 5 head_y ISO/TS 18571, family median"): (
        "0.81 against 0.82, 0.01 short: the objective fits the corridors with the thesis's objective, not the "
        "ISO rating"),
    ("double", "passenger peak chest, median"): _CHEST,
    ("double", "passenger peak head, the 7 sets bracket 195 mm"): (
        "the family's softest set reaches 189 mm: the family spans 134-189 mm around its 169 mm median"),
}


@pytest.fixture(scope="module")
def targets():
    return load_targets()


@pytest.mark.slow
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
        cfg = load_model_config(model, name)
        ps = posture_stiffness(cfg)
        assert ps.holds, f"{name}: stiffness margin {ps.margin:.1f} N m/rad"
        # the floor of the calibration: at least 2.5 x gravity's forward stiffness
        assert cfg.parameters.stiffness[0] >= 2.5 * ps.gravity[0, 0] * (1 - 1e-6), name


@pytest.mark.parametrize("model", ["single", "double"])
def test_every_shipped_set_holds_its_posture_with_seat_and_belt_off(model: str) -> None:
    # a global check, not the local stiffness: 5 s standing, then a 0.3 g push for 0.3 s and 5 s to recover
    t = np.arange(0.0, 10.0, 0.001)
    s = np.zeros((t.size, N_SAMPLE))
    s[:, Sample.T] = t
    s[:, [Sample.YAW_ACC, Sample.ERR]] = np.nan
    s[(t >= 5.0) & (t < 5.3), Sample.AX] = -0.3 * 9.81
    for name in load_parameter_sets()[model]:
        cfg = load_model_config(model, name, overrides={"seat.enabled": False, "belt.enabled": False})
        st = Stepper(cfg)
        res = st.run(s)
        q0 = st.initial_q[0]
        assert abs(q0[0] - cfg.posture.theta1) < np.radians(1.0), f"{name}: starts away from its posture"
        standing = np.abs(res.q[0, t < 5.0] - q0).max()
        recovered = np.abs(res.q[0, -1] - q0).max()
        assert standing < np.radians(1.0), f"{name}: drifts {np.degrees(standing):.1f} deg standing"
        assert recovered < np.radians(1.0), f"{name}: {np.degrees(recovered):.1f} deg off 4.7 s after a push"


@pytest.mark.parametrize("model", ["single", "double"])
def test_every_shipped_set_returns_to_its_posture_within_2_s_of_each_manoeuvre(model: str, targets) -> None:
    names = list(load_parameter_sets()[model])
    slow = {n for n in names if (model, n) in SLOW_TO_RETURN}
    for m in targets.manoeuvres.values():
        s, t_err, _ = manoeuvre_samples(m, after_end=2.5)
        ov = {"err.activation_time": t_err, "err.peak_force": m.err_force} if m.err_force else {}
        ov = {**m.occupant_overrides(), **ov}  # as the calibration runs it
        configs = [load_model_config(model, n, occupant=m.occupant, belt=m.belt, overrides=ov) for n in names]
        res = Stepper(configs).run(s)
        ok = returns_to_posture(res, manoeuvre_end(m), within=2.0, tolerance=0.015)
        late = {n for n, k in zip(names, ok) if not k}
        assert late <= slow, f"{m.name}: {sorted(late - slow)} not back within 15 mm in 2 s"
        if m.generator == "braking" and m.occupant == "passenger":
            assert late == slow, f"{m.name}: {sorted(slow - late)} return in time now: drop them from SLOW_TO_RETURN"
