"""Physics of the model core: conservation, equilibrium, symmetry, restraints."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from helpers import REPO, SLOW_TO_RETURN
from scipy.optimize import brentq, fsolve

from occupant_ros.config import load_model_config, load_parameter_sets
from occupant_ros.model import (
    Stepper,
    _loop,
    body_points,
    gravity_stiffness,
    posture_stiffness,
    restraint_points,
    returns_to_posture,
    settle_time,
)
from occupant_ros.model import layout as L
from occupant_ros.model.manoeuvres import braking, combined, lane_change
from occupant_ros.model.params import pack
from occupant_ros.model.stepper import SimulationResult, initial_state

OFF = {"seat.enabled": False, "belt.enabled": False}
# seat off: the reclined posture hangs on the springs; a k_theta well above gravity's (175 N m/rad)
# keeps the equilibrium near it (the shipped single sets, near that floor, lean on the seat there)
SINGLE_OFF = {**OFF, "parameters.k_theta": 800.0}


def _samples(t: np.ndarray, ax=0.0, ay=0.0, w=0.0) -> np.ndarray:
    s = np.zeros((len(t), L.N_SAMPLE))
    s[:, L.Sample.T] = t
    s[:, L.Sample.AX] = ax
    s[:, L.Sample.AY] = ay
    s[:, L.Sample.YAW_RATE] = w
    s[:, L.Sample.YAW_ACC] = math.nan
    s[:, L.Sample.ERR] = math.nan
    return s


def _energy(p: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(total, kinetic) energy [J] from the documented geometry, computed here."""
    q, qd = x[:3], x[3:]

    def e(th, ph):
        return np.array([math.cos(th), math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph)])

    def pos(a, b, qq):
        return a * e(qq[0], qq[1]) + b * e(qq[2], qq[1])

    kin, pot = 0.0, 0.0
    h = 1e-6
    P = L.Param
    for m, a, b in ((p[P.STERNUM_MASS], p[P.STERNUM_DISTANCE], 0.0), (p[P.HEAD_MASS], p[P.HEAD_A], p[P.HEAD_B])):
        v = (pos(a, b, q + h * qd) - pos(a, b, q - h * qd)) / (2 * h)
        kin += 0.5 * m * v @ v
        pot += m * p[P.GRAVITY] * pos(a, b, q)[2]
    sprung, rest = q.copy(), p[L.REST_POSTURE].copy()
    if p[P.NECK_TORSO]:  # the neck spring stretches with the angle between the rods
        sprung[2] -= q[0]
        rest[2] -= rest[0]
    pot += 0.5 * np.sum(p[L.STIFFNESS] * (sprung - rest) ** 2)
    return kin + pot, kin


def _energy_drift(model: str, neck: str, method: str, dt: float) -> float:
    """Largest energy drift over 4 s of a kicked, undamped, unrestrained pendulum, per peak kinetic energy."""
    cfg = load_model_config(model=model, overrides={**(SINGLE_OFF if model == "single" else OFF),
                                                     "neck.reference": neck, "numerics.method": method,
                                                     "numerics.dt": dt})
    p = pack(cfg)
    p[L.DAMPING] = 0.0
    x, p = initial_state(p)
    x[3:6] = (1.5, -1.0, 2.0 if model == "double" else 0.0)  # kick it
    t = np.arange(0, 4.0 + 1e-9, dt)
    xs, aux = x[None].copy(), np.zeros((1, L.N_AUX))
    aux[:, L.Aux.ERR_ON] = aux[:, L.Aux.ERR_OFF] = math.nan
    out = np.empty((1, 1, L.N_OUT))
    e0, _ = _energy(p, xs[0])
    drift, kin_max = 0.0, 0.0
    for tk in t:  # one sample at a time, so the state can be read after each
        _loop.run_lanes_serial(xs, aux, p[None], _samples(np.array([tk]))[None], out)
        e, kin = _energy(p, xs[0])
        drift = max(drift, abs(e - e0))
        kin_max = max(kin_max, kin)
    assert kin_max > 1.0  # it really moved
    return drift / kin_max


@pytest.mark.slow
@pytest.mark.parametrize("model, neck", [("single", "vehicle"), ("double", "vehicle"), ("double", "torso")])
def test_energy_is_conserved_without_damping_and_restraints(model: str, neck: str) -> None:
    # RK4 at 1 ms: the equations themselves conserve energy (any error in them would show as drift)
    assert _energy_drift(model, neck, "rk4", 0.001) < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("model, neck", [("single", "vehicle"), ("double", "vehicle"), ("double", "torso")])
def test_velocity_verlet_energy_drift_is_small_and_second_order(model: str, neck: str) -> None:
    # the default integrator drifts by its truncation error, which falls as dt^2 (x4 per halving)
    coarse = _energy_drift(model, neck, "verlet", 0.001)
    fine = _energy_drift(model, neck, "verlet", 0.0005)
    assert coarse < 1e-4
    assert 3.0 < coarse / fine < 5.0


def _gravity_torque(cfg, th: float, ph: float) -> tuple[float, float]:
    """Gravity's generalized force on (theta, phi) of the single pendulum: m r de/dq . (0, 0, -g)."""
    mr = (cfg.body.sternum_mass + cfg.body.head_mass) * cfg.body.sternum_distance
    return -mr * cfg.gravity * math.cos(th) * math.sin(ph), -mr * cfg.gravity * math.sin(th) * math.cos(ph)


def _spring_rest(cfg) -> tuple[float, float]:
    """(theta, phi) rest of the single pendulum's springs: the posture, shifted by the holding torque
    k (q0 - rest) = G(q0) when the muscles hold the posture (muscles.rest_posture: hold)."""
    q0, k = cfg.posture, cfg.parameters.stiffness
    if cfg.muscle_rest == "initial":
        return q0.theta1, q0.phi
    g_th, g_ph = _gravity_torque(cfg, q0.theta1, q0.phi)
    return q0.theta1 - g_th / k[0], q0.phi - g_ph / k[1]


@pytest.mark.parametrize("rest", ["hold", "initial"])
def test_held_posture_is_the_muscle_only_equilibrium(rest: str) -> None:
    # seat, belt and arms off, vehicle at rest: "hold" stays at the posture, "initial" sags
    cfg = load_model_config(model="single", overrides={**SINGLE_OFF, "muscles.rest_posture": rest})
    res = Stepper(cfg).run(_samples(np.arange(0, 5.0, 0.001)))
    drift = abs(res.q[0, -1, 0] - cfg.posture.theta1)
    if rest == "hold":
        assert drift < 1e-9
    else:  # k (th - th0) = G(th): about G(th0) / (k - gravity's stiffness) behind the posture
        assert math.radians(2.0) < drift < math.radians(6.0)


@pytest.mark.parametrize("k", [1e7, 1e9])
@pytest.mark.parametrize("back", [104.0, 115.0])
def test_a_very_stiff_torso_starts_at_its_posture(k: float, back: float) -> None:
    # the Newton residual's rounding floor grows with the stiffness; the solve must still converge
    cfg = load_model_config("double", "DD", overrides={"parameters.k_theta1": k, "parameters.k_phi": k,
                                                        "seat.back_angle": back, "posture.theta1": back})
    q = Stepper(cfg).initial_q[0]
    assert abs(q[0] - cfg.posture.theta1) < 1e-6 and abs(q[1] - cfg.posture.phi) < 1e-6


@pytest.mark.parametrize("ax, ay", [(-3.0, 0.0), (0.0, 2.0), (-2.0, -1.5)])
def test_static_equilibrium_under_constant_acceleration_matches_analytic_balance(ax: float, ay: float) -> None:
    # single pendulum, springs only: k (q - q0) = m r d e/dq . (g_vec - a)
    cfg = load_model_config(model="single", overrides=SINGLE_OFF)
    st = Stepper(cfg)
    t = np.arange(0, 12.0, 0.001)
    res = st.run(_samples(t, ax=ax, ay=ay))
    m, r = cfg.body.sternum_mass + cfg.body.head_mass, cfg.body.sternum_distance
    k, q0, g = cfg.parameters.stiffness, cfg.posture, cfg.gravity
    rest = _spring_rest(cfg)

    def balance(q):
        th, ph = q
        f = m * np.array([-ax, -ay, -g])
        dth = r * np.array([-math.sin(th), math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph)])
        dph = r * np.array([0.0, -math.sin(th) * math.sin(ph), math.sin(th) * math.cos(ph)])
        return [dth @ f - k[0] * (th - rest[0]), dph @ f - k[1] * (ph - rest[1])]

    expected = fsolve(balance, [q0.theta1, q0.phi], xtol=1e-11)
    assert np.max(np.abs(balance(expected))) < 1e-9
    np.testing.assert_allclose(res.q[0, -1, :2], expected, atol=1e-6)
    assert np.max(np.abs(res.q[0, -1, :2] - res.q[0, 0, :2])) > 0.01  # the load did move it


def test_single_pendulum_braking_balance_with_brentq() -> None:
    # the same balance in the sagittal plane, as one scalar equation
    cfg = load_model_config(model="single", overrides=SINGLE_OFF)
    ax = -4.0
    st = Stepper(cfg)
    res = st.run(_samples(np.arange(0, 12.0, 0.001), ax=ax))
    m, r, k = cfg.body.sternum_mass + cfg.body.head_mass, cfg.body.sternum_distance, cfg.parameters.stiffness[0]
    rest = _spring_rest(cfg)[0]
    th = brentq(lambda th: m * r * (ax * math.sin(th) - cfg.gravity * math.cos(th)) - k * (th - rest),
                0.5, 2.5, xtol=1e-14)
    assert res.q[0, -1, 0] == pytest.approx(th, abs=1e-6)


def test_lane_change_mirrors_in_a_symmetric_configuration() -> None:
    cfg = load_model_config(overrides={"belt.enabled": False})
    left = Stepper(cfg).run(lane_change(left_first=True))
    right = Stepper(cfg).run(lane_change(left_first=False))
    assert np.max(np.abs(left.head[0, :, 1])) > 0.05
    np.testing.assert_allclose(left.head[0, :, 1], -right.head[0, :, 1], atol=1e-9)
    np.testing.assert_allclose(left.head[0, :, 0], right.head[0, :, 0], atol=1e-9)


def test_mirrored_seat_with_mirrored_manoeuvre_is_the_mirror_image() -> None:
    # the belt breaks left/right symmetry; the right-hand-drive passenger sits on
    # the other side, so a mirrored manoeuvre must give the mirrored motion
    lhd = Stepper(load_model_config(drive="lhd")).run(combined(left_first=True))
    rhd = Stepper(load_model_config(drive="rhd")).run(combined(left_first=False))
    assert lhd.locked.any()
    np.testing.assert_allclose(lhd.head[0, :, 1], -rhd.head[0, :, 1], atol=1e-9)
    np.testing.assert_allclose(lhd.head[0, :, 0], rhd.head[0, :, 0], atol=1e-9)
    np.testing.assert_allclose(lhd.belt_force, rhd.belt_force, atol=1e-6)


@pytest.mark.parametrize("model", ["single", "double"])
def test_pure_braking_keeps_lateral_head_motion_small(model: str) -> None:
    sets = load_parameter_sets()[model]
    cfg = load_model_config(model=model)
    st = Stepper([cfg.with_parameters(ps) for ps in sets.values()])
    res = st.run(braking(severity_g=1.1))
    assert np.all(np.max(res.head[:, :, 0], axis=1) > 0.05)
    assert np.max(np.abs(res.head[:, :, 1])) < 0.015  # [thesis §5.2]: below 15 mm


def _first_lock_time(res) -> float:
    idx = np.flatnonzero(res.locked[0])
    return float(res.t[idx[0]]) if idx.size else math.inf


def test_belt_locks_at_the_acceleration_threshold_and_not_below() -> None:
    # slow ramps keep the pay-out rate below its limit; only the acceleration can trip
    g = 9.81
    t = np.arange(0, 6.0, 0.001)
    ramp = np.clip(t / 4.0, 0, 1)
    below = Stepper(load_model_config()).run(_samples(t, ax=-0.44 * g * ramp))
    assert not below.locked.any()
    above = Stepper(load_model_config()).run(_samples(t, ax=-0.47 * g * ramp))
    t_lock = _first_lock_time(above)
    t_cross = 4.0 * 0.45 / 0.47
    assert t_cross <= t_lock <= t_cross + 0.0015


def test_belt_locks_on_pay_out_rate() -> None:
    cfg = load_model_config(overrides={"belt.lock_acceleration": 90.0})
    res = Stepper(cfg).run(braking(severity_g=1.0))
    assert res.locked.any()
    never = load_model_config(overrides={"belt.lock_acceleration": 90.0, "belt.lock_payout_rate": 9.0})
    assert not Stepper(never).run(braking(severity_g=1.0)).locked.any()


def test_film_spool_delays_the_belt_force() -> None:
    tight = Stepper(load_model_config(overrides={"belt.film_spool_slack": 0.0})).run(braking())
    slack = Stepper(load_model_config(overrides={"belt.film_spool_slack": 0.04})).run(braking())
    first = lambda r: r.t[np.argmax(r.belt_force[0] > 20.0)]
    assert first(slack) > first(tight)
    assert np.max(slack.head[0, :, 0]) > np.max(tight.head[0, :, 0])


def test_err_pulls_back_before_onset_and_reduces_forward_excursion() -> None:
    std = Stepper(load_model_config()).run(braking(onset=1.0))
    err_cfg = load_model_config(belt="err", overrides={"err.activation_time": 0.8})
    err = Stepper(err_cfg).run(braking(onset=1.0))
    k = np.searchsorted(err.t, 1.0)
    assert err.head[0, k, 0] < -0.002 and err.t1[0, k, 0] < -0.002  # pulled back at onset
    assert err.err_force[0, k] == pytest.approx(170.0)
    assert np.max(err.head[0, :, 0]) < np.max(std.head[0, :, 0]) - 0.005


def test_err_triggered_by_input_signal() -> None:
    s = braking(onset=1.0)
    s[:, L.Sample.ERR] = (s[:, L.Sample.T] >= 0.8).astype(float)
    res = Stepper(load_model_config(belt="err")).run(s)
    k = np.searchsorted(res.t, 0.8)
    assert res.err_force[0, k - 1] == 0.0 and res.err_force[0, k + 200] == pytest.approx(170.0)


def test_driver_arms_reduce_forward_excursion() -> None:
    with_arms = Stepper(load_model_config(occupant="driver")).run(braking())
    without = Stepper(load_model_config(occupant="driver", overrides={"arms.enabled": False})).run(braking())
    assert np.max(with_arms.head[0, :, 0]) < np.max(without.head[0, :, 0]) - 0.005


@pytest.mark.parametrize("manoeuvre", [braking, combined])
def test_halving_the_step_changes_peaks_by_less_than_half_a_millimetre(manoeuvre) -> None:
    s = manoeuvre()
    coarse = Stepper(load_model_config()).run(s)
    fine = Stepper(load_model_config(overrides={"numerics.dt": 0.0005})).run(s)
    for a, b in ((coarse.head, fine.head), (coarse.t1, fine.t1)):
        peak_a = np.max(np.abs(a[0]), axis=0)
        peak_b = np.max(np.abs(b[0]), axis=0)
        assert np.all(np.abs(peak_a - peak_b) < 0.0005)


def test_stepping_sample_by_sample_equals_a_whole_run() -> None:
    s = combined()[:1500]
    whole = Stepper(load_model_config()).run(s)
    st = Stepper(load_model_config())
    heads = np.array([st.step(row).head[0] for row in s])
    np.testing.assert_array_equal(heads, whole.head[0])


def test_step_rows_equals_a_whole_run_in_one_reused_buffer() -> None:
    """The live path: the numbers of Stepper.run, written into one buffer the stepper keeps."""
    cfg = load_model_config()
    sets = load_parameter_sets()["double"]
    cfgs = [cfg.with_parameters(sets[n]) for n in ("DA", "DG")]
    s = combined()[:1500]
    whole = Stepper(cfgs).run(s)
    st = Stepper(cfgs)
    buffers = set()
    for k, row in enumerate(s):
        rows = st.step_rows(*row.tolist())
        buffers.add(id(rows))
        np.testing.assert_array_equal(rows[:, L.HEAD_OUT], whole.head[:, k])
        np.testing.assert_array_equal(rows[:, L.Q_OUT], whole.q[:, k])
        np.testing.assert_array_equal(rows[:, L.Out.BELT_FORCE], whole.belt_force[:, k])
    assert len(buffers) == 1 and rows.shape == (2, L.N_OUT)
    assert np.max(np.abs(whole.head[:, :, 0])) > 0.02  # over a real excursion


def test_batch_lanes_equal_separate_runs() -> None:
    cfg = load_model_config()
    sets = load_parameter_sets()["double"]
    cfgs = [cfg.with_parameters(sets[n]) for n in ("DA", "DD", "DG")]
    batch = Stepper(cfgs).run(combined())
    for i, c in enumerate(cfgs):
        np.testing.assert_array_equal(batch.head[i], Stepper(c).run(combined()).head[0])
    # compliant sets move further than stiff ones
    peaks = np.max(batch.head[:, :, 0], axis=1)
    assert peaks[0] < peaks[1] < peaks[2]


@pytest.mark.slow
def test_many_lanes_parallel_equals_serial(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _loop.run_lanes_parallel.targetoptions["parallel"]  # compiled with prange, not a serial fallback
    calls = {"parallel": 0, "serial": 0}
    for name in calls:
        compiled = getattr(_loop, f"run_lanes_{name}")

        def counted(*args, _compiled=compiled, _name=name):
            calls[_name] += 1
            return _compiled(*args)

        monkeypatch.setattr(_loop, f"run_lanes_{name}", counted)
    cfg = load_model_config()
    inputs = np.stack([braking(severity_g=s, length=2.0) for s in np.linspace(0.3, 1.2, 40)])
    stepper = Stepper(cfg, lanes=40)  # construction warms the loop up: count the run alone
    calls.update(parallel=0, serial=0)
    par = stepper.run(inputs)
    assert calls == {"parallel": 1, "serial": 0}, "40 lanes must run in the parallel loop"
    for i in (0, 17, 39):
        one = Stepper(cfg)
        calls.update(parallel=0, serial=0)
        np.testing.assert_array_equal(par.head[i], one.run(inputs[i]).head[0])
        assert calls == {"parallel": 0, "serial": 1}


def test_displacement_starts_at_zero_from_static_equilibrium() -> None:
    res = Stepper(load_model_config()).run(_samples(np.arange(0, 2.0, 0.001)))
    assert np.max(np.abs(res.head)) < 1e-9 and np.max(np.abs(res.t1)) < 1e-9


def test_yaw_acceleration_is_derived_from_yaw_rate_when_missing() -> None:
    # sensor ahead of the hip: the Euler term of the hip transfer needs yaw acceleration
    over = {"vehicle.sensor_to_hip_x": -1.5}
    s = lane_change()
    derived = Stepper(load_model_config(overrides=over)).run(s)
    given = s.copy()
    given[:, L.Sample.YAW_ACC] = np.gradient(s[:, L.Sample.YAW_RATE], s[:, L.Sample.T])
    exact = Stepper(load_model_config(overrides=over)).run(given)
    ignored = s.copy()
    ignored[:, L.Sample.YAW_ACC] = 0.0
    none = Stepper(load_model_config(overrides=over)).run(ignored)
    err_derived = np.max(np.abs(derived.head[0] - exact.head[0]))
    err_ignored = np.max(np.abs(none.head[0] - exact.head[0]))
    assert err_ignored > 0.005  # the Euler term matters at this offset
    assert err_derived < 0.3 * err_ignored


@pytest.mark.parametrize("model, occupant", [("single", "passenger"), ("double", "driver")])
def test_body_points_agree_with_the_kernel_outputs(model: str, occupant: str) -> None:
    cfg = load_model_config(model=model, occupant=occupant, overrides={"vehicle.sensor_to_hip_x": -0.7})
    res = Stepper(cfg).run(combined())
    q = res.q[0]
    now, start = body_points(cfg, q), body_points(cfg, q[0])
    assert np.max(np.abs(res.head[0])) > 0.05  # it moved
    np.testing.assert_allclose(now.head - start.head, res.head[0], atol=1e-12)
    np.testing.assert_allclose(now.t1 - start.t1, res.t1[0], atol=1e-12)
    np.testing.assert_allclose(now.sternum - start.sternum, res.chest[0], atol=1e-12)
    np.testing.assert_allclose(now.hip, np.broadcast_to([-0.7, 0.0, 0.0], now.hip.shape))
    # points sit on the rods at their documented distances from the hip
    np.testing.assert_allclose(np.linalg.norm(now.t1 - now.hip, axis=-1), cfg.body.t1_distance)
    np.testing.assert_allclose(np.linalg.norm(now.sternum - now.hip, axis=-1), cfg.body.sternum_distance)
    fixed = restraint_points(cfg)
    assert fixed.d_ring[1] * cfg.outboard_sign > 0.0  # D-ring outboard
    with pytest.raises(ValueError):
        body_points(cfg, np.zeros(2))


def test_chest_moves_forward_less_than_the_head_in_braking() -> None:
    res = Stepper(load_model_config()).run(braking(severity_g=1.1))
    chest, head, t1 = (np.max(r[0, :, 0]) for r in (res.chest, res.head, res.t1))
    # the sternum sits below T1 on the same rod: its excursion is the T1 one scaled by the lever ratio
    cfg = load_model_config()
    assert 0.02 < chest < t1 < head
    assert np.max(np.abs(res.chest[0] * cfg.body.t1_distance - res.t1[0] * cfg.body.sternum_distance)) < 1e-12



# --- model options ---------------------------------------------------------------
def _diagonal_ramp(ax_g: float, ay_g: float) -> np.ndarray:
    """Braking and lateral acceleration ramped together over 4 s: slow, so the pay-out rate cannot lock."""
    t = np.arange(0, 6.0, 0.001)
    ramp = np.clip(t / 4.0, 0, 1)
    return _samples(t, ax=-ax_g * 9.81 * ramp, ay=ay_g * 9.81 * ramp)


def test_resultant_lock_sensing_locks_on_combined_braking_and_steering() -> None:
    # 0.35 g each way: 0.495 g resultant, above the 0.45 g limit; neither component is
    s = _diagonal_ramp(0.35, 0.35)
    per_component = Stepper(load_model_config(overrides={"belt.lock_sensing": "per_component"})).run(s)
    resultant = Stepper(load_model_config(overrides={"belt.lock_sensing": "resultant"})).run(s)
    assert not per_component.locked.any()
    t_cross = 4.0 * 0.45 / math.hypot(0.35, 0.35)
    assert t_cross <= _first_lock_time(resultant) <= t_cross + 0.0015
    # below the limit in magnitude, neither reading locks
    weak = _diagonal_ramp(0.30, 0.30)
    assert not Stepper(load_model_config(overrides={"belt.lock_sensing": "resultant"})).run(weak).locked.any()


def test_lock_sensing_is_settable_from_the_command_line_form() -> None:
    from occupant_ros.config import parse_override

    key, value = parse_override("belt.lock_sensing=per_component")
    assert load_model_config(overrides={key: value}).belt.lock_sensing == "per_component"
    key, value = parse_override("neck.reference=vehicle")
    assert load_model_config(overrides={key: value}).neck_reference == "vehicle"
    assert load_model_config().neck_reference == "torso"  # the shipped default (docs/model.md)
    assert load_model_config().belt.lock_sensing == "resultant"


def _err_pull_back(neck: str):
    """(dq [rad], head, T1) 1.45 s after a 170 N ERR pull before any vehicle motion."""
    cfg = load_model_config(belt="err", overrides={"err.activation_time": 0.5, "neck.reference": neck})
    res = Stepper(cfg).run(braking(onset=2.0, length=2.5))
    k = np.searchsorted(res.t, 1.95)
    assert res.err_force[0, k] == pytest.approx(170.0)
    return res.q[0, k] - res.q[0, 0], res.head[0, k], res.t1[0, k]


def test_torso_relative_neck_lets_the_err_pull_back_turn_the_head_rod() -> None:
    dq_v, head_v, t1_v = _err_pull_back("vehicle")
    dq_t, head_t, t1_t = _err_pull_back("torso")
    assert dq_v[0] > math.radians(0.3) and dq_t[0] > math.radians(0.3)  # the torso is pulled back
    # vehicle-relative neck: the head rod keeps its angle, head and T1 move alike
    assert abs(dq_v[2]) < 0.05 * dq_v[0]
    assert abs(head_v[0] - t1_v[0]) < 0.0005
    # torso-relative neck: the head rod follows the torso, the head moves back further than T1
    assert dq_t[2] > 0.5 * dq_t[0]
    assert head_t[0] < t1_t[0] - 0.001


# --- sitting up ----------------------------------------------------------------------
def test_springs_weaker_than_gravity_do_not_bring_the_torso_back_without_the_belt() -> None:
    cfg = load_model_config(model="single", overrides={"belt.enabled": False})
    g_theta = gravity_stiffness(cfg)[0]
    assert 150.0 < g_theta < 200.0  # m g r sin(theta1): 46 kg, 0.40 m, 104 deg
    res = {}
    for factor in (0.9, 2.5):
        c = load_model_config(model="single", overrides={"belt.enabled": False, "parameters.k_theta": factor * g_theta})
        assert posture_stiffness(c).holds == (factor > 1.0)
        res[factor] = Stepper(c).run(braking(severity_g=1.1, length=8.0))
    end = 1.0 + 2.0 + 0.3  # braking's onset + duration + release ramp
    assert not returns_to_posture(res[0.9], end)[0]
    assert returns_to_posture(res[2.5], end)[0]


def test_settle_time_reads_the_last_excursion_beyond_the_tolerance() -> None:
    t = np.arange(0.0, 5.0, 0.5)
    head = np.zeros((2, t.size, 3))
    head[0, t == 2.0, 0] = 0.02  # lane 0: out at 2.0 s, back from 2.5 s
    head[1, -1, 1] = -0.03  # lane 1: out at the end
    zeros = np.zeros_like(head)
    res = SimulationResult(t=t, head=head, t1=zeros, chest=zeros, belt_force=np.zeros((2, t.size)),
                           err_force=np.zeros((2, t.size)), q=zeros, locked=np.zeros((2, t.size), bool),
                           diverged=np.zeros((2, t.size), bool))
    np.testing.assert_array_equal(settle_time(res, 1.0), [1.5, math.inf])
    np.testing.assert_array_equal(settle_time(res, 2.5), [0.0, math.inf])
    assert returns_to_posture(res, 1.0, within=1.5).tolist() == [True, False]
    assert returns_to_posture(res, 1.0, within=1.4).tolist() == [False, False]
    with pytest.raises(ValueError):
        returns_to_posture(res, 3.0, within=2.0)  # the result ends before the check could be made


@pytest.mark.parametrize("model", ["single", "double"])
@pytest.mark.parametrize("manoeuvre", [braking, combined])
def test_every_shipped_set_returns_to_its_posture_within_2_s(model: str, manoeuvre) -> None:
    sets = load_parameter_sets()[model]
    cfg = load_model_config(model=model)
    res = Stepper([cfg.with_parameters(ps) for ps in sets.values()]).run(manoeuvre(severity_g=1.1, length=7.0))
    end = 1.0 + 2.0 + 0.3  # onset + duration (+ braking's release ramp)
    late = {n for n, ok in zip(sets, returns_to_posture(res, end)) if not ok}
    slow = {n for n in sets if (model, n) in SLOW_TO_RETURN}  # known, with the reason (helpers.py)
    assert late == slow, dict(zip(sets, settle_time(res, end)))


def test_docs_name_every_shipped_set_that_gravity_would_topple() -> None:
    # docs/model.md lists the sets whose springs alone do not hold the torso, and says why
    text = (REPO / "docs" / "model.md").read_text(encoding="utf-8")
    line = next(ln for ln in text.splitlines() if ln.startswith("Sets that do not hold the torso without the belt:"))
    documented = set(re.findall(r"\b[SD][A-G]\b", line))
    weak = {name for model, sets in load_parameter_sets().items() for name, ps in sets.items()
            if not posture_stiffness(load_model_config(model=model).with_parameters(ps)).holds}
    assert documented == weak
