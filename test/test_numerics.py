"""Accuracy and stability of the default integration (velocity Verlet, numerics.dt = 1 ms).

The accuracy target: on the built-in manoeuvres (1 kHz and 100 Hz input) and the
bundled recordings (100 Hz), the peaks of head, T1 and chest displacement (x, y and
horizontal resultant) lie within 0.1 mm, and the belt-force peak within 1 N, of the
same model integrated with classical RK4 at 0.25 ms. This is a convergence check
against the same equations at a finer step with a higher-order scheme, not a
comparison with independent data.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import REPO

from occupant_ros.config import load_model_config
from occupant_ros.evaluation._inputs import recording_overrides
from occupant_ros.model import Stepper, _integration, _loop
from occupant_ros.model import layout as L
from occupant_ros.model.manoeuvres import GENERATORS, braking, combined
from occupant_ros.model.params import pack
from occupant_ros.model.stepper import initial_state
from occupant_ros.recording import convention as cv
from occupant_ros.recording import open_recording, read_vehicle_samples

PEAK_TOLERANCE = 1e-4  # [m]
BELT_TOLERANCE = 1.0  # [N]
REFERENCE = {"numerics.method": "rk4", "numerics.dt": 0.00025}
ERR_AT = {"err.activation_time": 0.8}


def _peaks(res) -> tuple[np.ndarray, float]:
    """Peak |x|, |y| and horizontal resultant of head, T1 and chest [m] (9,), and the belt-force peak [N]."""
    values = []
    for point in (res.head, res.t1, res.chest):
        xy = point[0, :, :2]
        values += [np.max(np.abs(xy[:, 0])), np.max(np.abs(xy[:, 1])), np.max(np.hypot(xy[:, 0], xy[:, 1]))]
    return np.array(values), float(np.max(res.belt_force[0]))


def _assert_within_target(kw: dict, samples: np.ndarray) -> None:
    kw = dict(kw)
    over = kw.pop("overrides", {})
    ref = Stepper(load_model_config(overrides={**over, **REFERENCE}, **kw)).run(samples)
    res = Stepper(load_model_config(overrides=over, **kw)).run(samples)
    assert not ref.diverged.any() and not res.diverged.any()
    (p_ref, f_ref), (p, f) = _peaks(ref), _peaks(res)
    assert np.max(np.abs(p - p_ref)) < PEAK_TOLERANCE, np.abs(p - p_ref)
    assert abs(f - f_ref) < BELT_TOLERANCE


@pytest.mark.parametrize("rate", [1000.0, 100.0])
@pytest.mark.parametrize("belt", ["standard", "err"])
@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_builtin_manoeuvres_meet_the_accuracy_target(name: str, belt: str, rate: float) -> None:
    overrides = ERR_AT if belt == "err" else {}
    _assert_within_target(dict(belt=belt, overrides=overrides), GENERATORS[name](rate=rate))


def test_severe_driver_manoeuvre_meets_the_accuracy_target() -> None:
    # arms on, 1 g braking with the lane change: the largest belt force of the built-in shapes
    _assert_within_target(dict(occupant="driver", belt="err", overrides=ERR_AT), combined(severity_g=1.0))


@pytest.mark.parametrize("bag", sorted(p.stem for p in (REPO / "bags").glob("*.mcap")))
def test_bundled_recordings_meet_the_accuracy_target(bag: str) -> None:
    with open_recording(REPO / "bags" / f"{bag}.mcap") as rec:
        samples = np.array(list(read_vehicle_samples(rec)))
        meta = rec.metadata
        overrides = recording_overrides(meta, rec.topics().get(cv.ERR_TOPIC) == cv.BOOL_TYPE)
    samples[:, L.Sample.T] -= samples[0, L.Sample.T]
    _assert_within_target(dict(occupant=meta.occupant, belt=meta.belt, overrides=overrides), samples)


# stiff corners of the search space and of the configurable contacts
STIFF = {
    "neck damping at the search bound": {"parameters.c_theta2": 400.0},
    "all dampers at the search bound": {"parameters.c_theta1": 400.0, "parameters.c_phi": 400.0,
                                        "parameters.c_theta2": 400.0},
    "hard seat": {"seat.stiffness": 1e5, "seat.damping": 3000.0},
}


@pytest.mark.parametrize("corner", sorted(STIFF))
def test_stiff_configurations_stay_stable_and_meet_the_accuracy_target(corner: str) -> None:
    kw = dict(belt="err", overrides={**ERR_AT, **STIFF[corner]})
    for manoeuvre in (braking(severity_g=1.0), combined(severity_g=1.0)):
        _assert_within_target(kw, manoeuvre)


def _run_kernel(p: np.ndarray, x: np.ndarray, samples: np.ndarray) -> np.ndarray:
    aux = np.zeros((1, L.N_AUX))
    aux[:, L.Aux.ERR_ON] = p[L.Param.ERR_T_ACT]
    aux[:, L.Aux.ERR_OFF] = math.nan
    out = np.empty((1, len(samples), L.N_OUT))
    _loop.run_lanes_serial(x[None].copy(), aux, p[None], samples[None], out)
    return out[0]


def test_the_stable_step_limit_is_what_keeps_stiff_damping_stable() -> None:
    cfg = load_model_config(belt="err", overrides={**ERR_AT, "parameters.c_theta2": 400.0})
    x, p = initial_state(pack(cfg))
    assert p[L.Param.STABLE_STEP] < 0.5 * cfg.dt  # it does cut the 1 ms step here
    s = combined(severity_g=1.0)
    assert not _run_kernel(p, x, s)[:, L.Out.DIVERGED].any()
    unlimited = p.copy()
    unlimited[L.Param.STABLE_STEP] = 0.0  # no limit: 1 ms steps
    assert _run_kernel(unlimited, x, s)[:, L.Out.DIVERGED].any()


def test_shipped_sets_are_not_slowed_by_the_stable_step_limit() -> None:
    for model in ("single", "double"):
        for occupant in ("passenger", "driver"):
            st = Stepper(load_model_config(model=model, occupant=occupant, belt="err"))
            assert st._p[0, L.Param.STABLE_STEP] > st.configs[0].dt


def test_stepping_through_lock_unlock_and_err_edges_equals_a_whole_run() -> None:
    # the kept end-of-step acceleration must be dropped at every retractor and ERR change,
    # identically whether samples come one by one (live) or as a run (offline)
    s = braking(severity_g=0.8, onset=0.5, duration=0.6, length=3.0)
    # the ERR pulls from before the lock until after the release (an ERR that lets go while the
    # retractor is locked and loaded leaves it locked: its belt is not slack again)
    s[:, L.Sample.ERR] = ((s[:, L.Sample.T] >= 0.3) & (s[:, L.Sample.T] < 2.0)).astype(float)
    cfg = load_model_config(belt="err", overrides={"belt.unlock_hold": 0.1})
    whole = Stepper(cfg).run(s)
    locked = whole.locked[0]
    assert locked.any() and not locked[-1]  # it locked and released
    assert whole.err_force[0].max() > 0.0
    st = Stepper(cfg)
    rows = [st.step(row) for row in s]
    np.testing.assert_array_equal(np.array([r.head[0] for r in rows]), whole.head[0])
    np.testing.assert_array_equal(np.array([r.belt_force[0] for r in rows]), whole.belt_force[0])
    chunked = Stepper(cfg)
    parts = [chunked.run(part).chest[0] for part in np.array_split(s, 7)]
    np.testing.assert_array_equal(np.concatenate(parts), whole.chest[0])


@pytest.mark.parametrize("sensing", ["per_component", "resultant"])
def test_lock_fraction_is_where_the_interpolated_acceleration_crosses_the_limit(sensing: str) -> None:
    cfg = load_model_config(overrides={"belt.lock_sensing": sensing})
    p = pack(cfg)
    limit = cfg.belt.lock_acceleration

    def trips(ax: float, ay: float) -> bool:
        if sensing == "resultant":
            return math.hypot(ax, ay) > limit
        return -ax > limit or abs(ay) > limit

    rng = np.random.default_rng(5)
    crossings = 0
    for _ in range(500):
        a0, a1 = rng.uniform(-1.5 * limit, 1.5 * limit, 2), rng.uniform(-1.5 * limit, 1.5 * limit, 2)
        frac = _integration.acc_lock_fraction(p, (a0[0], a0[1], 0.0, 0.0), (a1[0], a1[1], 0.0, 0.0))
        if trips(*a0) or not trips(*a1):
            assert frac == 1.0
            continue
        crossings += 1
        assert 0.0 <= frac < 1.0
        for s in np.linspace(0.0, 1.0, 41):  # no trip before the fraction, a trip just after it
            if s < frac - 1e-9:
                assert not trips(*(a0 + s * (a1 - a0))), (a0, a1, frac, s)
        after = min(1.0, frac + 1e-9)
        assert trips(*(a0 + after * (a1 - a0))) or after == 1.0
    assert crossings > 50


def test_a_lock_inside_a_long_step_is_not_rounded_to_the_step_end() -> None:
    # 100 Hz braking at 2.5 ms steps: rounding the lock instant up to the step end put the
    # head peak 0.22 mm off the reference; locating it inside the step keeps the target
    kw = dict(belt="standard", overrides={"numerics.dt": 0.0025})
    _assert_within_target(kw, braking(rate=100.0))
