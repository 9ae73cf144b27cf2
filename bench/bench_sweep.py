"""Sweep speed and memory: N four-second cases, one parameter set.

Figures printed:
- bare batched kernel: Stepper.summarize on the same cases, pre-generated, in
  one process on all cores (no partitions, files or result rows);
- generating the cases from the design (what a partition's loader does), apart;
- embedded sweep (`execute`, no scheduler) on all cores: its overhead over the
  bare kernel (target <= 10 %), split into the partition phase (per case) and
  the fixed cost of a sweep's end (merge, flags, summary, histogram), which a
  round of this bench pays once per round and a sweep of 10^5 cases once;
- a local Dask cluster of 1 and of 2 single-threaded workers (target >= 1.7x):
  both clusters start before the clock, partitions are sized so that every
  round gives each worker of the larger cluster 8 to 16; from the scheduler's
  task stream, how busy each worker was (--timeline prints every partition's
  start and end per worker);
- peak RSS of a whole embedded sweep in a fresh process (--rss N ...);
- with --population N alone: N cases x the three body presets (AF05, AM50, AM95: a design's
  body grid) and N cases each with its own body drawn from config/population.yaml, against the
  same N cases with the default body, in the same run (embedded sweeps, rounds alternating
  which side goes first): CPU and wall time per case, and their ratios (target: the same
  cost per case).

Usage: python bench/bench_sweep.py [--cases 100000] [--rss 10000 100000] [--skip-dask] [--timeline]
       python bench/bench_sweep.py --population 10000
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


def bare_kernel(p: Plan, start: int, stop: int, chunk: int = 500) -> tuple[float, float]:
    """Seconds of Stepper.summarize alone over cases [start, stop), and CPU seconds of generating them (apart)."""
    from occupant_ros.sweep._plan import _stepper

    st = _stepper(p.settings, tuple(p.settings.variants({})))
    total = 0.0
    generate = 0.0
    for a in range(start, stop, chunk):
        t0 = time.thread_time()  # CPU of this thread: the figure is subtracted from the side's CPU time
        block = p.source.batch(a, min(a + chunk, stop)).load_block()
        generate += time.thread_time() - t0
        crash = np.full(len(block), np.nan)
        t0 = time.perf_counter()
        st.summarize(block.samples, block.bounds, np.zeros(len(block), dtype=np.int64), crash, parallel=True)
        total += time.perf_counter() - t0
        block.release()
    return total, generate


class _Clocked(Progress):
    """Progress that notes when the last partition is written (the end of the partition phase)."""

    def __init__(self, total: int) -> None:
        super().__init__(total, _Quiet())
        self.last = time.perf_counter()
        self.last_cpu = time.process_time()

    def update(self, n: int) -> None:
        super().update(n)
        self.last = time.perf_counter()
        self.last_cpu = time.process_time()


PHASE_CPU: list[float] = []  # process CPU time at the last partition file of each timed sweep


def timed_sweep(p: Plan, **kw) -> tuple[float, float]:
    """Seconds of a whole sweep, and of its partition phase (start to the last partition file)."""
    with tempfile.TemporaryDirectory() as out:
        progress = _Clocked(p.n_cases)
        t0 = time.perf_counter()
        execute(p, Path(out), progress=progress, **kw)
        PHASE_CPU.append(progress.last_cpu)
        return time.perf_counter() - t0, progress.last - t0


def dask_round(client, p: Plan) -> tuple[float, list[tuple[str, str, float, float]], float, float]:
    """A sweep on a cluster: its seconds, and per partition (worker, key, start, stop) [s] from the
    scheduler's task stream, with the client's clock at the start and at the last partition file."""
    from distributed import get_task_stream

    with get_task_stream(client=client) as ts:
        t0 = time.time()
        seconds, phase = timed_sweep(p, client=client)
    spans = [(rec["worker"], str(rec["key"]), ss["start"], ss["stop"]) for rec in ts.data
             for ss in rec.get("startstops", ()) if ss.get("action") == "compute" and "occupant-sweep" in
             str(rec["key"])]
    return seconds, spans, t0, t0 + phase


def busy(spans, t0: float, t1: float) -> dict[str, float]:
    """Each worker's share of [t0, t1] spent computing partitions."""
    out: dict[str, float] = {}
    for worker, _, a, b in spans:
        out[worker] = out.get(worker, 0.0) + max(0.0, min(b, t1) - max(a, t0))
    return {w: v / max(t1 - t0, 1e-9) for w, v in sorted(out.items())}


def round_plan(n: int, start: int, stop: int, partition: int) -> Plan:
    """The cases [start, stop) of the n-case design as a plan of their own (same cases, same ids)."""
    return slice_plan(plan(n, partition), start, stop)


def population_plan(n: int, partition: int, occupants: dict, draws: int | None = None) -> Plan:
    """design(n)'s manoeuvres (draws: that many instead) with the occupant factors `occupants`
    ({"grid": {...}} and/or {"random": {...}}), the default settings."""
    tree = {"seed": 1, "length": 4.0, "rate": 1000.0, "fixed": {"manoeuvre": "combined"},
            "grid": dict(occupants.get("grid", {})),
            "random": {"draws": draws or n, "severity_g": {"uniform": [0.2, 1.0]}, "onset": {"uniform": [0.5, 1.5]},
                       "lateral_share": {"uniform": [0.0, 1.0]}, **occupants.get("random", {})}}
    settings = make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"], {})
    return Plan(DesignSource(parse_design(tree)), settings, partition)


def slice_plan(full: Plan, start: int, stop: int) -> Plan:
    """The cases [start, stop) of a plan as a plan of their own (same cases, same ids)."""

    class Slice:
        description = full.source.description
        meta_columns = full.source.meta_columns
        meta_units = getattr(full.source, "meta_units", {})

        def __len__(self) -> int:
            return stop - start

        def case_id(self, i: int) -> str:
            return full.source.case_id(start + i)

        def batch(self, a: int, b: int):
            return full.source.batch(start + a, start + b)

        def fingerprint(self) -> str:
            return f"{full.source.fingerprint()}:{start}:{stop}"

    return Plan(Slice(), full.settings, full.partition_size)


def population_bench(n: int, partition: int) -> None:
    """Per body preset and for drawn bodies: n cases against the same n cases with the default body."""
    print(f"cores: {os.cpu_count()}, load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"population: {n} cases of 4 s, 1 kHz x each body, against the same {n} cases with the default "
          f"body; partitions of {partition}; embedded sweeps, all cores")
    default = population_plan(n, partition, {})
    presets = population_plan(n, partition, {"grid": {"body": ["AF05", "AM50", "AM95"]}})
    drawn = population_plan(n, partition, {"random": {"sex": {"choice": ["female", "male"]},
                                                      "body": {"population": "ansur2"}}})
    timed_sweep(population_plan(64, 64, {"grid": {"body": ["AF05", "AM95"]}}, draws=32))  # compile, load
    sides = [(name, slice_plan(presets, k * n, (k + 1) * n)) for k, name in enumerate(("AF05", "AM50", "AM95"))]
    sides.append(("drawn (ansur2, one body per case)", drawn))
    total = {"default": [0.0, 0.0], "bodies": [0.0, 0.0]}
    for r, (name, body_plan) in enumerate(sides):
        got = {}
        for side in (("default", default), (name, body_plan))[:: 1 if r % 2 == 0 else -1]:
            c0 = time.process_time()
            wall, _ = timed_sweep(side[1])
            got[side[0]] = (time.process_time() - c0, wall)
        (cb, wb), (cd, wd) = got[name], got["default"]
        total["default"][0] += cd
        total["default"][1] += wd
        total["bodies"][0] += cb
        total["bodies"][1] += wb
        print(f"  {name}: CPU {cb / n * 1e3:.3f} ms per case against {cd / n * 1e3:.3f} (default body), ratio "
              f"{cb / cd:.3f}; wall {wb / n * 1e3:.3f} against {wd / n * 1e3:.3f} ms per case, ratio {wb / wd:.3f}")
    (cb, wb), (cd, wd) = total["bodies"], total["default"]
    print(f"all bodies ({len(sides)} x {n} cases) against the default body ({len(sides)} x {n}, interleaved): CPU "
          f"{cb / cd:.3f}x, wall {wb / wd:.3f}x per case (target: 1.0)")
    print(f"load average at the end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")


def median(xs: list[float]) -> float:
    return float(np.median(xs))


def rss_child(n: int) -> None:
    p = plan(n, 500)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        execute(p, Path(out), progress=Progress(p.n_cases, _Quiet()))
        t = time.perf_counter() - t0
        size = (Path(out) / "results.parquet").stat().st_size
    print(json.dumps({"cases": n, "seconds": t, "results_bytes": size,
                      "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=100_000)
    ap.add_argument("--rounds", type=int, default=5, help="A/B rounds the cases are split into (noise on a shared "
                                                           "machine: each round times both sides back to back)")
    ap.add_argument("--partition-size", type=int, default=500)
    ap.add_argument("--rss", type=int, nargs="*", default=[10_000, 100_000])
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--dask-partition-size", type=int, help="partition size of the cluster rounds (default: "
                                                              "32 per round, 16 at least, of 100 cases where a round has enough)")
    ap.add_argument("--timeline", action="store_true", help="print each partition's start and end per worker "
                                                            "(2-worker rounds)")
    ap.add_argument("--population", type=int, metavar="N", help="only the population comparison: N cases x the "
                                                                   "body presets and drawn bodies against the default body")
    ap.add_argument("--rss-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rss_child:
        rss_child(args.rss_child)
        return
    if args.population:
        population_bench(args.population, args.partition_size)
        return
    cores = os.cpu_count() or 1
    print(f"cores: {cores}, load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"{args.cases} cases of 4 s, 1 kHz, one set, partitions of {args.partition_size}, {args.rounds} rounds")
    warm = plan(64, 64)
    timed_sweep(warm)  # compile / load the kernels
    bare_kernel(warm, 0, 64)
    edges = np.linspace(0, args.cases, args.rounds + 1).astype(int)
    rounds = [(int(a), int(b)) for a, b in zip(edges, edges[1:])]
    bare_t = emb_t = gen_t = phase_t = bare_cpu = emb_cpu = phase_cpu = 0.0
    ratios = []
    phase_ratios = []
    for r, (a, b) in enumerate(rounds):
        def bare_side(a: int = a, b: int = b) -> tuple[float, float]:
            return bare_kernel(plan(args.cases, args.partition_size), a, b)

        def sweep_side(a: int = a, b: int = b) -> tuple[float, float]:
            return timed_sweep(round_plan(args.cases, a, b, args.partition_size))

        def cpu_of(side):
            c0 = time.process_time()  # all threads of this process: less dependent on the load than wall time
            got = side()
            return got, time.process_time() - c0

        def sweep_cpu():
            c0 = time.process_time()
            got = sweep_side()
            return got, time.process_time() - c0, PHASE_CPU[-1] - c0

        if r % 2 == 0:
            ((kb, kg), cb), ((ks, kp), cs, cp) = cpu_of(bare_side), sweep_cpu()
        else:
            (ks, kp), cs, cp = sweep_cpu()
            (kb, kg), cb = cpu_of(bare_side)
        bare_t, emb_t, gen_t, phase_t = bare_t + kb, emb_t + ks, gen_t + kg, phase_t + kp
        bare_cpu += cb - kg  # the bare side's generation is not part of the bare kernel
        emb_cpu += cs
        phase_cpu += cp
        ratios.append(ks / kb)
        phase_ratios.append(kp / kb)
        print(f"  round {r}: {b - a} cases, bare kernel {kb:.2f} s, embedded sweep {ks:.2f} s "
              f"({100 * (ks / kb - 1):+.1f} %; partition phase {kp:.2f} s, {100 * (kp / kb - 1):+.1f} %)")
    n = args.cases
    print(f"bare batched kernel (summaries, all cores): {bare_t:.2f} s = {n / bare_t:.0f} cases/s = "
          f"{n / bare_t / cores:.0f} cases per core-second ({bare_t / n * cores * 1e3:.2f} ms per case per core)")
    print(f"generating the cases alone (one thread, not in the bare figure): {gen_t:.2f} CPU seconds "
          f"({gen_t / n * 1e3:.3f} ms per case)")
    fixed = (emb_t - phase_t) / len(rounds)
    print(f"embedded sweep (all cores, everything: generation, checks, Parquet, merge, summary): {emb_t:.2f} s = "
          f"{n / emb_t:.0f} cases/s; overhead over the bare kernel: total {100 * (emb_t / bare_t - 1):+.1f} %, "
          f"median of rounds {100 * (median(ratios) - 1):+.1f} % (target <= 10 %)")
    print(f"  CPU time of all threads: bare kernel {bare_cpu / n * 1e3:.3f} ms per case, embedded sweep "
          f"{emb_cpu / n * 1e3:.3f} ms per case ({100 * (emb_cpu / bare_cpu - 1):+.1f} %), of which the partition "
          f"phase {phase_cpu / n * 1e3:.3f} ms ({100 * (phase_cpu / bare_cpu - 1):+.1f} %, "
          f"{(phase_cpu - bare_cpu) / n * 1e3:+.3f} ms per case)")
    big = 100_000
    print(f"  partition phase (generation, checks, rows, partition files): {100 * (phase_t / bare_t - 1):+.1f} % "
          f"(median of rounds {100 * (median(phase_ratios) - 1):+.1f} %); the end of a sweep (merge, flags, "
          f"summary, histogram) {fixed:.2f} s per sweep of {n // len(rounds)} cases; a sweep of {big} cases: "
          f"{100 * ((phase_t / n * big + fixed) / (bare_t / n * big) - 1):+.1f} %")
    if not args.skip_dask:
        from distributed import Client, LocalCluster

        # partitions for the cluster rounds: every worker of the 2-worker cluster gets several per round
        per_round = n // len(rounds)
        dask_size = args.dask_partition_size or max(per_round // 32, min(100, -(-per_round // 16)), 1)
        w = {}
        kw = dict(threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0")
        with LocalCluster(n_workers=1, **kw) as c1, Client(c1) as k1, LocalCluster(n_workers=2, **kw) as c2, \
                Client(c2) as k2:
            for client in (k1, k2):
                client.wait_for_workers(len(client.cluster.workers))
                timed_sweep(plan(4, 1), client=client)  # load the compiled kernel on every worker
            ratios = []
            w = {1: 0.0, 2: 0.0}
            busiest: dict = {1: [], 2: []}
            timeline = []

            def cpu(client) -> float:
                # CPU seconds used so far by the cluster's worker processes
                return sum(client.run(time.process_time).values())

            cpu0 = {k1: cpu(k1), k2: cpu(k2)}
            for r, (a, b) in enumerate(rounds):
                order = (k1, k2) if r % 2 == 0 else (k2, k1)
                got = {}
                for client in order:
                    seconds, spans, t0, t1 = dask_round(client, round_plan(n, a, b, dask_size))
                    got[client] = seconds
                    nw = 1 if client is k1 else 2
                    shares = busy(spans, t0, t1)
                    busiest[nw].append(min(shares.values()) if len(shares) == nw else 0.0)
                    if nw == 2:
                        timeline.append((r, t0, spans))
                w[1] += got[k1]
                w[2] += got[k2]
                ratios.append(got[k1] / got[k2])
                print(f"  round {r}: 1 worker {got[k1]:.2f} s, 2 workers {got[k2]:.2f} s ({got[k1] / got[k2]:.2f}x); "
                      f"least busy worker during the partition phase: {100 * busiest[1][-1]:.0f} % (1 worker), "
                      f"{100 * busiest[2][-1]:.0f} % (2 workers)")
            used = {k: cpu(k) - cpu0[k] for k in (k1, k2)}
        print(f"local Dask cluster, partitions of {dask_size}: 1 worker {w[1]:.2f} s ({n / w[1]:.0f} cases/s), "
              f"2 workers {w[2]:.2f} s ({n / w[2]:.0f} cases/s): speed-up total {w[1] / w[2]:.2f}x, median of rounds "
              f"{median(ratios):.2f}x (target >= 1.7x)")
        print(f"  CPU time in the workers: 1 worker {used[k1] / n * 1e3:.2f} ms per case, 2 workers "
              f"{used[k2] / n * 1e3:.2f} ms per case (bare kernel {bare_t / n * cores * 1e3:.2f} ms per case per core); "
              f"CPU share the workers got: 1 worker {used[k1] / w[1]:.2f} cores, 2 workers {used[k2] / w[2]:.2f} cores")
        print(f"  worker busy fraction (computing partitions, from the first start to the last partition file), "
              f"least busy worker, median of rounds: 1 worker {100 * median(busiest[1]):.0f} %, 2 workers "
              f"{100 * median(busiest[2]):.0f} %")
        if args.timeline:
            for r, t0, spans in timeline:
                print(f"  timeline, round {r}, 2 workers (seconds from the sweep's start):")
                for worker in sorted({sp[0] for sp in spans}):
                    parts = sorted((a - t0, b - t0, key.rsplit("-", 1)[-1]) for wk, key, a, b in spans if wk == worker)
                    print(f"    {worker}: " + " ".join(f"[{k} {a:.2f}-{b:.2f}]" for a, b, k in parts))
    for m in args.rss:
        out = subprocess.run([sys.executable, __file__, "--rss-child", str(m)], capture_output=True, text=True,
                             check=True)
        res = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"peak RSS, embedded sweep of {res['cases']} cases: {res['max_rss_mb']:.0f} MB ({res['seconds']:.1f} s); "
              f"results.parquet {res.get('results_bytes', 0) / res['cases']:.0f} bytes per row")
    print(f"load average at the end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
