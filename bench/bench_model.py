"""Model speed: one 4 s double-pendulum manoeuvre and a batch of 10,000.

Targets (issue 2, this 2-core machine): single <= 20 ms, batch <= 30 s.
Reference: the thesis needed 0.7 s for a 4 s manoeuvre (Simulink ODE4, i7 2.7 GHz) [S 4.1].
Usage: python bench/bench_model.py [--lanes N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from occupant_ros.config import load_model_config
from occupant_ros.model import Stepper
from occupant_ros.model.manoeuvres import combined

THESIS_S = 0.7


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lanes", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    # all restraints on: seat, belt with locking, ERR pulse from 0.8 s
    cfg = load_model_config(belt="err", overrides={"err.activation_time": 0.8})
    s = combined(length=4.0, rate=1000.0)  # 4 s at 1 kHz, RK4 at 1 ms
    st = Stepper(cfg)
    st.run(s)  # compile / load cache
    times = []
    for _ in range(args.repeats):
        st.reset()
        t0 = time.perf_counter()
        st.run(s)
        times.append(time.perf_counter() - t0)
    single = statistics.median(times)
    print(f"single 4 s double pendulum, 1 ms RK4, all restraints: median {single * 1e3:.2f} ms "
          f"(min {min(times) * 1e3:.2f} ms) | target 20 ms: {single / 0.020:.2f} of target "
          f"| thesis 0.7 s: {THESIS_S / single:.0f}x faster")

    severities = np.linspace(0.2, 1.0, args.lanes)
    batch_inputs = np.repeat(s[None], args.lanes, axis=0)
    batch_inputs[:, :, 1] *= severities[:, None]
    batch_inputs[:, :, 2] *= severities[:, None]
    batch_inputs[:, :, 3] *= severities[:, None]
    bst = Stepper(cfg, lanes=args.lanes)
    Stepper(cfg, lanes=64).run(batch_inputs[:64])  # compile the parallel loop
    t0 = time.perf_counter()
    res = bst.run(batch_inputs)
    batch = time.perf_counter() - t0
    per = batch / args.lanes
    print(f"batch {args.lanes} manoeuvres: {batch:.2f} s ({per * 1e3:.3f} ms each, "
          f"{args.lanes / batch * 60:.0f} manoeuvres/min) | target 30 s: {batch / 30.0:.2f} of target "
          f"| thesis: {args.lanes * THESIS_S / batch:.0f}x faster")
    print(f"diverged lanes: {int(res.diverged.any(axis=1).sum())}")


if __name__ == "__main__":
    main()
