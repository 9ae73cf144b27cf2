"""`occupant replay`: run recordings through the model, score it, and write a report."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

from ..config import choose_parameter_sets, load_model_config
from ..errors import OccupantError, OutputError, one_line
from ..evaluation import Acceptance, RecordingReplay, accept, replay_recording
from ..outputs import check_output_path
from ._options import (
    add_drive_option,
    add_model_option,
    add_override_option,
    add_parameter_sets_option,
    add_set_options,
    add_size_limit_options,
    overrides_from_args,
    size_limits_from_args,
)

# A progress line on stderr at most this often during one recording [s wall time].
PROGRESS_EVERY_S = 5.0
# exit status of --accept when a set fails the acceptance rule (2 stays bad input or a recording not replayed)
ACCEPT_FAILED = 1


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="recording(s) following docs/recording-convention")
    p.add_argument("--report", type=Path, required=True, metavar="DIR",
                   help="directory for metrics.json, report.md and the plots (created)")
    add_model_option(p)
    add_parameter_sets_option(p, several=True)
    add_set_options(p, family=True)
    add_drive_option(p)
    add_override_option(p, note="; the recording's belt, occupant and sensor_to_hip still apply")
    p.add_argument("--output-bag", type=Path, metavar="OUT.mcap",
                   help="write inputs, references and predicted topics to one MCAP (with several "
                        "recordings: OUT_<recording>.mcap each)")
    p.add_argument("--accept", action="store_true",
                   help="judge every set by the acceptance rule (docs/replay.md): a pass/fail table in the "
                        f"report and exit status {ACCEPT_FAILED} when a set fails")
    add_size_limit_options(p)


def run(args: argparse.Namespace) -> int:
    from . import _report as report  # matplotlib only when replay runs

    # Bad options fail once, before any recording is read.
    sets = choose_parameter_sets(args.model, args.parameter_sets, args.parameter_set, args.family)
    overrides = overrides_from_args(args)
    for c in sets:
        load_model_config(model=args.model, parameter_set=c.name, drive=args.drive, overrides=overrides,
                          parameter_sets_yaml=c.file)
    out_bags = _check_outputs(args)  # an output that may not be written fails before any recording is read, too
    results: list[RecordingReplay] = []
    failures: list[tuple[Path, str]] = []
    # Two recordings are in flight at a time: while one is read and stepped (Python, holding the
    # GIL), the other's ratings run on the shared rating pool (numba kernels that release the
    # GIL), so both CPUs stay busy. A recording's plots are drawn on a thread of their own as soon
    # as the model has run, while its own ratings and later recordings run, so the last recording's
    # plots do not wait for its ratings. Results are taken in the order of the command line.
    cpus = os.cpu_count() or 1
    rating_pool = ThreadPoolExecutor(max_workers=cpus)
    replays = ThreadPoolExecutor(max_workers=min(2, len(args.bags)))
    plotter = ThreadPoolExecutor(max_workers=1)
    plots: dict[str, Future] = {}
    drawing: dict[int, Future] = {}  # command-line position -> its plots, drawn meanwhile

    def replay_one(i: int, path: Path, out_bag: Path | None) -> tuple[RecordingReplay, float]:
        started = time.monotonic()

        def draw(stepped: RecordingReplay) -> None:
            try:
                report.prepare_directory(args.report)
            except OccupantError:
                return  # write_report refuses the directory with this error, in the main thread
            drawing[i] = plotter.submit(report.plot_recording, stepped, Path(args.report))

        result = replay_recording(path, args.model, sets, drive=args.drive, overrides=overrides,
                                  output_bag=out_bag, progress=_progress_printer(path), executor=rating_pool,
                                  on_stepped=draw, limits=size_limits_from_args(args))
        return result, time.monotonic() - started

    try:
        pending = [replays.submit(replay_one, i, path, out_bag)
                   for i, (path, out_bag) in enumerate(zip(args.bags, out_bags))]
        for i, (path, job) in enumerate(zip(args.bags, pending), 1):
            try:
                result, seconds = job.result()
            except OccupantError as exc:
                text = one_line(exc)
                print(f"occupant replay: error: {text}", file=sys.stderr)
                failures.append((path, text))
                continue
            results.append(result)
            if i - 1 in drawing:
                plots[result.name] = drawing[i - 1]
            print(f"occupant replay: [{i}/{len(args.bags)}] {path.name}: {result.samples} samples, "
                  f"{len(sets)} set(s), {len(result.channels)} channel(s), {seconds:.1f} s",
                  file=sys.stderr)
        verdict = accept(results) if args.accept and results else None
        if results:
            report.write_report(args.report, results, failures, run=_run_record(args, sets, overrides), plots=plots,
                                verdict=verdict)
            print(f"occupant replay: report in {args.report}", file=sys.stderr)
    finally:
        replays.shutdown(wait=True, cancel_futures=True)
        plotter.shutdown(wait=True)
        rating_pool.shutdown(wait=True)
    if failures:
        return 2
    if verdict is not None:
        _print_verdict(verdict)
        return 0 if verdict.passed else ACCEPT_FAILED
    return 0


def _print_verdict(verdict: Acceptance) -> None:
    """The acceptance verdict per set on stderr, one line each."""
    for name in verdict.sets():
        groups = verdict.judged(name)
        failed = [g.channel for g in groups if not g.passed(verdict.rule)]
        print(f"occupant replay: accept {name}: {'pass' if not failed else 'FAIL'} "
              f"({len(groups) - len(failed)}/{len(groups)} groups pass"
              + (f"; failing: {', '.join(failed)})" if failed else ")"), file=sys.stderr)


def _check_outputs(args: argparse.Namespace) -> list[Path | None]:
    """Refuse a report or output bag that may not be written; the output bag of each recording."""
    if args.report.exists() and not args.report.is_dir():
        raise OutputError(f"--report {args.report}: exists and is not a directory")
    if args.output_bag is not None:
        _prepare_output_bag(args.output_bag)
    out_bags = [_output_bag_path(args.output_bag, path, len(args.bags)) for path in args.bags]
    for out_bag in out_bags:
        if out_bag is not None:
            check_output_path(out_bag, inputs=args.bags)
    if len({str(b.resolve()) for b in out_bags if b is not None}) < sum(b is not None for b in out_bags):
        raise OutputError("--output-bag: two recordings would write the same output bag (give them different names)")
    return out_bags


def _run_record(args: argparse.Namespace, sets: list, overrides: dict) -> dict:
    """What the report needs to say how it was made: the options as one command line, and its inputs."""
    cmd = ["occupant", "replay", *map(str, args.bags), "--report", str(args.report), "--model", args.model]
    for f in args.parameter_sets or []:
        cmd += ["--parameter-sets", str(f)]
    if args.family:
        cmd.append("--family")
    elif args.parameter_set is not None:
        cmd += ["--parameter-set", args.parameter_set]
    cmd += ["--drive", args.drive]
    for text in args.overrides:
        cmd += ["--set", text]
    if args.output_bag is not None:
        cmd += ["--output-bag", str(args.output_bag)]
    if args.accept:
        cmd.append("--accept")
    return {"command": shlex.join(cmd), "model": args.model, "drive": args.drive, "overrides": overrides,
            "sets": sets}


def _prepare_output_bag(path: Path) -> None:
    """Create the output bag's folder (as --report creates its own); refuse a directory as the bag."""
    if path.is_dir():
        raise OutputError(f"--output-bag {path}: is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--output-bag {path}: cannot create {path.parent} ({exc.strerror or exc})") from None


def _progress_printer(path: Path):
    last = [time.monotonic()]

    def progress(t_rel: float) -> None:
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVERY_S:
            last[0] = now
            print(f"occupant replay: {path.name}: {t_rel:.1f} s of recording processed", file=sys.stderr)

    return progress


def _output_bag_path(option: Path | None, bag: Path, count: int) -> Path | None:
    if option is None:
        return None
    if count == 1:
        return option
    return option.with_name(f"{option.stem}_{bag.stem}{option.suffix or '.mcap'}")
