"""Occupant presets (config/bodies.yaml): a name -> the model.yaml keys body.stature and body.mass.

The scaling from the reference body is the model core's (occupant_ros.model.params.BodyScale);
this module only reads the presets and turns a name, a volunteer group or a backrest angle into
configuration overrides.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from .config import SCHEMA
from .errors import ConfigError, quote, quote_names
from .loading import read_yaml
from .paths import config_dir

PRESET_KEYS = {"stature": "body.stature", "mass": "body.mass"}
SEXES = ("female", "male")


def presets() -> dict[str, dict[str, float]]:
    """{preset name: {"body.stature": m, "body.mass": kg}} of config/bodies.yaml."""
    return _table()[0]


def preset_sex(name: str) -> str:
    """The sex of preset `name` (female or male); ConfigError naming the known presets otherwise."""
    preset_overrides(name)
    return _table()[1][name]


@lru_cache(maxsize=1)
def _table() -> tuple[dict[str, dict[str, float]], dict[str, str]]:
    path = config_dir() / "bodies.yaml"
    tree = read_yaml(path)
    if not isinstance(tree, dict) or not tree:
        raise ConfigError(f"{path.name}: expected a mapping of presets")
    out: dict[str, dict[str, float]] = {}
    sexes: dict[str, str] = {}
    for name, entry in tree.items():
        if not isinstance(entry, dict) or set(entry) != {"description", "sex", *PRESET_KEYS}:
            raise ConfigError(f"{path.name}: {quote(name)} needs description, sex, stature and mass")
        sex = entry["sex"]
        if not isinstance(sex, dict) or sex.get("value") not in SEXES or not sex.get("source"):
            raise ConfigError(f"{path.name}: {name}.sex needs a value ({', '.join(SEXES)}) and a source")
        values: dict[str, float] = {}
        for key, path_key in PRESET_KEYS.items():
            leaf, spec = entry[key], SCHEMA[path_key]
            if not isinstance(leaf, dict) or leaf.get("unit") != spec.unit or not leaf.get("source"):
                raise ConfigError(f"{path.name}: {name}.{key} needs a value, unit {spec.unit} and a source")
            values[path_key] = leaf["value"]
        out[str(name)] = values
        sexes[str(name)] = sex["value"]
    return out, sexes


def preset_overrides(name: object) -> dict[str, Any]:
    """The model.yaml overrides of preset `name`; ConfigError naming the known presets for any other value."""
    table = presets()
    if not isinstance(name, str) or name not in table:
        raise ConfigError(f"body: {quote(name)} is not a preset ({quote_names(table)})")
    return dict(table[name])


# the body standing for a volunteer group: the middle body of its majority sex (docs/model.md)
GROUP_BODIES = {"male": "AM50", "female": "AF50"}


def group_body(male: int, female: int) -> str:
    """The preset standing for a group of `male` men and `female` women: the 50th-percentile body
    of the majority (a tie counts as male: the thesis's and the reference body's sex)."""
    return GROUP_BODIES["female" if female > male else "male"]


def backrest_overrides(angle_deg: float) -> dict[str, Any]:
    """The model.yaml overrides of a backrest at `angle_deg` [deg from +X]: the seat back, and the torso's
    initial angle resting against it (as model.yaml's defaults do, thesis §3.1.2)."""
    return {"seat.back_angle": float(angle_deg), "posture.theta1": float(angle_deg)}


__all__ = ["GROUP_BODIES", "SEXES", "backrest_overrides", "group_body", "presets", "preset_overrides",
           "preset_sex"]
