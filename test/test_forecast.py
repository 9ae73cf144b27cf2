"""Stepper.forecast: the same numbers as a full run of the same profile, and the live state untouched."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.config import choose_parameter_sets, load_model_config
from occupant_ros.errors import InputError
from occupant_ros.model import VARIANTS, ForecastError, Profile, Stepper
from occupant_ros.model import layout as L
from occupant_ros.model._forecast import forecast_lanes
from occupant_ros.model.manoeuvres import braking, combined

FAMILY = [load_model_config(model="double", parameter_set=c.name, belt="err")
          for c in choose_parameter_sets("double", family=True)]
PROFILES = (Profile.hold(), Profile.ramp(decel=9.0, jerk=30.0, delay=0.05),
            Profile.series([0.0, 0.3, 0.8], [-2.0, -8.0, -6.0], [0.0, 3.0, -2.0], [0.0, 0.2, -0.1]))


@pytest.fixture(scope="module")
def family() -> Stepper:
    return Stepper(FAMILY)


@pytest.fixture(scope="module")
def reference() -> Stepper:
    return Stepper(FAMILY)


def _prefix(stop: float) -> np.ndarray:
    s = combined(severity_g=0.5, onset=0.2, duration=2.0, length=2.5)
    return s[s[:, L.Sample.T] <= stop]


def _full_run(ref: Stepper, prefix: np.ndarray, inputs: np.ndarray):
    ref.reset()
    ref.run(prefix)
    return ref.run(inputs)


def _check_against_full_run(fc, ref: Stepper, prefix: np.ndarray) -> None:
    for j in range(len(fc.profiles)):
        for v, name in enumerate(fc.variants):
            res = _full_run(ref, prefix, fc.inputs(j, name))
            k = int(np.searchsorted(res.t, fc.t_eval))
            assert res.t[k] == fc.t_eval
            ok = ~res.diverged.any(axis=1)
            assert np.array_equal(fc.diverged[:, j, v], ~ok)
            for got, full in ((fc.head, res.head), (fc.t1, res.t1), (fc.chest, res.chest)):
                np.testing.assert_allclose(got[ok, j, v], full[ok, k], rtol=0, atol=1e-9)
            np.testing.assert_allclose(fc.belt_force[ok, j, v], res.belt_force[ok, k], rtol=0, atol=1e-6)
            assert np.array_equal(fc.locked[ok, j, v], res.locked[ok, k])
            head_xy = np.hypot(res.head[ok, :, 0], res.head[ok, :, 1])
            np.testing.assert_allclose(fc.head_peak[ok, j, v], head_xy.max(axis=1), rtol=0, atol=1e-9)
            peak_t = np.where(head_xy.max(axis=1) > 0, res.t[np.argmax(head_xy, axis=1)], math.nan)
            np.testing.assert_array_equal(fc.head_peak_time[ok, j, v], peak_t)
            chest_xy = np.hypot(res.chest[ok, :, 0], res.chest[ok, :, 1])
            np.testing.assert_allclose(fc.chest_peak[ok, j, v], chest_xy.max(axis=1), rtol=0, atol=1e-9)
            np.testing.assert_allclose(fc.belt_force_peak[ok, j, v], np.maximum(res.belt_force[ok].max(axis=1), 0),
                                       rtol=0, atol=1e-6)
            lock_t = np.array([res.t[np.argmax(r)] if r.any() else math.nan for r in res.locked[ok]])
            np.testing.assert_array_equal(fc.lock_time[ok, j, v], lock_t)


@pytest.mark.slow
def test_a_forecast_is_the_full_run_of_its_profile(family, reference):
    prefix = _prefix(0.45)
    family.reset()
    family.run(prefix)
    fc = family.forecast(PROFILES, horizon_s=1.0, ttc_s=0.7)
    assert fc.head.shape == (7, 3, 2, 3) and fc.variants == VARIANTS
    assert fc.t0 == prefix[-1, L.Sample.T] and fc.t_eval == pytest.approx(fc.t0 + 0.7, abs=1e-12)
    assert not fc.diverged.any()
    _check_against_full_run(fc, reference, prefix)


def test_a_forecast_is_what_occupant_simulate_gives_for_the_same_input(tmp_path):
    """The prefix and a forecast's inputs as one CSV through `occupant simulate`: the same head, T1 and
    chest at the evaluation time (the CSV's 9 significant digits are the tolerance)."""
    st_ = Stepper(load_model_config(model="double", parameter_set="DD", belt="err"))
    prefix = _prefix(0.4)
    # a CSV's yaw_acc column is given on every row or none: the prefix's too, as the ramp's is
    prefix[:, L.Sample.YAW_ACC] = np.gradient(prefix[:, L.Sample.YAW_RATE], prefix[:, L.Sample.T])
    st_.run(prefix)
    fc = st_.forecast([Profile.ramp(8.0, 25.0)], horizon_s=0.6, ttc_s=0.5)
    for v, name in enumerate(VARIANTS):
        rows = np.concatenate([prefix, fc.inputs(0, name)])
        rows[:, L.Sample.ERR] = np.nan_to_num(rows[:, L.Sample.ERR], nan=0.0)  # no signal: 0 in a CSV
        src, out = tmp_path / f"{name}.csv", tmp_path / f"{name}_out.csv"
        np.savetxt(src, rows, delimiter=",", header="t,ax,ay,yaw_rate,yaw_acc,err", comments="",
                   fmt="%.17g")
        code, err = run_cli(["simulate", "--input", str(src), "--output", str(out), "--parameter-set", "DD",
                             "--belt", "err"])
        assert code == 0, err
        table = np.genfromtxt(out, delimiter=",", names=True)
        k = int(np.argmin(np.abs(table["t"] - fc.t_eval)))
        assert abs(table["t"][k] - fc.t_eval) < 1e-12
        for body, got in (("head", fc.head), ("t1", fc.t1), ("chest", fc.chest)):
            want = [table[f"{body}_{a}"][k] for a in "xyz"]
            np.testing.assert_allclose(got[0, 0, v], want, rtol=0, atol=1e-9)


def test_the_forecast_leaves_the_live_state_as_it_was(family, reference):
    s = _prefix(1.2)
    head, tail = s[:400], s[400:]
    for st_ in (family, reference):
        st_.reset()
        st_.run(head)
    before = family.state
    family.forecast(PROFILES, horizon_s=1.5)
    assert np.array_equal(family.state, before) and family.time == reference.time
    got, want = family.run(tail), reference.run(tail)
    for name in ("head", "t1", "chest", "belt_force", "err_force", "q", "locked"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), name


def test_firing_the_err_before_braking_holds_the_head_back(family):
    """Braking from rest: the ERR fired now pulls the torso into the seat before the deceleration
    builds, so the forecast head excursion at collision is smaller with it, for every set."""
    family.reset()
    family.run(braking(severity_g=0.0, length=0.2))
    fc = family.forecast([Profile.ramp(decel=10.0, jerk=40.0, delay=0.2)], horizon_s=1.0, ttc_s=0.8)
    benefit = fc.err_benefit()
    assert benefit.shape == (7, 1)
    assert np.all(benefit > 0.0), benefit
    assert np.all(fc.locked[:, 0, :])


def test_without_an_err_the_variants_agree_and_each_is_its_full_run():
    cfg = load_model_config(model="double", belt="standard")
    st_ = Stepper(cfg)
    st_.run(_prefix(0.3))
    fc = st_.forecast([Profile.hold()], horizon_s=0.3)
    assert np.array_equal(fc.head[:, :, 0], fc.head[:, :, 1])
    assert np.array_equal(fc.err_benefit(), np.zeros((1, 1)))
    _check_against_full_run(fc, Stepper(cfg), _prefix(0.3))  # the err variant too, with its ERR input 1.0


def test_the_compiled_forecast_releases_the_gil():
    assert forecast_lanes.targetoptions["nogil"]


_finite = st.floats(-12.0, 12.0, allow_nan=False)


@st.composite
def profiles(draw):
    kind = draw(st.sampled_from(["hold", "ramp", "series"]))
    if kind == "hold":
        return Profile.hold()
    if kind == "ramp":
        return Profile.ramp(draw(st.floats(0.0, 12.0)), draw(st.floats(0.5, 200.0)), draw(st.floats(0.0, 0.3)))
    n = draw(st.integers(1, 6))
    t = np.cumsum(draw(st.lists(st.floats(0.01, 0.3), min_size=n, max_size=n))) - 0.01
    vals = [draw(st.lists(_finite, min_size=n, max_size=n)) for _ in range(3)]
    yaw_acc = draw(st.none() | st.lists(st.floats(-2.0, 2.0), min_size=n, max_size=n))
    return Profile.series(t, vals[0], vals[1], [v / 20.0 for v in vals[2]], yaw_acc)


@pytest.fixture(scope="module")
def one() -> tuple[Stepper, Stepper]:
    cfg = load_model_config(model="double", belt="err")
    return Stepper(cfg), Stepper(cfg)


@given(prs=st.lists(profiles(), min_size=1, max_size=3), horizon=st.floats(0.002, 0.4) | st.floats(1e-13, 2e-3),
       ttc_frac=st.floats(0.01, 1.0), stop=st.floats(0.0, 0.6))
def test_generated_profiles_forecast_what_a_full_run_gives(one, prs, horizon, ttc_frac, stop):
    live, ref = one
    prefix = _prefix(stop)
    live.reset()
    live.run(prefix)
    before = live.state
    fc = live.forecast(prs, horizon_s=horizon, ttc_s=horizon * ttc_frac)
    assert np.array_equal(live.state, before)
    _check_against_full_run(fc, ref, prefix)


_bad_number = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def bad_requests(draw):
    """(profiles, horizon, ttc, step) with exactly one thing wrong."""
    good = dict(profiles=[Profile.hold()], horizon_s=0.5, ttc_s=None, step_s=None)
    what = draw(st.sampled_from(["horizon", "ttc_past", "ttc_beyond", "ttc_nan", "step", "profiles", "too_long"]))
    if what == "horizon":
        good["horizon_s"] = draw(_bad_number | st.floats(max_value=0.0) | st.just("1"))
    elif what == "ttc_past":
        good["ttc_s"] = draw(st.floats(max_value=0.0))
    elif what == "ttc_beyond":
        good["ttc_s"] = draw(st.floats(min_value=0.5, exclude_min=True, allow_infinity=False))
    elif what == "ttc_nan":
        good["ttc_s"] = draw(_bad_number)
    elif what == "step":
        good["step_s"] = draw(_bad_number | st.floats(max_value=0.0) | st.floats(min_value=10.5, max_value=1e9))
    elif what == "profiles":
        good["profiles"] = draw(st.sampled_from([[], [None], ["hold"], [Profile.hold(), "ramp"]]))
    else:
        good["horizon_s"] = draw(st.floats(1100.0, 1e12))
    return good


@given(request=bad_requests())
def test_a_bad_request_is_refused_and_changes_nothing(one, request):
    live, _ = one
    live.reset()
    live.run(_prefix(0.2))
    before = live.state
    with pytest.raises(ForecastError) as info:
        live.forecast(**request)
    assert isinstance(info.value, InputError) and "\n" not in str(info.value)
    assert np.array_equal(live.state, before)


@given(values=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=5),
       column=st.integers(0, 4))
def test_a_profile_series_that_is_not_finite_is_refused(values, column):
    n = len(values)
    cols = [list(np.arange(n) * 0.1), [0.0] * n, [0.0] * n, [0.0] * n, [0.0] * n]
    cols[column] = values
    if all(math.isfinite(v) for v in values) and (column or np.all(np.diff(values) > 0) and values[0] >= 0):
        Profile.series(*cols)
        return
    with pytest.raises(ForecastError):
        Profile.series(*cols)


@pytest.mark.parametrize("make", [
    lambda: Profile.ramp(math.nan, 10.0), lambda: Profile.ramp(5.0, 0.0), lambda: Profile.ramp(5.0, 10.0, -1.0),
    lambda: Profile.ramp(-1.0, 10.0), lambda: Profile.series([], [], [], []),
    lambda: Profile.series([0.0, 0.1], [0.0], [0.0], [0.0]), lambda: Profile.series([-0.1], [0.0], [0.0], [0.0]),
    lambda: Profile.series([[0.0]], [[0.0]], [[0.0]], [[0.0]]), lambda: Profile.series(["a"], [0.0], [0.0], [0.0]),
    lambda: Profile("bogus"), lambda: Profile("series"), lambda: Profile("ramp", decel=1.0),
    lambda: Profile("ramp", decel="1", jerk=2.0), lambda: Profile("series", t=(0.0,), ax=(0.0,), ay=(0.0,),
                                                                   yaw_rate=(math.nan,)),
])
def test_a_bad_profile_is_refused(make):
    with pytest.raises(ForecastError):
        make()


def test_a_forecast_needs_a_last_sample_shared_by_the_lanes():
    st_ = Stepper(load_model_config(model="double"), lanes=2)
    with pytest.raises(ForecastError, match="no sample yet"):
        st_.forecast([Profile.hold()], 0.5)
    s = np.stack([_prefix(0.1), _prefix(0.1)])
    s[1, :, L.Sample.AX] += 1.0
    st_.run(s)
    with pytest.raises(ForecastError, match="different samples"):
        st_.forecast([Profile.hold()], 0.5)
    with pytest.raises(ForecastError, match="variants"):
        Stepper(load_model_config(model="double")).forecast([Profile.hold()], 0.5, variants=("maybe",))
