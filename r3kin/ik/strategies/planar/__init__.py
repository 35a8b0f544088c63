"""Inverse parallel-plane kinematics: the paper's snapping strategies.

See docs/conventions.md, "Inverse kinematics".

Applies to chains of the form (read from the NVO table, never from a robot's name)::

    [fixed / telescope rows]  one rotary row along +-z (the base yaw)
    [fixed rows]  m >= 3 rotary rows whose axes are parallel to one horizontal p  (swivel arms)
    [fixed rows]  two more rotary rows w1, w2 (the wrist)  [fixed rows: the tool]

— the Fig. 2 arm (five parallel +-y swivels B/C ... J/K, wrist K/L roll + L/M pitch), its
Fig. 1b footpoint and gantry variants (gantry strokes held), and UR-type arms (shoulder,
elbow, wrist 1 parallel; wrist 2, wrist 3).

The solve follows the paper's snap process, compiled (one kernel loops over the batch;
N = 1 is the same code):

1. *Target arm, "forward kinematics backwards".* The TCP orientation gives the rotation after
   the last joint, so the start point ``W`` of the last rotary row (M' ... ) is known.
2. *Rotate the arm to zero about z.* The base yaw turns ``W`` into the plane of the swivel
   arms; the sum of the lateral (``p``) offsets fixes it up to front/back (no solution inside
   the base column, the cylinder of that radius about the yaw axis).
3. *Wrist.* ``R = Rz(yaw) Rp(phi) R3(w1, t1) R3(w2, t2)`` is split (Davenport angles; two
   wrist branches), giving ``phi``, the direction of the last swivel arm.
4. *Target arm in 2-D.* From ``W`` back along the swivel arms whose joints the strategy holds
   (their values come from ``q0``, default mechanical zero) to the point ``H'``.
5. *Catch.* The remaining arms ``C/D`` (about the start arm's axis), ``E/F`` (the middle
   element) and ``G/H`` (about ``H'``) close the gap; the strategy fixes the silhouette.

Options: ``base`` ("front"/"back"), ``wrist`` ("+"/"-"), ``elbow`` ("up"/"down", two-arm
catches), ``axis`` (parallel / telescope: in-plane angle of G/H, rad from +z towards +x),
``keep`` (semi-automatic: the configuration whose silhouette must be kept, default ``q0``),
``polish_steps`` (Newton steps on the FK residual, default 0: the snap is closed form).

Strategies (each a registered :class:`~r3kin.ik.solve.Strategy`; see docs/ik-strategies.md):
``convex``, ``concave``, ``zigzag-a``, ``zigzag-b`` (three catching arms), ``parallel`` and
``telescope`` (``G/H`` held, ``C/D`` snaps alone) and ``semi-automatic`` (the closing pose
nearest a hand-posed ``q0`` that keeps every joint on ``q0``'s side of its singular values).
With two catching arms (UR type) ``convex`` / ``concave``
are elbow up / down. "Above" means on the left of the line from the first swivel point ``C``
to ``H'`` in the arm plane seen along ``+p`` (x outward, z up) — for an arm reaching outward,
above; for the "back" branch (reaching over the yaw axis) the plane is mirrored, so above is
again the world's up side.

Redundancy (the Fig. 2 arm has 8 joints for a 6-D pose): the wrist pitch ``J/K`` — every
swivel joint after the third catching arm — is held at its ``q0`` value (default 0: ``I/J``
collinear with the roll axis ``K/L``), which leaves one degree of freedom in the catch, fixed
by the strategy's silhouette rule. Gantry strokes (rows before the yaw) are held at ``q0``.

Modules: :mod:`.structure` (detection from the table), :mod:`.snap_kernel` (the compiled
snap), :mod:`.semi_kernel` (the semi-automatic catch), :mod:`.labels` (silhouettes,
signatures), :mod:`.branches` (the branch combinations each strategy tries, failure
reasons), :mod:`.quick` (one target and ``follow``'s steps, snap and verdict compiled as one
call), :mod:`.strategies` (the batch path, options, registration).
"""

from __future__ import annotations

from ....geometry.turn_split import SINGULAR as WRIST_SINGULAR
from .branches import AUTO_ORDER, SHAPES
from .labels import arm_points, link_angles, signature, silhouette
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
           "link_angles", "polish", "quick_axis", "run", "signature", "silhouette", "snap",
           "structure", "telescope_axis", "to_source"]
