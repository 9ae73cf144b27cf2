"""Replay report: DIR/metrics.json (machine-readable), DIR/report.md (human) and PNG plots."""

from __future__ import annotations

import json
import math
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import OutputError
from ..evaluation import OUTPUT_COLUMNS, RecordingReplay
from ..outputs import atomic_output, check_output_path, write_text_atomic

REFERENCE_BANNER = (
    "**Reference data: reconstructed from published figures — values marked assumed are not measured.**"
)
BACK_ANGLE_NOTE = (
    "The model keeps its configured seat-back angle for every recording (the thesis used 104° for all "
    "datasets); the recorded angle is listed for information only."
)
# Plot groups: figure name -> channel base names, y label, scale to plot units.
_BODIES = {"head": ("head displacement", "mm", 1000.0), "t1": ("T1 displacement", "mm", 1000.0),
           "belt_force": ("belt force", "N", 1.0)}


def _fmt(value: float | None, scale: float = 1.0, digits: int = 1) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value * scale:.{digits}f}"


def _body_of(channel: str) -> str:
    return "belt_force" if channel == "belt_force" else channel.rsplit("_", 1)[0]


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


def metrics_document(results: list[RecordingReplay], failures: list[tuple[Path, str]]) -> dict[str, Any]:
    """The content of metrics.json."""
    entries: list[dict[str, Any]] = []
    recordings: list[dict[str, Any]] = []
    for rec in results:
        recordings.append({
            "recording": rec.name, "path": str(rec.path), "model": rec.model, "parameter_sets": rec.parameter_sets,
            "samples": rec.samples, "duration_s": rec.duration_s, "first_imu_stamp_s": rec.t0,
            "channels": [c.name for c in rec.channels], "diverged": rec.diverged,
            "output_bag": None if rec.output_bag is None else str(rec.output_bag),
            "metadata": _metadata_summary(rec),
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
        "format_version": 1,
        "generator": {"occupant_ros": __version__, "objective_rating_metrics": _version("objective_rating_metrics")},
        "reference_note": "reconstructed from published figures; values listed as assumed are not measured",
        "model_seat_back_angle_note": BACK_ANGLE_NOTE,
        "recordings": recordings,
        "results": entries,
        "failed": [{"path": str(p), "error": e} for p, e in failures],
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


# --------------------------------------------------------------------------- plots
def plot_recording(rec: RecordingReplay, directory: Path) -> list[Path]:
    """One PNG per recording x body (x/y/z subplots), in the style of thesis Figs 4.1-4.10."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written: list[Path] = []
    for body, (label, unit, scale) in _BODIES.items():
        chans = [c for c in rec.channels if _body_of(c.name) == body]
        if not chans:
            continue
        fig, axes = plt.subplots(len(chans), 1, figsize=(7.0, 2.8 * len(chans)), sharex=True, squeeze=False)
        for ax, ch in zip(axes[:, 0], chans):
            if ch.lower is not None and ch.upper is not None:
                ax.fill_between(ch.t, ch.lower * scale, ch.upper * scale, color="0.85", label="corridor", lw=0)
            ax.plot(ch.t, ch.mean * scale, "k--", lw=1.5, label="mean")
            for lane, name in enumerate(rec.parameter_sets):
                ax.plot(rec.plot_t, rec.plot_values[lane, :, OUTPUT_COLUMNS.index(ch.name)] * scale, lw=1.0,
                        label=name)
            ax.axvline(rec.metadata.onset_s, color="0.4", lw=0.8, ls=":", label="onset")
            axis = "" if ch.name == "belt_force" else f" {ch.name[-1]}"
            ax.set_ylabel(f"{label}{axis} [{unit}]")
            ax.grid(True, lw=0.3)
        axes[-1, 0].set_xlabel("time since first IMU stamp [s]")
        axes[0, 0].set_title(f"{rec.name}: {label} ({rec.model} pendulum)")
        axes[0, 0].legend(fontsize=7, ncol=4, loc="best")
        fig.tight_layout()
        path = directory / f"{rec.name}_{body}.png"
        try:
            with atomic_output(path, binary=True) as fh:
                fig.savefig(fh, format="png", dpi=110)
        finally:
            plt.close(fig)
        written.append(path)
    return written


# --------------------------------------------------------------------------- markdown
def _recording_markdown(rec: RecordingReplay, plots: list[Path]) -> list[str]:
    m = rec.metadata
    lines = [f"## {rec.name}", ""]
    err = "none" if m.err_settings is None else (
        f"{m.err_settings.force_N:g} N, triggered {m.err_settings.trigger_before_onset_s:g} s before onset")
    lines += [
        "| | |", "|---|---|",
        f"| study / dataset | {m.study} / {m.dataset_no if m.dataset_no is not None else '–'} |",
        f"| manoeuvre, occupant, belt | {m.manoeuvre}, {m.occupant}, {m.belt} (ERR: {err}) |",
        f"| subjects | {m.subjects.male} male, {m.subjects.female} female |",
        f"| corridor | {m.corridor_definition} |",
        f"| onset | {m.onset_s:g} s after the first IMU stamp |",
        f"| sensor to hip | {', '.join(f'{v:g}' for v in m.sensor_to_hip_m)} m |",
        f"| seat-back angle | recorded {m.seat_back_angle_deg:g}°, model {rec.configured_back_angle_deg:g}° |",
        f"| samples | {rec.samples} over {rec.duration_s:.2f} s |",
        f"| reconstruction | {'yes' if m.reconstruction else 'no'} ({m.generator or 'no generator'}) |",
        "",
    ]
    diverged = [name for name, d in rec.diverged.items() if d]
    if diverged:
        lines += [f"**Diverged:** {', '.join(diverged)} (state left its valid range; values after that are not usable).", ""]
    flagged = {c.name: assumed_reference_keys(rec, c.name) for c in rec.channels}
    header = ["set"]
    for c in rec.channels:
        mark = " †" if flagged[c.name] else ""
        unit = "mm" if c.unit == "m" else "N"
        header += [f"{c.name}{mark} RMSE [{unit}]", f"peak err [{unit}]", "t-peak err [s]", "in corridor [%]", "ISO"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in rec.parameter_sets:
        row = [name]
        for c in rec.channels:
            mt = rec.metrics.get((name, c.name))
            scale = 1000.0 if c.unit == "m" else 1.0
            if mt is None:
                row += ["–"] * 5
                continue
            row += [_fmt(mt.rmse, scale), _fmt(mt.peak_error, scale), _fmt(mt.time_of_peak_error_s, 1.0, 3),
                    _fmt(mt.corridor_share, 100.0, 0), _fmt(None if mt.iso is None else mt.iso.overall, 1.0, 3)]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines += ["ISO/TS 18571 sub-scores (corridor / phase / magnitude / slope):", ""]
    header = ["set"] + [c.name for c in rec.channels]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in rec.parameter_sets:
        row = [name]
        for c in rec.channels:
            mt = rec.metrics.get((name, c.name))
            if mt is None or mt.iso is None:
                row.append("–" if mt is None else f"undefined ({mt.iso_note})")
            else:
                i = mt.iso
                row.append(f"{i.corridor:.2f} / {i.phase:.2f} / {i.magnitude:.2f} / {i.slope:.2f}")
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    if any(flagged.values()):
        lines.append("† reference values marked **assumed** (not measured) in the recording's provenance:")
        lines.append("")
        for channel, keys in flagged.items():
            if keys:
                lines.append(f"- {channel}: " + ", ".join(f"`{k}`" for k in keys))
        lines.append("")
    other = sorted(k for k, p in m.provenance.items() if p.status == "assumed" and not k.startswith("reference."))
    if other:
        lines += ["Other assumed recording values: " + ", ".join(f"`{k}`" for k in other), ""]
    for plot in plots:
        lines += [f"![{plot.stem}]({plot.name})", ""]
    return lines


def write_report(directory: Path, results: list[RecordingReplay], failures: list[tuple[Path, str]]) -> None:
    """Write metrics.json, report.md and the plots into `directory` (created)."""
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        for name in ("metrics.json", "report.md"):
            check_output_path(directory / name)  # refused before any plot is written
        plots = {rec.name: plot_recording(rec, directory) for rec in results}
        doc = _json_safe(metrics_document(results, failures))
        write_text_atomic(directory / "metrics.json", json.dumps(doc, indent=2, allow_nan=False) + "\n")
        md = ["# Replay report", "", REFERENCE_BANNER, "",
              f"occupant_ros {__version__}, objective-rating-metrics {_version('objective_rating_metrics')}. "
              "Metric definitions: docs/replay.md. Evaluation window: manoeuvre onset to the end of each reference.",
              "", BACK_ANGLE_NOTE, ""]
        if failures:
            md += ["**Recordings that could not be replayed:**", ""]
            md += [f"- `{p}`: {e}" for p, e in failures]
            md.append("")
        for rec in results:
            md += _recording_markdown(rec, plots[rec.name])
        write_text_atomic(directory / "report.md", "\n".join(md))
    except OSError as exc:
        raise OutputError(f"cannot write the report to {directory}: {exc.strerror or exc}") from None


__all__ = ["REFERENCE_BANNER", "metrics_document", "plot_recording", "write_report"]
