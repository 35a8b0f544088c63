"""Every family's compiled solver behind one integer code: the index of its kind in
:data:`KINDS` (the ``kind`` argument of :func:`r3kin.ik.families.candidates.candidates`
and :func:`r3kin.ik.families.held.held_row`).

:func:`solve_family` ``(kind, H, P, targets, q, ok)`` writes ``q`` (N, 8, 6) rad and
``ok`` (N, 8) for ``targets`` (N, 4, 4) by the family's ``solve_one``. ``kind`` is a
run-time value: one compiled tree holds every family's solver (each ~0.4 s to compile),
so the candidate loop and the redundant hold around it are compiled once for all the
families, not once per family (docs/kernels.md, "First call").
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

#: The families by code: the forward ones, then the mirrored ones (``mirrored.FORWARD``).
KINDS = ("three-parallel", "spherical-parallel", "spherical-intersecting", "spherical-shoulder",
         "spherical-general", "shoulder-general", "three-inner-parallel",
         "first-three-parallel", *("mirrored-" + k for k in mirrored.FORWARD))

#: The code of the first mirrored family (``kind - MIRRORED`` indexes ``mirrored.FORWARD``).
MIRRORED = 8


@njit(cache=True)
def solve_family(kind, h, p, t, q, ok):
    """``q`` (N, 8, 6) rad and ``ok`` (N, 8) for targets ``t`` (N, 4, 4) by the family
    ``KINDS[kind]`` (see the module docstring)."""
    for i in range(t.shape[0]):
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
        else:
            mirrored.solve_one(kind - MIRRORED, h, p, t, i, q, ok)
