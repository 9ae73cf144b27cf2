"""The replay report's PNG plots (matplotlib, imported only when a plot is drawn): an overview per
recording, one figure per body with a reference and one per arc-length path, drawn into figures kept
per thread and layout, with the legend placed right of the axes."""

from __future__ import annotations

import math
import threading
from pathlib import Path
from typing import Any

import numpy as np

from ..evaluation import OUTPUT_COLUMNS, RecordingReplay
from ..evaluation.arc_length import ArcReference, model_path
from ..outputs import atomic_output

# Plot groups: figure name -> channel base names, y label, scale to plot units.
_BODIES = {"head": ("head displacement", "mm", 1000.0), "t1": ("T1 displacement", "mm", 1000.0),
           "chest": ("chest displacement", "mm", 1000.0), "belt_force": ("belt force", "N", 1.0)}


def _body_of(channel: str) -> str:
    return "belt_force" if channel == "belt_force" else channel.rsplit("_", 1)[0]


# Sizes, resolutions and fixed margins of the figures [in, dpi]: a layout from these costs nothing,
# where matplotlib's tight_layout measured every tick label of every figure (a quarter of the
# plots' CPU). The right margin is what the figure's legend needs, measured once per figure.
_BODY_WIDTH_IN, _BODY_ROW_IN, _BODY_DPI = 8.2, 2.8, 110
_OVERVIEW_SIZE_IN, _OVERVIEW_DPI = (9.0, 11.5), 100
_LEFT_IN, _BOTTOM_IN, _TOP_IN = 1.0, 0.55, 0.6
_LEGEND_PAD_IN = 0.1  # between the legend and the figure's right edge
_TWIN_AXIS_IN = 0.75  # the overview's yaw-rate axis: its tick labels and label, right of the axes
_AXES_GAP_IN = 0.15  # between the axes and the legend
_PNG_ZLIB_LEVEL = 3
# one line style per parameter-set file, in the order the files first appear; one colour per set
_FILE_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)), (0, (1, 3)))

_figures = threading.local()  # per thread: layout -> the figure kept for the next recording


def _reference_note(rec: RecordingReplay) -> str:
    m = rec.metadata
    made = "reconstructed from published figures" if m.reconstruction else "measured"
    return f"reference: {m.corridor_definition} corridor (grey), {made}"


def _centre_label(rec: RecordingReplay) -> str:
    return "reference median" if rec.metadata.corridor_definition.startswith("median") else "reference mean"


def set_styles(rec: RecordingReplay) -> list[tuple[Any, Any]]:
    """(colour, line style) per lane: a colour of its own for every set (tab10 up to 10 sets, tab20 up
    to 20, evenly spaced hues beyond), and one line style per parameter-set file."""
    from matplotlib import colormaps

    n = len(rec.parameter_sets)
    if n <= 10:
        colours = [colormaps["tab10"](i) for i in range(n)]
    elif n <= 20:
        colours = [colormaps["tab20"](i) for i in range(n)]
    else:
        colours = [colormaps["turbo"](x) for x in np.linspace(0.05, 0.95, n)]
    files = [c.path for c in rec.set_choices] if len(rec.set_choices) == n else [None] * n
    order = list(dict.fromkeys(files))
    return [(colour, _FILE_STYLES[order.index(f) % len(_FILE_STYLES)]) for colour, f in zip(colours, files)]


def _figure(rows: int, size_in: tuple[float, float], dpi: int, twin_first: bool = False) -> tuple[Any, list[Any]]:
    """This thread's figure of this layout with its axes (a twin y axis on the first one last),
    emptied of the previous recording's artists. Axes and their ticks are made once per thread
    and layout: making them cost more than drawing them. No pyplot: no global figure registry."""
    cache = getattr(_figures, "by_layout", None)
    if cache is None:
        cache = _figures.by_layout = {}
    key = (rows, size_in, dpi, twin_first)
    fig = cache.get(key)
    if fig is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=size_in, dpi=dpi)  # laid out at the resolution it is written at
        FigureCanvasAgg(fig)
        axes = list(fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0])
        if twin_first:
            axes[0].twinx()
        cache[key] = fig
        return fig, list(fig.axes)
    for legend in list(fig.legends):
        legend.remove()
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts]:
            artist.remove()
        ax.set_title("")
        ax.set_ylabel("")
        ax.relim()  # the data limits of the next recording alone
        ax.autoscale(True)
    return fig, list(fig.axes)


def _set_handles(rec: RecordingReplay) -> list[Any]:
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=colour, ls=ls, lw=1.2, label=name)
            for name, (colour, ls) in zip(rec.parameter_sets, set_styles(rec))]


def _legend_and_place(fig: Any, handles: list[Any], rows: int, gap_in: float, right_gap_in: float,
                      fontsize: float = 7) -> None:
    """One legend for the figure, right of the axes, its columns as many as its height needs to fit
    between the top and bottom margins; then the margins, the right one as wide as the legend."""
    width, height = fig.get_size_inches()
    renderer = fig.canvas.get_renderer()
    room = height - _TOP_IN - _BOTTOM_IN
    ncol = 1
    while True:
        legend = fig.legend(handles=handles, fontsize=fontsize, ncol=ncol, loc="upper right",
                            bbox_to_anchor=(1.0 - _LEGEND_PAD_IN / width, 1.0 - _TOP_IN / height))
        extent = legend.get_window_extent(renderer)
        if extent.height / fig.dpi <= room or ncol >= len(handles):
            break
        legend.remove()
        ncol = max(ncol + 1, math.ceil(ncol * extent.height / fig.dpi / room))
    right = extent.width / fig.dpi + _LEGEND_PAD_IN + right_gap_in
    axes_height = (height - _BOTTOM_IN - _TOP_IN - (rows - 1) * gap_in) / rows
    fig.subplots_adjust(left=_LEFT_IN / width, right=1.0 - right / width, bottom=_BOTTOM_IN / height,
                        top=1.0 - _TOP_IN / height, hspace=gap_in / axes_height)


def _plot_sets(ax: Any, rec: RecordingReplay, column: str, scale: float, **style: Any) -> None:
    for lane, (colour, ls) in enumerate(set_styles(rec)):
        ax.plot(rec.plot_t, rec.plot_values[lane, :, OUTPUT_COLUMNS.index(column)] * scale, color=colour, ls=ls,
                **{"lw": 1.0, **style})


def plot_recording(rec: RecordingReplay, directory: Path) -> list[Path]:
    """PNGs of one recording: an overview (input pulse, head, T1, chest, belt force), then one per body
    with a reference (x/y/z subplots, in the style of thesis Figs 4.1-4.10). Every figure says
    which corridor definition it shows and whether the reference is reconstructed."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    written = [_plot_overview(rec, directory)]
    note = _reference_note(rec)
    for body, (label, unit, scale) in _BODIES.items():
        chans = [c for c in rec.channels if _body_of(c.name) == body]
        if not chans:
            continue
        rows = len(chans)
        fig, axes = _figure(rows, (_BODY_WIDTH_IN, _BODY_ROW_IN * rows + 0.4), _BODY_DPI)
        corridor = False
        for ax, ch in zip(axes, chans):
            if ch.lower is not None and ch.upper is not None:
                corridor = True
                ax.fill_between(ch.t, ch.lower * scale, ch.upper * scale, color="0.85", lw=0)
            ax.plot(ch.t, ch.mean * scale, "k--", lw=1.5)
            _plot_sets(ax, rec, ch.name, scale)
            ax.axvline(rec.metadata.onset_s, color="0.4", lw=0.8, ls=":")
            axis = "" if ch.name == "belt_force" else f" {ch.name[-1]}"
            ax.set_ylabel(f"{label}{axis} [{unit}]")
            ax.grid(True, lw=0.3)
        axes[-1].set_xlabel("time since first IMU stamp [s]")
        axes[0].set_title(f"{rec.name}: {label} ({rec.model} pendulum)\n{note}", fontsize=9)
        common = ([Patch(color="0.85", label="corridor")] if corridor else []) + [
            Line2D([], [], color="k", ls="--", lw=1.5, label=_centre_label(rec)),
            Line2D([], [], color="0.4", ls=":", lw=0.8, label="onset")]
        _legend_and_place(fig, common + _set_handles(rec), rows, gap_in=0.3, right_gap_in=_AXES_GAP_IN)
        path = directory / f"{rec.name}_{body}.png"
        _save_png(fig, path)
        written.append(path)
    return written + [_plot_path(rec, ref, directory) for ref in rec.arcs]


def _plot_path(rec: RecordingReplay, ref: ArcReference, directory: Path) -> Path:
    """A body's horizontal path, y over x [mm], against its arc-length corridor (grey) and characteristic
    path (dashed), one line per set from the onset on."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, (ax,) = _figure(1, (_BODY_WIDTH_IN, _BODY_ROW_IN * 2 + 0.4), _BODY_DPI)
    polygon = ref.polygon * 1000.0
    ax.fill(polygon[:, 0], polygon[:, 1], color="0.85", lw=0)
    ax.plot(ref.mean[:, 0] * 1000.0, ref.mean[:, 1] * 1000.0, "k--", lw=1.5)
    for lane, (colour, ls) in enumerate(set_styles(rec)):
        xy = model_path(rec.plot_t, rec.plot_values, lane, ref.body, rec.metadata.onset_s) * 1000.0
        ax.plot(xy[:, 0], xy[:, 1], color=colour, ls=ls, lw=1.0)
    label = _BODIES[ref.body][0]
    ax.set_xlabel(f"{label} x [mm]")
    ax.set_ylabel(f"{label} y [mm]")
    ax.grid(True, lw=0.3)
    ax.set_title(f"{rec.name}: {label}, path y over x from the onset ({rec.model} pendulum)\n"
                 "reference: ARCGen arc-length corridor (grey) and characteristic path", fontsize=9)
    handles = [Patch(color="0.85", label="arc-length corridor"),
               Line2D([], [], color="k", ls="--", lw=1.5, label="characteristic path")]
    _legend_and_place(fig, handles + _set_handles(rec), 1, gap_in=0.3, right_gap_in=_AXES_GAP_IN)
    path = directory / f"{rec.name}_{ref.body}_path.png"
    _save_png(fig, path)
    return path


def _plot_input(ax: Any, yaw: Any, rec: RecordingReplay) -> list[Any]:
    """The input pulse on the overview's first axes (yaw rate on its twin); its legend entries."""
    yaw.set_ylabel("")
    yaw.set_visible(rec.plot_inputs is not None)
    if rec.plot_inputs is None:
        return []
    ax.plot(rec.plot_t, rec.plot_inputs[:, 0], color="C0", lw=1.2, label="a_x")
    ax.plot(rec.plot_t, rec.plot_inputs[:, 1], color="C1", lw=2.0, label="a_y")
    ax.set_ylabel("vehicle accel. [m/s²]")
    yaw.plot(rec.plot_t, rec.plot_inputs[:, 2], color="darkgreen", lw=1.6, ls=(0, (1, 1.5)), label="yaw rate")
    yaw.set_ylabel("yaw rate [rad/s]", color="darkgreen")
    return ax.get_lines() + yaw.get_lines()


def _plot_overview(rec: RecordingReplay, directory: Path) -> Path:
    """Input pulse, head, T1 and chest x/y against the reference where there is one, and the model's belt
    force, on one page. x is drawn strong, y faint, both in the set's colour and its file's style."""
    from matplotlib.lines import Line2D

    fig, all_axes = _figure(5, _OVERVIEW_SIZE_IN, _OVERVIEW_DPI, twin_first=True)
    axes, yaw = all_axes[:5], all_axes[5]
    handles = _plot_input(axes[0], yaw, rec)
    axes[0].set_title(f"{rec.name}: input pulse and response ({rec.model} pendulum)\n{_reference_note(rec)}",
                      fontsize=9)
    by_name = {c.name: c for c in rec.channels}
    for ax, body, label in ((axes[1], "head", "head"), (axes[2], "t1", "T1"), (axes[3], "chest", "chest")):
        for axis, style in (("x", {"lw": 1.0}), ("y", {"lw": 0.8, "alpha": 0.45})):
            ch = by_name.get(f"{body}_{axis}")
            if ch is not None and np.any(np.abs(ch.mean[np.isfinite(ch.mean)]) > 1e-4):
                if ch.lower is not None and ch.upper is not None:
                    ax.fill_between(ch.t, ch.lower * 1000, ch.upper * 1000, color="0.88", lw=0)
                ax.plot(ch.t, ch.mean * 1000, "k", ls="--" if axis == "x" else ":", lw=1.4)
            _plot_sets(ax, rec, f"{body}_{axis}", 1000.0, **style)
        ax.set_ylabel(f"{label} displacement [mm]\n(x strong, y faint)")
        if not any(_body_of(c.name) == body for c in rec.channels):
            ax.set_title(f"{label} (model; no reference in this recording)", fontsize=8)
    ch = by_name.get("belt_force")
    if ch is not None:
        axes[4].plot(ch.t, ch.mean, "k--", lw=1.4)
    _plot_sets(axes[4], rec, "belt_force", 1.0)
    err = rec.configs[0].err if rec.configs else None
    belt = rec.configs[0].belt_kind if rec.configs else rec.metadata.belt
    err_txt = f", ERR {err.peak_force:g} N" if err is not None and err.enabled else ""
    axes[4].set_ylabel("shoulder-belt force [N]")
    axes[4].set_title(f"belt force (model{'' if ch is not None else '; no reference in this recording'}), "
                      f"belt: {belt}{err_txt}", fontsize=8)
    for ax in axes:
        ax.axvline(rec.metadata.onset_s, color="0.4", lw=0.8, ls=":")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("time since first IMU stamp [s] (dotted: manoeuvre onset)")
    handles += [Line2D([], [], color="k", ls="--", lw=1.4, label=f"{_centre_label(rec)} x, belt force"),
                Line2D([], [], color="k", ls=":", lw=1.4, label=f"{_centre_label(rec)} y"),
                Line2D([], [], color="0.88", lw=6, label="corridor")]
    _legend_and_place(fig, handles + _set_handles(rec), 5, gap_in=0.45, right_gap_in=_TWIN_AXIS_IN)
    path = directory / f"{rec.name}_overview.png"
    _save_png(fig, path)
    return path


def _save_png(fig: Any, path: Path) -> None:
    """Write the figure atomically (occupant_ros.outputs) at zlib level 3: the same pixels for
    a third less of the encoder's CPU than PIL's default level 6, in files 3 % larger."""
    with atomic_output(path, binary=True) as fh:
        fig.savefig(fh, format="png", pil_kwargs={"compress_level": _PNG_ZLIB_LEVEL})


__all__ = ["plot_recording", "set_styles"]
