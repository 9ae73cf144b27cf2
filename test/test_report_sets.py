"""Reports over many sets and several files: one colour per set, one line style per file, a legend
that fits, sets with the same values marked as such, and the acceptance rule with its exit status."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import REPO, run_cli

from occupant_ros.cli import _report_plots as report_plots
from occupant_ros.config import choose_parameter_sets
from occupant_ros.evaluation import AcceptanceRule, accept, replay_recording, standings
from occupant_ros.evaluation._acceptance import Acceptance, GroupVerdict
from occupant_ros.paths import config_dir

BAG = REPO / "bags" / "safer_lateral_lane_change_standard.mcap"
BUNDLED = config_dir() / "parameter_sets.yaml"


def _tuned_copy(directory: Path, change: float | None = None) -> Path:
    """The bundled double family in a file of its own, its DD stiffness scaled by `change` if given."""
    tree = yaml.safe_load(BUNDLED.read_text())
    tree.pop("provenance")
    if change is not None:
        for key in ("k_theta1", "k_phi", "k_theta2"):
            tree["double"]["DD"][key] *= change
    path = directory / "tuned.yaml"
    path.write_text(yaml.safe_dump(tree))
    return path


@pytest.fixture(scope="module")
def fourteen(tmp_path_factory: pytest.TempPathFactory):
    """One recording replayed with 14 sets: the double family from two files, DD softer in the second."""
    tuned = _tuned_copy(tmp_path_factory.mktemp("sets"), change=0.8)
    sets = choose_parameter_sets("double", [BUNDLED, tuned], family=True)
    assert len(sets) == 14
    return replay_recording(BAG, "double", sets)


def test_every_set_has_its_colour_and_every_file_its_line_style(fourteen) -> None:
    styles = report_plots.set_styles(fourteen)
    colours = [tuple(np.round(c, 6)) for c, _ in styles]
    assert len(set(colours)) == 14
    by_file: dict[Path, set] = {}
    for choice, (_, ls) in zip(fourteen.set_choices, styles):
        by_file.setdefault(choice.path, set()).add(str(ls))
    assert len(by_file) == 2 and all(len(s) == 1 for s in by_file.values())
    assert len({next(iter(s)) for s in by_file.values()}) == 2


def test_the_legend_of_14_sets_fits_in_every_figure(fourteen, tmp_path: Path, monkeypatch) -> None:
    checked: list[str] = []

    def check(fig, path: Path) -> None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        assert len(fig.legends) == 1, path.name
        legend = fig.legends[0]
        box, frame = legend.get_window_extent(renderer), fig.bbox
        assert box.x0 >= frame.x0 and box.x1 <= frame.x1 and box.y0 >= frame.y0 and box.y1 <= frame.y1, \
            f"{path.name}: legend {box} outside the figure {frame}"
        right = max(ax.get_tightbbox(renderer).x1 for ax in fig.axes if ax.get_visible())
        assert box.x0 >= right - 0.5, f"{path.name}: legend over the axes"
        labels = [t.get_text() for t in legend.get_texts()]
        assert all(s in labels for s in fourteen.parameter_sets), path.name
        checked.append(path.name)

    monkeypatch.setattr(report_plots, "_save_png", check)
    worker = threading.Thread(target=report_plots.plot_recording, args=(fourteen, tmp_path))
    worker.start()
    worker.join()
    assert any(n.endswith("_overview.png") for n in checked) and len(checked) >= 3, checked


def test_sets_with_the_same_values_share_a_rank_and_say_so(fourteen) -> None:
    ranked = standings([fourteen])
    by_label = {st.label: st for st in ranked}
    # the second file's sets equal the bundled ones except DD, which was made softer
    for name in ("DA", "DB", "DC", "DE", "DF", "DG"):
        twin = by_label[f"tuned:{name}"]
        assert twin.same_as == f"parameter_sets:{name}"
        assert twin.rank == by_label[f"parameter_sets:{name}"].rank
        assert twin.mean_iso == by_label[f"parameter_sets:{name}"].mean_iso
    assert by_label["tuned:DD"].same_as is None and by_label["parameter_sets:DD"].same_as is None
    assert by_label["tuned:DD"].rank != by_label["parameter_sets:DD"].rank
    ranks = sorted(st.rank for st in ranked if st.same_as is None)
    assert ranks == sorted(set(ranks))  # distinct sets never share a rank


def test_the_acceptance_rule_counts_as_its_text_says() -> None:
    rule = AcceptanceRule()
    g = GroupVerdict("S", "head_x", [("a", 0.5, ""), ("b", 0.9, ""), ("c", 0.7, ""), ("d", 0.4999, "")])
    assert g.passes(rule) == [True, True, True, False] and g.passed(rule)  # 3 of 4 = 75 %
    g2 = GroupVerdict("S", "t1_x", [("a", 0.9, ""), ("b", None, "diverged"), ("c", 0.6, ""), ("d", 0.1, "")])
    assert g2.passes(rule) == [True, False, True, False] and not g2.passed(rule)  # 2 of 4; diverged fails
    # a reference without variation is not judged: 3 of the 4 judged recordings pass
    g3 = GroupVerdict("T", "t1_x", [("a", 0.9, ""), ("b", None, "reference has no variation"), ("c", 0.6, ""),
                                    ("d", 0.7, ""), ("e", 0.2, "")])
    assert g3.passes(rule) == [True, True, True, False] and g3.passed(rule)
    flat = GroupVerdict("T", "head_x", [("a", None, "reference has no variation")])
    assert not flat.judged() and not flat.passed(rule)
    verdict = Acceptance(rule, [g, g2, g3, flat])
    assert verdict.set_passed("T") and not verdict.set_passed("S") and not verdict.passed
    assert not Acceptance(rule, [flat]).set_passed("T")  # nothing judged: no pass


def test_the_acceptance_window_starts_before_the_onset() -> None:
    one = replay_recording(REPO / "bags" / "safer_lateral_combined_standard.mcap", "double", ["DB", "DF"])
    # with no lead the rule rates exactly the metrics' window (onset to the end): the same ratings
    at_onset = accept([one], AcceptanceRule(lead_s=0.0))
    for g in at_onset.groups:
        for _, rating, _ in g.ratings:
            m = one.metrics[(g.set, g.channel)]
            if m.iso is None:  # undefined (a reference without variation) in both
                assert rating is None
            else:
                assert rating == pytest.approx(m.iso.overall, abs=1e-9)
    earlier = accept([one], AcceptanceRule())
    assert any(a[1] != b[1] for ga, gb in zip(at_onset.groups, earlier.groups) for a, b in zip(ga.ratings, gb.ratings))


def test_accept_gives_a_table_and_the_exit_status(tmp_path: Path) -> None:
    code, err = run_cli(["replay", str(BAG), "--report", str(tmp_path / "ok"), "--parameter-set", "DD", "--accept"])
    doc = json.loads((tmp_path / "ok" / "metrics.json").read_text())
    verdict = doc["acceptance"]
    assert code == (0 if verdict["passed"] else 1), err
    assert "occupant replay: accept DD:" in err
    for g in verdict["groups"]:
        passing = [r["passed"] for r in g["recordings"]]
        assert g["share"] == pytest.approx(sum(passing) / len(passing))
        assert g["passed"] == (g["share"] >= 0.75)
    assert "### Acceptance" in (tmp_path / "ok" / "report.md").read_text()
    # a torso that barely moves cannot follow a lane change: the set fails, exit 1
    code, err = run_cli(["replay", str(BAG), "--report", str(tmp_path / "stiff"), "--parameter-set", "DD",
                         "--set", "parameters.k_theta1=10000000", "--set", "parameters.k_phi=10000000", "--accept"])
    doc = json.loads((tmp_path / "stiff" / "metrics.json").read_text())
    assert code == 1 and doc["acceptance"]["passed"] is False, err
    assert "FAIL" in err
    # without --accept: no verdict, and the exit status of a replay
    code, _ = run_cli(["replay", str(BAG), "--report", str(tmp_path / "plain"), "--parameter-set", "DD"])
    assert code == 0 and "acceptance" not in json.loads((tmp_path / "plain" / "metrics.json").read_text())
