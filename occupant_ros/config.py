"""Load and validate the YAML configuration into :class:`ModelConfig` objects.

``config/model.yaml`` holds the constants (each leaf ``{value, unit, source}``),
``config/parameter_sets.yaml`` the tunable sets. Loading refuses unknown or
missing keys, wrong units and out-of-range values, naming the key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from .errors import ConfigError, is_finite_number, quote, quote_names
from .loading import parse_yaml, read_text, read_yaml
from .model.params import (
    INTEGRATION_METHODS,
    LOCK_SENSINGS,
    MUSCLE_RESTS,
    NECK_REFERENCES,
    Arms,
    Belt,
    Body,
    BodyScale,
    Err,
    ModelConfig,
    ParameterSet,
    Posture,
    Seat,
)
from .paths import config_dir

MODELS = ("single", "double")
OCCUPANTS = ("passenger", "driver")
DRIVES = ("lhd", "rhd")
BELTS = ("standard", "err")
DEFAULT_MODEL = "double"
DEFAULT_OCCUPANT = "passenger"
DEFAULT_DRIVE = "lhd"
DEFAULT_BELT = "standard"


@dataclass(frozen=True)
class Spec:
    unit: str
    kind: str  # float | bool | vec3 | floats | optional_float | choice
    lo: float = -math.inf
    hi: float = math.inf
    choices: tuple[str, ...] = ()  # the admissible words of a choice


# every key of model.yaml, its unit and its admissible range
SCHEMA: dict[str, Spec] = {
    "gravity": Spec("m/s^2", "float", 9.0, 10.0),
    "body.upper_body_mass": Spec("kg", "float", 10.0, 150.0),
    "body.head_mass": Spec("kg", "float", 1.0, 15.0),
    "body.sternum_distance": Spec("m", "float", 0.1, 1.0),
    "body.t1_distance": Spec("m", "float", 0.1, 1.0),
    "body.head_distance_single": Spec("m", "float", 0.1, 1.5),
    "body.t1_head_distance": Spec("m", "float", 0.05, 0.5),
    "body.stature": Spec("m", "float", 1.3, 2.2),
    "body.mass": Spec("kg", "float", 30.0, 200.0),
    "body.reference_stature": Spec("m", "float", 1.3, 2.2),
    "body.reference_mass": Spec("kg", "float", 30.0, 200.0),
    "neck.reference": Spec("-", "choice", choices=NECK_REFERENCES),
    "muscles.rest_posture": Spec("-", "choice", choices=MUSCLE_RESTS),
    "muscles.torso_torque_limit": Spec("N*m", "float", 1.0, 1e5),
    "posture.theta1": Spec("deg", "float", 40.0, 150.0),
    "posture.phi": Spec("deg", "float", 45.0, 135.0),
    "posture.theta2": Spec("deg", "float", 30.0, 150.0),
    "vehicle.sensor_to_hip_x": Spec("m", "float", -10.0, 10.0),
    "vehicle.sensor_to_hip_y": Spec("m", "float", -5.0, 5.0),
    "vehicle.yaw_filter_tau": Spec("s", "float", 0.0, 1.0),
    "seat.enabled": Spec("-", "bool"),
    "seat.back_angle": Spec("deg", "float", 60.0, 150.0),
    "seat.stiffness": Spec("N/m", "float", 100.0, 1e6),
    "seat.damping": Spec("N*s/m", "float", 0.0, 1e5),
    "belt.enabled": Spec("-", "bool"),
    "belt.d_ring": Spec("m", "vec3", -2.0, 2.0),
    "belt.buckle": Spec("m", "vec3", -2.0, 2.0),
    "belt.lock_acceleration": Spec("m/s^2", "float", 0.1, 100.0),
    "belt.lock_sensing": Spec("-", "choice", choices=LOCK_SENSINGS),
    "belt.lock_payout_rate": Spec("m/s", "float", 0.001, 10.0),
    "belt.film_spool_slack": Spec("m", "float", 0.0, 0.3),
    "belt.unlock_hold": Spec("s", "float", 0.0, 10.0),
    "belt.force_elongation.elongation": Spec("m", "floats", 0.0, 1.0),
    "belt.force_elongation.force": Spec("N", "floats", 0.0, 1e5),
    "err.activation_time": Spec("s", "optional_float", -1e6, 1e6),
    "err.peak_force": Spec("N", "float", 1.0, 1000.0),
    "err.ramp_slope": Spec("N/s", "float", 1.0, 1e6),
    "err.duration": Spec("s", "float", 0.0, 1e4),
    "arms.enabled": Spec("-", "bool"),
    "arms.wheel": Spec("m", "vec3", -2.0, 2.0),
    "arms.stiffness": Spec("N/m", "float", 0.0, 1e6),
    "arms.damping": Spec("N*s/m", "float", 0.0, 1e5),
    "arms.force_limit": Spec("N", "float", 1.0, 1e5),
    "numerics.dt": Spec("s", "float", 1e-5, 0.01),
    "numerics.method": Spec("-", "choice", choices=INTEGRATION_METHODS),
    "numerics.max_rate": Spec("rad/s", "float", 1.0, 1e4),
    "numerics.max_sample_gap": Spec("s", "float", 0.001, 3600.0),
}

PARAMETER_KEYS = {
    "single": ("k_theta", "k_phi", "c_theta", "c_phi", "gamma_seat"),
    "double": ("k_theta1", "k_phi", "k_theta2", "c_theta1", "c_phi", "c_theta2", "gamma_seat"),
}
DEFAULT_PARAMETER_SET = {"single": "SD", "double": "DD"}
PARAMETER_UNITS = {
    "k_theta": "N*m/rad", "k_phi": "N*m/rad", "c_theta": "N*m*s/rad", "c_phi": "N*m*s/rad",
    "k_theta1": "N*m/rad", "k_theta2": "N*m/rad", "c_theta1": "N*m*s/rad", "c_theta2": "N*m*s/rad",
    "gamma_seat": "deg",
}


def _flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Leaves {value, unit, source} keyed by dotted path."""
    flat: dict[str, Any] = {}
    for key, node in tree.items():
        path = f"{prefix}{key}"
        if isinstance(node, Mapping) and "value" in node:
            flat[path] = node
        elif isinstance(node, Mapping):
            flat.update(_flatten(node, path + "."))
        else:
            raise ConfigError(f"{path}: expected {{value, unit, source}}, got {quote(node)}")
    return flat


def _coerce(path: str, spec: Spec, value: Any) -> Any:
    def num(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{path}: expected a number, got {quote(v)}")
        f = float(v)
        if not math.isfinite(f) or not spec.lo <= f <= spec.hi:
            raise ConfigError(f"{path}: {quote(v)} {spec.unit} is outside [{spec.lo:g}, {spec.hi:g}]")
        return f

    if spec.kind == "choice":
        if value not in spec.choices:
            raise ConfigError(f"{path}: {quote(value)} is not one of {', '.join(spec.choices)}")
        return value
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{path}: expected true or false, got {quote(value)}")
        return value
    if spec.kind == "optional_float":
        return math.nan if value is None else num(value)
    if spec.kind == "float":
        return num(value)
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{path}: expected a list, got {quote(value)}")
    if spec.kind == "vec3" and len(value) != 3:
        raise ConfigError(f"{path}: expected 3 numbers [x, y, z], got {len(value)}")
    return tuple(num(v) for v in value)


def check_value(key: str, value: Any) -> Any:
    """`value` of model.yaml key `key` as the model reads it; ConfigError (one line, naming the key) if
    the key does not take it (its kind and range in SCHEMA)."""
    if key not in SCHEMA:
        raise ConfigError(f"{quote(key)}: not a model.yaml key")
    return _coerce(key, SCHEMA[key], value)


def parse_model_yaml(tree: Any, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Validate a model.yaml tree (+ overrides by dotted key) into {path: SI-ish value}."""
    return _overridden(_file_values(tree), overrides)


def _file_values(tree: Any) -> dict[str, Any]:
    """parse_model_yaml's values of the tree alone (every leaf checked)."""
    if not isinstance(tree, Mapping):
        raise ConfigError("model configuration: expected a mapping at the top level")
    flat = _flatten(tree)
    for path in flat:
        if path not in SCHEMA:
            raise ConfigError(f"{quote(path, bare=True)}: unknown key")
    for path in SCHEMA:
        if path not in flat:
            raise ConfigError(f"{path}: missing")
    values: dict[str, Any] = {}
    for path, leaf in flat.items():
        spec = SCHEMA[path]
        extra = set(leaf) - {"value", "unit", "source"}
        if extra:
            raise ConfigError(f"{path}: unknown field {quote(sorted(extra)[0])}")
        if leaf.get("unit") != spec.unit:
            raise ConfigError(f"{path}: unit must be {quote(spec.unit)}, got {quote(leaf.get('unit'))}")
        if not isinstance(leaf.get("source"), str) or not leaf["source"].strip():
            raise ConfigError(f"{path}: a source is required (seed section, reference or 'assumed')")
        values[path] = _coerce(path, spec, leaf["value"])
    return values


def _overridden(file_values: Mapping[str, Any], overrides: Mapping[str, Any] | None) -> dict[str, Any]:
    """parse_model_yaml's values: the file's with the overrides, then the checks across keys."""
    values = dict(file_values)
    for path, value in (overrides or {}).items():
        if path not in SCHEMA:
            raise ConfigError(f"{quote(path, bare=True)}: unknown key")
        values[path] = _coerce(path, SCHEMA[path], value)
    xs, fs = values["belt.force_elongation.elongation"], values["belt.force_elongation.force"]
    if len(xs) != len(fs) or not 2 <= len(xs) <= 16:
        raise ConfigError("belt.force_elongation: elongation and force need the same length, 2 to 16 points")
    if any(b <= a for a, b in zip(xs, xs[1:])) or any(b < a for a, b in zip(fs, fs[1:])):
        raise ConfigError("belt.force_elongation: elongation must increase and force must not decrease")
    if fs[0] != 0.0:
        raise ConfigError("belt.force_elongation.force: the first point must be 0 N (tension-only belt)")
    return values


def parse_parameter_sets(tree: Any) -> dict[str, dict[str, ParameterSet]]:
    """Validate parameter_sets.yaml into {model: {name: ParameterSet}}."""
    if not isinstance(tree, Mapping):
        raise ConfigError("parameter sets: expected a mapping at the top level")
    allowed = {"status", "source", "units", "bounds", "single", "double", "provenance"}
    for key in tree:
        if key not in allowed:
            raise ConfigError(f"parameter sets: {quote(key, bare=True)}: unknown key")
    units = tree.get("units")
    if not isinstance(units, Mapping):
        raise ConfigError("parameter sets: units: missing (each parameter's unit is required)")
    for key, unit in PARAMETER_UNITS.items():
        if units.get(key) != unit:
            raise ConfigError(f"parameter sets: units.{key}: must be {quote(unit)}, got {quote(units.get(key))}")
    for key in units:
        if key not in PARAMETER_UNITS:
            raise ConfigError(f"parameter sets: units.{quote(key, bare=True)}: unknown key")
    bounds = tree.get("bounds")
    if not isinstance(bounds, Mapping):
        raise ConfigError("parameter sets: bounds: missing (the search bounds of thesis Tables 3.2/3.3)")
    out: dict[str, dict[str, ParameterSet]] = {}
    for model, keys in PARAMETER_KEYS.items():
        sets = tree.get(model)
        if not isinstance(sets, Mapping) or not sets:
            raise ConfigError(f"parameter sets: {model}: missing or empty")
        out[model] = {}
        for name, values in sets.items():
            where = f"parameter sets: {model}.{quote(name, bare=True)}"
            if not isinstance(values, Mapping):
                raise ConfigError(f"{where}: expected a mapping")
            for key in values:
                if key not in keys:
                    raise ConfigError(f"{where}.{quote(key, bare=True)}: unknown key")
            vals = {}
            for key in keys:
                if key not in values:
                    raise ConfigError(f"{where}.{key}: missing")
                v = values[key]
                if not is_finite_number(v):
                    raise ConfigError(f"{where}.{key}: expected a number, got {quote(v)}")
                try:
                    lo, hi = (float(b) for b in bounds[model][key])
                except (KeyError, TypeError, ValueError):
                    raise ConfigError(f"parameter sets: bounds.{model}.{key}: missing or not [min, max]") from None
                if not lo <= v <= hi:
                    raise ConfigError(f"{where}.{key}: {quote(v)} is outside the search bounds [{lo}, {hi}]")
                vals[key] = float(v)
            out[model][str(name)] = parameter_set_from_values(model, str(name), vals)
    return out


def parameter_set_from_values(model: str, name: str, v: Mapping[str, float]) -> ParameterSet:
    """ParameterSet from the YAML names (gamma_seat in degrees)."""
    if model == "single":
        k = (v["k_theta"], v["k_phi"], 0.0)
        c = (v["c_theta"], v["c_phi"], 0.0)
    else:
        k = (v["k_theta1"], v["k_phi"], v["k_theta2"])
        c = (v["c_theta1"], v["c_phi"], v["c_theta2"])
    return ParameterSet(name=name, stiffness=k, damping=c, gamma_seat=math.radians(v["gamma_seat"]))


def parameter_set_values(model: str, ps: ParameterSet) -> dict[str, float]:
    """Inverse of parameter_set_from_values (gamma_seat back to degrees)."""
    if model == "single":
        vals = [ps.stiffness[0], ps.stiffness[1], ps.damping[0], ps.damping[1]]
    else:
        vals = [ps.stiffness[0], ps.stiffness[1], ps.stiffness[2], ps.damping[0], ps.damping[1], ps.damping[2]]
    vals.append(math.degrees(ps.gamma_seat))
    return dict(zip(PARAMETER_KEYS[model], vals))


def _read_yaml(path: Path) -> Any:
    return read_yaml(path, error=ConfigError)


@lru_cache(maxsize=8)
def _model_values(where: str, text: str) -> dict[str, Any]:
    """A model.yaml's checked values, parsed once per content of the file (a sweep builds one
    configuration per drawn occupant); _overridden copies them."""
    return _file_values(parse_yaml(text, where, ConfigError))


@lru_cache(maxsize=8)
def _parsed_parameter_sets(where: str, text: str) -> dict[str, dict[str, ParameterSet]]:
    return parse_parameter_sets(parse_yaml(text, where, ConfigError))


def load_parameter_sets(path: Path | None = None) -> dict[str, dict[str, ParameterSet]]:
    """{model: {name: ParameterSet}} of a parameter-set file (default: the bundled one).

    Errors name the file: ``FILE: parameter sets: double.DA.k_phi: ...``.
    """
    file = config_dir() / "parameter_sets.yaml" if path is None else Path(path)
    try:
        sets = _parsed_parameter_sets(str(file), read_text(file, str(file), ConfigError))
        return {model: dict(named) for model, named in sets.items()}
    except ConfigError as exc:
        text = str(exc)
        if path is None:
            raise
        raise ConfigError(text if text.startswith(str(path)) else f"{path}: {text}") from None


def bundled_parameter_sets_file() -> Path:
    return config_dir() / "parameter_sets.yaml"


@dataclass(frozen=True)
class SetChoice:
    """One parameter set to run: its label (reports, topics), its name in its file, and the file."""

    label: str
    name: str
    file: Path | None = None  # None = the bundled config/parameter_sets.yaml

    @property
    def path(self) -> Path:
        return self.file if self.file is not None else bundled_parameter_sets_file()


def default_set_name(model: str, names: list[str]) -> str:
    """DD / SD where the file has it, else the middle set of the file's family."""
    return DEFAULT_PARAMETER_SET[model] if DEFAULT_PARAMETER_SET[model] in names else names[len(names) // 2]


def choose_parameter_sets(model: str, files: list[Path] | None = None, parameter_set: str | None = None,
                          family: bool = False) -> list[SetChoice]:
    """The sets to run from one or several parameter-set files (default: the bundled file).

    Per file: every set of the model (family), the named one, or the file's default set.
    Labels are the set names; with several files a name found in more than one of them is
    labelled ``STEM:NAME`` (STEM = the file name without .yaml). `parameter_set` may be
    such a label. Raises ConfigError naming the file or the set.
    """
    _choice("model", model, MODELS)
    paths: list[Path | None] = list(files) if files else [None]
    seen: set[Path] = set()
    per_file: list[tuple[Path | None, list[str]]] = []
    for path in paths:
        if path is not None:
            key = Path(path).resolve()
            if key in seen:
                raise ConfigError(f"{path}: parameter-set file given twice")
            seen.add(key)
        names = list(load_parameter_sets(path)[model])
        per_file.append((path, names))
    count: dict[str, int] = {}
    for _, names in per_file:
        for n in names:
            count[n] = count.get(n, 0) + 1
    stems = [Path(p).stem if p is not None else "parameter_sets" for p, _ in per_file]
    every: list[SetChoice] = []
    for (path, names), stem in zip(per_file, stems):
        for n in names:
            if count[n] > 1 and stems.count(stem) > 1:
                raise ConfigError(f"{path}: set {quote(n, bare=True)} is also in another file named {stem}.yaml; "
                                  "rename one of them")
            every.append(SetChoice(f"{stem}:{n}" if count[n] > 1 else n, n, path))
    if family:
        return every
    if parameter_set is not None:
        hits = [c for c in every if parameter_set in (c.label, c.name)]
        if not hits:
            where = ", ".join(str(p) for p in files) if files else "config/parameter_sets.yaml"
            raise ConfigError(f"parameter set {quote(parameter_set)} is not a {model}-pendulum set of {where} "
                              f"({', '.join(c.label for c in every)})")
        if len(hits) > 1:
            raise ConfigError(f"parameter set {quote(parameter_set)} is in several files: give one of "
                              f"{', '.join(c.label for c in hits)}")
        return hits
    chosen = []
    for path, names in per_file:
        name = default_set_name(model, names)
        chosen.extend(c for c in every if c.file == path and c.name == name)
    return chosen


def _choice(name: str, value: str, options: tuple[str, ...]) -> str:
    if value not in options:
        raise ConfigError(f"{name}: {quote(value)} is not one of {', '.join(options)}")
    return value


def build_config(
    values: Mapping[str, Any],
    parameters: ParameterSet,
    model: str = DEFAULT_MODEL,
    occupant: str = DEFAULT_OCCUPANT,
    belt: str = DEFAULT_BELT,
    drive: str = DEFAULT_DRIVE,
) -> ModelConfig:
    """Assemble a ModelConfig from validated model.yaml values and one parameter set."""
    v = values
    rad = math.radians
    total, head = v["body.upper_body_mass"], v["body.head_mass"]
    if head >= total:
        raise ConfigError("body.head_mass: must be less than body.upper_body_mass")
    scale = body_scale(v)
    body = scale.body(Body(
        sternum_mass=total - head, head_mass=head,
        sternum_distance=v["body.sternum_distance"], t1_distance=v["body.t1_distance"],
        head_distance=v["body.head_distance_single"] if model == "single" else v["body.t1_head_distance"],
    ))
    return ModelConfig(
        model=model, occupant=occupant, drive=drive, belt_kind=belt,
        body=body,
        posture=Posture(rad(v["posture.theta1"]), rad(v["posture.phi"]), rad(v["posture.theta2"])),
        parameters=scale.parameters(parameters),
        seat=Seat(v["seat.enabled"], rad(v["seat.back_angle"]), v["seat.stiffness"], v["seat.damping"]),
        belt=Belt(
            enabled=v["belt.enabled"], d_ring=v["belt.d_ring"], buckle=v["belt.buckle"],
            lock_acceleration=v["belt.lock_acceleration"], lock_sensing=v["belt.lock_sensing"],
            lock_payout_rate=v["belt.lock_payout_rate"],
            film_spool_slack=v["belt.film_spool_slack"], unlock_hold=v["belt.unlock_hold"],
            elongation=v["belt.force_elongation.elongation"], force=v["belt.force_elongation.force"],
        ),
        err=Err(
            enabled=belt == "err", activation_time=v["err.activation_time"],
            ramp_slope=v["err.ramp_slope"], peak_force=v["err.peak_force"], duration=v["err.duration"],
        ),
        arms=scale.arms(Arms(v["arms.enabled"], v["arms.wheel"], v["arms.stiffness"], v["arms.damping"],
                             v["arms.force_limit"])),
        gravity=v["gravity"],
        sensor_to_hip=(v["vehicle.sensor_to_hip_x"], v["vehicle.sensor_to_hip_y"]),
        yaw_filter_tau=v["vehicle.yaw_filter_tau"],
        dt=v["numerics.dt"],
        max_rate=v["numerics.max_rate"],
        max_sample_gap=v["numerics.max_sample_gap"],
        neck_reference=v["neck.reference"],
        muscle_rest=v["muscles.rest_posture"],
        torso_torque_limit=scale.torque_limit(v["muscles.torso_torque_limit"]),
        method=v["numerics.method"],
        body_scale=scale,
    )


# body mass index range of the occupants the scaling is meant for [kg/m^2] (assumed: WHO underweight
# grade 3 below 16, beyond class III obesity at 40, with margin both sides)
BMI_RANGE = (13.0, 60.0)


def body_scale(v: Mapping[str, Any]) -> BodyScale:
    """The occupant (body.stature, body.mass) relative to the body the model.yaml values describe."""
    stature, mass = v["body.stature"], v["body.mass"]
    bmi = mass / stature**2
    if not BMI_RANGE[0] <= bmi <= BMI_RANGE[1]:
        raise ConfigError(f"body: {mass:g} kg at {stature:g} m is a body mass index of {bmi:.1f} kg/m^2, "
                          f"outside [{BMI_RANGE[0]:g}, {BMI_RANGE[1]:g}]")
    return BodyScale(length=stature / v["body.reference_stature"], mass=mass / v["body.reference_mass"])


def load_model_config(
    model: str = DEFAULT_MODEL,
    parameter_set: str | None = None,
    occupant: str = DEFAULT_OCCUPANT,
    belt: str = DEFAULT_BELT,
    drive: str = DEFAULT_DRIVE,
    overrides: Mapping[str, Any] | None = None,
    model_yaml: Path | None = None,
    parameter_sets_yaml: Path | None = None,
) -> ModelConfig:
    """The one way every entry point builds a configuration (shared defaults).

    overrides: dotted model.yaml keys (``seat.stiffness``) in the file's units,
    or ``parameters.<key>`` to change one value of the chosen parameter set.
    """
    _choice("model", model, MODELS)
    _choice("occupant", occupant, OCCUPANTS)
    _choice("belt", belt, BELTS)
    _choice("drive", drive, DRIVES)
    overrides = dict(overrides or {})
    param_over = {k.split(".", 1)[1]: overrides.pop(k) for k in list(overrides) if k.startswith("parameters.")}
    file = model_yaml or config_dir() / "model.yaml"
    values = _overridden(_model_values(str(file), read_text(file, str(file), ConfigError)), overrides)
    sets = load_parameter_sets(parameter_sets_yaml)[model]
    name = parameter_set or default_set_name(model, list(sets))
    if name not in sets:
        where = "" if parameter_sets_yaml is None else f" of {parameter_sets_yaml}"
        raise ConfigError(f"parameter set {quote(name)} is not a {model}-pendulum set{where} ({quote_names(sets)})")
    ps = sets[name]
    if param_over:
        current = parameter_set_values(model, ps)
        for key, val in param_over.items():
            if key not in current:
                raise ConfigError(f"parameters.{quote(key, bare=True)}: unknown key for the {model} pendulum")
            if not is_finite_number(val) or val < 0:
                raise ConfigError(f"parameters.{key}: expected a non-negative number, got {quote(val)}")
            current[key] = float(val)
        ps = parameter_set_from_values(model, name + "*", current)
    return build_config(values, ps, model=model, occupant=occupant, belt=belt, drive=drive)


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` from the command line; VALUE is YAML (number, true, [x, y, z], null), without aliases."""
    if "=" not in text:
        raise ConfigError(f"--set {quote(text)}: expected KEY=VALUE")
    key, raw = text.split("=", 1)
    key = key.strip()
    return key, parse_yaml(raw, f"--set {quote(key, bare=True)}", ConfigError)
