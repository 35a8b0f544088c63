"""Every family's compiled solver behind one native function pointer.

Each family's ``solve_one`` is wrapped, on first use, in a C-callable kernel
(``numba.cfunc``, cached on disk like the rest) looping over the targets:
``solve(h, p, t, n, q, ok, box, nbox)`` with the (6, 3), (7, 3), (n, 4, 4), (n, 8, 6),
(n, 8) and (nbox, 5) arrays as data pointers (C-contiguous). :func:`address` gives its
address; the compiled callers (the candidate loop, the redundant hold) hold the address as
a run-time value and call it through :func:`solve_family` (:mod:`r3kin.kernels.native`).
So those callers are compiled once for every family without any family's solver in their
code, and a process compiles the solvers of the families it meets only (docs/kernels.md,
"First call").
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import carray, types
from numba.core.errors import TypingError
from numba.extending import overload

from ...kernels._jit import njit
from ...kernels.native import address_of, c_kernel, call
from . import (
    first_three_parallel,
    mirrored,
    shoulder_general,
    spherical_general,
    spherical_intersecting,
    spherical_parallel,
    spherical_shoulder,
    three_inner_parallel,
    three_parallel,
)

#: The families by code: the forward ones, then the mirrored ones (``mirrored.FORWARD``).
KINDS = ("three-parallel", "spherical-parallel", "spherical-intersecting", "spherical-shoulder",
         "spherical-general", "shoulder-general", "three-inner-parallel",
         "first-three-parallel", *("mirrored-" + k for k in mirrored.FORWARD))

#: The forward families' ``solve_one(h, p, t, i, q, ok)`` by code (the spherical
#: shoulder's takes the box of admitted angles, ``solve_within``); the mirrored ones
#: follow, ``mirrored.solve_one(code, ...)``.
_FORWARD: tuple[Any, ...] = (
    three_parallel.solve_one, spherical_parallel.solve_one, spherical_intersecting.solve_one,
    spherical_shoulder.solve_within, spherical_general.solve_one, shoulder_general.solve_one,
    three_inner_parallel.solve_one, first_three_parallel.solve_one)
_BOXED = KINDS.index("spherical-shoulder")

_F64P, _BOOLP = types.CPointer(types.float64), types.CPointer(types.boolean)
#: The native signature of every family's solver.
SIGNATURE = types.void(_F64P, _F64P, _F64P, types.int64, _F64P, _BOOLP, _F64P, types.int64)


@njit(cache=True)
def _arrays(h, p, t, n, q, ok, box, nbox):
    """The solver's arguments as arrays (views of the pointers). (A kernel of its own:
    ``carray`` in the C-callable solver itself compiles again in every process.)"""
    return (carray(h, (6, 3)), carray(p, (7, 3)), carray(t, (n, 4, 4)), carray(q, (n, 8, 6)),
            carray(ok, (n, 8)), carray(box, (nbox, 5)))


@njit(cache=True)
def _blank(q, ok, i):
    """Row ``i`` of ``q`` NaN and of ``ok`` False (before the solver writes it)."""
    for s in range(8):
        ok[i, s] = False
        for c in range(6):
            q[i, s, c] = np.nan


def _solve_one(kind: int, h: Any, p: Any, t: Any, i: int, q: Any, ok: Any, box: Any
               ) -> None:
    """Row ``i`` of ``q`` / ``ok`` for target ``t[i]`` by family ``kind``; compiled only
    with ``kind`` a compile-time constant (the closure of :func:`_native`), so that each
    native solver holds its own family's code."""
    raise NotImplementedError("compiled code only (a numba literal family code)")


@overload(_solve_one, prefer_literal=True)
def _solve_one_typed(kind: Any, h: Any, p: Any, t: Any, i: Any, q: Any, ok: Any,
                     box: Any) -> Any:
    if not isinstance(kind, types.IntegerLiteral):
        raise TypingError(f"_solve_one needs a constant family code, got {kind}")
    code = kind.literal_value
    if code >= len(_FORWARD):
        forward = code - len(_FORWARD)

        def mirrored_one(kind: Any, h: Any, p: Any, t: Any, i: Any, q: Any, ok: Any,
                         box: Any) -> None:
            mirrored.solve_one(forward, h, p, t, i, q, ok)
        return mirrored_one
    solve = _FORWARD[code]
    if code == _BOXED:
        def boxed_one(kind: Any, h: Any, p: Any, t: Any, i: Any, q: Any, ok: Any,
                      box: Any) -> None:
            solve(h, p, t, i, q, ok, box)
        return boxed_one

    def one(kind: Any, h: Any, p: Any, t: Any, i: Any, q: Any, ok: Any, box: Any) -> None:
        solve(h, p, t, i, q, ok)
    return one


def _native(kind: int) -> Any:
    """The C-callable solver of family ``kind`` (compiled, or loaded from the disk cache:
    its one closure variable is the integer ``kind``, part of the cache key). Its outputs
    are NaN / False first, so a root the solver leaves unwritten is not read as a
    number."""

    def run(h, p, t, n, q, ok, box, nbox):
        H, P, T, Q, OK, B = _arrays(h, p, t, n, q, ok, box, nbox)
        for i in range(n):
            _blank(Q, OK, i)
            _solve_one(kind, H, P, T, i, Q, OK, B)
    return c_kernel(SIGNATURE, run, f"{KINDS[kind]} family's solver")


_NATIVE: dict[int, Any] = {}  # the compiled solvers of this process, by family code


def address(kind: int) -> int:
    """The native address of family ``kind``'s solver (:data:`KINDS` index), compiled or
    loaded on first use in this process."""
    fn = _NATIVE.get(kind)
    if fn is None:
        if not 0 <= kind < len(KINDS):
            raise ValueError(f"no closed-form family has code {kind!r}: the codes are "
                             f"0..{len(KINDS) - 1}, {', '.join(KINDS)}")
        fn = _NATIVE[kind] = _native(kind)
    return address_of(fn)


@njit(cache=True)
def solve_family(addr, h, p, t, q, ok, box):
    """``q`` (N, 8, 6) rad and ``ok`` (N, 8) for targets ``t`` (N, 4, 4) by the family
    solver at ``addr`` (:func:`address`); ``h`` (6, 3), ``p`` (7, 3) its axes and offsets;
    ``box`` (K, 5) the spherical shoulder's admitted angles (K = 0: all; the other
    families ignore it). ``q`` and ``ok`` C-contiguous (written through their data
    pointers); the inputs are copied when not (no copy when they are)."""
    if not (q.flags.c_contiguous and ok.flags.c_contiguous):
        raise ValueError("solve_family writes `q` and `ok` through their data pointers: "
                         "C-contiguous")
    h, p, t, box = (np.ascontiguousarray(h), np.ascontiguousarray(p),
                    np.ascontiguousarray(t), np.ascontiguousarray(box))
    call(addr, (h, p, t, t.shape[0], q, ok, box, box.shape[0]))
