"""Three-parallel families read from the tool: axes 3, 4, 5 parallel (with axes 1 and 2
meeting: a UR arm mounted by its wrist; or not), or axes 4, 5, 6 parallel with axes 1 and 2
meeting.

Inverting the forward kinematics ``T = Tr(p01) R1 Tr(p12) R2 ... R6 Tr(p6T)`` gives
``T^-1 = Tr(-p6T) R6^T Tr(-p56) ... R1^T Tr(-p01)``, the forward kinematics of the arm
with axes ``-h6, ..., -h1``, offsets ``-p6T, ..., -p01`` and angles ``q6, ..., q1``
(``R(h, q)^T = R(-h, q)``). The family stores that reversed arm (``H``, ``P`` the
reversed arm's canonical arrays); each kernel solves ``T^-1`` with the forward family's
chain and writes the angles back in the arm's own order (slot and branch as the forward
family's for the reversed arm). ``code`` names the forward family: :data:`FORWARD`.
"""

from __future__ import annotations

import numpy as np

from ...kernels._jit import njit
from . import first_three_parallel, three_inner_parallel, three_parallel

#: The forward family of each ``code``.
FORWARD = ("three-parallel", "three-inner-parallel", "first-three-parallel")


@njit(cache=True)
def _inverse(t, i):
    """``t[i]^-1`` (a rigid pose) as a (1, 4, 4) array."""
    x = np.zeros((1, 4, 4))
    for a in range(3):
        for b in range(3):
            x[0, a, b] = t[i, b, a]
        x[0, a, 3] = -(t[i, 0, a] * t[i, 0, 3] + t[i, 1, a] * t[i, 1, 3]
                       + t[i, 2, a] * t[i, 2, 3])
    x[0, 3, 3] = 1.0
    return x


@njit(cache=True)
def _back(six, good, q, ok, i):
    for s in range(8):
        for c in range(6):
            q[i, s, c] = six[0, s, 5 - c]
        ok[i, s] = good[0, s]


@njit(cache=True)
def solve_one(code, h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]`` (``h``,
    ``p``: the reversed arm, of the family ``FORWARD[code]``)."""
    x = _inverse(t, i)
    six = np.empty((1, 8, 6))
    good = np.empty((1, 8), dtype=np.bool_)
    if code == 0:
        three_parallel.solve_one(h, p, x, 0, six, good)
    elif code == 1:
        three_inner_parallel.solve_one(h, p, x, 0, six, good)
    else:
        first_three_parallel.solve_one(h, p, x, 0, six, good)
    _back(six, good, q, ok, i)

