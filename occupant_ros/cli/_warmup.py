"""`occupant warmup`: compile every numba kernel into numba's on-disk cache now.

Run once after installing (`make venv` does): in a container image's build, on a Dask
worker's set-up, with the NUMBA_CACHE_DIR that the later runs use. A node, a sweep or a
replay started afterwards loads the compiled code instead of compiling it (tens of seconds
of CPU per process on an empty cache). The node's part needs rclpy; without it that part
is skipped and said so.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from collections.abc import Callable

import numba
import numpy as np

from ..config import MODELS, load_model_config, load_parameter_sets


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--skip-node", action="store_true", help="leave out the node's per-message path (needs rclpy)")


def _model() -> None:
    """Stepper.run (simulate, replay, tune) and Stepper.forecast (forecast, the node's forecast thread)
    over one set and over each model's family; the family envelope (the node's forecast, replay's bag)."""
    from ..model import Profile, Stepper, envelope
    from ..model.manoeuvres import combined

    samples = combined(length=0.5, rate=200.0)
    for model in MODELS:
        sets = list(load_parameter_sets()[model])
        for names in (sets[:1], sets):
            stepper = Stepper([load_model_config(model, parameter_set=n) for n in names])
            stepper.run(samples)
            stepper.forecast([Profile.hold()], 0.01)
    envelope(np.zeros((2, 3)), 0, True)


def _sweep() -> None:
    """A sweep's case generation and summaries, in one process (embedded) and per worker (Dask)."""
    from ..sweep import DesignSource, Plan, make_settings, parse_design, run_partition

    design = parse_design({"seed": 1, "length": 0.5, "rate": 200.0,
                           "fixed": {"manoeuvre": "combined", "onset": 0.1, "duration": 0.3},
                           "random": {"draws": 2, "severity_g": {"uniform": [0.5, 1.0]}}})
    settings = make_settings(MODELS[-1], None, False, ["passenger"], ["standard"], ["lhd"], {})
    plan = Plan(DesignSource(design), settings, 2)
    for parallel in (True, False):
        run_partition(plan.partition(0), parallel)


def _rating() -> None:
    """The ISO/TS 18571 rating of replay and tune."""
    from ..evaluation.rating import rate

    t = np.linspace(0.0, 1.0, 2000)
    rate(np.sin(3.0 * t), np.sin(3.0 * t + 0.1))


def _node() -> None:
    from ..node import warmup

    warmup.warm()


def _cache_dir() -> str:
    where = numba.config.CACHE_DIR
    return f"NUMBA_CACHE_DIR={where}" if where else "numba's default (__pycache__ beside the package)"


def run(args: argparse.Namespace) -> int:
    parts: list[tuple[str, Callable[[], None]]] = [("model", _model), ("sweep", _sweep), ("rating", _rating)]
    if args.skip_node:
        pass
    elif importlib.util.find_spec("rclpy") is None:
        print("occupant warmup: node: skipped (rclpy is not installed)", file=sys.stderr)
    else:
        parts.append(("node", _node))
    done = []
    for name, warm in parts:
        t0 = time.perf_counter()
        warm()
        done.append(f"{name} {time.perf_counter() - t0:.1f} s")
    print(f"occupant warmup: compiled {', '.join(done)}; cache: {_cache_dir()}")
    return 0


__all__ = ["add_arguments", "run"]
