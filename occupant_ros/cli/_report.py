"""Replay report: DIR/metrics.json (machine-readable), DIR/report.md (human) and PNG plots.

This module writes the directory; the plots (report_plots), the first page (report_first_page), the
details per recording (report_details) and the provenance (report_provenance) are drawn and written
as Markdown (report_markdown) by their own modules, metrics.json's document by evaluation.metrics_file."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import OutputError
from ..evaluation import Acceptance, RecordingReplay
from ..evaluation.metrics_file import BACK_ANGLE_NOTE, metrics_document, metrics_json
from ..outputs import check_output_path, write_text_atomic
from ._report_details import arc_markdown, recording_markdown
from ._report_first_page import first_page
from ._report_markdown import md_code, md_text
from ._report_plots import plot_recording
from ._report_provenance import provenance_markdown

REFERENCE_BANNER = (
    "**Reference data: reconstructed from published figures — values marked assumed are not measured.**"
)


def prepare_directory(directory: Path) -> None:
    """Create the report directory and refuse report files that may not be written, before any plot."""
    try:
        Path(directory).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot write the report to {directory}: {exc.strerror or exc}") from None
    for name in ("metrics.json", "report.md"):
        check_output_path(Path(directory) / name)


def write_report(directory: Path, results: list[RecordingReplay], failures: list[tuple[Path, str]],
                 run: dict[str, Any] | None = None, plots: dict[str, Any] | None = None,
                 verdict: Acceptance | None = None) -> None:
    """Write metrics.json, report.md and the plots into `directory` (created).

    plots: recording name -> its plot paths, or a Future of them (drawn meanwhile); drawn here if missing.
    verdict: the acceptance rule's verdict, if one was asked for.
    """
    directory = Path(directory)
    prepare_directory(directory)  # refused before any plot is written here
    try:
        given = plots or {}
        plots = {}
        for rec in results:
            p = given.get(rec.name)
            plots[rec.name] = plot_recording(rec, directory) if p is None else (
                p.result() if hasattr(p, "result") else p)
        doc = metrics_document(results, failures, run, verdict)
        write_text_atomic(directory / "metrics.json", metrics_json(doc))
        md = ["# Replay report", "", REFERENCE_BANNER, ""]
        if failures:
            md += ["**Recordings that could not be replayed:**", ""]
            md += [f"- {md_code(p)}: {md_text(e)}" for p, e in failures]
            md.append("")
        md += first_page(results, plots, verdict)
        md += ["## Details per recording", "",
               f"occupant_ros {__version__}. Metric definitions: docs/replay.md. Evaluation window: manoeuvre "
               "onset to the end of each reference.", "", BACK_ANGLE_NOTE, ""]
        for rec in results:
            md += recording_markdown(rec, plots[rec.name]) + arc_markdown(rec)
        md += provenance_markdown(doc["provenance"], results)
        write_text_atomic(directory / "report.md", "\n".join(md))
    except OSError as exc:
        raise OutputError(f"cannot write the report to {directory}: {exc.strerror or exc}") from None


__all__ = ["REFERENCE_BANNER", "plot_recording", "prepare_directory", "write_report"]
