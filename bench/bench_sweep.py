"""Sweep speed and memory: N four-second cases, one parameter set.

Figures printed:
- bare batched kernel: Stepper.summarize on the same cases, pre-generated, in
  one process on all cores (no partitions, files or case objects);
- embedded sweep (`execute`, no scheduler) on all cores: its overhead over the
  bare kernel (target <= 10 %);
- a local Dask cluster of 1 and of 2 single-threaded workers (target >= 1.7x);
  the cluster is started before the clock starts;
- peak RSS of a whole embedded sweep in a fresh process (--rss N ...).

Usage: python bench/bench_sweep.py [--cases 100000] [--rss 10000 100000] [--skip-dask]
The machine is shared: figures are what this run measured.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from occupant_ros.sweep import DesignSource, Plan, Progress, execute, make_settings, parse_design


def design(n: int):
    # four-second combined manoeuvres of random severity, onset and lateral share
    return parse_design({"seed": 1, "length": 4.0, "rate": 1000.0, "fixed": {"manoeuvre": "combined"},
                         "random": {"draws": n, "severity_g": {"uniform": [0.2, 1.0]},
                                    "onset": {"uniform": [0.5, 1.5]}, "lateral_share": {"uniform": [0.0, 1.0]}}})


def plan(n: int, partition: int) -> Plan:
    settings = make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"], {})
    return Plan(DesignSource(design(n)), settings, partition)


class _Quiet:
    def write(self, _text: str) -> None:
        pass

    def flush(self) -> None:
        pass


def bare_kernel(p: Plan, chunk: int = 500) -> tuple[float, float]:
    """Seconds of Stepper.summarize alone over every case, and of generating the cases (apart)."""
    from occupant_ros.sweep.plan import _stepper

    st = _stepper(p.settings, tuple(p.settings.variants({})))
    total = 0.0
    generate = 0.0
    for start in range(0, p.n_cases, chunk):
        t0 = time.perf_counter()
        cases = p.source.batch(start, min(start + chunk, p.n_cases)).load()
        generate += time.perf_counter() - t0
        flat = np.concatenate([c.samples for c in cases])
        lengths = np.array([len(c.samples) for c in cases])
        ends = np.cumsum(lengths)
        bounds = np.column_stack([ends - lengths, ends])
        crash = np.full(len(cases), np.nan)
        t0 = time.perf_counter()
        st.summarize(flat, bounds, np.zeros(len(cases), dtype=np.int64), crash, parallel=True)
        total += time.perf_counter() - t0
    return total, generate


def timed_sweep(p: Plan, **kw) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        execute(p, Path(out), progress=Progress(p.n_cases, _Quiet()), **kw)
        return time.perf_counter() - t0


def dask_sweep(p: Plan, workers: int) -> float:
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, \
            Client(cluster) as client:
        # load the compiled kernel on every worker before the clock starts
        warm = plan(workers, 1)
        timed_sweep(warm, client=client)
        return timed_sweep(p, client=client)


def rss_child(n: int) -> None:
    p = plan(n, 500)
    t = timed_sweep(p)
    print(json.dumps({"cases": n, "seconds": t, "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=100_000)
    ap.add_argument("--partition-size", type=int, default=500)
    ap.add_argument("--rss", type=int, nargs="*", default=[10_000, 100_000])
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--rss-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rss_child:
        rss_child(args.rss_child)
        return
    print(f"cores: {os.cpu_count()}, load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    warm = plan(64, 64)
    timed_sweep(warm)  # compile / load the kernels
    bare_kernel(warm)
    p = plan(args.cases, args.partition_size)
    bare, generate = bare_kernel(p)
    emb = timed_sweep(p)
    cores = os.cpu_count() or 1
    print(f"{args.cases} cases of 4 s, 1 kHz, one set, partitions of {args.partition_size}")
    print(f"bare batched kernel (summaries, all cores): {bare:.2f} s = {args.cases / bare:.0f} cases/s "
          f"= {args.cases / bare / cores:.0f} cases per core-second ({bare / args.cases * cores * 1e3:.2f} ms "
          f"per case per core)")
    print(f"generating the cases alone (one thread): {generate:.2f} s ({generate / args.cases * 1e3:.2f} ms per case)")
    print(f"embedded sweep (all cores): {emb:.2f} s = {args.cases / emb:.0f} cases/s; "
          f"overhead over the bare kernel {100 * (emb / bare - 1):+.1f} % (target <= 10 %)")
    if not args.skip_dask:
        w1 = dask_sweep(p, 1)
        w2 = dask_sweep(p, 2)
        print(f"local Dask cluster: 1 worker {w1:.2f} s ({args.cases / w1:.0f} cases/s), 2 workers {w2:.2f} s "
              f"({args.cases / w2:.0f} cases/s): speed-up {w1 / w2:.2f}x (target >= 1.7x)")
    for n in args.rss:
        out = subprocess.run([sys.executable, __file__, "--rss-child", str(n)], capture_output=True, text=True,
                             check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"peak RSS, embedded sweep of {r['cases']} cases: {r['max_rss_mb']:.0f} MB ({r['seconds']:.1f} s)")
    print(f"load average at the end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
