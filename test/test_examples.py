"""The examples run as a user runs them: examples/tour.py drives a Stepper, makes and reads a small
sweep's results.parquet and a replay's metrics.json."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from helpers import REPO


def test_the_tour_runs_and_reads_what_it_made(tmp_path: Path) -> None:
    work = tmp_path / "tour"
    done = subprocess.run([sys.executable, str(REPO / "examples" / "tour.py"), "--work", str(work)],
                          capture_output=True, text=True, timeout=1800, env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr[-2000:]
    out = done.stdout
    peaks = re.findall(r"^(DB|DF): head x peaks at ([0-9.]+) mm", out, flags=re.M)
    assert [name for name, _ in peaks] == ["DB", "DF"] and all(float(v) > 10.0 for _, v in peaks)
    assert re.search(r"^4 runs, \d+ columns$", out, flags=re.M)  # 2 cases x 2 sets
    assert len(re.findall(r"^case[01] D[BF]: head excursion \d+ mm \(impact\)", out, flags=re.M)) == 4
    doc = json.loads((work / "replay" / "metrics.json").read_text())
    for entry in doc["results"]:
        assert f"{entry['channel']}: ISO {entry['metrics']['iso']['overall']:.3f}" in out
    assert "rank 1: DD" in out
    # given the directories, it reads them instead of making new ones
    again = subprocess.run([sys.executable, str(REPO / "examples" / "tour.py"), "--work", str(tmp_path / "other"),
                            "--sweep", str(work / "sweep"), "--replay", str(work / "replay")],
                           capture_output=True, text=True, timeout=1800)
    assert again.returncode == 0 and not (tmp_path / "other" / "sweep").exists(), again.stderr[-2000:]
    assert "4 runs" in again.stdout
