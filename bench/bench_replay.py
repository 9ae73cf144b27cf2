"""Replay and ISO/TS 18571 rating (10 kHz) end to end, as a user runs them.

Two figures, each a fresh `occupant replay` process (start-up, imports and numba cache
loading included; one untimed run before fills the numba cache):

- one bundled bag, the default parameter set: target < 3 s;
- the family of seven over the six bundled bags: target < 15 s.

Then the cost of the rating's DTW kernel alone, in this process: one banded DTW of two
30 000-sample curves (a 3 s window at 10 kHz), the thread CPU time of the best of three,
per cell of the band.

Prints wall time, CPU time of the process and the machine's load average, since the
machine may be shared: wall time over CPU time says how much of it was waiting.
Run: make bench, or AMENT_PREFIX_PATH=.venv .venv/bin/python bench/bench_replay.py
"""

from __future__ import annotations

import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted((ROOT / "bags").glob("*.mcap"))
ONE = ROOT / "bags" / "safer_longitudinal_braking_standard.mcap"
TARGET_ONE_S = 3.0
TARGET_FAMILY_S = 15.0


def _run(args: list[str]) -> tuple[float, float]:
    """(wall s, CPU s) of one `occupant replay` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "occupant_ros.cli", "replay", *args],
                          capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"bench_replay: occupant replay failed ({proc.returncode}): {proc.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _dtw_kernel() -> tuple[int, int, float]:
    """(samples, band cells, best thread CPU s) of one 10 kHz DTW on analytic curves."""
    import numpy as np

    from occupant_ros.evaluation import rating

    n = 30_000
    t = np.linspace(0.0, 3.0, n)
    reference = np.exp(-0.5 * ((t - 1.2) / 0.3) ** 2) - 0.3 * np.exp(-0.5 * ((t - 2.0) / 0.3) ** 2)
    comparison = 1.1 * np.exp(-0.5 * ((t - 1.3) / 0.35) ** 2) - 0.25 * np.exp(-0.5 * ((t - 2.1) / 0.3) ** 2)
    w = rating.dtw_band(n)
    rating.dtw_path_sums(comparison[:100], reference[:100], 9)  # load the compiled kernel
    best = math.inf
    for _ in range(3):
        start = time.thread_time()
        rating.dtw_path_sums(comparison, reference, w)
        best = min(best, time.thread_time() - start)
    cells = n * (2 * w + 1) - w * (w + 1)
    return n, cells, best


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        print(f"bench_replay: warm-up (fills the numba cache), {os.cpu_count()} CPU(s)", flush=True)
        _run([str(ONE), "--report", f"{tmp}/warm"])
        rows = []
        load = os.getloadavg()[0]
        wall, cpu = _run([str(ONE), "--report", f"{tmp}/one"])
        rows.append((f"1 bag ({ONE.name}), 1 set", wall, cpu, TARGET_ONE_S))
        wall, cpu = _run([*map(str, BAGS), "--family", "--report", f"{tmp}/family"])
        rows.append((f"{len(BAGS)} bags, family of 7", wall, cpu, TARGET_FAMILY_S))
        load_after = os.getloadavg()[0]
    print(f"load average (1 min) before / after: {load:.1f} / {load_after:.1f}")
    print(f"{'case':40s} {'wall [s]':>9s} {'CPU [s]':>8s} {'target [s]':>10s} {'wall/target':>11s}")
    for name, wall, cpu, target in rows:
        print(f"{name:40s} {wall:9.2f} {cpu:8.2f} {target:10.1f} {wall / target:11.2f}")
    n, cells, cpu = _dtw_kernel()
    print(f"DTW kernel, {n} samples, {cells / 1e6:.0f} M band cells: {cpu * 1e3:.0f} ms CPU, "
          f"{cpu / cells * 1e9:.2f} ns per cell (load average {os.getloadavg()[0]:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
