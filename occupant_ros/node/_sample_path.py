"""The outputs of a sample: every message's stamp and values written into its serialized bytes.

`OutputPlan` lists the messages one sample publishes, in publishing order, with
the addresses of their stamp and values in buffers that rclpy's
`serialize_message` made once; `fill_outputs` (compiled) writes a sample's
stamp and output rows into all of them, from the compiled per-message path
(`live.integrate`). The caller then publishes the buffers.

Outputs are written through raw addresses of the serialized messages'
bytearrays (`OutputPlan` pins each buffer with a ctypes export, so none can be
resized or freed while its address is in the plan).
"""

from __future__ import annotations

import ctypes
import enum
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import numpy as np
from numba import types
from numba.extending import intrinsic

from ..model import Out, belt_pull, envelope
from ._conversion import compiled


class Fill(enum.IntEnum):
    """What an output message holds (OutputPlan row: kind, lane, Out column, geometry index, addresses)."""

    VALUES = 0  # the lane's three Out columns from `column`
    POSITION = enum.auto()  # geometry[lane, index:index + 3] + the three columns
    BELT = enum.auto()  # the shoulder belt's pull on the sternum [N] (model.belt_pull)
    MIN = enum.auto()  # per column of the three, the smallest over the lanes (model.envelope)
    MAX = enum.auto()


# plan columns
P_KIND, P_LANE, P_COLUMN, P_INDEX, P_STAMP, P_XYZ = range(6)
# geometry columns per lane: head0, t1_0, sternum0, d_ring (3 each)
G_HEAD0, G_T1_0, G_STERNUM0, G_DRING = 0, 3, 6, 9
N_GEOMETRY = 12

_BELT, _CHEST_X = int(Out.BELT_FORCE), int(Out.CHEST_X)


# -- raw memory ----------------------------------------------------------------------------------
@intrinsic
def _store_f64(typingctx: Any, address: Any, value: Any) -> Any:
    """Store a float64 at an integer address, unaligned (CDR doubles sit 4 bytes off in a buffer)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        ptr = builder.inttoptr(args[0], context.get_value_type(types.float64).as_pointer())
        builder.store(args[1], ptr, align=1)
        return context.get_dummy_value()
    return types.void(types.int64, types.float64), codegen


@intrinsic
def _store_u32(typingctx: Any, address: Any, value: Any) -> Any:
    """Store the low 32 bits of an int64 at an integer address (int32 sec and uint32 nanosec alike)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        i32 = context.get_value_type(types.int32)
        ptr = builder.inttoptr(args[0], i32.as_pointer())
        builder.store(builder.trunc(args[1], i32), ptr, align=1)
        return context.get_dummy_value()
    return types.void(types.int64, types.int64), codegen


# -- outputs -------------------------------------------------------------------------------------
@compiled
def fill_outputs(plan: np.ndarray, geometry: np.ndarray, rows: np.ndarray, sec: int, nanosec: int) -> None:
    """Write stamp (sec, nanosec) and values from output rows (N, N_OUT) into every message of the plan."""
    for j in range(plan.shape[0]):
        kind, lane, c, g = plan[j, P_KIND], plan[j, P_LANE], plan[j, P_COLUMN], plan[j, P_INDEX]
        r = rows[lane]
        if kind == Fill.VALUES:
            x, y, z = r[c], r[c + 1], r[c + 2]
        elif kind == Fill.POSITION:
            x, y, z = geometry[lane, g] + r[c], geometry[lane, g + 1] + r[c + 1], geometry[lane, g + 2] + r[c + 2]
        elif kind == Fill.BELT:
            s0 = geometry[lane, G_STERNUM0:G_STERNUM0 + 3]
            d = geometry[lane, G_DRING:G_DRING + 3]
            x, y, z = belt_pull(s0[0] + r[_CHEST_X], s0[1] + r[_CHEST_X + 1], s0[2] + r[_CHEST_X + 2],
                                d[0], d[1], d[2], r[_BELT])
        else:  # MIN / MAX over the lanes: the family envelope's one rule
            x, y, z = envelope(rows, c, kind == Fill.MAX)
        _store_u32(plan[j, P_STAMP], sec)
        _store_u32(plan[j, P_STAMP] + 4, nanosec)
        a = plan[j, P_XYZ]
        _store_f64(a, x)
        _store_f64(a + 8, y)
        _store_f64(a + 16, z)


# -- the plan ------------------------------------------------------------------------------------
class OutputPlan:
    """The messages one sample fills and publishes, in publishing order, as `fill_outputs` reads them.

    `add(buffer, stamp_offset, xyz_offset, publish, kind, lane, column, index)`
    appends one; `publishers` are then `publish(buffer)` bound, in that order.
    Each buffer is pinned (a ctypes export: it cannot be resized or freed) for
    as long as the plan lives.
    """

    def __init__(self, geometry: Sequence[Sequence[float]]) -> None:
        self.geometry = np.ascontiguousarray(np.array(geometry, dtype=np.float64).reshape(-1, N_GEOMETRY))
        self._rows: list[tuple[int, int, int, int, int, int]] = []
        self._pins: list[Any] = []
        self.publishers: list[Callable[[], None]] = []
        self.plan = np.zeros((0, 6), dtype=np.int64)

    def add(self, buffer: bytearray, stamp_offset: int, xyz_offset: int, publish: Callable[[bytearray], None],
            kind: Fill, lane: int, column: int = 0, index: int = 0) -> None:
        if not (0 <= stamp_offset <= len(buffer) - 8 and 0 <= xyz_offset <= len(buffer) - 24):
            raise ValueError("an output slot lies outside its message")
        pin = (ctypes.c_char * len(buffer)).from_buffer(buffer)
        base = ctypes.addressof(pin)
        self._pins.append(pin)
        self._rows.append((int(kind), lane, column, index, base + stamp_offset, base + xyz_offset))
        self.plan = np.array(self._rows, dtype=np.int64).reshape(-1, 6)
        self.publishers.append(partial(publish, buffer))  # a C call per publish, no Python frame

    def fill(self, rows: np.ndarray, sec: int, nanosec: int) -> None:
        """Stamp and values of every message from output rows (N, N_OUT)."""
        fill_outputs(self.plan, self.geometry, rows, sec, nanosec)


def geometry_row(head0: Sequence[float], t1_0: Sequence[float], sternum0: Sequence[float],
                 d_ring: Sequence[float]) -> list[float]:
    """One lane's geometry row (G_* columns)."""
    return [*map(float, head0), *map(float, t1_0), *map(float, sternum0), *map(float, d_ring)]
