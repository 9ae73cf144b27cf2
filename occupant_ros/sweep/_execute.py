"""Running a plan: embedded (in this process), on a local Dask cluster, or on an existing one.

The client writes every partition file (atomically) as its result arrives;
workers only compute. A rerun with the same output directory skips the
partitions whose files are complete (resume). A worker lost mid-sweep costs
only the partitions it had not returned: the scheduler runs them again, and a
partition is written once, under its own name, whoever computed it.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from .. import __version__
from ..errors import QUOTE_LIMIT, InputError, OccupantError, one_line, quote
from ..loading import parse_json, read_text
from ..outputs import write_text_atomic
from ._plan import Plan, compute_partition, run_partition
from ._results import Totals, merge, partition_done, results_table, schema, write_partition, write_summary

MANIFEST = "sweep.json"


@dataclass(frozen=True)
class Outcome:
    totals: Totals
    computed: int  # partitions computed by this run
    skipped: int  # partitions found finished (resume)
    summary: str
    elapsed: float

    @property
    def failed(self) -> int:
        return len(self.totals.failed_cases)


class Progress:
    """A bar with rate and ETA on a terminal; plain lines every `interval` seconds otherwise."""

    def __init__(self, total: int, stream: IO[str] | None = None, interval: float = 10.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval
        self.clock = clock
        self.start = clock()
        self.done = 0
        self.base = 0  # cases already done before this run (resume): not in the rate
        self._last = -math.inf

    def skip(self, n: int) -> None:
        self.done += n
        self.base += n

    def update(self, n: int) -> None:
        self.done += n
        now = self.clock()
        if self.tty or now - self._last >= self.interval or self.done == self.total:
            self._last = now
            self._show(now)

    def _show(self, now: float) -> None:
        elapsed = max(now - self.start, 1e-9)
        rate = (self.done - self.base) / elapsed
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        eta = "?" if not math.isfinite(left) else time.strftime("%H:%M:%S", time.gmtime(left))
        if self.tty:
            width = 30
            fill = int(width * self.done / max(self.total, 1))
            self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} cases "
                              f"{rate:.0f}/s ETA {eta} ")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"occupant sweep: {self.done}/{self.total} cases "
                              f"({100.0 * self.done / max(self.total, 1):.0f} %), {rate:.1f} cases/s, ETA {eta}\n")
        self.stream.flush()


def _check_manifest(out_dir: Path, plan: Plan) -> None:
    """Write the plan's manifest, or refuse an output directory that holds another sweep."""
    path = out_dir / MANIFEST
    describe = plan.describe()
    if path.exists():
        try:
            old = parse_json(read_text(path, error=InputError), str(path), InputError)
        except InputError as exc:
            raise InputError(f"{exc}: unreadable sweep manifest; choose another --output") from None
        if not isinstance(old, dict) or old.get("fingerprint") != describe["fingerprint"]:
            raise InputError(f"{out_dir}: holds a different sweep (other cases, options or model code); "
                             f"choose another --output")
        return
    if (out_dir / "partitions").exists() and any((out_dir / "partitions").iterdir()):
        raise InputError(f"{out_dir}: has partition files but no {MANIFEST}; choose another --output")
    write_text_atomic(path, json.dumps(describe, indent=2) + "\n")


def prepare(out_dir: Path, plan: Plan) -> None:
    """Create the output directory and claim it for this plan (before any work)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"{out_dir}: exists and is not a directory")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out_dir}: cannot create ({exc.strerror})") from None
    _check_manifest(out_dir, plan)


def execute(plan: Plan, out_dir: Path, threshold: float = 0.15, workers: int | None = None,
            scheduler: str | None = None, client=None, progress: Progress | None = None,
            started: float | None = None) -> Outcome:
    """Run every unfinished partition, then merge. workers/scheduler/client choose Dask; none: embedded.

    started: the time.perf_counter() reading the reported wall time counts from (default: now); the
    command passes its own start, so that time includes building the plan and any compile.
    """
    t0 = time.perf_counter() if started is None else started
    out_dir = Path(out_dir)
    prepare(out_dir, plan)
    sch = schema(tuple(sorted(plan.source.meta_columns.items())))
    todo = [k for k in range(plan.n_partitions) if not partition_done(out_dir, k, sch)]
    progress = progress or Progress(plan.n_cases)
    pending = set(todo)
    progress.skip(sum(plan.partition_cases(k) for k in range(plan.n_partitions) if k not in pending))

    def finished(k: int, table) -> None:
        write_partition(out_dir, k, table)
        progress.update(plan.partition_cases(k))

    if client is not None:
        _run_dask(plan, todo, client, finished)
    elif workers is not None or scheduler is not None:
        _run_with_cluster(plan, todo, workers, scheduler, finished)
    else:
        _run_embedded(plan, todo, finished)
    describe = plan.describe()
    totals = merge(out_dir, plan.n_partitions, sch, threshold, describe)
    elapsed = time.perf_counter() - t0
    summary = write_summary(out_dir, totals, describe, elapsed)
    return Outcome(totals, len(todo), plan.n_partitions - len(todo), summary, elapsed)


def _run_embedded(plan: Plan, todo: list[int], finished) -> None:
    """In this process, the kernel on all cores. The compiled kernel releases the GIL, so
    while it runs one thread generates or reads the next partition's cases and another
    builds and writes the previous partition's table: the kernel never waits for either."""
    from concurrent.futures import ThreadPoolExecutor

    if not todo:
        return

    def write(part, rows, summaries) -> None:
        finished(part.index, results_table(part, rows, summaries))

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="sweep-load") as loader, \
            ThreadPoolExecutor(max_workers=1, thread_name_prefix="sweep-write") as writer:
        parts = [plan.partition(k) for k in todo]
        loading = loader.submit(parts[0].batch.load_block)
        writing = None
        for i, part in enumerate(parts):
            block = loading.result()
            if i + 1 < len(parts):
                loading = loader.submit(parts[i + 1].batch.load_block)
            rows, summaries = compute_partition(part, parallel=True, block=block)
            if writing is not None:
                writing.result()  # one file in flight: its errors surface here, in order
            writing = writer.submit(write, part, rows, summaries)
        writing.result()


def _run_with_cluster(plan: Plan, todo: list[int], workers: int | None, scheduler: str | None, finished) -> None:
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect ({one_line(exc, QUOTE_LIMIT)})") from None
        with client:
            _run_dask(plan, todo, client, finished)
        return
    # one single-threaded worker process per core asked for: the kernel runs serially inside each
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, \
            Client(cluster) as client:
        _run_dask(plan, todo, client, finished)


WORKER_CHECK_TIMEOUT = 30.0  # [s] for the workers to show up and report their package version


def _worker_version_probe():
    """The occupant_ros version a worker imports, or None. Defined inside a function so that
    cloudpickle sends it by value: a worker without the package can still run it."""

    def probe():
        try:
            import occupant_ros
        except ImportError:
            return None
        return getattr(occupant_ros, "__version__", None)

    return probe


def check_worker_versions(versions: dict[str, str | None], expected: str = __version__) -> None:
    """InputError (one line) unless every worker imports occupant_ros `expected`."""
    if not versions:
        raise InputError("the Dask cluster has no workers")
    wrong = {w: v for w, v in sorted(versions.items()) if v != expected}
    if wrong:
        worker, version = next(iter(wrong.items()))
        what = "no occupant_ros" if version is None else f"occupant_ros {version}"
        raise InputError(f"{len(wrong)} of {len(versions)} Dask worker(s) import {what} (first: {worker}), this "
                         f"client {expected}: install the same version on every worker")


def worker_versions(client, timeout: float = WORKER_CHECK_TIMEOUT) -> dict[str, str | None]:
    """{worker address: the occupant_ros version it imports (None: none)}, within `timeout` seconds
    (InputError if the cluster has no worker or does not answer by then)."""
    from concurrent.futures import ThreadPoolExecutor
    from concurrent.futures import TimeoutError as FutureTimeout

    def ask() -> dict[str, str | None]:
        client.wait_for_workers(1, timeout=timeout)
        return client.run(_worker_version_probe(), on_error="return")

    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sweep-version-check")
    try:
        answers = pool.submit(ask).result(timeout=timeout)
    except (FutureTimeout, TimeoutError):
        raise InputError(f"the Dask workers did not report their occupant_ros version within {timeout:g} s "
                         "(no workers, or they cannot run tasks)") from None
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    out: dict[str, str | None] = {}
    for worker, answer in answers.items():
        if isinstance(answer, BaseException):
            raise InputError(f"Dask worker {worker} cannot run the version check "
                             f"({type(answer).__name__}: {one_line(answer, QUOTE_LIMIT)})")
        out[worker] = answer if isinstance(answer, str) or answer is None else quote(answer)
    return out


def _run_dask(plan: Plan, todo: list[int], client, finished) -> None:
    from distributed import as_completed

    if not todo:
        return
    check_worker_versions(worker_versions(client))
    nworkers = max(1, len(client.scheduler_info().get("workers", {})))
    window = max(4, 4 * nworkers)  # futures in flight: bounded memory on the client for any number of partitions
    fp = plan.fingerprint()
    pending = iter(todo)

    def submit(k: int):
        # pure key: a partition resubmitted (same plan) is the same task, computed once
        return client.submit(run_partition, plan.partition(k), False, key=f"occupant-sweep-{fp}-{k:05d}",
                             retries=2)

    first = [submit(k) for _, k in zip(range(window), pending)]
    index = {f.key: int(f.key.rsplit("-", 1)[1]) for f in first}
    seq = as_completed(first)
    for fut in seq:
        k = index.pop(fut.key)
        try:
            table = fut.result()
        except Exception as exc:  # the task's own error, or KilledWorker after the retries
            raise OccupantError(f"partition {k} failed on the cluster ({type(exc).__name__}: "
                                f"{' '.join(str(exc).split())[:200]}); finished partitions are kept, rerun to "
                                f"resume") from None
        fut.release()
        finished(k, table)
        nxt = next(pending, None)
        if nxt is not None:
            f = submit(nxt)
            index[f.key] = nxt
            seq.add(f)


def trajectories(plan: Plan, rows: list[dict]):
    """(row, SimulationResult) of chosen result rows, re-run with Stepper.run (the same sample step)."""
    from ..model import Stepper
    from ._plan import Variant

    for row in rows:
        k = int(row["case_index"])
        (case,) = plan.source.batch(k, k + 1).load()
        if case.samples is None:
            continue
        v = Variant(row["parameter_set"], row["occupant"], row["belt"], row["drive"], case.overrides)
        yield row, Stepper(plan.settings.config(v)).run(case.samples)
