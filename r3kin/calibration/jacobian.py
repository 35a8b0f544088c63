"""The identification Jacobian: how each parameter moves the predicted poses, analytically.

Rows per configuration: position (3, m) then rotation (3, rad, a world-frame rotation
vector). With ``R_{k-1}`` the cumulative rotation before row ``k``, ``d_k`` its current
direction, ``P`` the kink points and ``x`` the tool point (all from ``Robot.forward``):

* length of row k: ``dx = d_k``;
* zero offset of a rotary joint on row k: ``dx = d_k x (x - P_{k-1})``, ``dw = d_k``; of a
  telescope joint: ``dx = d_k``;
* direction of row k turned by ``e`` (one of two fixed axes perpendicular to the home
  direction): ``psi = R_{k-1} e``, ``D = psi - R_k e``; ``dx = L_k(q) psi x d_k +
  D x (x - P_k)``, ``dw = D`` (``D = 0`` for a fixed row: only its end point moves);
* base (world-frame twist): ``dx = v + w x x``, ``dw = w``; tool (tool-frame twist):
  ``dx = R v``, ``dw = R w``.

Every column is checked against central differences in the tests. Batched over
configurations; pure numpy, no I/O.
"""

from __future__ import annotations

import numpy as np

from ..rotation import Array
from .model import Model, Param, row_joints
from .rigid import log_so3


def identification_jacobian(model: Model, q: Array, params: list[Param]) -> Array:
    """``(M, 6, P)`` derivative of the predicted poses for ``q`` (M, dof) per parameter."""
    robot = model.robot
    table = model.table
    fwd = robot.forward(q)
    pts, rots, dirs = fwd.points, fwd.rotations, fwd.directions
    fk = robot.fk(q)
    rb = model.base[:3, :3]
    x_tab = fk[:, :3, 3] + fk[:, :3, :3] @ model.tool[:3, 3]  # tool point, table frame
    pred = model.base @ fk @ model.tool
    x, rot = pred[:, :3, 3], pred[:, :3, :3]
    joints = table.joints
    jrows = row_joints(table)
    joint_row = {j: k for k, (r, t) in enumerate(jrows) for j in (r, t) if j >= 0}
    sign = np.array([j.sign for j in joints], dtype=float)
    offset = np.array([j.offset * table.units.joint_scale(j.kind) for j in joints])
    ls = table.units.length_scale
    out = np.zeros((q.shape[0], 6, len(params)))

    def put(c: int, dx_tab: Array, dw_tab: Array | None) -> None:
        out[:, :3, c] = dx_tab @ rb.T
        if dw_tab is not None:
            out[:, 3:, c] = dw_tab @ rb.T

    for c, p in enumerate(params):
        if p.group == "base":
            if p.index < 3:
                out[:, p.index, c] = 1.0
            else:
                out[:, :3, c] = np.cross(np.eye(3)[p.index - 3], x)
                out[:, p.index, c] = 1.0
        elif p.group == "tool":
            out[:, 3 * (p.index >= 3):3 * (p.index >= 3) + 3, c] = rot[:, :, p.index % 3]
        elif p.group == "lengths":
            put(c, dirs[:, p.index], None)
        elif p.group == "offsets":
            k = joint_row[p.index]
            d = dirs[:, k]
            if joints[p.index].kind == "rotary":
                put(c, np.cross(d, x_tab - pts[:, k]), d)
            else:
                put(c, d, None)
        else:
            k, s = divmod(p.index, 2)
            row = table.rows[k]
            e = model.basis(k)[s]
            psi = rots[:, k] @ e
            big_d = psi - rots[:, k + 1] @ e
            length = np.full(q.shape[0], row.length * ls)
            tel = jrows[k][1]
            if tel >= 0:
                length = length + sign[tel] * q[:, tel] + offset[tel]
            dx = length[:, None] * np.cross(psi, dirs[:, k]) + np.cross(big_d,
                                                                      x_tab - pts[:, k + 1])
            put(c, dx, big_d)
    return out


def _unit(v: tuple[float, float, float]) -> Array:
    a = np.asarray(v, dtype=float)
    return a / np.linalg.norm(a)


def pose_residuals(pred: Array, positions: Array, rotations: Array | None) -> Array:
    """``(M, 6)`` (or ``(M, 3)`` without rotations) measured minus predicted: position (m)
    and the world-frame rotation vector of ``R_meas R_pred^T`` (rad)."""
    dp = positions - pred[:, :3, 3]
    if rotations is None:
        return np.asarray(dp, dtype=float)
    dr = log_so3(rotations @ np.swapaxes(pred[:, :3, :3], -1, -2))
    return np.concatenate([dp, dr], axis=-1)
