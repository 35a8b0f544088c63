"""How a 7-axis chain reduces to a closed form with one joint held (read from the NVO
table at mechanical zero), and two helpers the 1-D searches share; see
:mod:`r3kin.ik.strategies.redundant` and ``docs/ik-redundant.md``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..chain import per_chain
from ..coupling import has_coupling
from ..geometry import line_meet
from ..kernels._jit import njit
from ..kernels.limits import keep_distinct
from . import families
from .families.structure import DUPLICATE_TOL, home_axes, home_pose

if TYPE_CHECKING:
    from .model import Array
    from .model import RobotModel as Robot


#: Geometric tolerance (m, and sine of an angle) for "parallel" and "meet".
GEOMETRY_TOL = families.GEOMETRY_TOL
#: Looser geometric tolerance (m, and sine of an angle) for axes that meet or are parallel
#: only up to the rounding of the source (xArm's URDF writes pi/2 as 1.5708): the closed
#: form is then a first guess that Gauss-Newton steps make exact.
APPROX_TOL = 1e-5
#: Branch signs (shoulder, elbow, wrist) of the 8 candidates of a family.
BRANCHES = families.BRANCHES


def _label(signs: Array) -> str:
    names = ("shoulder", "elbow", "wrist")
    return " ".join(f"{n}={'+' if v > 0 else '-'}" for n, v in zip(names, signs))


@dataclass(frozen=True, eq=False)
class Reduction:
    """How a 7-axis chain reduces to a closed form.

    joint : index of the held joint (0 or 6; 2 for a middle hold); other : the joint the
        ratio mode pairs it with (the other end; 0 for a middle hold).
    backwards : the six are read from the tool (their order reversed, axes negated).
    order : (6,) indices of the six joints in the order of ``family``'s axes.
    family : the closed-form family of the six (for a middle hold: with the held joint at
        NVO angle 0; its axes 3-6 and points 3-7 turn with the held joint).
    h, o : (3,) the held joint's home axis direction and a point on it (m).
    m : (4, 4) the home tool pose of the seven; ``home`` (4, 4) that of the six.
    branches : (8, 3) silhouette signs (shoulder, elbow, wrist) of the family's 8
        branches in the arm's own order (reversed when ``backwards``).
    approximate : the geometry holds only to :data:`APPROX_TOL` (first guess + Newton).
    """

    joint: int
    other: int
    backwards: bool
    order: tuple[int, ...]
    family: families.Family
    h: Array
    o: Array
    m: Array
    home: Array
    branches: Array
    approximate: bool = False
    labels: tuple[str, ...] = ()  # silhouette labels of the 8 branches

    def __post_init__(self) -> None:
        object.__setattr__(self, "labels", tuple(_label(b) for b in self.branches))

    @property
    def middle(self) -> bool:
        """Whether the held joint is a middle one (the arm turns with it)."""
        return 0 < self.joint < 6

    @property
    def kind(self) -> str:
        """The family's name."""
        return self.family.kind


def reduction(robot: Robot) -> Reduction | None:
    """The reduction of ``robot``'s chain, or None (see :mod:`r3kin.ik.strategies.redundant`)."""
    return _reduction(robot.chain)


def _offsets(points: Array) -> Array:
    """IK-Geo offsets (7, 3) from points on the six axes and the TCP (7, 3)."""
    return np.ascontiguousarray(np.diff(points, axis=0, prepend=np.zeros((1, 3))))


def _middle(h: Array, o: Array, m: Array, tol: float) -> Reduction | None:
    """The middle-joint hold (joint 3) when axes 1, 2 meet and axes 5, 6, 7 meet."""
    c = line_meet(o[0], h[0], o[1], h[1], tol)
    w = line_meet(o[4], h[4], o[5], h[5], tol)
    if c is None or w is None or float(np.linalg.norm(np.cross(w - o[6], h[6]))) > tol:
        return None  # no spherical shoulder, or axis 7 misses the meet of axes 5 and 6
    if float(np.linalg.norm(np.cross(h[5], h[6]))) <= tol:
        return None
    order = (0, 1, 3, 4, 5, 6)
    pts = np.array([c, c, o[3], w, w, w, m[:3, 3]])
    fam = families.Family("spherical-shoulder", np.ascontiguousarray(h[list(order)]),
                          _offsets(pts))
    return Reduction(2, 0, False, order, fam, h[2], o[2], m, m, BRANCHES.copy(),
                     tol > GEOMETRY_TOL)


@per_chain
def _reduction(chain: Any) -> Reduction | None:
    if chain.dof != 7 or not np.all(chain.is_rotary) or has_coupling(chain):
        return None
    h, o = home_axes(chain)
    m = home_pose(chain)
    # The SP5 families (general=True) only when no other family fits any hold.
    for general, tol in ((False, GEOMETRY_TOL), (False, APPROX_TOL), (True, GEOMETRY_TOL),
                         (True, APPROX_TOL)):
        mid = None if general else _middle(h, o, m, tol)
        if mid is not None:
            return mid
        for joint in (6, 0):
            rest = [j for j in range(7) if j != joint]
            for backwards in (False, True):
                order = rest[::-1] if backwards else rest
                home = m if (joint == 0 and not backwards) else np.eye(4)
                hh = -h[order] if backwards else h[order]
                fam = families.detect_family(hh, _offsets(np.vstack([o[order], home[:3, 3]])),
                                             tol, general)
                if fam is not None:
                    br = BRANCHES[:, ::-1] if backwards else BRANCHES
                    return Reduction(joint, 6 - joint, backwards, tuple(order), fam,
                                     h[joint], o[joint], m, home, br.copy(),
                                     tol > GEOMETRY_TOL)
    return None


# ---------------------------------------------------------------------------------------
# Candidates
# ---------------------------------------------------------------------------------------


def inverse_poses(t: Array) -> Array:
    """Inverses (K, 4, 4) of rigid poses ``t`` (K, 4, 4)."""
    out = np.zeros_like(t)
    rt = np.swapaxes(t[:, :3, :3], 1, 2)
    out[:, :3, :3] = rt
    out[:, :3, 3] = -(rt @ t[:, :3, 3, None])[..., 0]
    out[:, 3, 3] = 1.0
    return out


@njit(cache=True)
def _distinct_kernel(q, conv, rotary, tol, keep):
    for i in range(q.shape[0]):
        keep_distinct(q[i], conv[i], rotary, tol, keep[i])


def distinct_slots(q: Array, conv: Array, rotary: Array) -> Array:
    """(N, S): converged slots of ``q`` (N, S, dof) not within
    :data:`r3kin.ik.families.structure.DUPLICATE_TOL` (rotary joints modulo 2 pi) of an earlier kept
    slot (compiled)."""
    keep = np.empty(conv.shape, dtype=np.bool_)
    _distinct_kernel(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(conv),
                     np.ascontiguousarray(rotary, dtype=float), DUPLICATE_TOL, keep)
    return keep
