"""A recording as model inputs: the configs its metadata implies, and its reference channels."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..bodies import backrest_overrides, group_body, preset_overrides
from ..config import SetChoice, choose_parameter_sets, load_model_config
from ..model import ModelConfig
from ..paths import shipped_config_dir
from ..recording import DatasetMetadata
from ..recording import convention as cv

# Model output columns compared and resampled: head xyz, T1 xyz, chest (sternum point) xyz, belt tension.
OUTPUT_COLUMNS = ("head_x", "head_y", "head_z", "t1_x", "t1_y", "t1_z", "chest_x", "chest_y", "chest_z", "belt_force")
_AXES = "xyz"


@dataclass(frozen=True)
class ReferenceChannel:
    """One compared channel: the reference mean and corridor on the recording's time base (s after first IMU stamp)."""

    name: str  # e.g. head_x, t1_y, chest_x, belt_force (an OUTPUT_COLUMNS entry)
    topic: str  # the mean topic
    unit: str  # m | N
    t: np.ndarray
    mean: np.ndarray
    lower: np.ndarray | None
    upper: np.ndarray | None

    @property
    def column(self) -> int:
        return OUTPUT_COLUMNS.index(self.name)



def parameter_set_names(model: str, parameter_set: str | None, family: bool) -> list[str]:
    """Names of the bundled sets to run: the whole family, the named one, or the default."""
    return [c.label for c in choose_parameter_sets(model, None, parameter_set, family)]


def as_choices(sets: Sequence[str | SetChoice]) -> list[SetChoice]:
    """Set names of the bundled file, or SetChoices, as SetChoices."""
    return [s if isinstance(s, SetChoice) else SetChoice(s, s, None) for s in sets]


def recording_occupant(meta: DatasetMetadata, model_yaml: Path | None = None) -> dict[str, Any]:
    """The occupant a recording implies, as model.yaml overrides: its seat-back angle (the torso starting
    against it) and the body standing for its volunteer group (bodies.group_body) -- each unless the model
    file (`model_yaml`, default config_dir()'s) chooses its own: a seat back (seat.back_angle,
    posture.theta1) or body (body.stature, body.mass) other than the shipped model.yaml's."""
    mine, shipped = (load_model_config(model_yaml=f) for f in (model_yaml, shipped_config_dir() / "model.yaml"))
    over: dict[str, Any] = {}
    if (mine.seat.back_angle, mine.posture.theta1) == (shipped.seat.back_angle, shipped.posture.theta1):
        over.update(backrest_overrides(meta.seat_back_angle_deg))
    if mine.body_scale == shipped.body_scale:
        over.update(preset_overrides(group_body(meta.subjects.male, meta.subjects.female)))
    return over


def recording_overrides(meta: DatasetMetadata, has_err_topic: bool, model_yaml: Path | None = None) -> dict[str, Any]:
    """Config overrides the recording's metadata implies: the sensor position, the ERR force and timing,
    and the occupant (recording_occupant)."""
    over: dict[str, Any] = {
        "vehicle.sensor_to_hip_x": float(meta.sensor_to_hip_m[0]),
        "vehicle.sensor_to_hip_y": float(meta.sensor_to_hip_m[1]),
        **recording_occupant(meta, model_yaml),
    }
    if meta.err_settings is not None:
        over["err.peak_force"] = float(meta.err_settings.force_N)
        if not has_err_topic:
            # No trigger signal recorded: fire at the documented time before onset.
            over["err.activation_time"] = meta.onset_s - meta.err_settings.trigger_before_onset_s
    return over


def recording_configs(meta: DatasetMetadata, model: str, sets: Sequence[str | SetChoice], drive: str,
                      overrides: dict[str, Any], has_err_topic: bool) -> list[ModelConfig]:
    """One config per set: belt, seat back and occupant from the recording (recording_overrides, a seat back
    or body the model file chooses kept); `overrides` (--body, --set) win over the recording's."""
    over = {**recording_overrides(meta, has_err_topic), **overrides}
    return [
        load_model_config(model=model, parameter_set=c.name, occupant=meta.occupant, belt=meta.belt,
                          drive=drive, overrides=over, parameter_sets_yaml=c.file)
        for c in as_choices(sets)
    ]


def reference_channels(raw: dict[str, tuple[np.ndarray, np.ndarray]], t0: float) -> list[ReferenceChannel]:
    """The comparable channels among /reference/* (components that are not all NaN).

    The optional bodies (cv.OPTIONAL_BODIES, the chest) give channels only where the recording has them.
    """
    groups: list[tuple[str, dict[str, str], str, tuple[int, ...]]] = [
        (body, {b: cv.REFERENCE_DISPLACEMENT_TOPICS[(body, b)] for b in cv.CORRIDOR_BOUNDS}, "m", (0, 1, 2))
        for body in cv.REFERENCE_BODIES
    ]
    groups.append(("belt_force", dict(cv.BELT_FORCE_TOPICS), "N", (0,)))
    channels: list[ReferenceChannel] = []
    for base, topics, unit, components in groups:
        if topics["mean"] not in raw:
            continue
        t_abs, mean = raw[topics["mean"]]
        if t_abs.size < 2:
            continue
        order = np.argsort(t_abs, kind="stable")
        t = t_abs[order] - t0
        for c in components:
            m = mean[order, c]
            if not np.any(np.isfinite(m)):
                continue
            bounds: dict[str, np.ndarray | None] = {}
            for b in ("lower", "upper"):
                bt = raw.get(topics[b])
                if bt is not None and bt[0].shape == t_abs.shape and np.allclose(np.sort(bt[0]), t_abs[order]):
                    vals = bt[1][:, c][np.argsort(bt[0], kind="stable")]
                    bounds[b] = vals if np.any(np.isfinite(vals)) else None
                else:
                    bounds[b] = None  # corridor missing or on another time base: not used
            name = base if base == "belt_force" else f"{base}_{_AXES[c]}"
            channels.append(ReferenceChannel(name, topics["mean"], unit, t, m, bounds["lower"], bounds["upper"]))
    return channels


