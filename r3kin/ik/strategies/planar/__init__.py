"""Inverse parallel-plane kinematics: the paper's snapping strategies (docs/ik-strategies.md
has the snap process step by step, the strategies, options and figures; docs/conventions.md,
"Inverse kinematics").

Applies to chains of the form (read from the NVO table, never from a robot's name)::

    [fixed / telescope rows]  one rotary row along +-z (the base yaw)
    [fixed rows]  m >= 3 rotary rows whose axes are parallel to one horizontal p  (swivel arms)
    [fixed rows]  two more rotary rows w1, w2 (the wrist)  [fixed rows: the tool]

— the Fig. 2 arm, its Fig. 1b footpoint and gantry variants (gantry strokes held), and
UR-type arms. The snap, compiled (one kernel loops over the batch; N = 1 is the same code):
the TCP orientation gives the start ``W`` of the last rotary row; the base yaw turns ``W``
into the swivel plane (front / back; no solution inside the base column); the wrist split
(two branches) gives the last swivel arm's direction; from ``W`` back along the held swivel
arms to ``H'``; the catching arms ``C/D``, ``E/F``, ``G/H`` close the gap, the strategy
fixing the silhouette. Swivel joints after the third catching arm (the Fig. 2 wrist pitch
``J/K``) are held at ``q0`` (default 0).

Strategies: ``convex``, ``concave``, ``zigzag-a``, ``zigzag-b`` (three catching arms; with
two, UR type, ``convex`` / ``concave`` are elbow up / down), ``parallel`` and ``telescope``
(``G/H`` held, ``C/D`` snaps alone), ``semi-automatic`` (the closing pose nearest a
hand-posed ``q0`` that keeps its silhouette) and ``parallel-plane`` (the silhouettes in
order). Options: ``base``, ``wrist``, ``elbow``, ``axis`` (rad), ``keep``, ``polish_steps``.

Modules: :mod:`.structure` (detection from the table), :mod:`.snap_kernel` (the compiled
snap), :mod:`.semi_kernel` (the semi-automatic catch), :mod:`.labels` (silhouettes,
signatures), :mod:`.branches` (the branch combinations each strategy tries, failure
reasons), :mod:`.quick` (one target and ``follow``'s steps, snap and verdict compiled as one
call), :mod:`.strategies` (the batch path, options, registration).
"""

from __future__ import annotations

from ....geometry.turn_split import SINGULAR as WRIST_SINGULAR
from .branches import AUTO_ORDER, SHAPES
from .labels import arm_points, link_angles, signature
from .quick import follow_steps, quick_axis
from .semi_kernel import SEMI_REFINE, SEMI_SAMPLES
from .strategies import (
    POLISH_TOL,
    SNAP_QUICK,
    Snap,
    all_solutions,
    polish,
    run,
    snap,
    telescope_axis,
    to_source,
)
from .structure import PlanarStructure, structure

__all__ = ["AUTO_ORDER", "POLISH_TOL", "SEMI_REFINE", "SEMI_SAMPLES", "SHAPES", "SNAP_QUICK",
           "WRIST_SINGULAR", "PlanarStructure", "Snap", "all_solutions", "arm_points",
           "follow_steps",
           "link_angles", "polish", "quick_axis", "run", "signature", "snap",
           "structure", "telescope_axis", "to_source"]
