"""Forecast speed: the 7-set double family from mid-manoeuvre, both ERR variants, at the model step.

Targets (one core): 1 profile x 7 sets x 2 variants over 1.5 s <= 5 ms; 10 profiles x 7 x 2 <= 10 ms
(stretch). The forecast runs the same compiled sample step as Stepper.step, so its cost is that of
(sets x profiles x variants x horizon / step) samples; the same-run figure per sample says how it
compares with a plain Stepper.run of the family.
Each case runs at the model step (one input sample per integration step, the targets' case) and
with forecast samples every 10 ms (the integration step stays the model step; fewer output rows).
Then the same family with the standard belt (the node's default; without an ERR both variants are
one run), and one forecast split into its compiled runs and the Python around them.
Usage: python bench/bench_forecast.py [--repeats N] [--horizon S]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from occupant_ros.config import choose_parameter_sets, load_model_config
from occupant_ros.model import Profile, Stepper
from occupant_ros.model import _forecast as forecast_module
from occupant_ros.model.manoeuvres import combined

TARGETS_S = {1: 0.005, 10: 0.010}


def _profiles(count: int) -> list[Profile]:
    """hold, then AEB ramps of 0.5 to 1.1 g at 20 to 40 m/s^3."""
    ramps = [Profile.ramp(decel=9.81 * (0.5 + 0.6 * i / 8), jerk=20.0 + 20.0 * (i % 3) / 2) for i in range(9)]
    return ([Profile.hold()] + ramps)[:count]


def _median_s(fn, repeats: int) -> tuple[float, float, float]:
    """(median wall time, median and smallest CPU time of this thread) [s]: on a loaded machine the CPU
    time is closer to what one idle core would take (it leaves out the time other processes had the
    core), and its smallest the closest."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.thread_time()
        fn()
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - t0)
    return statistics.median(wall), statistics.median(cpu), min(cpu)


def _standard_belt(warmup, horizon: float, repeats: int) -> None:
    """The node's default belt: without an ERR the two variants are one run."""
    st = Stepper([load_model_config(model="double", parameter_set=c.name, belt="standard")
                  for c in choose_parameter_sets("double", family=True)])
    st.run(warmup)
    st.forecast(_profiles(1), horizon)
    med, cpu, cpu_min = _median_s(lambda: st.forecast(_profiles(1), horizon), repeats)
    print(f"family of {st.n} x 2 variants, standard belt (no ERR: one run for both), 1 profile, {horizon:g} s horizon, "
          f"at the model step: {med * 1e3:.1f} ms (CPU {cpu * 1e3:.1f} ms, smallest {cpu_min * 1e3:.1f} ms)")


def _split(st: Stepper, profiles: list[Profile], horizon: float, repeats: int) -> None:
    """How much of one Stepper.forecast call is its compiled runs (forecast_lanes: the sample steps
    and their reduction) and how much the rest (checks, the profiles' inputs, the result); CPU of
    this thread, the compiled call timed from inside the real one."""
    compiled = forecast_module.forecast_lanes
    inside: list[float] = []

    def timed(*args):
        c0 = time.thread_time()
        compiled(*args)
        inside.append(time.thread_time() - c0)

    forecast_module.forecast_lanes = timed
    try:
        whole = []
        for _ in range(repeats):
            c0 = time.thread_time()
            st.forecast(profiles, horizon)
            whole.append(time.thread_time() - c0)
    finally:
        forecast_module.forecast_lanes = compiled
    rest = [w - c for w, c in zip(whole, inside)]
    print(f"one profile at the model step, CPU median / smallest: the call {statistics.median(whole) * 1e3:.2f} / "
          f"{min(whole) * 1e3:.2f} ms, its compiled runs {statistics.median(inside) * 1e3:.2f} / "
          f"{min(inside) * 1e3:.2f} ms, the rest {statistics.median(rest) * 1e3:.3f} / {min(rest) * 1e3:.3f} ms")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=50)
    ap.add_argument("--horizon", type=float, default=1.5)
    args = ap.parse_args()
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    configs = [load_model_config(model="double", parameter_set=c.name, belt="err")
               for c in choose_parameter_sets("double", family=True)]
    st = Stepper(configs)
    dt = configs[0].dt
    warmup = combined(severity_g=0.5, onset=0.2, duration=2.0, length=0.6)  # from mid-manoeuvre: belt locked
    tail = combined(severity_g=0.5, onset=0.2, duration=2.0, length=0.6 + args.horizon)[len(warmup):]

    def plain() -> None:
        st.reset()
        st.run(warmup)
        st.run(tail)

    plain()
    _, t_warm, _ = _median_s(lambda: (st.reset(), st.run(warmup)), args.repeats)
    _, cpu, _ = _median_s(plain, args.repeats)
    plain_per = (cpu - t_warm) / (len(configs) * len(tail))
    print(f"same run: Stepper.run of the family over the same {args.horizon:g} s at the model step: CPU "
          f"{(cpu - t_warm) * 1e3:.1f} ms ({plain_per * 1e9:.0f} ns per lane-step): one variant of one profile")
    st.reset()
    st.run(warmup)
    st.forecast(_profiles(1), args.horizon)  # compile / load the cache
    for step in (dt, 0.01):
        for count, target in TARGETS_S.items():
            profiles = _profiles(count)
            med, cpu, cpu_min = _median_s(lambda pr=profiles, h=step: st.forecast(pr, args.horizon, step_s=h),
                                          args.repeats)
            per = cpu / (len(configs) * count * 2 * round(args.horizon / dt))
            at = "at the model step" if step == dt else f"samples every {step * 1e3:g} ms (model step {dt * 1e3:g} ms)"
            print(f"family of {len(configs)} x 2 variants, {count} profile{'s' if count > 1 else ''}, "
                  f"{args.horizon:g} s horizon, {at}: {med * 1e3:.1f} ms (CPU {cpu * 1e3:.1f} ms, smallest "
                  f"{cpu_min * 1e3:.1f} ms, "
                  f"{per * 1e9:.0f} ns per lane-step, {per / plain_per:.2f}x Stepper.run's) | "
                  f"target {target * 1e3:g} ms: {cpu / target:.2f} of target (CPU)")
    _standard_belt(warmup, args.horizon, args.repeats)
    _split(st, _profiles(1), args.horizon, args.repeats)

if __name__ == "__main__":
    main()
