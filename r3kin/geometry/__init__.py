"""Geometry kernels: the canonical IK subproblems, common normals, Davenport angles.

Public batched forms (``(N, 3)`` arrays, see :mod:`r3kin.geometry.batch`): :func:`sp1` …
:func:`sp6`, :func:`common_normal` (and :func:`line_meet` of two lines), :func:`davenport2`,
:func:`davenport3`. The one-target compiled kernels (``sp1_one`` …, on tuples) are what
closed-form IK families compose (:mod:`r3kin.ik.families`). Formulas: each module's
docstring and ``docs/geometry.md``.
"""

from .batch import common_normal, davenport2, davenport3, line_meet, sp1, sp2, sp3, sp4, sp5, sp6
from .subproblems import EXACT_TOL

__all__ = ["EXACT_TOL", "common_normal", "davenport2", "davenport3", "line_meet", "sp1", "sp2",
           "sp3", "sp4", "sp5", "sp6"]
