"""The report's plots: every text inside the figure and clear of the axes it labels from the
outside (legends), the corridor definition and the reconstruction named in every figure, and a
figure reused for the next recording drawn exactly as a fresh one."""

from __future__ import annotations

import dataclasses
import threading
from pathlib import Path

import numpy as np
import pytest
from helpers import REPO
from matplotlib.image import imread

from occupant_ros.cli import _report_plots as report_plots
from occupant_ros.evaluation import replay_recording

BAGS = {name: REPO / "bags" / f"{name}.mcap" for name in
        ("graz_combined_standard", "safer_longitudinal_braking_err", "safer_lateral_lane_change_standard")}


@pytest.fixture(scope="module")
def replays() -> dict:
    return {name: replay_recording(path, "double", ["DB", "DD", "DF"]) for name, path in BAGS.items()}


def _in_fresh_thread(fn, *args):
    """Run fn in a new thread: its figures are made for it, none reused from another test."""
    out: list = []
    worker = threading.Thread(target=lambda: out.append(fn(*args)))
    worker.start()
    worker.join()
    assert out, "plotting raised (see the thread's traceback)"
    return out[0]


def test_every_text_is_inside_the_figure_and_legends_clear_the_axes(replays: dict, tmp_path: Path,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.text import Text

    seen: list[str] = []
    save = report_plots._save_png

    def checked_save(fig, path: Path) -> None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        frame = fig.bbox

        def inside(box, what: str) -> None:
            assert (box.x0 >= frame.x0 - 0.5 and box.x1 <= frame.x1 + 0.5 and box.y0 >= frame.y0 - 0.5
                    and box.y1 <= frame.y1 + 0.5), f"{path.name}: {what} clipped at {box} in {frame}"

        # tick labels: an axis keeps Text objects for ticks beyond its view that it does not draw,
        # so the drawn ones are checked through each axes' tight box, which holds exactly those
        ticks = {id(t) for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)
                 for t in axis.get_ticklabels(which="both")}
        for ax in fig.axes:
            if ax.get_visible():
                inside(ax.get_tightbbox(renderer), f"axes {ax.get_ylabel()!r} with its tick labels")
        for text in fig.findobj(Text):
            if id(text) in ticks or not text.get_visible() or not text.get_text().strip():
                continue
            inside(text.get_window_extent(renderer), repr(text.get_text()))
        axes_right = max(ax.get_window_extent(renderer).x1 for ax in fig.axes if ax.get_visible())
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is not None:
                assert legend.get_window_extent(renderer).x0 > axes_right - 0.5, f"{path.name}: legend over axes"
        titles = " ".join(ax.get_title() for ax in fig.axes)
        seen.append(path.name)
        assert "corridor" in titles and "reconstructed from published figures" in titles, path.name
        save(fig, path)

    monkeypatch.setattr(report_plots, "_save_png", checked_save)
    # long labels, as sets from several files get (STEM:NAME), need a wider legend margin
    rec = replays["graz_combined_standard"]
    long = dataclasses.replace(rec, parameter_sets=[f"a_tuned_family_file:{s}" for s in rec.parameter_sets])
    for r in [*replays.values(), long]:
        written = _in_fresh_thread(report_plots.plot_recording, r, tmp_path)
        assert all(p.stat().st_size > 10_000 for p in written)
    assert len(seen) == 4 * 3  # overview, head, T1 of each


def test_a_reused_figure_draws_the_next_recording_as_a_fresh_one(replays: dict, tmp_path: Path) -> None:
    first, second = replays["graz_combined_standard"], replays["safer_lateral_lane_change_standard"]
    fresh = _in_fresh_thread(report_plots.plot_recording, first, tmp_path / "fresh")  # dirs made below
    reused = _in_fresh_thread(lambda: (report_plots.plot_recording(second, tmp_path / "reused"),
                                       report_plots.plot_recording(first, tmp_path / "reused"))[1])
    assert [p.name for p in fresh] == [p.name for p in reused]
    for a, b in zip(fresh, reused):
        assert np.array_equal(imread(a), imread(b)), a.name


@pytest.fixture(autouse=True)
def _dirs(tmp_path: Path) -> None:
    (tmp_path / "fresh").mkdir()
    (tmp_path / "reused").mkdir()
