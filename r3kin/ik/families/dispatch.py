"""Every family's compiled solver behind one integer code: the index of its kind in
:data:`KINDS` (the ``kind`` argument of :func:`r3kin.ik.families.candidates.candidates`
and :func:`r3kin.ik.families.held.held_kernel`).

``solve_one(kind, H, P, targets, i, q, ok)`` writes row ``i`` of ``q`` (N, 8, 6) rad and
``ok`` (N, 8) for ``targets[i]`` (the family's ``solve_one``); :func:`solve_kernel` loops
over the targets.
"""

from __future__ import annotations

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
