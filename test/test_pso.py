"""PSO with Clerc's constriction factor [thesis §2.6]: Booth minimum, determinism, bounds, chi."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.errors import OccupantError, TuningError
from occupant_ros.tuning._swarm import Swarm, SwarmSettings, constriction_factor, minimise


def booth(x: np.ndarray) -> np.ndarray:
    """Eq. 2.31, minimum 0 at (1, 3)."""
    return (x[:, 0] + 2 * x[:, 1] - 7) ** 2 + (2 * x[:, 0] + x[:, 1] - 5) ** 2


LO, HI = np.array([-10.0, -10.0]), np.array([10.0, 10.0])  # thesis §2.6.4 search space


def test_constriction_factor_is_clercs_value() -> None:
    assert constriction_factor(2.05, 2.05) == pytest.approx(0.72984, abs=1e-5)
    assert SwarmSettings().chi == pytest.approx(0.72984, abs=1e-5)
    with pytest.raises(TuningError):
        constriction_factor(2.0, 2.0)  # phi = 4: no real constriction


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_finds_the_booth_minimum(seed: int) -> None:
    res = minimise(booth, LO, HI, SwarmSettings(particles=20, iterations=60), seed=seed)
    assert res.best_position == pytest.approx([1.0, 3.0], abs=1e-2)
    assert res.best_value < 1e-3
    assert res.evaluations == 20 * 60
    assert res.best_value < res.initial_best_value  # the swarm improved on its random start


def test_history_never_gets_worse() -> None:
    res = minimise(booth, LO, HI, SwarmSettings(particles=10, iterations=30), seed=7)
    assert res.history.shape == (30,)
    assert np.all(np.diff(res.history) <= 0)
    assert res.history[0] == res.initial_best_value and res.history[-1] == res.best_value


def test_same_seed_same_result_and_other_seed_differs() -> None:
    s = SwarmSettings(particles=8, iterations=10)
    a = minimise(booth, LO, HI, s, seed=42)
    b = minimise(booth, LO, HI, s, seed=42)
    c = minimise(booth, LO, HI, s, seed=43)
    assert np.array_equal(a.best_position, b.best_position) and np.array_equal(a.history, b.history)
    assert not np.array_equal(a.best_position, c.best_position)


@given(
    lo=st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=4),
    width=st.floats(1e-3, 1e3),
    shift=st.floats(-50.0, 50.0),
    seed=st.integers(0, 2**32 - 1),
    vmax=st.floats(0.01, 1.0),
)
def test_positions_never_leave_the_bounds(lo: list[float], width: float, shift: float, seed: int, vmax: float) -> None:
    lower = np.array(lo)
    upper = lower + width
    centre = lower + shift * width  # often outside the box: the swarm presses against a wall

    seen: list[np.ndarray] = []

    def f(x: np.ndarray) -> np.ndarray:
        seen.append(x.copy())
        return np.sum((x - centre) ** 2, axis=1)

    res = minimise(f, lower, upper, SwarmSettings(particles=6, iterations=8, vmax_fraction=vmax), seed=seed)
    allx = np.concatenate(seen)
    assert np.all(allx >= lower) and np.all(allx <= upper)
    assert np.all(res.best_position >= lower) and np.all(res.best_position <= upper)


def test_velocity_is_clamped_and_zeroed_at_a_wall() -> None:
    sw = Swarm(LO, HI, SwarmSettings(particles=5, iterations=50, vmax_fraction=0.1), rng=3)
    for _ in range(20):
        # objective pulls everything toward x = +inf: particles pile up on the upper x bound
        sw.tell(-sw.positions[:, 0])
        assert np.all(np.abs(sw.velocities) <= sw.vmax + 1e-12)
        at_wall = sw.positions[:, 0] == HI[0]
        assert np.all(sw.velocities[at_wall, 0] <= 0.0 + 1e-12) or not at_wall.any()
    assert np.any(sw.positions[:, 0] == HI[0])


def test_non_finite_values_never_become_the_best() -> None:
    def f(x: np.ndarray) -> np.ndarray:
        v = booth(x)
        v[::2] = np.nan  # half the swarm "diverges"
        return v

    res = minimise(f, LO, HI, SwarmSettings(particles=6, iterations=5), seed=0)
    assert math.isfinite(res.best_value)


@pytest.mark.parametrize("kw", [dict(particles=1), dict(iterations=0), dict(vmax_fraction=0.0),
                                dict(vmax_fraction=1.5), dict(c1=1.0, c2=1.0)])
def test_bad_settings_are_refused(kw: dict) -> None:
    with pytest.raises(OccupantError):
        SwarmSettings(**kw)


def test_bad_bounds_and_values_are_refused() -> None:
    with pytest.raises(TuningError):
        Swarm(np.array([1.0]), np.array([1.0]), SwarmSettings())
    sw = Swarm(LO, HI, SwarmSettings(particles=3, iterations=1), rng=0)
    with pytest.raises(TuningError):
        sw.tell(np.zeros(4))
    sw.tell(np.zeros(3))
    with pytest.raises(TuningError):
        sw.tell(np.zeros(3))  # done
