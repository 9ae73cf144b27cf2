"""Parameters of `occupant_node`: declarations with descriptors, validation, mapping to the config API.

No rclpy Node in here beyond the descriptor and Parameter types, so the validation
and the mapping to :func:`occupant_ros.config.load_model_config` are testable
without a running node. Defaults come from occupant_ros.config (DEFAULT_*
constants and the default model.yaml), never from literals here, so the node
starts with the same occupant as `occupant simulate`.
"""

from __future__ import annotations

import collections.abc
import hashlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

import occupant_ros.topics as topics

from ..bodies import preset_overrides
from ..config import (
    BELTS,
    DEFAULT_BELT,
    DEFAULT_DRIVE,
    DEFAULT_MODEL,
    DEFAULT_OCCUPANT,
    DEFAULT_PARAMETER_SET,
    DRIVES,
    MODELS,
    OCCUPANTS,
    SCHEMA,
    bundled_parameter_sets_file,
    load_model_config,
)
from ..errors import ConfigError
from ..model import ModelConfig, Stepper

INPUTS = ("imu", "accel")
DEFAULT_INPUT = "imu"
# Node-only defaults (not model constants), all "assumed" (see docs/node.md).
DEFAULT_MAX_INPUT_GAP = 0.1  # s: 10 missed samples at 100 Hz
DEFAULT_MAX_TIME_JUMP_BACK = 1.0  # s: a looping recording jumps back by its length
DEFAULT_VALIDITY_ACCELERATION = 15.0  # m/s^2 ~ 1.5 g: beyond the volunteer manoeuvres the model was tuned on
DEFAULT_FRAME_ID = topics.FRAME_ID  # REP 105 vehicle frame
# the positions' and markers' frame: the sensor point with the axes of frame_id (the URDF's root link)
DEFAULT_POSITION_FRAME_ID = topics.POSITION_FRAME_ID
DEFAULT_MARKER_RATE = topics.DEFAULT_MARKER_RATE  # Hz
EVERY_SAMPLE = 0.0  # Hz: joint_state_rate = 0 publishes joint_states with every sample (the default)
DISABLED_ACTIVATION_TIME = -1.0  # s: err_activation_time < 0 = no time trigger
DEFAULT_MAX_INPUT_LOSS = 0.001  # -: 1 in 1000 samples lost before the node (the soak lost 3 in 10,000)
DEFAULT_MAX_LATENCY_P99 = 0.01  # s: 10 ms stamp-to-publish, ten 1 kHz samples late
FORECAST_PROFILES = ("hold", "ramp")
DEFAULT_FORECAST_RATE = 50.0  # Hz on the input time axis: a restraint controller's 20 ms decision cycle (assumed)
MAX_FORECAST_RATE = 1000.0  # Hz: at most one forecast per input sample of a 1 kHz IMU
DEFAULT_FORECAST_HORIZON = 1.5  # s: warning-to-impact times are 0.7-1.5 s (docs/forecast.md)
DEFAULT_FORECAST_PROFILE = "hold"
# the ramp of `occupant forecast`'s default profiles (ramp:9.81:25, docs/forecast.md): AEB-like braking to 1 g
DEFAULT_FORECAST_RAMP_DECEL = 9.81  # m/s^2
DEFAULT_FORECAST_RAMP_JERK = 25.0  # m/s^3
# a time to collision older than this (its decision stamp before the last input sample) is not used:
# two cycles of a 20 Hz pre-crash sensor fusion (assumed; docs/node.md)
DEFAULT_FORECAST_TTC_TIMEOUT = 0.1  # s

# Parameters whose change needs a new Stepper (and so resets the occupant state).
STRUCTURAL = frozenset({
    "model", "parameter_set", "occupant", "drive", "belt", "family", "sensor_to_hip",
    "err_peak_force", "err_ramp_slope", "err_duration", "err_activation_time", "parameter_sets_file",
    "posture_theta1", "posture_phi", "posture_theta2", "body",
})
# node parameter -> model.yaml key of the initial posture (the same unit, deg, and range as `--set`)
POSTURE_KEYS = {"posture_theta1": "posture.theta1", "posture_phi": "posture.phi", "posture_theta2": "posture.theta2"}


@dataclass(frozen=True)
class NodeSettings:
    """Every node parameter, typed, SI units."""

    model: str
    parameter_set: str  # "" = the model's default set (DD double, SD single)
    occupant: str
    drive: str
    belt: str
    input: str
    sensor_to_hip: tuple[float, float]  # m, vehicle frame
    mounting_rpy: tuple[float, float, float]  # rad, IMU frame in the vehicle frame
    err_peak_force: float  # N
    err_ramp_slope: float  # N/s
    err_duration: float  # s
    err_activation_time: float  # s after the first sample after a reset; < 0 = disabled
    max_input_gap: float  # s
    max_time_jump_back: float  # s
    validity_acceleration: float  # m/s^2
    frame_id: str
    marker_rate: float  # Hz, 0 = no markers
    family: tuple[str, ...]  # parameter set names; empty = single-set mode
    max_input_loss: float  # -, share of the input lost before the node above which diagnostics warn
    max_latency_p99: float  # s, stamp-to-publish p99 above which diagnostics warn
    parameter_sets_file: str = ""  # parameter-set file; "" = the bundled config/parameter_sets.yaml
    joint_state_rate: float = EVERY_SAMPLE  # Hz on the input time axis, 0 = every sample
    body: str = ""  # config/bodies.yaml preset; "" = model.yaml's occupant (the reference body, AM50)
    posture_theta1: float = math.nan  # deg, initial torso angle to +X (model.yaml posture.theta1); NaN = model.yaml
    posture_phi: float = math.nan  # deg, initial torso azimuth about +X (posture.phi)
    posture_theta2: float = math.nan  # deg, initial head-rod angle to +X, double model (posture.theta2)
    forecast_enabled: bool = False  # forecast thread and ~/forecast/* outputs (read-only)
    forecast_rate_hz: float = DEFAULT_FORECAST_RATE  # Hz on the input time axis
    forecast_horizon_s: float = DEFAULT_FORECAST_HORIZON  # s after the last sample
    forecast_profile: str = DEFAULT_FORECAST_PROFILE  # hold | ramp
    forecast_ramp_decel: float = DEFAULT_FORECAST_RAMP_DECEL  # m/s^2, the ramp's target deceleration
    forecast_ramp_jerk: float = DEFAULT_FORECAST_RAMP_JERK  # m/s^3, the ramp's jerk
    forecast_ttc_timeout_s: float = DEFAULT_FORECAST_TTC_TIMEOUT  # s, age at which a time to collision is stale
    position_frame_id: str = DEFAULT_POSITION_FRAME_ID

    @property
    def set_names(self) -> tuple[str, ...]:
        """The parameter set of each lane."""
        if self.family:
            return self.family
        return (self.parameter_set or DEFAULT_PARAMETER_SET[self.model],)

    def overrides(self) -> dict[str, Any]:
        """load_model_config overrides for the geometry and ERR parameters."""
        t_act = None if self.err_activation_time < 0.0 else self.err_activation_time
        posture = {key: getattr(self, name) for name, key in POSTURE_KEYS.items()
                   if not math.isnan(getattr(self, name))}
        return {
            **(preset_overrides(self.body) if self.body else {}),
            **posture,
            "vehicle.sensor_to_hip_x": self.sensor_to_hip[0],
            "vehicle.sensor_to_hip_y": self.sensor_to_hip[1],
            "err.peak_force": self.err_peak_force,
            "err.ramp_slope": self.err_ramp_slope,
            "err.duration": self.err_duration,
            "err.activation_time": t_act,
        }


@dataclass(frozen=True)
class ParamSpec:
    name: str
    unit: str
    description: str
    read_only: bool = False
    lo: float | None = None  # FloatingPointRange for doubles
    hi: float | None = None
    array_length: int | None = None  # fixed-length double arrays
    boolean: bool = False


SPECS: tuple[ParamSpec, ...] = (
    ParamSpec("model", "-", f"pendulum model: {' | '.join(MODELS)}"),
    ParamSpec("parameter_set", "-", "muscle/seat parameter set name (config/parameter_sets.yaml); '' = the model's default"),
    ParamSpec("occupant", "-", f"seat: {' | '.join(OCCUPANTS)}"),
    ParamSpec("drive", "-", f"left- or right-hand drive: {' | '.join(DRIVES)}"),
    ParamSpec("belt", "-", f"belt kind: {' | '.join(BELTS)} (err = electric reversible retractor)"),
    ParamSpec("input", "-", "input topic and type: imu (sensor_msgs/Imu on 'imu') | accel (geometry_msgs/AccelStamped on 'accel')", read_only=True),
    ParamSpec("sensor_to_hip", "m", "[x, y] vector from the sensor point to the occupant's hip point, vehicle frame", array_length=2),
    ParamSpec("mounting_rpy", "rad", "[roll, pitch, yaw] of the IMU frame in the vehicle frame (REP 103 fixed-axis XYZ)", array_length=3),
    ParamSpec("err_peak_force", "N", "ERR force plateau", lo=1.0, hi=1000.0),
    ParamSpec("err_ramp_slope", "N/s", "ERR force ramp-up slope", lo=1.0, hi=1e6),
    ParamSpec("err_duration", "s", "ERR hold time from activation to ramp-down", lo=0.0, hi=1e4),
    ParamSpec("err_activation_time", "s", "ERR time trigger, seconds after the first sample following a (re)start/reset; negative = disabled (only err_command triggers)", lo=-1.0, hi=1e6),
    ParamSpec("max_input_gap", "s", "a stamp gap longer than this resets the model with a warning", lo=1e-4, hi=10.0),
    ParamSpec("max_time_jump_back", "s", "a stamp going back by more than this (looping recording) resets and accepts; less is dropped", lo=0.0, hi=1e6),
    ParamSpec("validity_acceleration", "m/s^2", "horizontal acceleration above which outputs are flagged out of validity (diagnostics WARN)", lo=0.1, hi=1000.0),
    ParamSpec("frame_id", "-", "frame_id of the published displacements and belt force (vehicle frame)"),
    ParamSpec("position_frame_id", "-", "frame_id of the positions and markers: origin at the sensor point, axes of frame_id (urdf/occupant.urdf's root link)"),
    ParamSpec("marker_rate", "Hz", "marker publication rate on the input time axis; 0 = no markers", lo=0.0, hi=1000.0),
    ParamSpec("joint_state_rate", "Hz", "~/joint_states publication rate on the input time axis; 0 = every sample", lo=0.0, hi=1e4),
    ParamSpec("family", "-", "parameter set names simulated together (family mode); empty = single-set mode"),
    ParamSpec("max_input_loss", "-", "share of input samples lost before the node (sequence or stamp gaps) above which diagnostics warn", lo=0.0, hi=1.0),
    ParamSpec("max_latency_p99", "s", "stamp-to-publish latency p99 above which diagnostics warn", lo=1e-4, hi=10.0),
    ParamSpec("parameter_sets_file", "-", "parameter-set file (as `occupant tune` writes); '' = config/parameter_sets.yaml"),
    ParamSpec("body", "-", "occupant size preset of config/bodies.yaml (AF05 | AM50 | AM95); '' = model.yaml's "
              "occupant, the reference body (AM50)"),
    *(ParamSpec(name, SCHEMA[key].unit, f"initial posture, model.yaml {key}; the muscles' rest posture follows it "
                "(muscles.rest_posture)", lo=SCHEMA[key].lo, hi=SCHEMA[key].hi)
      for name, key in POSTURE_KEYS.items()),
    ParamSpec("forecast_enabled", "-", "run the forecast thread and publish ~/forecast/*", read_only=True, boolean=True),
    ParamSpec("forecast_rate_hz", "Hz", "forecast rate on the input time axis, at most one per input sample",
              lo=0.01, hi=MAX_FORECAST_RATE),
    ParamSpec("forecast_horizon_s", "s", "forecast horizon after the last sample; the forecast predicts its end",
              lo=0.001, hi=10.0),
    ParamSpec("forecast_profile", "-", f"vehicle motion assumed over the horizon: {' | '.join(FORECAST_PROFILES)}"),
    ParamSpec("forecast_ramp_decel", "m/s^2", "ramp profile: target deceleration", lo=0.0, hi=100.0),
    ParamSpec("forecast_ramp_jerk", "m/s^3", "ramp profile: jerk towards it", lo=0.01, hi=1e4),
    ParamSpec("forecast_ttc_timeout_s", "s", "a time to collision whose decision stamp is older than this "
              "(before the last input sample) is stale: the forecast predicts the horizon's end", lo=0.001, hi=10.0),
)
SPEC_BY_NAME = {s.name: s for s in SPECS}


@lru_cache(maxsize=1)
def _default_config() -> ModelConfig:
    return load_model_config(model=DEFAULT_MODEL, occupant=DEFAULT_OCCUPANT, belt=DEFAULT_BELT, drive=DEFAULT_DRIVE)


def default_settings() -> NodeSettings:
    """The defaults of `occupant simulate` plus the node's own (assumed) defaults."""
    cfg = _default_config()
    t_act = cfg.err.activation_time
    return NodeSettings(
        model=DEFAULT_MODEL, parameter_set=DEFAULT_PARAMETER_SET[DEFAULT_MODEL],
        occupant=DEFAULT_OCCUPANT, drive=DEFAULT_DRIVE, belt=DEFAULT_BELT, input=DEFAULT_INPUT,
        sensor_to_hip=(float(cfg.sensor_to_hip[0]), float(cfg.sensor_to_hip[1])),
        mounting_rpy=(0.0, 0.0, 0.0),
        err_peak_force=cfg.err.peak_force, err_ramp_slope=cfg.err.ramp_slope, err_duration=cfg.err.duration,
        err_activation_time=DISABLED_ACTIVATION_TIME if math.isnan(t_act) else t_act,
        max_input_gap=DEFAULT_MAX_INPUT_GAP, max_time_jump_back=DEFAULT_MAX_TIME_JUMP_BACK,
        validity_acceleration=DEFAULT_VALIDITY_ACCELERATION, frame_id=DEFAULT_FRAME_ID,
        marker_rate=DEFAULT_MARKER_RATE, joint_state_rate=EVERY_SAMPLE, family=(),
        max_input_loss=DEFAULT_MAX_INPUT_LOSS, max_latency_p99=DEFAULT_MAX_LATENCY_P99,
        posture_theta1=math.degrees(cfg.posture.theta1), posture_phi=math.degrees(cfg.posture.phi),
        posture_theta2=math.degrees(cfg.posture.theta2),
    )


def default_values() -> dict[str, Any]:
    """{parameter name: default value} as declared (lists for arrays)."""
    d = default_settings()
    return {f.name: (list(v) if isinstance(v := getattr(d, f.name), tuple) else v) for f in fields(d)}


def descriptor(spec: ParamSpec, default: Any) -> ParameterDescriptor:
    unit = "" if spec.unit == "-" else f" [{spec.unit}]"
    desc = ParameterDescriptor(
        description=spec.description + unit,
        read_only=spec.read_only,
        additional_constraints=f"{spec.array_length} values" if spec.array_length else "",
    )
    if spec.lo is not None and spec.hi is not None:
        desc.floating_point_range = [FloatingPointRange(from_value=spec.lo, to_value=spec.hi, step=0.0)]
    if spec.name == "family":
        desc.type = ParameterType.PARAMETER_STRING_ARRAY
    elif is_numeric(spec.name):
        # `-p marker_rate:=10` and `err_peak_force: 200` in YAML arrive as integers, which a
        # statically typed double refuses before any callback sees them: the type is left
        # open and numbers_as_doubles() makes them doubles; _coerce refuses what is no number
        desc.dynamic_typing = True
    return desc


def is_numeric(name: str) -> bool:
    """A double or fixed-length double array parameter."""
    spec = SPEC_BY_NAME[name]
    return spec.lo is not None or spec.array_length is not None


def numbers_as_doubles(params: Sequence[Any]) -> list[Any]:
    """rclpy Parameters with integers (or integer arrays) for numeric parameters turned into doubles."""
    out = []
    for p in params:
        if p.name in SPEC_BY_NAME and is_numeric(p.name):
            if p.type_ == Parameter.Type.INTEGER:
                p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            elif p.type_ == Parameter.Type.INTEGER_ARRAY:
                p = Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in p.value])
        out.append(p)
    return out


def settings_from_values(values: Mapping[str, Any], base: NodeSettings | None = None) -> NodeSettings:
    """NodeSettings from {name: value}; missing names keep base's value. Raises ConfigError."""
    s = base or default_settings()
    changes: dict[str, Any] = {}
    for name, value in values.items():
        if name not in SPEC_BY_NAME:
            continue  # use_sim_time and other node-level parameters are not ours
        changes[name] = _coerce(name, value)
    s = replace(s, **changes)
    _check_choices(s)
    return s


def _number(name: str, value: Any) -> float:
    # bool is an int in Python, but True is no ERR force
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name}: {value!r} is not a number")
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"{name}: {value!r} is not a finite number")
    return v


def _coerce(name: str, value: Any) -> Any:
    """A parameter value as NodeSettings holds it; ConfigError naming the parameter otherwise.

    rclpy's descriptors already refuse other types at the node; this also holds for
    callers that pass plain values (tests, tools).
    """
    spec = SPEC_BY_NAME[name]
    if name == "family" or spec.array_length is not None:
        if value is None:
            value = ()
        # rclpy hands arrays over as list or array.array
        if isinstance(value, (str, bytes)) or not isinstance(value, collections.abc.Sequence):
            raise ConfigError(f"{name}: expected a list, got {value!r}")
    if spec.boolean:
        if not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        return value
    if name == "family":
        if not all(isinstance(v, str) for v in value):
            raise ConfigError(f"{name}: parameter set names must be strings, got {list(value)!r}")
        names = tuple(value)
        if any(not n for n in names):
            raise ConfigError("family: parameter set names must not be empty")
        if len(set(names)) != len(names):
            raise ConfigError(f"family: duplicate parameter set names in {list(names)}")
        return names
    if spec.array_length is not None:
        if len(value) != spec.array_length:
            raise ConfigError(f"{name}: expected {spec.array_length} numbers, got {len(value)}")
        try:
            return tuple(_number(name, v) for v in value)
        except ConfigError:
            raise ConfigError(f"{name}: values must be finite numbers, got {list(value)!r}") from None
    if spec.lo is not None:
        v = _number(name, value)
        assert spec.hi is not None
        if not spec.lo <= v <= spec.hi:
            raise ConfigError(f"{name}: {v:g} is outside [{spec.lo:g}, {spec.hi:g}] {spec.unit}")
        return v
    if not isinstance(value, str):
        raise ConfigError(f"{name}: expected a string, got {value!r}")
    return value


def _check_choices(s: NodeSettings) -> None:
    for name, options in (("model", MODELS), ("occupant", OCCUPANTS), ("drive", DRIVES),
                          ("belt", BELTS), ("input", INPUTS), ("forecast_profile", FORECAST_PROFILES)):
        if getattr(s, name) not in options:
            raise ConfigError(f"{name}: {getattr(s, name)!r} is not one of {', '.join(options)}")
    for name in ("frame_id", "position_frame_id"):
        if not getattr(s, name):
            raise ConfigError(f"{name}: must not be empty")
    if s.body:
        preset_overrides(s.body)  # the presets' own rule: ConfigError naming the known ones


def build_configs(s: NodeSettings) -> list[ModelConfig]:
    """One ModelConfig per lane. Raises ConfigError naming the bad value."""
    return [
        load_model_config(model=s.model, parameter_set=name, occupant=s.occupant, belt=s.belt,
                          drive=s.drive, overrides=s.overrides(),
                          parameter_sets_yaml=Path(s.parameter_sets_file) if s.parameter_sets_file else None)
        for name in s.set_names
    ]


def build_stepper(s: NodeSettings) -> Stepper:
    """A Stepper over all lanes. Raises ConfigError or EquilibriumError."""
    return Stepper(build_configs(s))


def sets_file_identity(s: NodeSettings) -> tuple[str, str]:
    """(absolute path, sha256) of the parameter-set file the lanes are built from; sha256 "unreadable"
    if it cannot be read now (it was when the lanes were built)."""
    path = (Path(s.parameter_sets_file) if s.parameter_sets_file else bundled_parameter_sets_file()).absolute()
    try:
        with open(path, "rb") as fh:
            return str(path), hashlib.file_digest(fh, "sha256").hexdigest()
    except OSError:
        return str(path), "unreadable"


def structural_change(old: NodeSettings, new: NodeSettings) -> list[str]:
    """Names of changed parameters that need a new Stepper (state reset)."""
    return [n for n in sorted(STRUCTURAL) if getattr(old, n) != getattr(new, n)]


def changed(old: NodeSettings, new: NodeSettings) -> list[str]:
    return [f.name for f in fields(old) if getattr(old, f.name) != getattr(new, f.name)]


def parameter_items() -> Sequence[tuple[str, Any, ParameterDescriptor]]:
    """(name, default, descriptor) for Node.declare_parameters."""
    defaults = default_values()
    return [(s.name, defaults[s.name], descriptor(s, defaults[s.name])) for s in SPECS]
