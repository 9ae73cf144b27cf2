"""A design's factors (docs/sweep.md): their units and kinds, and the rule a factor value obeys.

One rule for every place a factor value comes from: a design's fixed, grid and random
values, and a case table's occupant columns.
"""

from __future__ import annotations

import math
from typing import Any

from ..config import BELTS, DRIVES, OCCUPANTS
from ..errors import ConfigError, quote
from ..model.manoeuvres import GENERATORS
from . import _occupants as occupants

# factor -> (unit, kind): "float" factors need finite numbers; "choice" factors strings
FACTORS: dict[str, tuple[str, str]] = {
    "manoeuvre": ("-", "choice"),  # braking | lane-change | combined
    "severity_g": ("g", "float"),  # peak acceleration; combined: total, split by lateral_share
    "onset": ("s", "float"),
    "duration": ("s", "float"),
    "rise": ("s", "float"),  # braking ramp time
    "lateral_share": ("-", "float"),  # combined: lateral part of severity (rest: braking); omitted = both full
    "left_first": ("-", "float"),  # lane change direction (1 left first, 0 right first)
    "speed": ("m/s", "float"),  # sets the yaw rate a_y / v
    "err_time": ("s", "float"),  # the ERR trigger signal rises at the first sample at or after it
    "crash_time": ("s", "float"),  # impact time for the excursion at impact
    "occupant": ("-", "choice"),
    "drive": ("-", "choice"),
    "belt": ("-", "choice"),
    "parameter_set": ("-", "choice"),
    # who sits there (occupants.py): a body preset or a drawn population, or the size itself
    "body": ("-", "choice"),  # AF05 | AM50 | AM95; random: also {population: NAME}
    "sex": ("-", "choice"),  # female | male
    "stature": ("m", "float"),
    "mass": ("kg", "float"),
    "bmi": ("kg/m^2", "float"),  # mass = bmi x stature^2
    "back_angle": ("deg", "float"),  # the backrest, and the torso's initial angle against it
    "lean": ("deg", "float"),  # the torso's initial angle (posture.theta1), e.g. 60: leaning forward off the backrest
    "lean_side": ("deg", "float"),  # its azimuth (posture.phi)
    "head_angle": ("deg", "float"),  # the head's initial angle (posture.theta2)
}
CHOICES = {"manoeuvre": tuple(sorted(GENERATORS)), "occupant": OCCUPANTS, "drive": DRIVES, "belt": BELTS}
# valid ranges of the float factors (inclusive)
RANGES = {"severity_g": (0.0, 5.0), "onset": (0.0, math.inf), "duration": (1e-3, math.inf), "rise": (0.0, math.inf),
          "lateral_share": (0.0, 1.0), "left_first": (0.0, 1.0), "speed": (0.1, math.inf),
          "err_time": (0.0, math.inf), "crash_time": (0.0, math.inf), **occupants.RANGES}


def number(where: str, v: Any) -> float:
    """A finite number (ConfigError naming `where`); a bool only for left_first."""
    if isinstance(v, bool) and where.split(".")[-1].split("[")[0] != "left_first":
        raise ConfigError(f"{where}: expected a number, got {quote(v)}")
    if not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ConfigError(f"{where}: expected a finite number, got {quote(v)}")
    return float(v)


def value(where: str, name: str, v: Any) -> Any:
    """Factor `name`'s value v, checked (ConfigError naming `where`): a number in the factor's range, or a
    known name."""
    if name not in FACTORS:
        raise ConfigError(f"{where}: unknown factor {quote(name)} (known: {', '.join(FACTORS)})")
    if FACTORS[name][1] == "float":
        x = number(where, v)
        lo, hi = RANGES[name]
        if not lo <= x <= hi:
            raise ConfigError(f"{where}: {quote(x)} is outside [{lo:g}, {hi:g}] {FACTORS[name][0]}")
        return x
    occupants.check_name(where, name, v)  # body and sex: their own rules, for a value of any type
    if not isinstance(v, str) or not v:
        raise ConfigError(f"{where}: expected a name, got {quote(v)}")
    if name in CHOICES and v not in CHOICES[name]:
        raise ConfigError(f"{where}: {quote(v)} is not one of {', '.join(CHOICES[name])}")
    return v


__all__ = ["FACTORS", "CHOICES", "RANGES", "number", "value"]
