"""`occupant tune`: fit parameter sets to recordings by particle swarm optimisation [thesis §3.4]."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

from ..config import load_parameter_sets
from ..errors import TuningError, is_finite_number, quote
from ..outputs import check_output_path
from ..paths import config_dir
from ..tuning import (
    TARGETS,
    SwarmSettings,
    load_recording,
    merged_tree,
    read_base,
    search_bounds,
    tune,
    write_parameter_sets,
)
from ._options import add_body_option, add_model_option, add_parameter_sets_option, body_overrides


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="tuning recording(s) (dataset No. 2 in the thesis)")
    add_model_option(p, required=True)
    add_body_option(p, note="; the recordings are simulated on it, their own belt, occupant and sensor "
                             "position kept; the tuned values are the reference body's, as in every set file")
    p.add_argument("--particles", type=int, default=50, help="swarm size (default %(default)s, thesis §3.4.1)")
    p.add_argument("--iterations", type=int, default=40,
                   help="swarm evaluations incl. the initial one (default %(default)s, thesis §3.4.1)")
    p.add_argument("--seed", type=int, default=0, help="random seed; same seed -> same sets (default %(default)s)")
    p.add_argument("--target", choices=TARGETS, default="corridor",
                   help="what to fit: corridor mean, 7 traces across the corridor, or volunteer runs "
                        "(default %(default)s)")
    p.add_argument("--vmax-fraction", type=float, default=0.2,
                   help="velocity clamp as a fraction of each bound range (default %(default)s, thesis §2.6.2)")
    p.add_argument("--output", type=Path, required=True, metavar="SETS.yaml",
                   help="parameter-set file to write (merged into if it exists)")
    add_parameter_sets_option(p, note="; its bounds are searched, and it is the base of a new --output")
    p.add_argument("--prefix", default=None, metavar="P",
                   help="name the tuned sets P + A..G (P + M for --target mean), e.g. T -> TA..TG, so they can "
                        "sit beside the shipped sets; letters, digits, _ (default: S or D by model)")


def run(args: argparse.Namespace) -> int:
    settings = _settings(args.particles, args.iterations, args.vmax_fraction)
    out = check_output_path(args.output, inputs=args.bags)  # refused before the search, not after it

    def log(msg: str) -> None:
        print(f"occupant tune: {msg}", file=sys.stderr, flush=True)

    prefix = _prefix(args.prefix)
    body = body_overrides(args)
    sets_file = args.parameter_sets
    if sets_file is not None:
        load_parameter_sets(sets_file)  # a bad file fails here with its name
        bounds = search_bounds(read_base(sets_file), args.model)
    base_path = out if out.exists() else (sets_file or config_dir() / "parameter_sets.yaml")
    base_tree = read_base(base_path)
    if sets_file is None:
        bounds = search_bounds(base_tree, args.model)
    recordings = [load_recording(p, body) for p in args.bags]  # each simulated on --body's preset
    if body:
        log(f"body {args.body}: " + ", ".join(f"{k} {v:g}" for k, v in sorted(body.items())))
    result = tune(recordings, args.model, args.target, settings, args.seed, bounds, log=log)
    if prefix is not None:
        for ts in result.sets:
            ts.name = prefix + ts.name[1:]  # DA -> TA: the model letter replaced by the prefix
    tree = merged_tree(base_tree, result, base_path)
    write_parameter_sets(out, tree)
    log(f"wrote {len(result.sets)} {args.model} set(s) ({', '.join(s.name for s in result.sets)}) to {out}")
    return 0


def _prefix(value: Any) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,15}", value):
        raise TuningError(f"--prefix must be a letter followed by up to 15 letters, digits or _, got {quote(value)}")
    return value


def _settings(particles: Any, iterations: Any, vmax_fraction: Any) -> SwarmSettings:
    if not isinstance(particles, int) or particles < 2:
        raise TuningError(f"--particles must be at least 2, got {quote(particles)}")
    if not isinstance(iterations, int) or iterations < 1:
        raise TuningError(f"--iterations must be at least 1, got {quote(iterations)}")
    if not (is_finite_number(vmax_fraction) and 0 < vmax_fraction <= 1):
        raise TuningError(f"--vmax-fraction must be in (0, 1], got {quote(vmax_fraction)}")
    return SwarmSettings(particles=particles, iterations=iterations, vmax_fraction=vmax_fraction)
