"""The node's compiled calls: whether numba's on-disk cache holds them, and compiling them into it.

A node on an empty cache compiles its per-message path (~30 s of CPU) before it can take
input; `occupant warmup` (run by `make venv`, and by an image build or a Dask worker's
set-up) calls `warm()` so that a node started later loads the compiled code instead.
`is_cold()` tells the node, at start-up, that it is about to compile.
"""

from __future__ import annotations

from dataclasses import replace

from ..config import load_parameter_sets
from ..model.stepper import COMPILED_CALLS
from . import _conversion as conversion
from . import _live as live
from . import _parameters as P
from . import _sample_path as sample_path
from ._messages import LaneGeometry

# the compiled calls the node makes from Python, building its Stepper and per message (the rest are
# compiled into these)
ENTRY_POINTS = (*COMPILED_CALLS, live.sample_bytes, live.sample_fields, live.integrate, sample_path.fill_outputs,
                conversion.imu_sample, conversion.accel_sample)


def _cached(dispatcher) -> bool:
    """The on-disk cache has a compile of this function, of its current source, for this CPU."""
    cache = getattr(dispatcher, "_cache", None)
    index = getattr(cache, "_cache_file", None)
    if index is None:  # numba's cache layout is not what this reads: say nothing rather than guess
        return True
    magic = dispatcher.targetctx.codegen().magic_tuple()
    return any(len(key) > 1 and key[1] == magic for key in index._load_index())


def is_cold() -> bool:
    """True when starting the node will compile (some entry point has no usable cached compile)."""
    return not all(_cached(d) for d in ENTRY_POINTS)


def output_plan(geometry: list[LaneGeometry]) -> sample_path.OutputPlan:
    """An empty OutputPlan over the lanes' geometry (the node adds its messages to it)."""
    return sample_path.OutputPlan([sample_path.geometry_row(g.head0, g.t1_0, g.sternum0, g.d_ring)
                                   for g in geometry])


def warm() -> None:
    """Compile (or load) every call the node makes, for one set and for a family, into the cache."""
    single = P.default_settings()
    family = replace(single, family=tuple(load_parameter_sets()[single.model]))
    for s in (single, family):
        stepper = P.build_stepper(s)
        lm = live.LiveModel(stepper, s.input, s.max_input_gap, s.max_time_jump_back, s.validity_acceleration)
        plan = output_plan(LaneGeometry.of_stepper(s.set_names, stepper))
        lm.bind(plan.plan, plan.geometry)
        lm.warm()
        plan.fill(lm.rows, 0, 0)
