"""`occupant tune`: fit parameter sets to recordings by particle swarm optimisation [S 3.4].

Each PSO iteration evaluates every particle of every target swarm in ONE
batched simulation per recording (Stepper over all lanes, the recording's
vehicle samples shared by the lanes); the objective (occupant_ros.objective)
then scores each lane against its target's reference on a common time grid.

Targets (docs/tuning.md):
  mean        one set per model, fitted to the corridor mean (named SM / DM);
  corridor    7 traces spread across the corridor from its inner (small
              excursion) to its outer bound -> 7 sets SA..SG / DA..DG, stiff to compliant;
  volunteers  one set per /volunteer/<id>/ run, then 7 selected by spread of
              head excursion among those fitting better than the median.

The result is merged into the base parameter-set file (--output if it exists,
else the shipped config/parameter_sets.yaml) by occupant_ros.parameter_sets_file.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .config import (
    MODELS, PARAMETER_KEYS, load_model_config, parameter_set_from_values,
)
from .errors import ConfigError, OccupantError, RecordingError
from .model import EquilibriumError, ModelConfig, Stepper
from .objective import (
    CHANNELS, THESIS_WEIGHTS, WINDOW_BEFORE_ONSET_S, ObjectiveValue, evaluate, renormalised_weights,
)
from .parameter_sets_file import merged_tree, read_base, write_parameter_sets
from .paths import config_dir
from .pso import Swarm, SwarmSettings
from .recording import open_recording, read_reference_channels, read_vehicle_samples
from .recording import convention as cv
from .replay import recording_overrides, reference_channels

TARGETS = ("mean", "corridor", "volunteers")
FAMILY_SIZE = 7
FAMILY_LETTERS = "ABCDEFG"
MODEL_PREFIX = {"single": "S", "double": "D"}
# The objective window starts this long before the manoeuvre onset [S 3.4.1 uses the whole trace;
# a short pre-onset stretch keeps the static posture in the fit without weighting idle seconds].
# Sign weight of the corridor spread: tanh(mean / (this x peak |mean|)) -> 0 where the mean is ~0.
SIGN_SOFTNESS = 0.05
OUTPUT_ROUND_DIGITS = 6  # significant digits of the tuned values in the YAML
_VOLUNTEER_TOPIC = re.compile(r"^/volunteer/([A-Za-z0-9_]+)/(head|t1)_displacement$")


class TuningError(OccupantError):
    """A tuning run cannot start or finish (bad options, nothing to fit against)."""


# --------------------------------------------------------------------------- CLI
def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="tuning recording(s) (dataset No. 2 in the thesis)")
    p.add_argument("--model", choices=MODELS, required=True, help="pendulum model to tune")
    p.add_argument("--particles", type=int, default=50, help="swarm size (default %(default)s, S 3.4.1)")
    p.add_argument("--iterations", type=int, default=40,
                   help="swarm evaluations incl. the initial one (default %(default)s, S 3.4.1)")
    p.add_argument("--seed", type=int, default=0, help="random seed; same seed -> same sets (default %(default)s)")
    p.add_argument("--target", choices=TARGETS, default="corridor",
                   help="what to fit: corridor mean, 7 traces across the corridor, or volunteer runs "
                        "(default %(default)s)")
    p.add_argument("--vmax-fraction", type=float, default=0.2,
                   help="velocity clamp as a fraction of each bound range (default %(default)s, S 2.6.2)")
    p.add_argument("--output", type=Path, required=True, metavar="SETS.yaml",
                   help="parameter-set file to write (merged into if it exists)")


def run(args: argparse.Namespace) -> int:
    settings = _settings(args.particles, args.iterations, args.vmax_fraction)
    out = Path(args.output)
    if not out.parent.is_dir():
        raise TuningError(f"--output {out}: directory {out.parent} does not exist")
    if out.is_dir():
        raise TuningError(f"--output {out}: is a directory")

    def log(msg: str) -> None:
        print(f"occupant tune: {msg}", file=sys.stderr, flush=True)

    base_path = out if out.exists() else config_dir() / "parameter_sets.yaml"
    base_tree = read_base(base_path)
    bounds = search_bounds(base_tree, args.model)
    recordings = [load_recording(p) for p in args.bags]
    result = tune(recordings, args.model, args.target, settings, args.seed, bounds, log=log)
    tree = merged_tree(base_tree, result, base_path)
    write_parameter_sets(out, tree)
    log(f"wrote {len(result.sets)} {args.model} set(s) ({', '.join(s.name for s in result.sets)}) to {out}")
    return 0


def _settings(particles: Any, iterations: Any, vmax_fraction: Any) -> SwarmSettings:
    if not isinstance(particles, int) or particles < 2:
        raise TuningError(f"--particles must be at least 2, got {particles!r}")
    if not isinstance(iterations, int) or iterations < 1:
        raise TuningError(f"--iterations must be at least 1, got {iterations!r}")
    if not (isinstance(vmax_fraction, float) and math.isfinite(vmax_fraction) and 0 < vmax_fraction <= 1):
        raise TuningError(f"--vmax-fraction must be in (0, 1], got {vmax_fraction!r}")
    return SwarmSettings(particles=particles, iterations=iterations, vmax_fraction=vmax_fraction)


# --------------------------------------------------------------------------- recordings
@dataclass
class TuningRecording:
    """One recording prepared for tuning: inputs, reference traces on the objective grid."""

    path: Path
    sha256: str
    configs: dict[str, ModelConfig]  # model -> recording's belt/occupant/sensor position, default set
    samples: np.ndarray  # (T, 6), t relative to the first IMU stamp
    grid: np.ndarray  # (n,) uniform objective grid [s], onset - 0.5 s .. end of the references
    mean: dict[str, np.ndarray]  # channel -> (n,) corridor mean on the grid
    inner: dict[str, np.ndarray]  # channel -> (n,) corridor bound nearer zero (stiff end)
    outer: dict[str, np.ndarray]  # channel -> (n,) bound farther from zero (compliant end)
    volunteers: dict[str, dict[str, np.ndarray]]  # id -> channel -> (n,)
    missing: dict[str, str] = field(default_factory=dict)  # channel -> why there is no reference


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read: {exc.strerror}") from None
    return h.hexdigest()


def _on_grid(t: np.ndarray, v: np.ndarray, grid: np.ndarray) -> np.ndarray | None:
    """Linear interpolation of the finite samples onto the grid; None unless they cover the whole grid."""
    ok = np.isfinite(t) & np.isfinite(v)
    if ok.sum() < 2:
        return None
    t, v = t[ok], v[ok]
    step = grid[1] - grid[0] if grid.size > 1 else 0.0
    if t[0] > grid[0] + 0.5 * step or t[-1] < grid[-1] - 0.5 * step:
        return None  # no extrapolation: the reference does not span the window
    return np.interp(grid, t, v)


def load_recording(path: Path) -> TuningRecording:
    """Read a recording's vehicle samples and reference channels (RecordingError/TuningError if unusable)."""
    path = Path(path)
    with open_recording(path) as rec:
        meta = rec.metadata
        topics = rec.topics()
        rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
        raw = read_reference_channels(rec)
        samples = np.array(list(read_vehicle_samples(rec)), dtype=float).reshape(-1, 6)
    if samples.shape[0] < 2:
        raise TuningError(f"{path}: {cv.IMU_TOPIC} has fewer than 2 samples")
    t0 = float(samples[0, 0])
    samples[:, 0] -= t0
    channels = {c.name: c for c in reference_channels(raw, t0)}
    vol_raw: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for topic, (t, xyz) in raw.items():
        m = _VOLUNTEER_TOPIC.match(topic)
        if m:
            order = np.argsort(t, kind="stable")
            for axis, c in (("x", 0), ("y", 1)):
                vol_raw.setdefault(m.group(1), {})[f"{m.group(2)}_{axis}"] = (t[order] - t0, xyz[order, c])
    times = [c.t for c in channels.values()] + [tv[0] for v in vol_raw.values() for tv in v.values()]
    if not times:
        raise TuningError(f"{path}: no reference channels (/reference/* or /volunteer/*) to tune against")
    ref_t = np.concatenate(times)
    steps = np.diff(np.sort(np.unique(ref_t)))
    dt = float(np.median(steps)) if steps.size else 0.0
    start = max(float(meta.onset_s) - WINDOW_BEFORE_ONSET_S, float(samples[0, 0]), float(ref_t.min()))
    end = min(float(ref_t.max()), float(samples[-1, 0]))
    if not dt > 0 or end - start < 4 * dt:
        raise TuningError(f"{path}: reference channels span too little time after the onset to tune against")
    grid = start + dt * np.arange(int(math.floor((end - start) / dt + 1e-9)) + 1)
    mean: dict[str, np.ndarray] = {}
    inner: dict[str, np.ndarray] = {}
    outer: dict[str, np.ndarray] = {}
    missing: dict[str, str] = {}
    for name in CHANNELS:
        ch = channels.get(name)
        g = None if ch is None else _on_grid(ch.t, ch.mean, grid)
        if g is None:
            missing[name] = "no reference topic" if ch is None else "reference does not cover the window"
            continue
        mean[name] = g
        lo = None if ch.lower is None else _on_grid(ch.t, ch.lower, grid)
        hi = None if ch.upper is None else _on_grid(ch.t, ch.upper, grid)
        if lo is None or hi is None:
            inner[name] = outer[name] = g  # no corridor: every corridor target is the mean
            continue
        # Bound nearer zero = smaller excursion. Per sample, by the sign of the mean, smoothed by tanh so
        # the targets stay continuous where the mean crosses zero (there they collapse onto the mean).
        peak = max(float(np.max(np.abs(g))), 1e-12)
        s = np.tanh(g / (SIGN_SOFTNESS * peak))
        half = 0.5 * (hi - lo)
        centre = 0.5 * (hi + lo)
        inner[name] = centre - s * half
        outer[name] = centre + s * half
    volunteers: dict[str, dict[str, np.ndarray]] = {}
    for vid, chans in sorted(vol_raw.items()):
        on = {n: _on_grid(t, v, grid) for n, (t, v) in chans.items()}
        on = {n: v for n, v in on.items() if v is not None}
        if on:
            volunteers[vid] = on
    if not mean and not volunteers:
        raise TuningError(f"{path}: the reference channels hold no finite values over the tuning window")
    overrides = recording_overrides(meta, has_err_topic=topics.get(cv.ERR_TOPIC) == cv.BOOL_TYPE)
    model_cfgs = {m: load_model_config(model=m, occupant=meta.occupant, belt=meta.belt, overrides=overrides)
                  for m in MODELS}
    return TuningRecording(
        path=path, sha256=_sha256(path), configs=model_cfgs, samples=samples, grid=grid,
        mean=mean, inner=inner, outer=outer, volunteers=volunteers, missing=missing,
    )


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
def _batched_stepper(configs: list[ModelConfig]) -> tuple[Stepper | None, np.ndarray]:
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


def _resample(t_src: np.ndarray, values: np.ndarray, t_dst: np.ndarray) -> np.ndarray:
    """Linear interpolation of (N, T) lanes sampled at t_src onto t_dst, all lanes at once."""
    idx = np.clip(np.searchsorted(t_src, t_dst, side="right") - 1, 0, t_src.size - 2)
    w = (t_dst - t_src[idx]) / (t_src[idx + 1] - t_src[idx])
    return values[:, idx] * (1.0 - w) + values[:, idx + 1] * w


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
    stepper, ok = _batched_stepper(configs)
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
        g = _resample(res.t, v, rec.grid)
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
@dataclass
class TunedSet:
    name: str
    values: dict[str, float]
    target: str
    objective: float
    initial_best: float
    rmse: dict[str, float]  # channel -> time-trace RMSE [m or N], mean over recordings
    spectrum_rmse: dict[str, float]
    peak_head_x_m: float  # max |head x| of the tuned set on the first recording's grid


@dataclass
class TuningResult:
    model: str
    target: str
    seed: int
    settings: SwarmSettings
    bounds: dict[str, tuple[float, float]]
    recordings: list[TuningRecording]
    weights: dict[tuple[str, str], float]  # renormalised, as used
    dropped: dict[str, str]  # channel -> reason
    sets: list[TunedSet]
    candidates: int  # sets tuned before selection (volunteers), else len(sets)
    seconds: float
    history: list[list[float]]  # per target, best-so-far per iteration


def search_bounds(tree: Any, model: str) -> dict[str, tuple[float, float]]:
    """The `bounds` section for the model [S Tables 3.2/3.3], validated."""
    raw = tree.get("bounds", {}).get(model) if isinstance(tree, dict) and isinstance(tree.get("bounds"), dict) else None
    if not isinstance(raw, dict):
        raise ConfigError(f"parameter sets: bounds.{model}: missing")
    out: dict[str, tuple[float, float]] = {}
    for key in PARAMETER_KEYS[model]:
        b = raw.get(key)
        if not (isinstance(b, list) and len(b) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                          and math.isfinite(v) for v in b) and 0 <= b[0] < b[1]):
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
        raise TuningError(f"model {model!r} is not one of {', '.join(MODELS)}")
    if target not in TARGETS:
        raise TuningError(f"target {target!r} is not one of {', '.join(TARGETS)}")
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
    """The thesis's two criteria [S 3.4.3], made concrete.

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
