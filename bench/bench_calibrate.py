"""Calibration speed: a full `occupant calibrate` of both families with the default swarm.

Target (on a 2-core machine): both families within 300 s. Prints the wall time per
stage, the total, the ratio to the target and the load average before and after
(the machine is shared: a busy machine shows in the load, not in a failed bench).
Writes into a temporary directory; config/ is not touched.
Usage: python bench/bench_calibrate.py [--particles 20] [--iterations 30]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

TARGET_S = 300.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=20)
    ap.add_argument("--iterations", type=int, default=30)
    args = ap.parse_args()
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as out:
        t0 = time.monotonic()
        proc = subprocess.run(
            [sys.executable, "-m", "occupant_ros.cli", "calibrate", "--output-dir", out,
             "--particles", str(args.particles), "--iterations", str(args.iterations),
             "--neck-reference", "torso", "--lock-sensing", "resultant"],
            capture_output=True, text=True, check=False)
        wall = time.monotonic() - t0
    if proc.returncode != 0:
        print(proc.stderr, file=sys.stderr)
        sys.exit(proc.returncode)
    stages = [ln.split(": ", 1)[1] for ln in proc.stderr.splitlines() if " objective " in ln and "iteration" not in ln]
    for s in stages:
        print(f"stage: {s}")
    load1 = os.getloadavg()
    print(f"both families: {wall:.1f} s wall ({args.particles} particles x {args.iterations} iterations per stage), "
          f"{wall / TARGET_S:.2f} x the {TARGET_S:.0f} s target")
    print(f"load average (1 min) before {load0[0]:.2f}, after {load1[0]:.2f}, cores {os.cpu_count()}")


if __name__ == "__main__":
    main()
