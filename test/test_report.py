"""The replay report: provenance that reproduces it, and a first page that ranks and grades the sets."""

from __future__ import annotations

import hashlib
import json
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import REPO, run_cli
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.config import load_parameter_sets, parameter_set_values
from occupant_ros.evaluation.rating import grade
from occupant_ros.paths import config_dir

# every test reads the module's report: two bundled recordings replayed through two sets and rated
pytestmark = pytest.mark.slow

BAGS = [REPO / "bags" / "safer_longitudinal_braking_err.mcap", REPO / "bags" / "safer_lateral_combined_err.mcap"]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("report")
    tree = yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text())
    tree.pop("provenance")
    tree["double"] = {"T" + k[1]: v for k, v in tree["double"].items() if k in ("DB", "DD", "DF")}
    sets = tmp / "tuned.yaml"
    sets.write_text(yaml.safe_dump(tree))
    code, err = run_cli(["replay", *map(str, BAGS), "--report", str(tmp / "r"), "--family",
                         "--parameter-sets", str(config_dir() / "parameter_sets.yaml"), "--parameter-sets", str(sets),
                         "--set", "err.ramp_slope=2500"])
    assert code == 0, err
    return tmp / "r"


def test_metrics_record_files_values_restraints_and_versions(report: Path) -> None:
    doc = json.loads((report / "metrics.json").read_text())
    prov = doc["provenance"]
    files = {f["path"]: f["sha256"] for f in prov["parameter_set_files"]}
    assert len(files) == 2
    for path, digest in files.items():
        assert digest == hashlib.sha256(Path(path).read_bytes()).hexdigest()
    assert prov["model_yaml"]["sha256"] == hashlib.sha256((config_dir() / "model.yaml").read_bytes()).hexdigest()
    assert prov["packages"]["occupant_ros"] and prov["packages"]["numba"]
    assert prov["overrides"] == {"err.ramp_slope": 2500}
    for r in prov["recordings"]:
        assert r["sha256"] == hashlib.sha256(Path(r["path"]).read_bytes()).hexdigest()
    by_label = {s["label"]: s for s in prov["parameter_sets"]}
    assert set(by_label) == {"DA", "DB", "DC", "DD", "DE", "DF", "DG", "TB", "TD", "TF"}
    shipped = load_parameter_sets()["double"]
    assert by_label["DC"]["values"] == pytest.approx(parameter_set_values("double", shipped["DC"]))
    assert by_label["TD"]["values"] == pytest.approx(parameter_set_values("double", shipped["DD"]))
    for rec in doc["recordings"]:
        r = rec["restraints"]
        assert r["belt"] == "err" and r["err"]["enabled"] is True
        assert r["err"]["ramp_slope"] == 2500.0 and r["err"]["peak_force"] == rec["metadata"]["err_settings"]["force_N"]


def test_the_recorded_command_reproduces_the_metrics(report: Path, tmp_path: Path) -> None:
    doc = json.loads((report / "metrics.json").read_text())
    argv = shlex.split(doc["provenance"]["command"])
    assert argv[:2] == ["occupant", "replay"]
    i = argv.index("--report")
    argv[i + 1] = str(tmp_path / "again")
    code, err = run_cli(argv[1:])
    assert code == 0, err
    again = json.loads((tmp_path / "again" / "metrics.json").read_text())
    assert again["results"] == doc["results"]


def test_first_page_ranks_every_set_by_mean_iso_and_grades_it(report: Path) -> None:
    doc = json.loads((report / "metrics.json").read_text())
    iso: dict[str, list[float]] = {}
    for e in doc["results"]:
        if e["metrics"] and e["metrics"]["iso"]:
            iso.setdefault(e["parameter_set"], []).append(e["metrics"]["iso"]["overall"])
    expected = sorted(iso, key=lambda s: -np.mean(iso[s]))
    md = (report / "report.md").read_text()
    first = md[:md.index("## Details per recording")]
    assert first.index("## Decision") < first.index("### Ranking of sets across recordings")
    assert f"**Best set: {expected[0]}**" in first
    rows = re.findall(r"^\| (\d+=?) \| (\w+)(?: \(same values as \w+\))? \| ([0-9.]+) \| (\w+) \|", first, flags=re.M)
    assert [r[1] for r in rows] == expected
    for _, label, mean, g in rows:
        assert float(mean) == pytest.approx(np.mean(iso[label]), abs=5e-4)
        assert g == grade(np.mean(iso[label]))
    # links to each recording's overview plot (input pulse, belt force), which exists
    for bag in BAGS:
        assert f"]({bag.stem}_overview.png)" in first and (report / f"{bag.stem}_overview.png").is_file()
    assert "## How this report was made" in md and doc["provenance"]["command"] in md


def test_the_same_set_in_two_files_shares_its_rank_and_says_so(report: Path) -> None:
    # tuned.yaml holds DB, DD and DF of the bundled file under the names TB, TD and TF
    doc = json.loads((report / "metrics.json").read_text())
    ranking = {r["set"]: r for r in doc["ranking"]}
    for twin, original in (("TB", "DB"), ("TD", "DD"), ("TF", "DF")):
        assert ranking[twin]["same_values_as"] == original
        assert ranking[twin]["rank"] == ranking[original]["rank"]
        assert ranking[original]["same_values_as"] is None
    md = (report / "report.md").read_text()
    rank = ranking["TD"]["rank"]
    assert f"| {rank}= | TD (same values as DD) |" in md and f"| {rank}= | DD |" in md
    assert sorted({r["rank"] for r in doc["ranking"]}) == sorted(r["rank"] for r in doc["ranking"]
                                                                 if r["same_values_as"] is None)


def test_a_zero_reference_has_no_timing_error_in_metrics_or_report(tmp_path: Path) -> None:
    # The lane change's longitudinal references are zero over the window: no peak, so no time of
    # peak. null in metrics.json, "–" in report.md, and left out of the ranking's mean timing.
    bag = REPO / "bags" / "safer_lateral_lane_change_standard.mcap"
    code, err = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--parameter-set", "DD"])
    assert code == 0, err
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    by_channel = {e["channel"]: e["metrics"] for e in doc["results"]}
    assert by_channel["head_x"]["peak_reference"] == 0.0
    assert by_channel["head_x"]["time_of_peak_reference_s"] is None
    assert by_channel["head_x"]["time_of_peak_error_s"] is None
    assert isinstance(by_channel["head_x"]["time_of_peak_model_s"], float)
    defined = [abs(m["time_of_peak_error_s"]) * 1000.0 for m in by_channel.values()
               if m["time_of_peak_error_s"] is not None]
    assert defined and len(defined) < len(by_channel)
    md = (tmp_path / "r" / "report.md").read_text()
    rank = re.search(r"^\| 1 \| DD \|(.*)\|$", md, flags=re.M)
    assert rank is not None
    assert rank.group(1).split("|")[5].strip() == f"{np.mean(defined):.0f}"
    best = re.search(r"^\| safer\\_lateral\\_lane\\_change\\_standard \| head_x \|(.*)\|$", md, flags=re.M)
    assert best is not None and best.group(1).split("|")[5].strip() == "–"


# --------------------------------------------------------------------------- untrusted strings
_MARKUP_CHARS = "\\`*_[]<>|~#"


def _unescaped(text: str) -> list[str]:
    """Markup characters in `text` that no backslash escapes."""
    found, k = [], 0
    while k < len(text):
        if text[k] == "\\" and k + 1 < len(text):
            k += 2
            continue
        if text[k] in _MARKUP_CHARS:
            found.append(text[k])
        k += 1
    return found


@given(value=st.text(max_size=300))
def test_any_text_becomes_one_line_of_literal_markdown(value: str) -> None:
    from occupant_ros.cli._report_markdown import md_code, md_text

    text = md_text(value)
    assert "\n" not in text and "\r" not in text and not _unescaped(text)
    code = md_code(value)
    assert "\n" not in code and "|" not in code.replace("\\|", "")


def test_hostile_recording_metadata_is_literal_text_in_the_report(tmp_path: Path) -> None:
    from dataclasses import replace

    from occupant_ros.recording import RecordingWriter, open_recording

    hostile = "x</td><script>alert(1)</script> [link](http://e) | *b* _c_ `d` ~e~ # f\n## g"
    src = BAGS[0]
    bag = tmp_path / "hostile.mcap"
    with open_recording(src) as rec:
        meta = replace(rec.metadata, study=hostile, generator=hostile)
        types = rec.topics()
        with RecordingWriter(bag, meta) as w:
            for topic, log_time, msg in rec.messages(sorted(types)):
                w.write_copy(topic, types[topic], log_time, msg)
    code, err = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--parameter-set", "DD"])
    assert code == 0, err
    md = (tmp_path / "r" / "report.md").read_text()
    assert "<script>" not in md and "[link](http" not in md and "\n## g" not in md
    (row,) = [line for line in md.splitlines() if line.startswith("| study / dataset |")]
    assert len(_unescaped(row)) == row.count("|") - row.count("\\|") == 3  # the table's own three pipes
    assert "\\<script\\>" in row
