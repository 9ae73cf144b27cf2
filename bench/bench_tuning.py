"""Tuning speed: one 50 x 40 PSO run (2,000 simulations) on the tuning recording, dataset No. 2.

Target (on a 2-core machine): <= 60 s for one set.
Reference: the thesis ran 2,000 simulations x 0.7 s ~ 23 min per set [thesis §3.4.1, thesis §4.1].
Also times the 7-set corridor family (7 swarms in lockstep, one batch of 350 lanes per iteration).
Usage: python bench/bench_tuning.py [--particles 50] [--iterations 40] [--no-family]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import yaml

from occupant_ros.paths import config_dir
from occupant_ros.tuning import load_recording, search_bounds, tune
from occupant_ros.tuning._swarm import SwarmSettings

BAG = Path(__file__).resolve().parents[1] / "bags" / "safer_lateral_combined_standard.mcap"
TARGET_S = 60.0
THESIS_S = 2000 * 0.7  # ~23 min


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=50)
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--model", choices=("single", "double"), default="double")
    ap.add_argument("--no-family", action="store_true", help="skip the 7-set corridor family timing")
    args = ap.parse_args()
    rec = load_recording(BAG)
    bounds = search_bounds(yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text()), args.model)
    settings = SwarmSettings(particles=args.particles, iterations=args.iterations)
    tune([rec], args.model, "mean", SwarmSettings(particles=32, iterations=1), 0, bounds)  # JIT cache / threads

    t0 = time.perf_counter()
    res = tune([rec], args.model, "mean", settings, 1, bounds)
    one = time.perf_counter() - t0
    runs = args.particles * args.iterations
    print(f"{args.model} {args.particles} x {args.iterations} PSO on {BAG.name} ({runs} simulations of "
          f"{rec.samples[-1, 0]:.1f} s): {one:.1f} s ({one / runs * 1e3:.2f} ms per simulation), "
          f"objective {res.sets[0].objective:.4f} | target 60 s: {one / TARGET_S:.2f} of target "
          f"| thesis ~23 min: {THESIS_S / one:.0f}x faster")
    if not args.no_family:
        t0 = time.perf_counter()
        fam = tune([rec], args.model, "corridor", settings, 1, bounds)
        t = time.perf_counter() - t0
        print(f"{args.model} corridor family, 7 sets x {runs} simulations: {t:.1f} s "
              f"({t / 7:.1f} s per set) | thesis 7 x 23 min: {7 * THESIS_S / t:.0f}x faster; "
              f"objectives {' '.join(f'{s.objective:.4f}' for s in fam.sets)}")


if __name__ == "__main__":
    main()
