"""Joint calibration of a family against published figures and recording corridors.

One particle of the swarm [thesis §2.6] is a whole family:

* the restraint characteristics the family shares (film-spool slack, a scale
  on the belt's force-elongation table, arm stiffness and damping), and
* the muscle parameters of its stiff end (set A) and compliant end (set G).

Set j (j = 0..6, A..G) takes each muscle parameter geometrically between the
ends, v_j = v_A^(1 - f_j) v_G^(f_j), f_j = j / 6, so the seven sets span the
volunteer spread from the inner to the outer corridor as the thesis's family
does [thesis §3.4.3], and set j is scored against the corridor trace at fraction f_j
of every trace target (inner bound for A, outer for G).

Objective of a particle (minimised):

    F = sum_f w_f |median_j m_fj - v_f| / v_f / sum_f w_f        published figures
      + sum_r w_r mean_j J_rj / sum_r w_r                        trace corridors

m_fj is set j's value of figure f (ratios: the ratio of the family medians),
J_rj the thesis objective [thesis §3.4.1, Tables 3.4/3.5] of set j against its
corridor trace on recording r. A lane without static equilibrium, that
diverges, or whose set does not hold the torso up by its muscles alone
(model.posture_stiffness) makes the particle +inf.

Every particle of an iteration runs in one batched Stepper per manoeuvre
(lanes = particles x 7).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..config import PARAMETER_KEYS, load_model_config, parameter_set_from_values
from ..errors import OccupantError
from ..model import ModelConfig, gravity_stiffness, posture_stiffness
from ..model import manoeuvres as mv
from ..model.params import anchors, unit_vector
from ._objective import THESIS_WEIGHTS, evaluate
from ._recordings import TuningRecording, load_recording
from ._swarm import Swarm, SwarmSettings
from .search import FAMILY_LETTERS, FAMILY_SIZE, batched_stepper, corridor_fraction_traces
from .targets import Figure, Manoeuvre, Targets

FLAT_REFERENCE = {"head_x": 0.005, "head_y": 0.005, "t1_x": 0.005, "t1_y": 0.005, "belt_force": 5.0}  # [m], [N]
# The search integrates at this step and samples the built-in manoeuvres at it (the shipped
# numerics.dt is 1 ms): figures differ by < 0.1 mm (test_calibration.py), the search runs ~3x faster.
SEARCH_DT = 0.004  # [s]
ONSET = 0.5  # [s] manoeuvre onset in the built-in runs (after the longest ERR lead)
PEAK_TAIL = 0.5  # [s] braking: run this long past the end of the hold
# What the calibration fits of the restraint and the driver's arms. The belt's force-elongation
# characteristic is not among them: it comes from restraint evidence (docs/model.md, "Belt
# characteristic"), so the occupant figures cannot bend it.
# The family also shares the torque limit of its torso muscles. The belt table itself follows
# from the chest's stiffness under the belt (belt_table), which the evidence pins to a range only.
RESTRAINT_KEYS = ("film_spool_slack", "chest_stiffness", "arms_stiffness", "arms_damping", "arms_force_limit",
                  "torso_torque_limit")
RESTRAINT_UNITS = {"film_spool_slack": "m", "chest_stiffness": "N/m", "arms_stiffness": "N/m", "arms_damping": "N*s/m",
                   "arms_force_limit": "N", "torso_torque_limit": "N*m"}
# The belt path's stiffness in series (docs/model.md, "Belt characteristic"): the webbing, 7 %
# strain at 11.1 kN (assumed typical polyester webbing; FMVSS 209 S4.2(c) allows up to 30 %),
# over the belt path plus the retractor-to-D-ring length (0.8 m, assumed), and the chest under
# the belt. The table is linear: force at BELT_TABLE_END of elongation.
WEBBING_EA = 11120.0 / 0.07  # [N]
RETRACTOR_WEBBING = 0.8  # [m]
BELT_TABLE_END = 0.1  # [m]
# search bounds (physical ranges, all assumed; docs/model.md)
RESTRAINT_BOUNDS = {
    # thesis §2.3: pay-out continues after locking until the spool is tight (no figure); 5-60 mm of belt
    # path covers a tightly wound to a loosely worn belt (clothing, webbing slack), assumed
    "film_spool_slack": (0.005, 0.06),  # [m]
    # quasi-static belt loading of the thorax, 10-25 N/mm (assumed range of the literature)
    "chest_stiffness": (10000.0, 25000.0),  # [N/m]
    "arms_stiffness": (500.0, 30000.0),  # [N/m]
    "arms_damping": (20.0, 2000.0),  # [N s/m]
    # bracing on the wheel: a few hundred N (seated pushing strength of the arms, assumed)
    "arms_force_limit": (50.0, 600.0),  # [N]
    # seated maximal trunk extension is about 910 N at the trunk pad (Kocjan & Sarabon 2014), some
    # 300-400 N*m about the hip; a braking response uses part of it (assumed bounds)
    "torso_torque_limit": (60.0, 400.0),  # [N*m]
}
# A set must hold the torso up by its muscles alone, with a margin: stiffness at least this many
# times gravity's destabilising stiffness about the initial posture (forward natural frequency
# about 0.8 Hz or more, docs/model.md "Sitting up").
GRAVITY_MARGIN = 2.5


@dataclass(frozen=True)
class SeverityRule:
    """A requirement on every set's braking response, not a published figure: the peak forward head
    excursion in passenger braking at `severity_g` over that at `reference_g` (the same pulse shape
    as the targets' passenger braking figure) is at most / at least `bound`."""

    name: str
    severity_g: float
    reference_g: float
    bound: float
    at_most: bool


# Below the retractor's 0.45 g lock only the muscles hold the torso, so gentle braking must move
# it far less than an emergency stop; and the excursion must grow with severity. Design
# requirements of the model (docs/validation/severity.md), checked per set; each weighs in the
# objective like SEVERITY_WEIGHT published figures (the hinge of its violation, mean over the sets),
# so that the search meets them where it can rather than trade them for a figure.
SEVERITY_RULES = (
    SeverityRule("gentle_braking_held", 0.3, 1.1, 0.35, at_most=True),
    SeverityRule("excursion_grows_with_severity", 1.1, 0.5, 1.6, at_most=False),
)
SEVERITY_POINT = "head"
SEVERITY_WEIGHT = 4.0


class CalibrationError(OccupantError):
    """A calibration cannot start or finish."""


# --------------------------------------------------------------------------- scenarios
def manoeuvre_end(m: Manoeuvre) -> float:
    """Time [s] from which the vehicle acceleration of manoeuvre m is zero again."""
    return ONSET + (2.0 * m.rise + m.hold if m.generator == "braking" else m.duration)


def manoeuvre_samples(m: Manoeuvre, dt: float = 0.001, after_end: float | None = None,
                      ) -> tuple[np.ndarray, float, float]:
    """Input samples (T, 6) of a built-in manoeuvre every dt [s], its ERR activation time [s]
    (NaN without ERR) and the end of its hold (braking) or manoeuvre [s].

    The samples run `after_end` [s] past manoeuvre_end(m), by default just long
    enough for the peaks and the steady state.
    """
    rate = 1.0 / dt
    if m.generator == "braking":
        duration = m.rise + m.hold
        length = ONSET + duration + PEAK_TAIL if after_end is None else manoeuvre_end(m) + after_end
        s = mv.braking(m.severity_g, onset=ONSET, duration=duration, rise=m.rise, length=length, rate=rate)
        end = ONSET + duration
    else:
        length = ONSET + m.duration + 0.25 if after_end is None else manoeuvre_end(m) + after_end
        s = mv.lane_change(m.severity_g, onset=ONSET, duration=m.duration, left_first=m.left_first,
                           length=length, rate=rate)
        end = ONSET + m.duration
    t_err = ONSET - m.err_lead if m.err_lead is not None else math.nan
    return s, t_err, end


@dataclass
class Scenario:
    """A built-in manoeuvre as the lanes' shared input, and the configuration its lanes start from."""

    manoeuvre: Manoeuvre
    samples: np.ndarray
    base: ModelConfig
    steady: np.ndarray  # (T,) bool, the steady-state window (braking)


def _scenarios(targets: Targets, model: str, model_overrides: dict, model_yaml: Path | None,
               dt: float | None) -> dict[str, Scenario]:
    # every manoeuvre a figure needs, fitted or only reported
    wanted = {getattr(f, key) for f in targets.figures.values() for key in ("manoeuvre", "baseline")
              if getattr(f, key)}
    out = {}
    for name in sorted(wanted):
        m = targets.manoeuvres[name]
        ov = {**m.occupant_overrides(), **model_overrides}
        if dt is not None:
            ov["numerics.dt"] = dt
        s, t_err, end = manoeuvre_samples(m, dt or 0.001)
        if m.err_force is not None:
            ov["err.activation_time"] = t_err
            ov["err.peak_force"] = m.err_force
        base = load_model_config(model, occupant=m.occupant, belt=m.belt, overrides=ov, model_yaml=model_yaml)
        t = s[:, 0]
        out[name] = Scenario(m, s, base, (t > end - targets.steady_window) & (t <= end))
    return out


def standard_manoeuvre(targets: Targets, generator: str = "braking", occupant: str = "passenger",
                       ) -> Manoeuvre | None:
    """The targets' first `generator` manoeuvre of `occupant` with the standard belt (None: there is none);
    with the defaults, the pulse the severity rules scale."""
    for m in targets.manoeuvres.values():
        if m.generator == generator and m.occupant == occupant and m.err_force is None:
            return m
    return None


def _severity_scenarios(targets: Targets, model: str, model_overrides: dict, model_yaml: Path | None,
                        dt: float | None) -> dict[float, Scenario]:
    m = standard_manoeuvre(targets)
    if m is None:
        return {}
    ov = dict(model_overrides)
    if dt is not None:
        ov["numerics.dt"] = dt
    base = load_model_config(model, occupant=m.occupant, belt=m.belt, overrides=ov, model_yaml=model_yaml)
    out = {}
    for g in sorted({v for r in SEVERITY_RULES for v in (r.severity_g, r.reference_g)}):
        scaled = replace(m, name=f"severity_{g:g}g", severity_g=g)
        s, _, end = manoeuvre_samples(scaled, dt or 0.001)
        out[g] = Scenario(scaled, s, base, np.zeros(s.shape[0], dtype=bool))
    return out


def severity_penalties(peaks: dict[float, np.ndarray]) -> dict[str, np.ndarray]:
    """Per rule: (..., 7) hinge of the violation relative to the bound (0 where a set meets it)."""
    out = {}
    for r in SEVERITY_RULES:
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = peaks[r.severity_g] / peaks[r.reference_g]
        excess = (ratio - r.bound) if r.at_most else (r.bound - ratio)
        out[r.name] = np.where(np.isfinite(ratio), np.maximum(excess, 0.0) / r.bound, np.inf)
    return out


# --------------------------------------------------------------------------- family from a particle
@dataclass(frozen=True)
class Layout:
    """What the dimensions of a particle mean: [restraint (unless fixed), set A muscles, set G muscles]."""

    model: str
    muscle_keys: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    fixed_restraint: dict[str, float] | None = None

    @property
    def names(self) -> list[str]:
        r = [] if self.fixed_restraint is not None else [*RESTRAINT_KEYS]
        return r + [f"A.{k}" for k in self.muscle_keys] + [f"G.{k}" for k in self.muscle_keys]


def make_layout(model: str, bounds: dict[str, tuple[float, float]], cfg: ModelConfig,
                fixed_restraint: dict[str, float] | None = None) -> Layout:
    """Search box: thesis bounds for the muscles (k_theta1, k_theta2 raised to hold the body up),
    RESTRAINT_BOUNDS for the restraint unless it is fixed."""
    keys = tuple(PARAMETER_KEYS[model])
    k1, _, k2 = gravity_stiffness(cfg)
    lo_m, hi_m = [], []
    for k in keys:
        lo, hi = bounds[k]
        if k in ("k_theta", "k_theta1"):
            lo = max(lo, GRAVITY_MARGIN * k1)
        if k == "k_theta2":
            lo = max(lo, GRAVITY_MARGIN * k2)
        lo_m.append(lo)
        hi_m.append(hi)
    r_lo = [] if fixed_restraint is not None else [RESTRAINT_BOUNDS[k][0] for k in RESTRAINT_KEYS]
    r_hi = [] if fixed_restraint is not None else [RESTRAINT_BOUNDS[k][1] for k in RESTRAINT_KEYS]
    return Layout(model, keys, np.array(r_lo + lo_m + lo_m), np.array(r_hi + hi_m + hi_m),
                  None if fixed_restraint is None else dict(fixed_restraint))


def family_values(layout: Layout, x: np.ndarray) -> tuple[dict[str, float], list[dict[str, float]]]:
    """(restraint values, 7 muscle-value dicts A..G) of one particle."""
    nm = len(layout.muscle_keys)
    if layout.fixed_restraint is not None:
        nr, restraint = 0, dict(layout.fixed_restraint)
    else:
        nr = len(RESTRAINT_KEYS)
        restraint = dict(zip(RESTRAINT_KEYS, map(float, x[:nr])))
    a, g = x[nr:nr + nm], x[nr + nm:nr + 2 * nm]
    sets = []
    for j in range(FAMILY_SIZE):
        f = j / (FAMILY_SIZE - 1)
        v = np.exp((1.0 - f) * np.log(a) + f * np.log(g))
        sets.append(dict(zip(layout.muscle_keys, map(float, v))))
    return restraint, sets


def _belt_path(cfg: ModelConfig) -> tuple[float, float]:
    """(|u|^2, webbing stiffness [N/m]) at the initial posture, u = unit(D-ring - P) + unit(buckle - P)."""
    d_ring, buckle, _ = anchors(cfg)
    sternum = cfg.body.sternum_distance * unit_vector(cfg.posture.theta1, cfg.posture.phi)
    to_d, to_b = np.asarray(d_ring) - sternum, np.asarray(buckle) - sternum
    u = to_d / np.linalg.norm(to_d) + to_b / np.linalg.norm(to_b)
    return float(u @ u), WEBBING_EA / (np.linalg.norm(to_d) + np.linalg.norm(to_b) + RETRACTOR_WEBBING)


def belt_table(cfg: ModelConfig, chest_stiffness: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(elongation [m], force [N]) of the belt: webbing and chest under the belt in series.

    The chest, compressed by the belt's net push T |u| on the sternum, lengthens the path by |u|
    times its compression: in terms of the tension it adds the compliance |u|^2 / chest_stiffness.
    """
    u2, webbing = _belt_path(cfg)
    k = 1.0 / (1.0 / webbing + u2 / chest_stiffness)
    return (0.0, BELT_TABLE_END), (0.0, round(k * BELT_TABLE_END, 1))


def chest_stiffness_of(cfg: ModelConfig) -> float:
    """belt_table's inverse [N/m]; NaN when the table is not a derived one (two points from 0)."""
    xs, fs = cfg.belt.elongation, cfg.belt.force
    u2, webbing = _belt_path(cfg)
    k = fs[-1] / xs[-1]
    if len(xs) != 2 or xs[0] != 0.0 or not 0.0 < k < webbing:
        return math.nan
    return u2 / (1.0 / k - 1.0 / webbing)


def apply_restraint(cfg: ModelConfig, r: dict[str, float]) -> ModelConfig:
    """cfg with the restraint values r (RESTRAINT_KEYS); a NaN chest stiffness keeps cfg's own belt
    table (one that is not derived, as the thesis protocol's)."""
    belt = replace(cfg.belt, film_spool_slack=r["film_spool_slack"])
    if not math.isnan(r["chest_stiffness"]):
        elongation, force = belt_table(cfg, r["chest_stiffness"])
        belt = replace(belt, elongation=elongation, force=force)
    # r holds the reference body's values (as model.yaml does): scaled to cfg's body like the file's
    arms = cfg.body_scale.arms(replace(cfg.arms, stiffness=r["arms_stiffness"], damping=r["arms_damping"],
                                       force_limit=r["arms_force_limit"]))
    return replace(cfg, belt=belt, arms=arms, torso_torque_limit=cfg.body_scale.torque_limit(r["torso_torque_limit"]))


def configured_restraint(cfg: ModelConfig) -> dict[str, float]:
    """The RESTRAINT_KEYS values of a configuration (apply_restraint's inverse: the reference body's)."""
    s = cfg.body_scale
    k, c, f = s.arms_factors
    return {"film_spool_slack": cfg.belt.film_spool_slack, "chest_stiffness": chest_stiffness_of(cfg),
            "arms_stiffness": cfg.arms.stiffness / k,
            "arms_damping": cfg.arms.damping / c, "arms_force_limit": cfg.arms.force_limit / f,
            "torso_torque_limit": cfg.torso_torque_limit / s.torque}


def _configs(base: ModelConfig, model: str, families: list[tuple[dict, list[dict]]]) -> list[ModelConfig]:
    out = []
    for i, (r, sets) in enumerate(families):
        b = apply_restraint(base, r)
        for j, v in enumerate(sets):
            out.append(b.with_parameters(parameter_set_from_values(model, f"p{i}{FAMILY_LETTERS[j]}", v)))
    return out


@dataclass
class Measured:
    """Per scenario: point -> (L, T, 3) displacement traces, steady mask, and the lanes' validity."""

    points: dict[str, np.ndarray]
    ok: np.ndarray  # (L,)


def run_scenario(sc: Scenario, model: str, families) -> Measured:
    cfgs = _configs(sc.base, model, families)
    st, ok = batched_stepper(cfgs)
    L, T = len(cfgs), sc.samples.shape[0]
    pts = {p: np.full((L, T, 3), np.nan) for p in ("head", "chest", "t1")}
    if st is not None:
        res = st.run(sc.samples)
        pts["head"][ok] = res.head
        pts["t1"][ok] = res.t1
        pts["chest"][ok] = res.chest
        bad = res.diverged.any(axis=1)
        idx = np.flatnonzero(ok)[bad]
        ok = ok.copy()
        ok[idx] = False
    return Measured(pts, ok)


def _resample(t_src, values, t_dst):
    idx = np.clip(np.searchsorted(t_src, t_dst, side="right") - 1, 0, t_src.size - 2)
    w = (t_dst - t_src[idx]) / (t_src[idx + 1] - t_src[idx])
    return values[:, idx] * (1.0 - w) + values[:, idx + 1] * w


def run_recording(rec: TuningRecording, model: str, families) -> tuple[dict[str, np.ndarray], np.ndarray]:
    cfgs = _configs(rec.configs[model], model, families)
    st, ok = batched_stepper(cfgs)
    L, n = len(cfgs), rec.grid.size
    out = {ch: np.full((L, n), np.nan) for ch in ("head_x", "head_y", "t1_x", "t1_y", "belt_force")}
    if st is not None:
        last = int(np.searchsorted(rec.samples[:, 0], rec.grid[-1], side="left")) + 1
        res = st.run(rec.samples[:min(last + 1, rec.samples.shape[0])])
        tr = {"head_x": res.head[..., 0], "head_y": res.head[..., 1], "t1_x": res.t1[..., 0],
              "t1_y": res.t1[..., 1], "belt_force": res.belt_force}
        bad = res.diverged.any(axis=1)
        for ch, v in tr.items():
            g = _resample(res.t, v, rec.grid)
            g[bad] = np.nan
            out[ch][ok] = g
        ok = ok.copy()
        ok[np.flatnonzero(ok)[bad]] = False
    return out, ok


def figure_values(fig: Figure, measured: dict[str, Measured], scen: dict[str, Scenario],
                  cache: dict) -> np.ndarray:
    """(L,) model value of a non-ratio figure per lane."""
    def measure(kind: str, man: str, point: str) -> np.ndarray:
        key = (kind, man, point)
        if key not in cache:
            p = measured[man].points[point]
            if kind == "peak_x":
                v = p[..., 0].max(axis=1)
            elif kind == "peak_abs_y":
                v = np.abs(p[..., 1]).max(axis=1)
            else:
                v = p[:, scen[man].steady, 0].mean(axis=1)
            cache[key] = v
        return cache[key]

    if fig.quantity == "reduction":
        base = measure(fig.measure, fig.baseline, fig.point)
        with_err = measure(fig.measure, fig.manoeuvre, fig.point)
        d = base - with_err
        return d / base if fig.unit == "1" else d
    return measure(fig.quantity, fig.manoeuvre, fig.point)


# --------------------------------------------------------------------------- calibration problem
@dataclass
class FamilyScore:
    total: np.ndarray  # (P,)
    figures: dict[str, np.ndarray]  # name -> (P,) family value (median or ratio of medians)
    per_set: dict[str, np.ndarray]  # name -> (P, 7) set values (non-ratio figures)
    traces: dict[str, np.ndarray]  # recording -> (P, 7) thesis objective per set


class Problem:
    """Everything to score families of one model against a set of targets."""

    def __init__(self, targets: Targets, model: str, model_yaml: Path | None = None,
                 model_overrides: dict | None = None, dt: float | None = None) -> None:
        """model_yaml/model_overrides: the base configuration every lane starts from (default: the
        shipped model.yaml); dt: integration step and built-in input sampling [s] (None: the
        configuration's numerics.dt, inputs at 1 kHz)."""
        self.targets, self.model = targets, model
        self.model_overrides = dict(model_overrides or {})
        if dt is not None:
            self.model_overrides["numerics.dt"] = dt
        self.scenarios = _scenarios(targets, model, self.model_overrides, model_yaml, dt)
        self.severity = _severity_scenarios(targets, model, self.model_overrides, model_yaml, dt)
        # each recording's lanes: its occupant, belt, sensor position and ERR, on the base configuration
        self.recordings = {k: load_recording(t.file, self.model_overrides, model_yaml) for k, t in targets.traces.items()}
        bases = [sc.base for sc in self.scenarios.values()] + [r.configs[model] for r in self.recordings.values()]
        if not bases:
            raise CalibrationError("no target to calibrate against (no figure, no trace)")
        self.base_config = bases[0]  # any lane's configuration: the family's posture and bounds
        self.weights = THESIS_WEIGHTS[model]
        # a channel without excursion (x of a pure lane change) has no shape to follow: its
        # normalised RMSE would only weigh millimetres of noise against the 1 mm floor
        self.corridor = {}
        for k, r in self.recordings.items():
            keep = {ch for ch, v in r.mean.items() if float(np.max(np.abs(v))) >= FLAT_REFERENCE.get(ch, 0.0)}
            keep -= targets.traces[k].excluded  # magnitudes set by a held-out study
            self.corridor[k] = [{ch: v for ch, v in corridor_fraction_traces(r, j).items() if ch in keep}
                                for j in range(FAMILY_SIZE)]

    def score(self, families: list[tuple[dict, list[dict]]]) -> FamilyScore:
        """Objective and figures of each family ((restraint, [7 muscle-value dicts]))."""
        P = len(families)
        measured = {name: run_scenario(sc, self.model, families) for name, sc in self.scenarios.items()}
        # every set must hold the torso up by its muscles alone (seat and belt off)
        ok = np.array([posture_stiffness(c).holds for c in _configs(self.base_config, self.model, families)])
        for m in measured.values():
            ok &= m.ok
        cache: dict = {}
        per_set: dict[str, np.ndarray] = {}
        fam: dict[str, np.ndarray] = {}
        for name, f in self.targets.figures.items():
            if f.quantity == "ratio":
                continue
            v = figure_values(f, measured, self.scenarios, cache).reshape(P, FAMILY_SIZE)
            per_set[name] = v
            fam[name] = np.median(v, axis=1)
        for name, f in self.targets.figures.items():
            if f.quantity == "ratio":
                with np.errstate(divide="ignore", invalid="ignore"):
                    fam[name] = fam[f.numerator] / fam[f.denominator]
        total = np.zeros(P)
        wsum = 0.0
        for name, f in self.targets.figures.items():
            if f.fit:
                total += f.weight * np.abs(fam[name] - f.value) / f.value
                wsum += f.weight
        if self.severity:
            peaks = {}
            for g, sc in self.severity.items():
                m = run_scenario(sc, self.model, families)
                ok &= m.ok
                peaks[g] = m.points[SEVERITY_POINT][..., 0].max(axis=1).reshape(P, FAMILY_SIZE)
            for name, pen in severity_penalties(peaks).items():
                per_set[name] = pen
                total += SEVERITY_WEIGHT * pen.mean(axis=1)
                wsum += SEVERITY_WEIGHT
        if wsum:
            total /= wsum
        traces: dict[str, np.ndarray] = {}
        tsum = 0.0
        tr_total = np.zeros(P)
        for key, rec in self.recordings.items():
            sim, rok = run_recording(rec, self.model, families)
            ok &= rok
            J = np.full((P, FAMILY_SIZE), np.inf)
            for j in range(FAMILY_SIZE):
                lanes = slice(j, P * FAMILY_SIZE, FAMILY_SIZE)
                ref = self.corridor[key][j]
                val = evaluate({ch: np.nan_to_num(v[lanes]) for ch, v in sim.items()}, ref, self.weights)
                J[:, j] = val.total
            traces[key] = J
            w = self.targets.traces[key].weight
            tr_total += w * J.mean(axis=1)
            tsum += w
        if tsum:
            total += tr_total / tsum
        okp = ok.reshape(P, FAMILY_SIZE).all(axis=1)
        total = np.where(okp & np.isfinite(total), total, np.inf)
        return FamilyScore(total, fam, per_set, traces)


@dataclass
class CalibrationResult:
    """One calibrated family: restraint (shared), seven muscle-value dicts A..G, how it was found."""

    model: str
    layout: Layout
    best: np.ndarray
    restraint: dict[str, float]
    sets: list[dict[str, float]]
    value: float
    initial_value: float
    history: list[float]
    seconds: float
    score: FamilyScore


def start_position(layout: Layout, restraint: dict[str, float], stiff: dict[str, float],
                   compliant: dict[str, float]) -> np.ndarray:
    """A particle from given restraint values and end sets (e.g. the shipped ones), clipped into the box."""
    r = [] if layout.fixed_restraint is not None else [restraint[k] for k in RESTRAINT_KEYS]
    x = np.array(r + [stiff[k] for k in layout.muscle_keys] + [compliant[k] for k in layout.muscle_keys])
    return np.clip(x, layout.lower, layout.upper)


def calibrate(problem: Problem, bounds: dict[str, tuple[float, float]], settings: SwarmSettings, seed: int,
              start: np.ndarray | None = None, fixed_restraint: dict[str, float] | None = None,
              log: Callable[[str], None] = lambda _m: None) -> CalibrationResult:
    """PSO over families of problem.model; `start` (a full particle) replaces the first random particle."""
    t0 = time.monotonic()
    layout = make_layout(problem.model, bounds, problem.base_config, fixed_restraint)
    swarm = Swarm(layout.lower, layout.upper, settings, rng=seed)
    if start is not None:
        swarm.positions[0] = np.clip(start, layout.lower, layout.upper)
    while not swarm.done:
        swarm.tell(problem.score([family_values(layout, x) for x in swarm.positions]).total)
        log(f"{problem.model}: iteration {len(swarm.history)}/{settings.iterations}: best objective "
            f"{swarm.gbest_value:.4f} ({time.monotonic() - t0:.1f} s)")
    if not math.isfinite(swarm.gbest_value):
        raise CalibrationError(f"{problem.model}: no particle gave a finite objective (every family diverged "
                               "or had no static equilibrium)")
    r, sets = family_values(layout, swarm.gbest)
    final = problem.score([(r, sets)])
    return CalibrationResult(problem.model, layout, swarm.gbest.copy(), r, sets, swarm.gbest_value,
                             swarm.initial_best_value, list(swarm.history), time.monotonic() - t0, final)
