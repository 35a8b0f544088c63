"""Every family's compiled solver behind one integer code: the index of its kind in
:data:`KINDS` (the ``kind`` argument of :func:`r3kin.ik.families.candidates.candidates`
and :func:`r3kin.ik.families.held.held_kernel`).

``solve_one(kind, H, P, targets, i, q, ok)`` writes row ``i`` of ``q`` (N, 8, 6) rad and
``ok`` (N, 8) for ``targets[i]`` (the family's ``solve_one``); :func:`solve_kernel` loops
over the targets. :func:`solve_family` is that loop for compiled callers: given a
constant ``kind`` (a numba literal) it holds that family's solver only, so a kernel
specialised on its family code (``kernel(literal=("kind",))``) compiles one family, not
all of them.
"""

from __future__ import annotations

from typing import Any

from numba.core import types
from numba.extending import overload

from ...kernels._jit import njit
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

#: The families by code, in the order of :func:`solve_one`'s branches.
KINDS = ("three-parallel", "spherical-parallel", "spherical-intersecting", "spherical-shoulder",
         "spherical-general", "shoulder-general", "three-inner-parallel",
         "first-three-parallel", *("mirrored-" + k for k in mirrored.FORWARD))


@njit(cache=True, inline=True)
def solve_one(kind, h, p, t, i, q, ok):
    """Row ``i`` of ``q`` and ``ok`` for ``t[i]`` by the family ``KINDS[kind]``."""
    if kind == 0:
        three_parallel.solve_one(h, p, t, i, q, ok)
    elif kind == 1:
        spherical_parallel.solve_one(h, p, t, i, q, ok)
    elif kind == 2:
        spherical_intersecting.solve_one(h, p, t, i, q, ok)
    elif kind == 3:
        spherical_shoulder.solve_one(h, p, t, i, q, ok)
    elif kind == 4:
        spherical_general.solve_one(h, p, t, i, q, ok)
    elif kind == 5:
        shoulder_general.solve_one(h, p, t, i, q, ok)
    elif kind == 6:
        three_inner_parallel.solve_one(h, p, t, i, q, ok)
    elif kind == 7:
        first_three_parallel.solve_one(h, p, t, i, q, ok)
    else:  # the mirrored ones, in the order of mirrored.FORWARD
        mirrored.solve_one(kind - 8, h, p, t, i, q, ok)


@njit(cache=True, inline=True)
def solve_kernel(kind, h, p, t, q, ok):
    """``q`` (N, 8, 6) rad and ``ok`` (N, 8) for targets ``t`` (N, 4, 4)."""
    for i in range(t.shape[0]):
        solve_one(kind, h, p, t, i, q, ok)


#: The families' ``solve_one`` by code, before the mirrored ones.
_SOLVERS = (three_parallel.solve_one, spherical_parallel.solve_one,
            spherical_intersecting.solve_one, spherical_shoulder.solve_one,
            spherical_general.solve_one, shoulder_general.solve_one,
            three_inner_parallel.solve_one, first_three_parallel.solve_one)


def solve_family(kind: int, h: Any, p: Any, t: Any, q: Any, ok: Any) -> None:
    """:func:`solve_kernel` for compiled callers, one family's code when ``kind`` is a
    compile-time constant (see the module docstring)."""
    solve_kernel(kind, h, p, t, q, ok)


@overload(solve_family, prefer_literal=True)
def _solve_family(kind: Any, h: Any, p: Any, t: Any, q: Any, ok: Any) -> Any:
    if not isinstance(kind, types.IntegerLiteral):
        def any_kind(kind: Any, h: Any, p: Any, t: Any, q: Any, ok: Any) -> None:
            solve_kernel(kind, h, p, t, q, ok)
        return any_kind
    code = kind.literal_value
    if code < len(_SOLVERS):
        solve = _SOLVERS[code]

        def one_kind(kind: Any, h: Any, p: Any, t: Any, q: Any, ok: Any) -> None:
            for i in range(t.shape[0]):
                solve(h, p, t, i, q, ok)
        return one_kind
    forward = code - len(_SOLVERS)

    def one_mirrored(kind: Any, h: Any, p: Any, t: Any, q: Any, ok: Any) -> None:
        for i in range(t.shape[0]):
            mirrored.solve_one(forward, h, p, t, i, q, ok)
    return one_mirrored
