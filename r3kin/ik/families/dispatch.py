"""Every family's compiled solver behind one integer code: the index of its kind in
:data:`KINDS` (the ``kind`` argument of :func:`r3kin.ik.families.candidates.candidates`
and :func:`r3kin.ik.families.held.held_kernel`).

:func:`solve_family` ``(kind, H, P, targets, q, ok)`` writes ``q`` (N, 8, 6) rad and
``ok`` (N, 8) for ``targets`` (N, 4, 4) by the family's ``solve_one``. For compiled callers
``kind`` must be a compile-time constant (a numba literal: a kernel specialised on its
family code, ``kernel(literal=("kind",))``, or one made per family): the call then holds
that family's solver only, so a process compiles the families of the arms it meets, never
all of them. From Python it runs :data:`KERNELS` ``[kind]``, the same loop compiled per
family.
"""

from __future__ import annotations

from typing import Any

from numba.core import types
from numba.core.errors import TypingError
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

#: The families by code: those of :data:`_SOLVERS`, then the mirrored ones (``mirrored.FORWARD``).
KINDS = ("three-parallel", "spherical-parallel", "spherical-intersecting", "spherical-shoulder",
         "spherical-general", "shoulder-general", "three-inner-parallel",
         "first-three-parallel", *("mirrored-" + k for k in mirrored.FORWARD))


#: The families' ``solve_one`` by code, before the mirrored ones.
_SOLVERS = (three_parallel.solve_one, spherical_parallel.solve_one,
            spherical_intersecting.solve_one, spherical_shoulder.solve_one,
            spherical_general.solve_one, shoulder_general.solve_one,
            three_inner_parallel.solve_one, first_three_parallel.solve_one)


def solve_family(kind: int, h: Any, p: Any, t: Any, q: Any, ok: Any) -> None:
    """``q`` (N, 8, 6) rad and ``ok`` (N, 8) for targets ``t`` (N, 4, 4) by the family
    ``KINDS[kind]`` (see the module docstring)."""
    KERNELS[kind](h, p, t, q, ok)


@overload(solve_family, prefer_literal=True)
def _solve_family(kind: Any, h: Any, p: Any, t: Any, q: Any, ok: Any) -> Any:
    if not isinstance(kind, types.IntegerLiteral):
        raise TypingError("solve_family needs a constant family code (a numba literal), "
                          f"got {kind}: specialise the caller on it")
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


def _kernel(kind: int) -> Any:
    """The loop of :func:`solve_family` for the family ``kind`` as a kernel callable from
    Python (the code is its constant: only that family is compiled, on first use)."""

    @njit(cache=True)
    def solve_targets(h, p, t, q, ok):
        """``q`` (N, 8, 6) rad and ``ok`` (N, 8) for targets ``t`` (N, 4, 4)."""
        solve_family(kind, h, p, t, q, ok)
    return solve_targets


#: Per family code, its :func:`solve_family` loop callable from Python.
KERNELS = tuple(_kernel(k) for k in range(len(KINDS)))
