"""Forward kinematics and the Jacobian of a :class:`~r3kin.chain.Chain`.

The arithmetic lives once, compiled, in :mod:`r3kin.kernels.fk` (one pass over the rows per
configuration, a loop over the batch inside the kernel). This module allocates the outputs,
picks the threaded driver for large batches, and keeps the paper's cascade
(:func:`cascade_reference`, numpy, its own Rodrigues) as an independent reference.

Every function here takes *source* joint values ``q`` of shape ``(M, dof)`` — a flat
batch, C-contiguous float64; :class:`r3kin.robot.Robot` handles shapes and checks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import kernels
from .chain import Array, Chain

#: Configurations from which the threaded driver pays for its start-up (~10 us).
PARALLEL_FROM = 2048

_NO_POSE = np.empty((1, 0, 4))
_NO_JAC = np.empty((1, 0, 0))
_NO_PTS = np.empty((1, 0, 3))
_NO_ROTS = np.empty((1, 0, 3, 3))


@dataclass(frozen=True)
class ForwardResult:
    """Everything forward kinematics knows about a batch of ``M`` configurations.

    points : (M, n + 1, 3) kink points A, B, ... in the CCR (m).
    rotations : (M, n + 1, 3, 3) cumulative rotation after each row (index 0: identity).
    directions : (M, n, 3) current unit direction of every row, ``R_{k-1} u_k``.
    """

    points: Array
    rotations: Array
    directions: Array


def run(chain: Chain, q: Array, pose: Array = _NO_POSE, jac: Array = _NO_JAC,
        pts: Array = _NO_PTS, rots: Array = _NO_ROTS, dirs: Array = _NO_PTS,
        threaded: bool | None = None) -> None:
    """Fill the wanted outputs for ``q`` (M, dof) (see :func:`r3kin.kernels.fk.chain_pass`).

    Raises ``ValueError`` naming the first non-finite entry of ``q`` (the kernel counts
    them as it goes: no separate pass over ``q``). ``threaded``: the threaded driver (None:
    from :data:`PARALLEL_FROM` configurations)."""
    if threaded is None:
        threaded = q.shape[0] >= PARALLEL_FROM
    fn = kernels.fk_batch_parallel if threaded else kernels.fk_batch
    if fn(q, chain.model, pose, jac, pts, rots, dirs):
        raise_not_finite(q)


def raise_not_finite(q: Array) -> None:
    """Raise ``ValueError`` naming the first NaN/inf of ``q`` (..., dof), if any."""
    bad = np.argwhere(~np.isfinite(q))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        raise ValueError(f"Expected finite `q`, got {float(q[idx])!r} at index {idx}")


def tcp(chain: Chain, q: Array) -> Array:
    """TCP poses ``(M, 4, 4)``."""
    out = np.empty((q.shape[0], 4, 4))
    if q.shape[0] >= PARALLEL_FROM:
        run(chain, q, pose=out)
    elif kernels.fk_tcp(q, chain.model, out):  # few arguments: the N = 1 path
        raise_not_finite(q)
    return out


def _bind_one(q: Array, model: Array, pose: Array) -> int:
    """First call of :data:`tcp_one`: load its compiled entry, put it in place, run."""
    global tcp_one
    tcp_one = kernels.fk_one_entry()
    return tcp_one(q, model, pose)


def _bind_one_limited(q: Array, model: Array, limits: Array, pose: Array) -> int:
    """First call of :data:`tcp_one_limited` (loaded only when first needed)."""
    global tcp_one_limited
    tcp_one_limited = kernels.fk_one_entry(limited=True)
    return tcp_one_limited(q, model, limits, pose)


#: ``tcp_one(q, model, pose) -> status``: the TCP pose of one configuration ``q`` (dof,)
#: (a float64 1-d ndarray — the caller checks that much — of any strides) into ``pose``
#: (4, 4), or a non-zero status (``pose`` not written) when ``q`` has the wrong size (1)
#: or a NaN/inf (2); :func:`r3kin.kernels.fk.tcp_one`. The compiled entry, no type
#: resolution.
tcp_one: Callable[..., int] = _bind_one
#: ``tcp_one_limited(q, model, limits, pose) -> status``: :data:`tcp_one` with ``q``
#: checked against ``limits`` (dof, 2) first (3: outside).
tcp_one_limited: Callable[..., int] = _bind_one_limited


def forward(chain: Chain, q: Array) -> ForwardResult:
    """Every kink point, cumulative rotation and row direction."""
    m, n = q.shape[0], chain.n_rows
    res = ForwardResult(np.empty((m, n + 1, 3)), np.empty((m, n + 1, 3, 3)),
                        np.empty((m, n, 3)))
    run(chain, q, pts=res.points, rots=res.rotations, dirs=res.directions)
    return res


def points(chain: Chain, q: Array) -> Array:
    """Kink points ``(M, n + 1, 3)`` only (no other output is formed)."""
    out = np.empty((q.shape[0], chain.n_rows + 1, 3))
    run(chain, q, pts=out)
    return out


def jacobian(chain: Chain, q: Array) -> Array:
    """Geometric Jacobian ``(M, 6, dof)`` of the TCP point in the CCR w.r.t. the source
    values: rows (linear; angular); a rotary row k contributes ``mul * [d_k x (P_n -
    P_{k-1}); d_k]``, a telescope row ``mul * [d_k; 0]``, to the column of its driver."""
    out = np.empty((q.shape[0], 6, chain.dof))
    run(chain, q, jac=out)
    return out


def pose_jacobian(chain: Chain, q: Array, jac: bool = True, threaded: bool | None = None
                  ) -> tuple[Array, Array, Array | None]:
    """TCP position ``(M, 3)``, rotation ``(M, 3, 3)`` and (``jac``) Jacobian ``(M, 6, dof)``
    from one pass."""
    pose = np.empty((q.shape[0], 4, 4))
    j = np.empty((q.shape[0], 6, chain.dof)) if jac else None
    run(chain, q, pose=pose, jac=_NO_JAC if j is None else j, threaded=threaded)
    return pose[:, :3, 3], pose[:, :3, :3], j


def mechanical_zero(chain: Chain) -> Array:
    """Source values ``(1, dof)`` of mechanical zero (every NVO value 0)."""
    return np.ascontiguousarray(-chain.offset * chain.sign)[None]


def frame_poses(chain: Chain, fwd: ForwardResult) -> Array:
    """Poses ``(M, n_frames, 4, 4)`` of the chain's named frames."""
    m = fwd.points.shape[0]
    nf = chain.frame_point.shape[0]
    out = np.zeros((m, nf, 4, 4))
    # frame_row = -1 (the base) selects rotations[:, 0], the identity.
    out[:, :, :3, :3] = fwd.rotations[:, chain.frame_row + 1] @ chain.frame_rot
    out[:, :, :3, 3] = fwd.points[:, chain.frame_point]
    out[:, :, 3, 3] = 1.0
    return out


def cascade_reference(chain: Chain, q: Array) -> tuple[Array, Array]:
    """The paper's building-block cascade for one configuration ``q`` (dof,) of source
    values — numpy, the test oracle.

    Each row's NVO value comes from the row-driven map, ``theta_k = mul_k * q[drv_k] +
    off_k`` (:attr:`Chain.row_map`; a free row's ``mul, off`` are its ``sign, offset``, a
    coupled row's fold in its mimic relation). Start with all home vectors; for row k in
    order: ``P_k = P_{k-1} + L_k v_k`` (a telescope row adds its value to ``L_k``); if row
    k is rotary, rotate every later vector and the tool axes by ``R3(v_k, theta_k)`` about
    the *current* vector ``v_k``. Returns the points ``(n + 1, 3)`` (m) and the TCP pose
    ``(4, 4)``.

    Independent of :mod:`r3kin.kernels` by design: its own Rodrigues
    (:func:`_rodrigues`, not :func:`r3kin.rotation.r3_unchecked`, which calls the
    kernel's R3) and its own loop, so a kernel bug cannot hide in both sides of a test.
    """
    q = np.asarray(q, dtype=float)
    rot_mul, rot_off, tel_mul, tel_off = chain.row_map.T
    vectors = chain.u.copy()
    tool = chain.tool.T.copy()  # rows: tool axes, rotated like every other vector
    pos = chain.base.copy()
    pts = [pos.copy()]
    for k in range(chain.n_rows):
        length = chain.length[k]
        if chain.tel_joint[k] >= 0:
            length = length + tel_mul[k] * q[chain.tel_joint[k]] + tel_off[k]
        pos = pos + length * vectors[k]
        pts.append(pos.copy())
        if chain.rot_joint[k] >= 0:
            theta = rot_mul[k] * q[chain.rot_joint[k]] + rot_off[k]
            rot = _rodrigues(vectors[k], float(theta))
            vectors[k + 1 :] = vectors[k + 1 :] @ rot.T
            tool = tool @ rot.T
    pose = np.eye(4)
    pose[:3, :3] = tool.T
    pose[:3, 3] = pos
    return np.array(pts), pose


def _rodrigues(u: Array, a: float) -> Array:
    """``R3(u, a) = cos a I + sin a [u]x + (1 - cos a) u u^T`` (3, 3) for a unit ``u`` (3,)
    — the oracle's own copy, kept apart from the kernels on purpose (see
    :func:`cascade_reference`)."""
    c, s = np.cos(a), np.sin(a)
    x, y, z = u
    ux = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.asarray(c * np.eye(3) + s * ux + (1.0 - c) * np.outer(u, u), dtype=float)
