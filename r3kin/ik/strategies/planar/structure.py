"""Which chains the parallel-plane snap applies to, read from the NVO table.

The structure (see :mod:`r3kin.ik.strategies.planar`): a base yaw along +-z (telescope rows
before it held), m >= 3 swivel joints parallel to one horizontal axis ``p``, then a two-axis wrist.
:func:`kernel_args` packs it as the arrays the compiled snap takes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ....chain import Array, IntArray, per_chain
from ....coupling import has_coupling
from ....geometry.lines import parallel_sign

if TYPE_CHECKING:
    from ...model import RobotModel as Robot


@dataclass(frozen=True, eq=False)
class PlanarStructure:
    """A parallel-plane chain, as the snap process sees it (SI; planar coords are (x, z)).

    pre_joints, pre_rows : the joints (telescopes; held at ``q0``) and rows before the yaw.
    yaw_joint, yaw_sign : the base yaw's joint, +1 for +z, -1 for -z.
    p, ex, ez : swivel axis (home), outward direction ``p x z`` and up ``z``.
    par_joints, par_sign : the m parallel joints and the sign of their axis along ``p``.
    links : (m, 2) in-plane home vector of the arm after each parallel joint.
    start : (2,) in-plane position of ``C`` (first swivel point) relative to the yaw point.
    lateral : total offset along ``p`` from the yaw point to ``W``.
    w1, w2, w1_joint, w2_joint : the wrist's home axes and joints.
    tail : (3,) home vector from ``W`` to the TCP (rows from the last rotary row on).
    n_catch : catching arms (3, or 2 for UR type); held : parallel joints held at ``q0``.
    """

    pre_joints: IntArray
    pre_rows: IntArray
    yaw_joint: int
    yaw_sign: float
    p: Array
    ex: Array
    ez: Array
    par_joints: IntArray
    par_sign: Array
    links: Array
    start: Array
    lateral: float
    w1: Array
    w2: Array
    w1_joint: int
    w2_joint: int
    tail: Array
    n_catch: int
    held: IntArray


@per_chain
def structure(robot: Robot) -> PlanarStructure | None:
    """The parallel-plane structure of ``robot``'s chain, or None when it has none."""
    ch = robot.chain
    if has_coupling(ch):  # closed forms read one free joint per moving row
        return None
    n = ch.n_rows
    rot_rows = [k for k in range(n) if ch.rot_joint[k] >= 0]
    if len(rot_rows) < 6:
        return None
    yaw = rot_rows[0]
    z = np.array([0.0, 0.0, 1.0])
    yaw_sign = parallel_sign(ch.u[yaw], z)
    if yaw_sign == 0.0 or ch.tel_joint[yaw] >= 0:
        return None
    if any(ch.tel_joint[k] >= 0 for k in range(yaw, n)):
        return None
    p = ch.u[rot_rows[1]]
    if abs(p @ z) > 1e-12:
        return None
    par = [rot_rows[1]]
    for k in rot_rows[2:]:
        if parallel_sign(ch.u[k], p) != 0.0:
            par.append(k)
        else:
            break
    rest = [k for k in rot_rows if k > par[-1]]
    if len(par) < 3 or len(rest) != 2:
        return None
    w1_row, w2_row = rest
    if parallel_sign(ch.u[w1_row], p) != 0.0:
        return None
    if np.any(ch.length[w1_row + 1:w2_row] != 0.0):
        return None  # arm lengths between the two wrist rotations are not supported
    ex = np.cross(p, z)
    vec = ch.length[:, None] * ch.u  # (n, 3) home row vectors

    def planar(v: Array) -> Array:
        return np.array([v @ ex, v @ z])

    start3 = vec[yaw:par[0] + 1].sum(axis=0)
    bounds = [*par, w2_row]
    links3 = [vec[bounds[i] + 1:bounds[i + 1] + (1 if i < len(par) - 1 else 0)].sum(axis=0)
              for i in range(len(par))]
    # rows j_i+1 .. j_{i+1} (the next parallel row's own length is before its rotation);
    # the last arm runs up to the row before w2 (w1's own length included).
    links = np.array([planar(v) for v in links3])
    lateral = float(start3 @ p + sum(v @ p for v in links3))
    m = len(par)
    n_catch = 3 if m >= 4 else 2
    if np.any(np.linalg.norm(links[:n_catch], axis=1) < 1e-9):
        return None
    pre_rows = np.arange(yaw)
    pre_joints = np.array([ch.tel_joint[k] for k in pre_rows if ch.tel_joint[k] >= 0],
                          dtype=np.intp)
    return PlanarStructure(
        pre_joints=pre_joints,
        pre_rows=pre_rows.astype(np.intp),
        yaw_joint=int(ch.rot_joint[yaw]),
        yaw_sign=yaw_sign,
        p=p.copy(),
        ex=ex,
        ez=z,
        par_joints=np.array([ch.rot_joint[k] for k in par], dtype=np.intp),
        par_sign=np.array([parallel_sign(ch.u[k], p) for k in par]),
        links=links,
        start=planar(start3),
        lateral=lateral,
        w1=ch.u[w1_row].copy(),
        w2=ch.u[w2_row].copy(),
        w1_joint=int(ch.rot_joint[w1_row]),
        w2_joint=int(ch.rot_joint[w2_row]),
        tail=vec[w2_row:].sum(axis=0),
        n_catch=n_catch,
        held=np.array([ch.rot_joint[k] for k in par[n_catch + 1:]], dtype=np.intp),
    )


@per_chain
def kernel_args(robot: Robot) -> tuple[Any, ...]:
    """The chain and structure arrays of the compiled snap (:mod:`.snap_kernel`), in its
    argument order; built once per robot."""
    st = structure(robot)
    assert st is not None
    ch = robot.chain
    pre = st.pre_rows
    f = np.ascontiguousarray
    angs = np.array([math.atan2(v[0], v[1]) for v in st.links])
    return (f(ch.base, dtype=float), f(ch.length[pre], dtype=float), f(ch.u[pre], dtype=float),
            f(ch.tel_joint[pre], dtype=np.int64), f(ch.tool, dtype=float),
            f(st.tail, dtype=float), f(st.ex, dtype=float), f(st.p, dtype=float),
            float(st.lateral), int(st.yaw_joint), float(st.yaw_sign), f(st.w1, dtype=float),
            f(st.w2, dtype=float), int(st.w1_joint), int(st.w2_joint),
            f(st.par_joints, dtype=np.int64), f(st.par_sign, dtype=float),
            f(st.links, dtype=float), angs, np.linalg.norm(st.links, axis=1),
            f(st.start, dtype=float), int(st.n_catch), f(st.held, dtype=np.int64),
            f(ch.sign, dtype=float), f(ch.offset, dtype=float),
            f(ch.is_rotary, dtype=float), f(robot.limits[:, 0], dtype=float),
            f(robot.limits[:, 1], dtype=float))
