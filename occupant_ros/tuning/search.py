"""`occupant tune`: fit parameter sets to recordings by particle swarm optimisation [thesis §3.4].

Each PSO iteration evaluates every particle of every target swarm in ONE
batched simulation per recording (Stepper over all lanes, the recording's
vehicle samples shared by the lanes); the objective (occupant_ros.tuning._objective)
then scores each lane against its target's reference on a common time grid.

Targets (docs/tuning.md):
  mean        one set per model, fitted to the corridor mean (named SM / DM);
  corridor    7 traces spread across the corridor from its inner (small
              excursion) to its outer bound -> 7 sets SA..SG / DA..DG, stiff to compliant;
  volunteers  one set per /volunteer/<id>/ run, then 7 selected by spread of
              head excursion among those fitting better than the median.

The result is merged into the base parameter-set file (--output if it exists,
else the shipped config/parameter_sets.yaml) by occupant_ros.tuning._sets_file.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import MODELS, PARAMETER_KEYS, parameter_set_from_values
from ..errors import ConfigError, OccupantError, TuningError, is_finite_number, quote
from ..evaluation import interpolate
from ..model import EquilibriumError, ModelConfig, Stepper
from ._objective import CHANNELS, THESIS_WEIGHTS, ObjectiveValue, evaluate, renormalised_weights
from ._recordings import TuningRecording
from ._result import TunedSet, TuningResult
from ._swarm import Swarm, SwarmSettings

TARGETS = ("mean", "corridor", "volunteers")
FAMILY_SIZE = 7
FAMILY_LETTERS = "ABCDEFG"
MODEL_PREFIX = {"single": "S", "double": "D"}
OUTPUT_ROUND_DIGITS = 6  # significant digits of the tuned values in the YAML


# --------------------------------------------------------------------------- targets
@dataclass(frozen=True)
class Target:
    """One fit: a reference per recording (channel -> (n,) on that recording's grid)."""

    label: str  # e.g. 'corridor 3/6', 'mean', 'volunteer P07'
    references: tuple[dict[str, np.ndarray], ...]


def corridor_fraction_traces(rec: TuningRecording, j: int, n: int = FAMILY_SIZE) -> dict[str, np.ndarray]:
    """target_j = inner + j/(n-1) (outer - inner), per channel (inner = lower bound where the mean is > 0)."""
    f = j / (n - 1)
    return {ch: rec.inner[ch] + f * (rec.outer[ch] - rec.inner[ch]) for ch in rec.mean}


def build_targets(recordings: Sequence[TuningRecording], target: str) -> list[Target]:
    if target == "mean":
        return [Target("mean", tuple(dict(r.mean) for r in recordings))]
    if target == "corridor":
        return [
            Target(f"corridor {j}/{FAMILY_SIZE - 1}", tuple(corridor_fraction_traces(r, j) for r in recordings))
            for j in range(FAMILY_SIZE)
        ]
    out: list[Target] = []
    for k, r in enumerate(recordings):
        for vid, chans in r.volunteers.items():
            refs = tuple(chans if i == k else {} for i in range(len(recordings)))
            label = f"volunteer {vid}" if len(recordings) == 1 else f"volunteer {r.path.stem}/{vid}"
            out.append(Target(label, refs))
    if not out:
        raise TuningError("--target volunteers: no recording has /volunteer/<id>/*_displacement runs")
    return out


# --------------------------------------------------------------------------- evaluation
def batched_stepper(configs: list[ModelConfig]) -> tuple[Stepper | None, np.ndarray]:
    """Stepper over the configs with a static equilibrium, and the mask of those (others are penalised)."""
    try:
        return Stepper(configs), np.ones(len(configs), dtype=bool)
    except EquilibriumError:
        pass
    ok = np.zeros(len(configs), dtype=bool)
    for i, c in enumerate(configs):  # find the offending ones only now: the batch constructor raised
        try:
            Stepper([c])
            ok[i] = True
        except EquilibriumError:
            pass
    good = [c for c, k in zip(configs, ok) if k]
    return (Stepper(good) if good else None), ok


def simulate_on_grid(rec: TuningRecording, model: str, keys: tuple[str, ...], positions: np.ndarray,
                     ) -> dict[str, np.ndarray]:
    """Run all positions (L, D) through the recording in one batched Stepper; channel -> (L, n) on rec.grid.

    Lanes without a static equilibrium or that diverge get NaN (-> +inf objective).
    """
    base = rec.configs[model]
    configs = [
        base.with_parameters(parameter_set_from_values(model, f"p{i}", dict(zip(keys, map(float, row)))))
        for i, row in enumerate(positions)
    ]
    stepper, ok = batched_stepper(configs)
    L, n = positions.shape[0], rec.grid.size
    out = {ch: np.full((L, n), np.nan) for ch in CHANNELS}
    if stepper is None:
        return out
    last = int(np.searchsorted(rec.samples[:, 0], rec.grid[-1], side="left")) + 1  # no need to run past the grid
    res = stepper.run(rec.samples[:min(last + 1, rec.samples.shape[0])])
    bad = res.diverged.any(axis=1)
    traces = {
        "head_x": res.head[..., 0], "head_y": res.head[..., 1], "t1_x": res.t1[..., 0], "t1_y": res.t1[..., 1],
        "belt_force": res.belt_force,
    }
    for ch, v in traces.items():
        g = interpolate(res.t, v, rec.grid)
        g[bad] = np.nan
        out[ch][ok] = g
    return out


def _score(target: Target, sims: Sequence[dict[str, np.ndarray]], lanes: slice,
           weights: dict[tuple[str, str], float]) -> tuple[np.ndarray, list[ObjectiveValue]]:
    """Mean objective over the recordings that hold this target's references."""
    values: list[ObjectiveValue] = []
    for refs, sim in zip(target.references, sims):
        if refs:
            values.append(evaluate({ch: v[lanes] for ch, v in sim.items()}, refs, weights))
    return np.mean([v.total for v in values], axis=0), values


# --------------------------------------------------------------------------- tuning
def search_bounds(tree: Any, model: str) -> dict[str, tuple[float, float]]:
    """The `bounds` section for the model [thesis Tables 3.2/3.3], validated."""
    raw = tree.get("bounds", {}).get(model) if isinstance(tree, dict) and isinstance(tree.get("bounds"), dict) else None
    if not isinstance(raw, dict):
        raise ConfigError(f"parameter sets: bounds.{model}: missing")
    out: dict[str, tuple[float, float]] = {}
    for key in PARAMETER_KEYS[model]:
        b = raw.get(key)
        if not (isinstance(b, list) and len(b) == 2 and all(is_finite_number(v) for v in b) and 0 <= b[0] < b[1]):
            raise ConfigError(f"parameter sets: bounds.{model}.{key}: expected [min, max] with 0 <= min < max")
        out[key] = (float(b[0]), float(b[1]))
    return out


def objective_weights(model: str, recordings: Sequence[TuningRecording], target: str,
                      ) -> tuple[dict[tuple[str, str], float], dict[str, str]]:
    """Thesis weights renormalised over the channels every recording has; dropped channel -> reason."""
    weights = THESIS_WEIGHTS[model]
    wanted = {ch for ch, _ in weights}
    dropped: dict[str, str] = {}
    for ch in sorted(wanted):
        for r in recordings:
            have = any(ch in v for v in r.volunteers.values()) if target == "volunteers" else ch in r.mean
            if not have:
                why = r.missing.get(ch, "no reference") if target != "volunteers" else "no volunteer trace"
                dropped.setdefault(ch, f"{why} in {r.path.name}")
    try:
        used = renormalised_weights(weights, wanted - set(dropped))
    except OccupantError:
        raise TuningError(f"no {model}-pendulum objective channel ({', '.join(sorted(wanted))}) has a reference "
                          f"in every recording") from None
    return used, dropped


def _set_names(model: str, target: str, count: int) -> list[str]:
    p = MODEL_PREFIX[model]
    if target == "mean":
        return [f"{p}M"]
    return [f"{p}{FAMILY_LETTERS[i]}" if count <= FAMILY_SIZE else f"{p}{i:02d}" for i in range(count)]


def tune(recordings: Sequence[TuningRecording], model: str, target: str, settings: SwarmSettings, seed: int,
         bounds: dict[str, tuple[float, float]], log: Callable[[str], None] = lambda _m: None) -> TuningResult:
    """Run the PSO for every target in lockstep (one batched simulation per recording per iteration)."""
    if model not in MODELS:
        raise TuningError(f"model {quote(model)} is not one of {', '.join(MODELS)}")
    if target not in TARGETS:
        raise TuningError(f"target {quote(target)} is not one of {', '.join(TARGETS)}")
    if not recordings:
        raise TuningError("no recordings given")
    started = time.monotonic()
    keys = PARAMETER_KEYS[model]
    lo = np.array([bounds[k][0] for k in keys])
    hi = np.array([bounds[k][1] for k in keys])
    targets = build_targets(recordings, target)
    weights, dropped = objective_weights(model, recordings, target)
    for ch, why in dropped.items():
        log(f"{ch}: {why} -> dropped from the objective")
    log("objective weights (renormalised to sum 1): "
        + ", ".join(f"{ch} {term} {w:.3f}" for (ch, term), w in sorted(weights.items())))
    streams = np.random.SeedSequence(seed).spawn(len(targets))
    swarms = [Swarm(lo, hi, settings, rng=np.random.default_rng(s)) for s in streams]
    P = settings.particles
    for it in range(1, settings.iterations + 1):
        positions = np.concatenate([s.positions for s in swarms])
        sims = [simulate_on_grid(r, model, keys, positions) for r in recordings]
        for k, (tg, sw) in enumerate(zip(targets, swarms)):
            total, _ = _score(tg, sims, slice(k * P, (k + 1) * P), weights)
            sw.tell(total)
        best = " ".join(f"{sw.gbest_value:.4f}" for sw in swarms)
        log(f"iteration {it}/{settings.iterations}: best objective {best} ({time.monotonic() - started:.1f} s)")

    # final evaluation of each best position: per-channel RMSE and the excursion for ordering/selection
    best_pos = np.array([sw.gbest for sw in swarms])
    sims = [simulate_on_grid(r, model, keys, best_pos) for r in recordings]
    tuned: list[TunedSet] = []
    for k, (tg, sw) in enumerate(zip(targets, swarms)):
        total, vals = _score(tg, sims, slice(k, k + 1), weights)
        rm = {ch: float(np.mean([v.time_rmse[ch][0] for v in vals if ch in v.time_rmse]))
              for ch in CHANNELS if any(ch in v.time_rmse for v in vals)}
        srm = {ch: float(np.mean([v.spectrum_rmse[ch][0] for v in vals if ch in v.spectrum_rmse]))
               for ch in CHANNELS if any(ch in v.spectrum_rmse for v in vals)}
        peak = float(np.nanmax(np.abs(sims[0]["head_x"][k]))) if np.any(np.isfinite(sims[0]["head_x"][k])) else math.nan
        tuned.append(TunedSet(
            name="", values={key: _rounded(float(v), bounds[key]) for key, v in zip(keys, sw.gbest)},
            target=tg.label, objective=float(sw.gbest_value), initial_best=float(sw.initial_best_value),
            rmse=rm, spectrum_rmse=srm, peak_head_x_m=peak,
        ))
    candidates = len(tuned)
    if target == "volunteers":
        tuned = select_family(tuned)
    for ts, name in zip(tuned, _set_names(model, target, len(tuned))):
        ts.name = name
    if not all(math.isfinite(t.objective) for t in tuned):
        bad = [t.target for t in tuned if not math.isfinite(t.objective)]
        raise TuningError(f"no particle produced a finite objective for {', '.join(bad)} "
                          f"(every lane diverged or had no equilibrium)")
    return TuningResult(
        model=model, target=target, seed=seed, settings=settings, bounds=bounds, recordings=list(recordings),
        weights=weights, dropped=dropped, sets=tuned, candidates=candidates,
        seconds=time.monotonic() - started, history=[list(sw.history) for sw in swarms],
    )


def _rounded(v: float, bound: tuple[float, float]) -> float:
    return min(max(float(f"{v:.{OUTPUT_ROUND_DIGITS}g}"), bound[0]), bound[1])


def select_family(candidates: list[TunedSet], size: int = FAMILY_SIZE) -> list[TunedSet]:
    """The thesis's two criteria [thesis §3.4.3], made concrete.

    (2) capture of dynamics: keep the sets whose objective is at most the median;
    (1) span of the stiffness spectrum: among them, sorted by peak head x
    excursion, take `size` evenly spread ranks (both extremes included).
    With fewer good sets than `size`, the next best by objective fill up.
    Returned ordered stiff (smallest excursion) to compliant.
    """
    finite = [c for c in candidates if math.isfinite(c.objective) and math.isfinite(c.peak_head_x_m)]
    if len(finite) <= size:
        return sorted(finite, key=lambda c: c.peak_head_x_m)
    median = float(np.median([c.objective for c in finite]))
    pool = [c for c in finite if c.objective <= median]
    if len(pool) < size:
        rest = sorted((c for c in finite if c not in pool), key=lambda c: c.objective)
        pool += rest[: size - len(pool)]
    pool.sort(key=lambda c: c.peak_head_x_m)
    picks = sorted({int(round(i)) for i in np.linspace(0, len(pool) - 1, size)})
    return [pool[i] for i in picks]
