"""The metrics.json format: what a replay measured, per recording x set x channel, and how it was made.

`metrics_document` builds the document (format_version 2; readers rely on its keys, new keys are
only ever added), `metrics_json` its text: NaN and inf are written as null.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

from .. import __version__
from ..config import PARAMETER_KEYS, PARAMETER_UNITS, parameter_set_values
from ..model import ModelConfig
from ..paths import config_dir
from ._acceptance import Acceptance
from ._ranking import standings
from ._replay import RecordingReplay
from .rating import RATE_HZ

BACK_ANGLE_NOTE = (
    "The model sits at each recording's seat-back angle (its metadata), the torso starting against the "
    "backrest, and is the body standing for the recording's volunteers (AM50 for a group that is mostly "
    "male, AF50 for one mostly female); --body and --set seat.back_angle / posture.theta1 override them."
)
BUNDLED_SETS = "config/parameter_sets.yaml (bundled)"
BUNDLED_MODEL = "config/model.yaml (bundled)"


def assumed_reference_keys(rec: RecordingReplay, channel: str) -> list[str]:
    """Provenance keys of this channel's reference values whose status is 'assumed'."""
    if channel == "belt_force":
        prefix = "reference.belt_force."
    else:
        body, axis = channel.rsplit("_", 1)
        prefix = f"reference.{body}.{axis}."
    return sorted(k for k, p in rec.metadata.provenance.items() if k.startswith(prefix) and p.status == "assumed")


def _metadata_summary(rec: RecordingReplay) -> dict[str, Any]:
    m = rec.metadata
    err = None
    if m.err_settings is not None:
        err = {"force_N": m.err_settings.force_N, "trigger_before_onset_s": m.err_settings.trigger_before_onset_s,
               "release_after_onset_s": m.err_settings.release_after_onset_s}
    return {
        "study": m.study, "dataset_no": m.dataset_no, "manoeuvre": m.manoeuvre, "occupant": m.occupant,
        "belt": m.belt, "err_settings": err, "seat_back_angle_deg": m.seat_back_angle_deg,
        "model_seat_back_angle_deg": rec.configured_back_angle_deg,
        "sensor_to_hip_m": list(m.sensor_to_hip_m),
        "subjects": {"male": m.subjects.male, "female": m.subjects.female, "tests": m.subjects.tests},
        "corridor_definition": m.corridor_definition, "onset_s": m.onset_s, "sources": list(m.sources),
        "reconstruction": m.reconstruction, "generator": m.generator,
        "assumed": sorted(k for k, p in m.provenance.items() if p.status == "assumed"),
    }


def _version(dist: str) -> str | None:
    try:
        return importlib_metadata.version(dist)
    except importlib_metadata.PackageNotFoundError:
        return None


def sha256_of(path: Path) -> str | None:
    try:
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        return h.hexdigest()
    except OSError:
        return None


def _restraints(cfg: ModelConfig) -> dict[str, Any]:
    """The belt and ERR settings a lane ran with (SI: m, N, s; ERR activation null = no time trigger)."""
    belt = asdict(cfg.belt)
    err = asdict(cfg.err)
    return {"belt": cfg.belt_kind, "belt_settings": belt, "err": err, "occupant": cfg.occupant, "drive": cfg.drive,
            "sensor_to_hip_m": list(cfg.sensor_to_hip), "seat_back_angle_deg": math.degrees(cfg.seat.back_angle)}


def provenance(results: list[RecordingReplay], run: dict[str, Any] | None) -> dict[str, Any]:
    """How the report was made: command, package versions, input files with sha256, set values."""
    run = dict(run or {})
    files: dict[str, Path] = {}
    sets: list[dict[str, Any]] = []
    rec0 = results[0] if results else None
    if rec0 is not None:
        for choice, cfg in zip(rec0.set_choices, rec0.configs):
            # the bundled file by its place in the package, a user's file as given
            shown = BUNDLED_SETS if choice.file is None else str(choice.file)
            files.setdefault(shown, choice.path)
            sets.append({"label": choice.label, "name": choice.name, "file": shown,
                         "values": parameter_set_values(rec0.model, cfg.parameters),
                         "units": {k: PARAMETER_UNITS[k] for k in PARAMETER_KEYS[rec0.model]}})
    model_yaml = config_dir() / "model.yaml"
    return {
        "command": run.get("command"),
        "model": run.get("model", rec0.model if rec0 else None),
        "drive": run.get("drive"),
        "overrides": run.get("overrides", {}),
        "packages": {"occupant_ros": __version__, "numpy": _version("numpy"), "numba": _version("numba"),
                     "mcap": _version("mcap"), "mcap-ros2-support": _version("mcap-ros2-support")},
        "iso18571": f"occupant_ros.evaluation.rating at {RATE_HZ:g} Hz (definitions of objective-rating-metrics 1.3)",
        "parameter_set_files": [{"path": k, "sha256": sha256_of(p)} for k, p in files.items()],
        "model_yaml": {"path": BUNDLED_MODEL, "sha256": sha256_of(model_yaml)},
        "recordings": [{"path": str(r.path), "sha256": sha256_of(r.path)} for r in results],
        "parameter_sets": sets,
    }


def metrics_document(results: list[RecordingReplay], failures: list[tuple[Path, str]],
                     run: dict[str, Any] | None = None, verdict: Acceptance | None = None) -> dict[str, Any]:
    """The content of metrics.json; `acceptance` only when a verdict is given."""
    entries: list[dict[str, Any]] = []
    recordings: list[dict[str, Any]] = []
    for rec in results:
        recordings.append({
            "recording": rec.name, "path": str(rec.path), "model": rec.model, "parameter_sets": rec.parameter_sets,
            "samples": rec.samples, "duration_s": rec.duration_s, "first_imu_stamp_s": rec.t0,
            "channels": [c.name for c in rec.channels], "diverged": rec.diverged,
            "output_bag": None if rec.output_bag is None else str(rec.output_bag),
            "metadata": _metadata_summary(rec),
            "restraints": _restraints(rec.configs[0]) if rec.configs else None,
        })
        for ch in rec.channels:
            for name in rec.parameter_sets:
                entry: dict[str, Any] = {
                    "recording": rec.name, "parameter_set": name, "channel": ch.name, "unit": ch.unit,
                    "reference_topic": ch.topic, "assumed_reference_values": assumed_reference_keys(rec, ch.name),
                    "diverged": rec.diverged.get(name, False),
                }
                metrics = rec.metrics.get((name, ch.name))
                if metrics is not None:
                    entry["metrics"] = metrics.as_dict()
                else:
                    entry["metrics"] = None
                    entry["error"] = rec.metric_errors.get((name, ch.name), "not computed")
                entries.append(entry)
    return {
        "format_version": 2,
        "generator": {"occupant_ros": __version__, "iso18571": f"occupant_ros.evaluation.rating, {RATE_HZ:g} Hz"},
        "provenance": provenance(results, run),
        "reference_note": "reconstructed from published figures; values listed as assumed are not measured",
        "model_seat_back_angle_note": BACK_ANGLE_NOTE,
        "recordings": recordings,
        "results": entries,
        "failed": [{"path": str(p), "error": e} for p, e in failures],
        "arc_length_results": [
            {"recording": rec.name, "parameter_set": name, "body": ref.body,
             "reference_topics": [f"/reference/{ref.body}_trajectory/{part}" for part in ("mean", "inner", "outer")],
             "metrics": None if (m := rec.arc_metrics.get((name, ref.body))) is None else m.as_dict()}
            for rec in results for ref in rec.arcs for name in rec.parameter_sets],
        "ranking": [{"rank": st.rank, "set": st.label, "mean_iso": st.mean_iso, "same_values_as": st.same_as}
                    for st in standings(results)],
        **({} if verdict is None else {"acceptance": verdict.as_dict()}),
    }


def _json_safe(value: Any) -> Any:
    """NaN/inf are not JSON: write them as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def metrics_json(document: dict[str, Any]) -> str:
    """The text of metrics.json: indented JSON, NaN and inf as null."""
    return json.dumps(_json_safe(document), indent=2, allow_nan=False) + "\n"


__all__ = ["BACK_ANGLE_NOTE", "assumed_reference_keys", "metrics_document", "metrics_json", "provenance", "sha256_of"]
