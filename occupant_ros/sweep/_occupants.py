"""Who sits there: a design's occupant factors and the per-case configuration they set.

Factors (docs/sweep.md, "Occupant factors"): ``body`` (a preset of config/bodies.yaml, or
``{population: NAME}`` in ``random``: stature and mass drawn by sex from
config/population.yaml), ``sex``, ``stature`` [m], ``mass`` [kg] or ``bmi`` [kg/m^2],
``back_angle`` [deg], and the initial posture ``lean``, ``lean_side``, ``head_angle`` [deg].
They reach the model as per-case overrides of the model.yaml keys body.stature, body.mass,
seat.back_angle and posture.* -- the keys `occupant
simulate --set` sets -- so a case's configuration is load_model_config's, with the
occupant scaled by the one BodyScale.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..bodies import SEXES, backrest_overrides, preset_overrides, preset_sex
from ..config import BMI_RANGE, SCHEMA
from ..errors import ConfigError, InputError, OccupantError, quote
from ._population import population

# the initial posture (docs/model.md, "Initial posture"): factor -> its model.yaml key [deg]; `lean` is the
# torso's angle from +X (a forward lean away from the backrest), `lean_side` its azimuth (below 90: towards +Y),
# `head_angle` the head's
POSTURE_FACTORS = {"lean": "posture.theta1", "lean_side": "posture.phi", "head_angle": "posture.theta2"}
BODY_FACTORS = ("body", "sex", "stature", "mass", "bmi", "back_angle", *POSTURE_FACTORS)
SIZE_FACTORS = ("stature", "mass", "bmi")
Z_KEY = "body#z"  # the population draw's standard-normal pairs (N, 2), internal to Design.columns
UNITS = {"body": "-", "sex": "-", "stature": "m", "mass": "kg", "bmi": "kg/m^2", "back_angle": "deg",
         **dict.fromkeys(POSTURE_FACTORS, "deg")}


def _range(key: str) -> tuple[float, float]:
    return SCHEMA[key].lo, SCHEMA[key].hi


# the backrest angle is also the torso's initial angle: both keys' ranges hold
RANGES = {"stature": _range("body.stature"), "mass": _range("body.mass"), "bmi": BMI_RANGE,
          "back_angle": (max(_range("seat.back_angle")[0], _range("posture.theta1")[0]),
                         min(_range("seat.back_angle")[1], _range("posture.theta1")[1])),
          **{name: _range(key) for name, key in POSTURE_FACTORS.items()}}


def check_name(where: str, name: str, v: object) -> None:
    """A body preset or sex name, any other value refused (ConfigError naming the known ones)."""
    if name == "body":
        try:
            preset_overrides(v)  # the presets' own rule and message
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}; a drawn population is random: body: {{population: NAME}}") from None
    if name == "sex" and v not in SEXES:
        raise ConfigError(f"{where}: {quote(v)} is not one of {', '.join(SEXES)}")


def parse_population(where: str, args: Any) -> tuple[str]:
    if not isinstance(args, str):
        raise ConfigError(f"{where}.population: expected a population name of config/population.yaml")
    try:
        population(args)
    except ConfigError as exc:
        raise ConfigError(f"{where}.population: {exc}") from None
    return (args,)


def check_combination(where: str, names: set[str], drawn: bool) -> None:
    """The rules joining the occupant factors (drawn: body is {population: ...})."""
    size = sorted(names & set(SIZE_FACTORS))
    if "body" in names and size:
        raise ConfigError(f"{where}: body sets stature and mass; drop {' and '.join(size)} or body")
    if "mass" in names and "bmi" in names:
        raise ConfigError(f"{where}: mass and bmi both set the body mass; give one")
    if "bmi" in names and "stature" not in names:
        raise ConfigError(f"{where}: bmi needs a stature factor (mass = bmi x stature^2)")
    if drawn and "sex" not in names:
        raise ConfigError(f"{where}: body {{population: ...}} draws by sex: add a sex factor "
                          "(fixed, grid, or random {choice: [female, male]})")
    if "body" in names and not drawn and "sex" in names:
        raise ConfigError(f"{where}: a body preset has its own sex (config/bodies.yaml); drop sex")
    if "sex" in names and "body" not in names and not size:
        raise ConfigError(f"{where}: sex alone changes nothing: draw the body (body: {{population: NAME}}) or "
                          "give stature and mass")


def derived(names: set[str]) -> set[str]:
    """The columns a design's occupant factors add to its own: the body each case runs with."""
    out = set()
    if "body" in names:
        out |= {"sex", "stature", "mass"}
    if "bmi" in names:
        out.add("mass")
    return out - names


def derive(cols: dict[str, np.ndarray]) -> None:
    """Fill the derived columns of factor columns (N,) in place (and drop the internal draw)."""
    z = cols.pop(Z_KEY, None)
    if "body" in cols:
        names = cols["body"]
        if z is not None:
            cols["stature"], cols["mass"] = population(str(names[0])).bodies(z, cols["sex"])
        else:
            table = {b: preset_overrides(b) for b in set(names.tolist())}
            cols["stature"] = np.array([table[b]["body.stature"] for b in names], dtype=float)
            cols["mass"] = np.array([table[b]["body.mass"] for b in names], dtype=float)
            cols["sex"] = np.array([preset_sex(b) for b in names], dtype=object)
    elif "bmi" in cols:
        cols["mass"] = cols["bmi"] * cols["stature"] ** 2


def override_keys(names: set[str]) -> tuple[str, ...]:
    """The model.yaml keys a design's occupant factors set per case."""
    keys = set()
    if names & {"body", "stature"}:
        keys.add("body.stature")
    if names & {"body", "mass", "bmi"}:
        keys.add("body.mass")
    if "back_angle" in names:
        keys |= set(backrest_overrides(0.0))
    keys |= {key for name, key in POSTURE_FACTORS.items() if name in names}
    return tuple(sorted(keys))


def overrides(cols: Mapping[str, np.ndarray], n: int) -> list[tuple[tuple[str, float], ...]] | None:
    """Per case, the (key, value) overrides its occupant factors set (None: the design has none)."""
    pairs = []
    if "stature" in cols:
        pairs.append(("body.stature", cols["stature"]))
    if "mass" in cols:
        pairs.append(("body.mass", cols["mass"]))
    if "back_angle" in cols:  # the torso against the backrest, unless a lean sets its angle
        pairs += [(key, cols["back_angle"]) for key in sorted(backrest_overrides(0.0))
                  if POSTURE_FACTORS["lean"] != key or "lean" not in cols]
    pairs += [(key, cols[name]) for name, key in POSTURE_FACTORS.items() if name in cols]
    if not pairs:
        return None
    values = [np.asarray(v, dtype=float).tolist() for _, v in pairs]
    return [tuple((k, col[i]) for (k, _), col in zip(pairs, values)) for i in range(n)]


def _extremes(design, name: str) -> list[float]:
    """The smallest and largest value a float factor takes in a design ([] when not a factor)."""
    values = [design.fixed[name]] if name in design.fixed else []
    values += [v for n, opts in design.grid if n == name for v in opts]
    values += [v for n, _, args in design.random if n == name for v in args]
    return sorted({min(values), max(values)}) if values else []


def candidate_bodies(design) -> list[dict[str, float]]:
    """Overrides of the bodies that bound what the design can produce: every preset it names,
    each sex's median body of a drawn population (whose whole ellipse the loader checks), or the
    corners of the stature x mass (or bmi) box; each with the smallest and largest back angle."""
    names = design.names
    sizes: list[dict[str, float]] = [{}]
    if "body" in names:
        kinds = [kind for n, kind, _ in design.random if n == "body"]
        if kinds == ["population"]:
            pop = population(next(a[0] for n, _, a in design.random if n == "body"))
            sizes = [{"body.stature": s.stature_mean, "body.mass": s.mass_median} for s in pop.sexes.values()]
        else:
            sizes = [preset_overrides(b) for b in sorted(set(design.values("body")))]
    elif names & set(SIZE_FACTORS):
        statures = _extremes(design, "stature") or [math.nan]
        if "bmi" in names:
            masses = [("bmi", b) for b in _extremes(design, "bmi")]
        else:
            masses = [("mass", m) for m in _extremes(design, "mass")] or [("mass", math.nan)]
        sizes = []
        for s in statures:
            for kind, m in masses:
                body = {} if math.isnan(s) else {"body.stature": s}
                if not math.isnan(m):
                    body["body.mass"] = m * s * s if kind == "bmi" else m
                sizes.append(body)
    angles = _extremes(design, "back_angle")
    if angles:
        sizes = [{**b, **backrest_overrides(a)} for b in sizes for a in angles]
    for name, key in POSTURE_FACTORS.items():  # each posture factor's extremes, with every body and backrest
        values = _extremes(design, name)
        if values:
            sizes = [{**b, key: v} for b in sizes for v in values]
    return sizes


def check_against(where: str, design, settings) -> None:
    """InputError (one line, before any work) when the design's occupant factors set a key the
    command line sets too, or can produce a body the model refuses (out of range, a body mass
    index outside BMI_RANGE, no static equilibrium)."""
    check_bodies(where, "the design's occupant factors", "a case the design can produce", design.names,
                 candidate_bodies(design), settings)


def check_bodies(where: str, setters: str, case: str, names: Iterable[str], bodies: Iterable[Mapping[str, float]],
                 settings) -> None:
    """check_against's rule for the occupant factors `names` and the bodies they can produce (each
    as model.yaml overrides); `setters` and `case` name them in the message."""
    from ..model import Stepper

    keys = override_keys(set(names))
    if not keys:
        return
    clash = sorted(set(keys) & {k for k, _ in settings.overrides})
    if clash:
        raise InputError(f"{where}: {setters} set {', '.join(clash)}, and so do --body/--set; drop one")

    def refuse(body: Mapping[str, float], exc: OccupantError) -> InputError:
        described = ", ".join(f"{k} {x:g}" for k, x in sorted(body.items())) or "the configured body"
        return InputError(f"{where}: {case} ({described}) is refused: {exc}")

    bodies = list(bodies)
    configs = []
    for body in bodies:
        try:
            configs.append(settings.config(settings.first_variant(tuple(sorted(body.items())))))
        except OccupantError as exc:
            raise refuse(body, exc) from None
    try:
        if configs:
            Stepper(configs)  # every body's equilibrium in one batch; the one that has none only if that fails
    except OccupantError:
        for body, cfg in zip(bodies, configs):
            try:
                Stepper(cfg)
            except OccupantError as exc:
                raise refuse(body, exc) from None
        raise

