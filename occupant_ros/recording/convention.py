"""The volunteer-recording convention: topic names, ROS 2 types, and the `dataset` metadata record.

See docs/recording-convention.md for the prose version. Everything a reader or
writer must agree on lives here, so reader.py and writer.py hold no literals.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from occupant_ros.errors import RecordingError

# --------------------------------------------------------------------------- MCAP profile
PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
METADATA_NAME = "dataset"

# --------------------------------------------------------------------------- frames
IMU_FRAME = "imu_link"  # sensor frame; the convention assumes identity mounting in base_link
VEHICLE_FRAME = "base_link"  # REP 103: x forward, y left, z up

# Gravitational acceleration [m/s²], [S footnote 4]. A level IMU at rest reads +G on z (REP 145).
GRAVITY_MPS2 = 9.81

# --------------------------------------------------------------------------- type names
IMU_TYPE = "sensor_msgs/msg/Imu"
ACCEL_TYPE = "geometry_msgs/msg/AccelStamped"
BOOL_TYPE = "std_msgs/msg/Bool"
POINT_TYPE = "geometry_msgs/msg/PointStamped"
VECTOR_TYPE = "geometry_msgs/msg/Vector3Stamped"

# --------------------------------------------------------------------------- topics
IMU_TOPIC = "/vehicle/imu"
ACCEL_TOPIC = "/vehicle/accel"
ERR_TOPIC = "/vehicle/err_command"

BODIES = ("head", "t1")
CORRIDOR_BOUNDS = ("mean", "lower", "upper")
REFERENCE_DISPLACEMENT_TOPICS: dict[tuple[str, str], str] = {
    (body, bound): f"/reference/{body}_displacement/{bound}" for body in BODIES for bound in CORRIDOR_BOUNDS
}
BELT_FORCE_TOPICS: dict[str, str] = {bound: f"/reference/belt_force/{bound}" for bound in CORRIDOR_BOUNDS}
# Predicted topics written by `occupant replay --output-bag`.
PREDICTED_DISPLACEMENT_TOPICS: dict[str, str] = {body: f"/occupant/{body}_displacement" for body in BODIES}

_VOLUNTEER_ID = re.compile(r"^[A-Za-z0-9_]+$")


def volunteer_topic(volunteer_id: str, body: str) -> str:
    """Topic of one volunteer's individual run, e.g. /volunteer/P07/head_displacement."""
    if not _VOLUNTEER_ID.match(volunteer_id):
        raise RecordingError(f"volunteer id {volunteer_id!r} must be letters, digits or '_'")
    if body not in BODIES:
        raise RecordingError(f"body {body!r} is not one of {', '.join(BODIES)}")
    return f"/volunteer/{volunteer_id}/{body}_displacement"


def is_reference_topic(topic: str) -> bool:
    """True for the small kinematic reference channels (/reference/*, /volunteer/*)."""
    return topic.startswith("/reference/") or topic.startswith("/volunteer/")


# --------------------------------------------------------------------------- message definitions
# Field lines of each .msg file as shipped by ROS 2 Jazzy (comments dropped).
# Dependencies are referenced the way the .msg files do (same-package types unqualified).
_MSG_FIELDS: dict[str, str] = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/msg/Bool": "bool data\n",
    "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/PointStamped": "std_msgs/Header header\nPoint point\n",
    "geometry_msgs/msg/Vector3Stamped": "std_msgs/Header header\nVector3 vector\n",
    "geometry_msgs/msg/Accel": "Vector3  linear\nVector3  angular\n",
    "geometry_msgs/msg/AccelStamped": "std_msgs/Header header\nAccel accel\n",
    "sensor_msgs/msg/Imu": (
        "std_msgs/Header header\n"
        "geometry_msgs/Quaternion orientation\n"
        "float64[9] orientation_covariance\n"
        "geometry_msgs/Vector3 angular_velocity\n"
        "float64[9] angular_velocity_covariance\n"
        "geometry_msgs/Vector3 linear_acceleration\n"
        "float64[9] linear_acceleration_covariance\n"
    ),
}
_DEFINITION_SEPARATOR = "=" * 80 + "\n"
_PRIMITIVES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 string wstring".split()
)


def _short_name(full_name: str) -> str:
    pkg, _, name = full_name.split("/")
    return f"{pkg}/{name}"


def _dependencies(full_name: str) -> list[str]:
    """Non-primitive field types of a message as pkg/msg/Type, sorted like rosbag2's std::set."""
    pkg = full_name.split("/")[0]
    deps: set[str] = set()
    for line in _MSG_FIELDS[full_name].splitlines():
        type_token = re.sub(r"\[.*\]$", "", line.split()[0])
        if type_token in _PRIMITIVES:
            continue
        dep_pkg, _, dep_name = type_token.rpartition("/")
        deps.add(f"{dep_pkg or pkg}/msg/{dep_name}")
    return sorted(deps, key=_short_name)


def _compose_definition(full_name: str) -> str:
    """Concatenated definition with dependencies, in rosbag2's (mcap storage) depth-first order."""
    seen: set[str] = set()

    def append(name: str) -> str:
        text = _MSG_FIELDS[name]
        for dep in _dependencies(name):
            if dep not in seen:
                seen.add(dep)
                text += "\n" + _DEFINITION_SEPARATOR + f"MSG: {_short_name(dep)}\n" + append(dep)
        return text

    return append(full_name)


IMU_DEFINITION = _compose_definition(IMU_TYPE)
ACCEL_DEFINITION = _compose_definition(ACCEL_TYPE)
BOOL_DEFINITION = _compose_definition(BOOL_TYPE)
POINT_DEFINITION = _compose_definition(POINT_TYPE)
VECTOR_DEFINITION = _compose_definition(VECTOR_TYPE)

MESSAGE_DEFINITIONS: dict[str, str] = {
    IMU_TYPE: IMU_DEFINITION,
    ACCEL_TYPE: ACCEL_DEFINITION,
    BOOL_TYPE: BOOL_DEFINITION,
    POINT_TYPE: POINT_DEFINITION,
    VECTOR_TYPE: VECTOR_DEFINITION,
}

# Topic -> type for the fixed topics; reference/volunteer topics are matched by prefix.
FIXED_TOPIC_TYPES: dict[str, str] = {
    IMU_TOPIC: IMU_TYPE,
    ACCEL_TOPIC: ACCEL_TYPE,
    ERR_TOPIC: BOOL_TYPE,
    **{topic: POINT_TYPE for topic in REFERENCE_DISPLACEMENT_TOPICS.values()},
    **{topic: VECTOR_TYPE for topic in BELT_FORCE_TOPICS.values()},
}

# --------------------------------------------------------------------------- dataset metadata
MANOEUVRES = ("braking", "lane_change", "combined")
OCCUPANTS = ("passenger", "driver")
BELTS = ("standard", "err")
CORRIDOR_DEFINITIONS = ("mean_sd", "median_q16_q84")
PROVENANCE_STATUSES = ("published", "assumed")
METADATA_FIELDS = (
    "study",
    "dataset_no",
    "manoeuvre",
    "occupant",
    "belt",
    "err_settings",
    "seat_back_angle_deg",
    "sensor_to_hip_m",
    "subjects",
    "corridor_definition",
    "onset_s",
    "sources",
    "provenance",
    "reconstruction",
    "generator",
)
# Numeric metadata fields whose provenance must be declared.
_NUMERIC_FIELDS = ("seat_back_angle_deg", "sensor_to_hip_m", "onset_s", "subjects")


@dataclass(frozen=True)
class ErrSettings:
    """Electrical reversible retractor (ERR) activation of the recorded test."""

    force_N: float
    trigger_before_onset_s: float  # trigger this long before manoeuvre onset
    release_after_onset_s: float | None = None  # None: held to the end of the recording


@dataclass(frozen=True)
class Subjects:
    male: int
    female: int
    tests: int | None = None  # number of tests when it differs from the number of volunteers

    @property
    def total(self) -> int:
        return self.male + self.female


@dataclass(frozen=True)
class Provenance:
    status: str  # "published" | "assumed"
    source: str  # source key such as "S 3.3.1; O13", or "assumed"
    note: str = ""  # why this value (rationale for assumed values, choice among published ones)


@dataclass(frozen=True)
class DatasetMetadata:
    """The `dataset` metadata record of a recording, validated on construction."""

    study: str
    dataset_no: int | None
    manoeuvre: str
    occupant: str
    belt: str
    err_settings: ErrSettings | None
    seat_back_angle_deg: float
    sensor_to_hip_m: tuple[float, float, float]
    subjects: Subjects
    corridor_definition: str
    onset_s: float  # manoeuvre onset, seconds after the first /vehicle/imu header stamp
    sources: tuple[str, ...]
    provenance: Mapping[str, Provenance] = field(default_factory=dict)
    reconstruction: bool = False
    generator: str = ""

    def __post_init__(self) -> None:
        problems = _validate(self)
        if problems:
            raise RecordingError("invalid dataset metadata: " + "; ".join(problems))

    def to_record(self) -> dict[str, str]:
        """MCAP metadata is str -> str: scalars as text, structured values JSON-encoded."""
        err = None
        if self.err_settings is not None:
            err = {
                "force_N": self.err_settings.force_N,
                "trigger_before_onset_s": self.err_settings.trigger_before_onset_s,
                "release_after_onset_s": self.err_settings.release_after_onset_s,
            }
        subjects: dict[str, int] = {"male": self.subjects.male, "female": self.subjects.female}
        if self.subjects.tests is not None:
            subjects["tests"] = self.subjects.tests
        provenance = {
            key: {"status": p.status, "source": p.source, **({"note": p.note} if p.note else {})}
            for key, p in sorted(self.provenance.items())
        }
        return {
            "study": self.study,
            "dataset_no": json.dumps(self.dataset_no),
            "manoeuvre": self.manoeuvre,
            "occupant": self.occupant,
            "belt": self.belt,
            "err_settings": json.dumps(err),
            "seat_back_angle_deg": repr(float(self.seat_back_angle_deg)),
            "sensor_to_hip_m": json.dumps([float(v) for v in self.sensor_to_hip_m]),
            "subjects": json.dumps(subjects),
            "corridor_definition": self.corridor_definition,
            "onset_s": repr(float(self.onset_s)),
            "sources": json.dumps(list(self.sources)),
            "provenance": json.dumps(provenance, sort_keys=True),
            "reconstruction": "true" if self.reconstruction else "false",
            "generator": self.generator,
        }

    @classmethod
    def from_record(cls, record: Mapping[str, str], where: str = "metadata") -> DatasetMetadata:
        """Parse and validate a `dataset` record; any problem -> RecordingError naming `where`."""
        missing = [name for name in METADATA_FIELDS if name not in record]
        if missing:
            raise RecordingError(f"{where}: 'dataset' record lacks {', '.join(missing)}")
        try:
            err_raw = _json(record, "err_settings")
            err = None
            if err_raw is not None:
                if not isinstance(err_raw, dict):
                    raise ValueError("err_settings must be a JSON object or null")
                release = err_raw.get("release_after_onset_s")
                err = ErrSettings(
                    force_N=_number(err_raw.get("force_N"), "err_settings.force_N"),
                    trigger_before_onset_s=_number(
                        err_raw.get("trigger_before_onset_s"), "err_settings.trigger_before_onset_s"
                    ),
                    release_after_onset_s=None
                    if release is None
                    else _number(release, "err_settings.release_after_onset_s"),
                )
            subjects_raw = _json(record, "subjects")
            if not isinstance(subjects_raw, dict):
                raise ValueError("subjects must be a JSON object")
            tests = subjects_raw.get("tests")
            subjects = Subjects(
                male=_count(subjects_raw.get("male"), "subjects.male"),
                female=_count(subjects_raw.get("female"), "subjects.female"),
                tests=None if tests is None else _count(tests, "subjects.tests"),
            )
            hip = _json(record, "sensor_to_hip_m")
            if not (isinstance(hip, list) and len(hip) == 3):
                raise ValueError("sensor_to_hip_m must be a JSON list [x, y, z]")
            sources = _json(record, "sources")
            if not (isinstance(sources, list) and all(isinstance(s, str) for s in sources)):
                raise ValueError("sources must be a JSON list of strings")
            prov_raw = _json(record, "provenance")
            if not isinstance(prov_raw, dict):
                raise ValueError("provenance must be a JSON object")
            provenance: dict[str, Provenance] = {}
            for key, entry in prov_raw.items():
                if not (isinstance(entry, dict) and isinstance(entry.get("status"), str)):
                    raise ValueError(f"provenance[{key!r}] must be an object with a status")
                provenance[key] = Provenance(
                    status=entry["status"], source=str(entry.get("source", "")), note=str(entry.get("note", ""))
                )
            dataset_no = _json(record, "dataset_no")
            if dataset_no is not None and (isinstance(dataset_no, bool) or not isinstance(dataset_no, int)):
                raise ValueError("dataset_no must be an integer or null")
            if record["reconstruction"] not in ("true", "false"):
                raise ValueError(f"reconstruction must be 'true' or 'false', not {record['reconstruction']!r}")
            return cls(
                study=record["study"],
                dataset_no=dataset_no,
                manoeuvre=record["manoeuvre"],
                occupant=record["occupant"],
                belt=record["belt"],
                err_settings=err,
                seat_back_angle_deg=_number(record["seat_back_angle_deg"], "seat_back_angle_deg"),
                sensor_to_hip_m=tuple(_number(v, "sensor_to_hip_m") for v in hip),
                subjects=subjects,
                corridor_definition=record["corridor_definition"],
                onset_s=_number(record["onset_s"], "onset_s"),
                sources=tuple(sources),
                provenance=provenance,
                reconstruction=record["reconstruction"] == "true",
                generator=record["generator"],
            )
        except ValueError as exc:
            raise RecordingError(f"{where}: invalid 'dataset' record: {exc}") from None
        except RecordingError as exc:
            raise RecordingError(f"{where}: {exc}") from None


def _json(record: Mapping[str, str], name: str) -> Any:
    try:
        return json.loads(record[name])
    except json.JSONDecodeError:
        raise ValueError(f"{name} is not valid JSON: {record[name][:60]!r}") from None


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number, not {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, not {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be finite, not {value!r}")
    return number


def _count(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, not {value!r}")
    return value


def _validate(meta: DatasetMetadata) -> list[str]:
    problems: list[str] = []
    if not meta.study:
        problems.append("study is empty")
    if meta.manoeuvre not in MANOEUVRES:
        problems.append(f"manoeuvre {meta.manoeuvre!r} is not one of {'|'.join(MANOEUVRES)}")
    if meta.occupant not in OCCUPANTS:
        problems.append(f"occupant {meta.occupant!r} is not one of {'|'.join(OCCUPANTS)}")
    if meta.belt not in BELTS:
        problems.append(f"belt {meta.belt!r} is not one of {'|'.join(BELTS)}")
    if (meta.belt == "err") != (meta.err_settings is not None):
        problems.append("err_settings must be given exactly when belt is 'err'")
    if meta.err_settings is not None:
        err = meta.err_settings
        if not (math.isfinite(err.force_N) and err.force_N > 0):
            problems.append(f"err_settings.force_N must be > 0, not {err.force_N}")
        if not (math.isfinite(err.trigger_before_onset_s) and err.trigger_before_onset_s >= 0):
            problems.append("err_settings.trigger_before_onset_s must be >= 0")
    if meta.corridor_definition not in CORRIDOR_DEFINITIONS:
        problems.append(
            f"corridor_definition {meta.corridor_definition!r} is not one of {'|'.join(CORRIDOR_DEFINITIONS)}"
        )
    if not (math.isfinite(meta.seat_back_angle_deg) and 60.0 <= meta.seat_back_angle_deg <= 150.0):
        problems.append(f"seat_back_angle_deg {meta.seat_back_angle_deg} outside 60..150 deg to horizontal")
    if len(meta.sensor_to_hip_m) != 3 or not all(math.isfinite(v) for v in meta.sensor_to_hip_m):
        problems.append("sensor_to_hip_m must be three finite numbers")
    if not (math.isfinite(meta.onset_s) and meta.onset_s >= 0):
        problems.append(f"onset_s must be finite and >= 0, not {meta.onset_s}")
    if meta.subjects.total <= 0:
        problems.append("subjects must count at least one volunteer")
    if meta.dataset_no is not None and meta.dataset_no <= 0:
        problems.append(f"dataset_no must be positive, not {meta.dataset_no}")
    for key, prov in meta.provenance.items():
        if prov.status not in PROVENANCE_STATUSES:
            problems.append(f"provenance[{key!r}].status {prov.status!r} is not published|assumed")
        elif prov.status == "published" and not prov.source.strip():
            problems.append(f"provenance[{key!r}] is published but names no source")
    required = list(_NUMERIC_FIELDS)
    if meta.err_settings is not None:
        required += ["err_settings.force_N", "err_settings.trigger_before_onset_s"]
        if meta.err_settings.release_after_onset_s is not None:
            required.append("err_settings.release_after_onset_s")
    undeclared = [key for key in required if key not in meta.provenance]
    if undeclared:
        problems.append(f"provenance lacks {', '.join(undeclared)}")
    return problems
