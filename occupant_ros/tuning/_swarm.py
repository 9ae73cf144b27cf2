"""Particle swarm optimisation with Clerc's constriction factor [thesis §2.6, Eq. 2.27-2.30].

Generic and vectorised: pure numpy, no model import. The objective receives the
positions of the whole swarm at once, shape (particles, dimensions), and returns
one value per particle, so the caller can evaluate a swarm in one batched
simulation. Minimisation. Non-finite objective values count as +inf (the
particle never becomes a best).

Two ways to drive it:

* :func:`minimise` for a single swarm and a callable objective;
* :class:`Swarm` (ask/tell) when several swarms are advanced in lockstep and
  evaluated together (the tuning runs 7 target swarms in one batch).

Choices (docs/tuning.md):

* ``iterations`` counts swarm evaluations including the initial one, so a
  50 x 40 run is 2,000 objective evaluations, as in the thesis [§3.4.1].
* Vmax = ``vmax_fraction`` x (upper - lower) per dimension; default 0.2, the
  upper end of the 10-20 % rule [thesis §2.6.2]. The constriction rule of thumb
  (Vmax = dynamic range, [thesis §2.6.3]) is ``vmax_fraction=1.0``.
* Bounds: a position that leaves [lower, upper] is clipped onto the bound and
  that velocity component is set to zero, so the particle does not keep
  pushing through the wall and is free to turn back at the next update.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import TuningError, quote

C1_CONSTRICTION = 2.05  # [thesis §2.6.3]: c1 = c2 = 2.05 with Clerc's constriction factor
C2_CONSTRICTION = 2.05
VMAX_FRACTION = 0.2  # [thesis §2.6.2]: Vmax is usually 10-20 % of the dynamic range


def constriction_factor(c1: float = C1_CONSTRICTION, c2: float = C2_CONSTRICTION) -> float:
    """Clerc's chi = 2 / |2 - phi - sqrt(phi^2 - 4 phi)|, phi = c1 + c2 > 4 (0.7298 for 2.05 + 2.05).

    The thesis prints Eq. 2.30 as ``2 - phi sqrt(phi^2 - 4 phi)`` (a lost minus);
    the Clerc/Eberhart-Shi form used here is the one that gives 0.7298.
    """
    phi = c1 + c2
    if not (math.isfinite(phi) and phi > 4.0):
        raise TuningError(f"constriction needs c1 + c2 > 4, got {quote(phi)}")
    return 2.0 / abs(2.0 - phi - math.sqrt(phi * phi - 4.0 * phi))


@dataclass(frozen=True)
class SwarmSettings:
    particles: int = 50
    iterations: int = 40
    c1: float = C1_CONSTRICTION
    c2: float = C2_CONSTRICTION
    vmax_fraction: float = VMAX_FRACTION

    def __post_init__(self) -> None:
        if isinstance(self.particles, bool) or not isinstance(self.particles, int) or self.particles < 2:
            raise TuningError(f"particles must be an integer >= 2, got {quote(self.particles)}")
        if isinstance(self.iterations, bool) or not isinstance(self.iterations, int) or self.iterations < 1:
            raise TuningError(f"iterations must be an integer >= 1, got {quote(self.iterations)}")
        if not (math.isfinite(self.vmax_fraction) and 0.0 < self.vmax_fraction <= 1.0):
            raise TuningError(f"vmax_fraction must be in (0, 1], got {quote(self.vmax_fraction)}")
        constriction_factor(self.c1, self.c2)

    @property
    def chi(self) -> float:
        return constriction_factor(self.c1, self.c2)


@dataclass
class PSOResult:
    best_position: np.ndarray  # (D,)
    best_value: float
    initial_best_value: float  # best of the initial swarm
    history: np.ndarray  # (iterations,) best value so far after each evaluation
    evaluations: int
    best_values: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))  # (P,) personal bests


def _bounds(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = np.asarray(lower, dtype=float).ravel()
    hi = np.asarray(upper, dtype=float).ravel()
    if lo.shape != hi.shape or lo.size == 0:
        raise TuningError("lower and upper bounds need the same, non-zero length")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise TuningError("bounds must be finite with upper > lower in every dimension")
    return lo, hi


class Swarm:
    """One swarm, ask/tell: read :attr:`positions`, evaluate them, pass the values to :meth:`tell`."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, settings: SwarmSettings,
                 rng: np.random.Generator | int | None = None) -> None:
        self.lower, self.upper = _bounds(lower, upper)
        self.settings = settings
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        p, d = settings.particles, self.lower.size
        self.vmax = settings.vmax_fraction * (self.upper - self.lower)
        # step 1 [thesis §2.6.2]: random positions in the search space, random velocities within Vmax
        self.positions = self.lower + self.rng.random((p, d)) * (self.upper - self.lower)
        self.velocities = (2.0 * self.rng.random((p, d)) - 1.0) * self.vmax
        self.pbest = self.positions.copy()
        self.pbest_values = np.full(p, np.inf)
        self.gbest = self.positions[0].copy()
        self.gbest_value = math.inf
        self.evaluations = 0
        self.history: list[float] = []
        self.initial_best_value = math.inf

    @property
    def done(self) -> bool:
        return len(self.history) >= self.settings.iterations

    def tell(self, values: np.ndarray) -> None:
        """Record the objective at the current positions, then move the swarm (unless done)."""
        if self.done:
            raise TuningError("the swarm has used all its iterations")
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape != (self.settings.particles,):
            raise TuningError(f"expected {self.settings.particles} objective values, got {v.size}")
        v = np.where(np.isfinite(v), v, np.inf)
        # steps 3-4: personal and global bests
        better = v < self.pbest_values
        self.pbest[better] = self.positions[better]
        self.pbest_values[better] = v[better]
        i = int(np.argmin(self.pbest_values))
        if self.pbest_values[i] < self.gbest_value:
            self.gbest_value = float(self.pbest_values[i])
            self.gbest = self.pbest[i].copy()
        self.evaluations += v.size
        if not self.history:
            self.initial_best_value = self.gbest_value
        self.history.append(self.gbest_value)
        if not self.done:
            self._move()

    def _move(self) -> None:
        s = self.settings
        shape = self.positions.shape
        r1 = self.rng.random(shape)
        r2 = self.rng.random(shape)
        # Eq. 2.29 (constricted velocity), clamped to Vmax; Eq. 2.28 (position)
        vel = s.chi * (self.velocities + s.c1 * r1 * (self.pbest - self.positions)
                       + s.c2 * r2 * (self.gbest - self.positions))
        vel = np.clip(vel, -self.vmax, self.vmax)
        pos = self.positions + vel
        outside = (pos < self.lower) | (pos > self.upper)
        self.positions = np.clip(pos, self.lower, self.upper)
        vel[outside] = 0.0
        self.velocities = vel

    def result(self) -> PSOResult:
        return PSOResult(
            best_position=self.gbest.copy(), best_value=self.gbest_value,
            initial_best_value=self.initial_best_value, history=np.array(self.history),
            evaluations=self.evaluations, best_values=self.pbest_values.copy(),
        )


def minimise(
    objective: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    settings: SwarmSettings | None = None,
    seed: int | None = None,
    callback: Callable[[int, Swarm], None] | None = None,
) -> PSOResult:
    """Minimise ``objective`` ((P, D) -> (P,)) over the box [lower, upper].

    ``callback(iteration, swarm)`` runs after each evaluation (iteration from 1),
    e.g. for progress output. Same seed, same settings -> same result.
    """
    swarm = Swarm(lower, upper, settings or SwarmSettings(), rng=seed)
    while not swarm.done:
        swarm.tell(objective(swarm.positions.copy()))
        if callback is not None:
            callback(len(swarm.history), swarm)
    return swarm.result()
