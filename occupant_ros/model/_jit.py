"""The numba compile options of the model's compiled core (_dynamics, _integration, _loop, _statics, _summaries)."""

from __future__ import annotations

from typing import Any

JIT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
# functions called per step are inlined into advance_lane at numba-IR level: a call that
# passes arrays marshals each array's fields; results stay bit for bit the same.
# advance_lane itself is compiled once for its callers: inlined into them, numba took more
# than 5 minutes of CPU to compile one (docs/performance-log.md)
HOT: dict[str, Any] = dict(inline="always", **JIT)
# the sample step and the loops around it allocate nothing, so they are compiled without numba's
# reference counting (numba's per-function `_nrt` option): every array they see is owned by a
# caller for the whole call. With it, each inlined helper took and dropped a reference on each
# array argument, a call and an atomic operation each, about half of a Verlet step's time
# (docs/performance-log.md). A function compiled so must not create an array.
STEP: dict[str, Any] = dict(_nrt=False, **JIT)
