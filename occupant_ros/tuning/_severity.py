"""Severity response: peak excursions of every set of a family against manoeuvre severity.

Braking uses the pulse of the calibration targets' passenger braking (raised-cosine rise, hold)
at every severity; the lane change that of their lane change. Computed with the model now; read
by docs/validation/severity.py and the severity requirements' test.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..config import load_model_config, load_parameter_sets
from ..model import Stepper
from ..paths import config_dir
from .calibration import ONSET, manoeuvre_samples, standard_manoeuvre
from .targets import Manoeuvre, Targets

BRAKING_SEVERITIES = tuple(round(0.1 * i, 1) for i in range(1, 13))  # [g]
LATERAL_SEVERITIES = tuple(round(0.1 * i, 1) for i in range(1, 9))  # [g]
POINTS = ("head", "t1", "chest")
ERR_FORCE, ERR_LEAD = 170.0, 0.2  # [N], [s] the SAFER Longitudinal ERR (thesis §2.3.1)


@dataclass(frozen=True)
class SeverityCurve:
    """Peak excursion [m] (sets x severities) per point, for one family and case."""

    model: str
    case: str  # passenger | driver | passenger_err | lane_change
    sets: tuple[str, ...]
    severities: tuple[float, ...]  # [g]
    peaks: dict[str, np.ndarray]  # point -> (sets, severities)


def _pulse(targets: Targets, generator: str, occupant: str) -> Manoeuvre:
    m = standard_manoeuvre(targets, generator, occupant)
    if m is None:
        raise LookupError(f"the calibration targets have no standard-belt {generator} manoeuvre of a {occupant}")
    return m


def severity_curve(targets: Targets, model: str, case: str, base: Path | None = None) -> SeverityCurve:
    """Peaks of every set of `model`'s family (configuration directory `base`) over the severities."""
    base = base or config_dir()
    lateral = case == "lane_change"
    pulse = _pulse(targets, "lane_change" if lateral else "braking", "driver" if case == "driver" else "passenger")
    severities = LATERAL_SEVERITIES if lateral else BRAKING_SEVERITIES
    err = case == "passenger_err"
    if err:
        pulse = replace(pulse, err_force=ERR_FORCE, err_lead=ERR_LEAD)
    overrides = {"err.activation_time": ONSET - ERR_LEAD, "err.peak_force": ERR_FORCE} if err else {}
    sets = load_parameter_sets(base / "parameter_sets.yaml")[model]
    samples = np.stack([manoeuvre_samples(replace(pulse, severity_g=g))[0] for g in severities])
    axis = 1 if lateral else 0
    peaks = {p: np.empty((len(sets), len(severities))) for p in POINTS}
    for i, name in enumerate(sets):
        cfg = load_model_config(model, parameter_set=name, occupant=pulse.occupant, belt=pulse.belt,
                                overrides=overrides, model_yaml=base / "model.yaml",
                                parameter_sets_yaml=base / "parameter_sets.yaml")
        res = Stepper(cfg, lanes=len(severities)).run(samples)
        for p in POINTS:
            trace = getattr(res, p)[..., axis]
            peaks[p][i] = np.abs(trace).max(axis=1) if lateral else trace.max(axis=1)
    return SeverityCurve(model, case, tuple(sets), severities, peaks)


def lock_interval(severities: tuple[float, ...], lock_g: float) -> tuple[int, int] | None:
    """Indices (i, i + 1) of the severities on either side of the retractor's lock threshold."""
    for i in range(len(severities) - 1):
        if severities[i] < lock_g <= severities[i + 1]:
            return i, i + 1
    return None
