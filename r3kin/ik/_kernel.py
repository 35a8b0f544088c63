"""Fast batched pose + Jacobian kernel for the IK solvers (pure numpy).

The chain is collapsed once into *stages*: a stage is the stretch of rows between two rotary
joints, during which the cumulative rotation ``R_s`` is constant. With ``w_s`` the home-frame
offset of the fixed lengths in stage ``s`` (and telescope strokes along their home
directions), the product form of docs/conventions.md, "Kinematics" becomes

    R_0 = I,  R_{j+1} = R_j R3(u_j, theta_j)     (one per rotary joint j)
    P_end(s) = A + sum_{s' <= s} R_{s'} w_{s'}    (a point on the axis of rotary joint s)
    TCP = P_end(last),  R_tcp = R_last R_tool.

Everything below works on a flat batch of ``M`` configurations in *source* joint values
``q`` (the solvers' variables); the NVO value is ``sign * q + offset``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..chain import Array, Chain, per_chain
from ..kinematics import _MIXED_COLUMNS as _MIXED
from ..kinematics import _turn_general as _turn

IntArray = NDArray[np.intp]

#: Configurations per block of :meth:`PoseKernel.pose_jacobian` on large batches.
_CHUNK = 2048


def _skew(u: Array) -> Array:
    x, y, z = u
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


Coeffs = tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class _Stage:
    """Stage ``s`` of :meth:`PoseKernel.pose_jacobian` in per-joint bases.

    Rotary joint ``j`` gets a constant right-handed orthonormal basis ``B_j`` whose third
    column is its home axis ``u_j``; then ``R3(u_j, t) = B_j R3(e_z, t) B_j^T``. The kernel
    carries ``E = C_s B_{s-1}`` (``C_s`` the cumulative rotation of stage ``s``, ``B_{-1} = I``),
    so a stage's offset is ``C_s w = E (B_{s-1}^T w)``, the joint's basis is
    ``D = E (B_{s-1}^T B_s)``, its axis in the CCR is ``D``'s third column and the turn mixes
    ``D``'s first two columns.

    w : nonzero components ``(column, value)`` of ``B_{s-1}^T w_s`` (m).
    tels : ``(joint, B_{s-1}^T u)`` of the telescope rows of the stage.
    k : columns of ``B_{s-1}^T B_s`` (None for the last stage).
    tool : columns of ``B_{s-1}^T R_tool`` (last stage only).

    An axis ``-e_i`` gets the basis of ``+e_i`` and turns by minus its angle, so the changes
    of basis between axis-aligned joints are permutations (no arithmetic).
    """

    w: tuple[tuple[int, float], ...]
    tels: tuple[tuple[int, Coeffs], ...]
    k: tuple[Coeffs, Coeffs, Coeffs] | None
    tool: tuple[Coeffs, Coeffs, Coeffs] | None
    perm: tuple[int, int, int] | None = None  # k as a permutation of E's columns, if it is


def _combine(cols: list[Array], k: Coeffs, m: int) -> Array:
    """``sum_i k[i] cols[i]`` of three ``(3, M)`` arrays, skipping zero coefficients and
    multiplications by +-1 (a new array unless it is one of ``cols`` unchanged)."""
    out: Array | None = None
    for i in range(3):
        ki = k[i]
        if ki == 0.0:
            continue
        term = cols[i] if ki == 1.0 else (-cols[i] if ki == -1.0 else ki * cols[i])
        out = term if out is None else out + term
    return np.zeros((3, m)) if out is None else out


def _basis(u: Array) -> Array:
    """Right-handed orthonormal ``B`` (3, 3) with third column ``u`` (``+e_i`` for an axis
    ``+-e_i``): a cyclic permutation of the identity for the axis-aligned ones."""
    nz = np.flatnonzero(u)
    if nz.size == 1 and abs(u[nz[0]]) == 1.0:
        ax = int(nz[0])
        a, b = _MIXED[ax]
        return np.eye(3)[:, [a, b, ax]]
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    b1 = helper - np.dot(helper, u) * u
    b1 /= np.linalg.norm(b1)
    return np.stack([b1, np.cross(u, b1), u], axis=1)


def _plan(ur: Array, w: Array, tel_stage: list[int], tel: list[int], u_tel: list[Array],
          tool: Array) -> tuple[_Stage, ...]:
    def coeffs(v: Array) -> Coeffs:
        return (float(v[0]), float(v[1]), float(v[2]))

    bases = [_basis(u) for u in ur]
    stages = []
    for s in range(len(bases) + 1):
        prev = np.eye(3) if s == 0 else bases[s - 1]
        ws = prev.T @ w[s]
        tels = tuple((tel[i], coeffs(prev.T @ u_tel[i]))
                     for i in range(len(tel)) if tel_stage[i] == s)
        last = s == len(bases)
        k = None if last else prev.T @ bases[s]
        t = prev.T @ tool if last else None
        perm = None
        if k is not None and np.all((k == 0.0) | (k == 1.0)) and np.all(k.sum(axis=0) == 1.0):
            p = np.argmax(k, axis=0)
            perm = (int(p[0]), int(p[1]), int(p[2]))
        stages.append(_Stage(
            w=tuple((c, float(ws[c])) for c in range(3) if ws[c] != 0.0), tels=tels,
            k=None if k is None else (coeffs(k[:, 0]), coeffs(k[:, 1]), coeffs(k[:, 2])),
            tool=None if t is None else (coeffs(t[:, 0]), coeffs(t[:, 1]), coeffs(t[:, 2])),
            perm=perm))
    return tuple(stages)


@dataclass(frozen=True, eq=False)
class PoseKernel:
    """Compiled stages of a chain (see the module docstring).

    rot : (n_rot,) joint index of each rotary joint, in chain order.
    k1, k2 : (n_rot, 3, 3) ``[u]x`` and ``[u]x^2`` of each rotary joint's home axis.
    u_rot : (n_rot, 3) home axes of the rotary joints.
    w : (n_rot + 1, 3) fixed home-frame offset of each stage (m).
    tel : (n_tel,) joint index of each telescope joint; ``tel_stage`` its stage,
    ``u_tel`` (n_tel, 3) its home direction, ``tel_length`` unused (lengths are in ``w``).
    sign, offset : (dof,) source -> NVO map.
    base : (3,) point A; tool : (3, 3) TCP home rotation.
    """

    dof: int
    rot: IntArray
    k1: Array
    k2: Array
    u_rot: Array
    w: Array
    tel: IntArray
    tel_stage: IntArray
    u_tel: Array
    sign: Array
    offset: Array
    base: Array
    tool: Array
    axis: IntArray  # (n_rot,) 0/1/2 for a home axis +-e_x/e_y/e_z, -1 for a general one
    flip: Array  # (n_rot,) +1 or -1: the sign of that home axis
    plan: tuple[_Stage, ...] = ()  # (n_rot + 1) stages in per-joint bases (see _Stage)
    jac_sign: Array = field(default_factory=lambda: np.ones(0))  # (dof,) see _build

    @property
    def n_rot(self) -> int:
        return int(self.rot.shape[0])

    def pose_jacobian(self, q: Array, jac: bool = True) -> tuple[Array, Array, Array | None]:
        """TCP position ``(M, 3)``, rotation ``(M, 3, 3)`` and Jacobian ``(M, 6, dof)``.

        The Jacobian is w.r.t. the source values ``q`` (rows: linear m; angular rad), in the
        CCR, for the TCP point — the same as :meth:`r3kin.Robot.jacobian`.

        Every turn is a turn about the third column of a per-joint basis (see
        :class:`_Stage`): two columns mixed, then one constant 3x3 change of basis, for
        axis-aligned and general axes alike (a general axis cost a full 3x3 rotation).
        """
        m = q.shape[0]
        if m > 2 * _CHUNK:  # cache-sized blocks (the (3, M) temporaries stay in cache)
            parts = [self.pose_jacobian(q[i:i + _CHUNK], jac) for i in range(0, m, _CHUNK)]
            return (np.concatenate([x[0] for x in parts]), np.concatenate([x[1] for x in parts]),
                    np.concatenate([x[2] for x in parts]) if jac else None)
        theta = (q * self.sign + self.offset).T  # (dof, M)
        nr = self.n_rot
        if nr:
            ang = theta[self.rot]
            cos = np.cos(ang)
            sin = np.sin(ang) * self.flip[:, None]  # turns about +e_i for -e_i axes
        e: list[Array] = [np.zeros((3, m)) for _ in range(3)]
        for i in range(3):
            e[i][i] = 1.0
        pos = np.empty((3, m))
        pos[:] = self.base[:, None]
        pts = np.empty((nr if jac else 0, 3, m))
        dirs = np.empty((nr if jac else 0, 3, m))
        dtel = np.empty((self.tel.shape[0], 3, m))
        ti = 0
        for s, st in enumerate(self.plan):
            for c, wc in st.w:
                pos += wc * e[c]
            for joint, u in st.tels:
                d = _combine(e, u, m)
                dtel[ti] = d
                pos += theta[joint] * d
                ti += 1
            if st.k is None:
                break
            if st.perm is not None:  # between axis-aligned joints: a permutation
                d0, d1, d2 = e[st.perm[0]], e[st.perm[1]], e[st.perm[2]]
            else:
                d0, d1, d2 = (_combine(e, col, m) for col in st.k)
            if jac:
                pts[s] = pos
                dirs[s] = d2
            c_, s_ = cos[s], sin[s]
            e = [d0 * c_ + d1 * s_, d1 * c_ - d0 * s_, d2]
        tool = self.plan[-1].tool
        assert tool is not None
        rot = np.empty((m, 3, 3))
        for j in range(3):
            rot[:, :, j] = _combine(e, tool[j], m).T
        tip = pos.T.copy()
        if not jac:
            return tip, rot, None
        j6 = np.zeros((6, self.dof, m))
        if nr:
            r = pos[None] - pts
            d = dirs
            j6[0, self.rot] = d[:, 1] * r[:, 2] - d[:, 2] * r[:, 1]
            j6[1, self.rot] = d[:, 2] * r[:, 0] - d[:, 0] * r[:, 2]
            j6[2, self.rot] = d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]
            j6[3:, self.rot] = np.swapaxes(d, 0, 1)
        if self.tel.shape[0]:
            j6[:3, self.tel] = np.swapaxes(dtel, 0, 1)
        j6 *= self.jac_sign[None, :, None]  # the source sign, and -1 for -e_i axes
        return tip, rot, np.ascontiguousarray(j6.transpose(2, 0, 1))

    def pose_jacobian_reference(self, q: Array, jac: bool = True
                                ) -> tuple[Array, Array, Array | None]:
        """:meth:`pose_jacobian` computed with the cumulative rotation's columns in the CCR
        and a full 3x3 rotation per general axis (the tested reference)."""
        m = q.shape[0]
        if m > 2 * _CHUNK:
            parts = [self.pose_jacobian_reference(q[i:i + _CHUNK], jac)
                     for i in range(0, m, _CHUNK)]
            return (np.concatenate([x[0] for x in parts]), np.concatenate([x[1] for x in parts]),
                    np.concatenate([x[2] for x in parts]) if jac else None)
        # Structure-of-arrays: the rotation is three column arrays (3, M); a turn about a
        # home axis +-e_i mixes only two of them (cf. kinematics.TcpKernel).
        theta = (q * self.sign + self.offset).T  # (dof, M)
        nr = self.n_rot
        if nr:
            ang = theta[self.rot]
            cos = np.cos(ang)
            sin = np.sin(ang)
        cols = [np.zeros((3, m)) for _ in range(3)]
        for i in range(3):
            cols[i][i] = 1.0
        pos = np.empty((3, m))
        pos[:] = self.base[:, None]
        pts = np.empty((nr if jac else 0, 3, m))
        dirs = np.empty((nr if jac else 0, 3, m))
        dtel = np.empty((self.tel.shape[0], 3, m))
        ti = 0
        for s in range(nr + 1):
            w = self.w[s]
            for c in range(3):
                if w[c] != 0.0:
                    pos += w[c] * cols[c]
            while ti < self.tel.shape[0] and self.tel_stage[ti] == s:
                u = self.u_tel[ti]
                d = u[0] * cols[0] + u[1] * cols[1] + u[2] * cols[2]
                dtel[ti] = d
                pos += theta[self.tel[ti]] * d
                ti += 1
            if s == nr:
                break
            ax, fl = int(self.axis[s]), float(self.flip[s])
            c_ = cos[s]
            s_ = sin[s] if fl > 0 else -sin[s]
            if jac:
                pts[s] = pos
                if ax >= 0:
                    dirs[s] = fl * cols[ax]
                else:
                    u = self.u_rot[s]
                    dirs[s] = u[0] * cols[0] + u[1] * cols[1] + u[2] * cols[2]
            if ax >= 0:
                a, b = _MIXED[ax]
                ca, cb = cols[a], cols[b]
                cols[a] = ca * c_ + cb * s_
                cols[b] = cb * c_ - ca * s_
            else:
                cols = _turn(cols, self.u_rot[s], c_, sin[s])
        t = self.tool
        rot = np.empty((m, 3, 3))
        for j in range(3):
            rot[:, :, j] = (cols[0] * t[0, j] + cols[1] * t[1, j] + cols[2] * t[2, j]).T
        tip = pos.T.copy()
        if not jac:
            return tip, rot, None
        j6 = np.zeros((6, self.dof, m))
        if nr:
            r = pos[None] - pts
            d = dirs
            j6[0, self.rot] = d[:, 1] * r[:, 2] - d[:, 2] * r[:, 1]
            j6[1, self.rot] = d[:, 2] * r[:, 0] - d[:, 0] * r[:, 2]
            j6[2, self.rot] = d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]
            j6[3:, self.rot] = np.swapaxes(d, 0, 1)
        if self.tel.shape[0]:
            j6[:3, self.tel] = np.swapaxes(dtel, 0, 1)
        j6 *= self.sign[None, :, None]
        return tip, rot, np.ascontiguousarray(j6.transpose(2, 0, 1))


@per_chain
def pose_kernel(chain: Chain) -> PoseKernel:
    """The (cached) :class:`PoseKernel` of ``chain``."""
    return _build(chain)


def _build(chain: Chain) -> PoseKernel:
    rot: list[int] = []
    u_rot: list[Array] = []
    w: list[Array] = [np.zeros(3)]
    tel: list[int] = []
    tel_stage: list[int] = []
    u_tel: list[Array] = []
    for k in range(chain.n_rows):
        w[-1] = w[-1] + chain.length[k] * chain.u[k]
        if chain.tel_joint[k] >= 0:
            tel.append(int(chain.tel_joint[k]))
            tel_stage.append(len(w) - 1)
            u_tel.append(chain.u[k])
        if chain.rot_joint[k] >= 0:
            rot.append(int(chain.rot_joint[k]))
            u_rot.append(chain.u[k])
            w.append(np.zeros(3))
    ur = np.array(u_rot, dtype=float).reshape(-1, 3)
    axis: list[int] = []
    flip: list[float] = []
    for u in ur:
        nz = np.flatnonzero(u)
        if nz.size == 1 and abs(u[nz[0]]) == 1.0:
            axis.append(int(nz[0]))
            flip.append(float(u[nz[0]]))
        else:
            axis.append(-1)
            flip.append(1.0)
    k1 = np.array([_skew(u) for u in ur]).reshape(-1, 3, 3)
    return PoseKernel(
        dof=chain.dof,
        rot=np.array(rot, dtype=np.intp),
        k1=k1,
        k2=k1 @ k1,
        u_rot=ur,
        w=np.array(w, dtype=float),
        tel=np.array(tel, dtype=np.intp),
        tel_stage=np.array(tel_stage, dtype=np.intp),
        u_tel=np.array(u_tel, dtype=float).reshape(-1, 3),
        sign=chain.sign.copy(),
        offset=chain.offset.copy(),
        base=chain.base.copy(),
        tool=chain.tool.copy(),
        axis=np.array(axis, dtype=np.intp),
        flip=np.array(flip, dtype=float),
        plan=_plan(ur, np.array(w, dtype=float), tel_stage, tel, u_tel, chain.tool),
        # Jacobian column signs of pose_jacobian: the source sign, times -1 for a rotary
        # joint about -e_i (its basis turns about +e_i by minus the angle).
        jac_sign=chain.sign * np.where(np.isin(np.arange(chain.dof), rot),
                                       _flip_of(chain.dof, rot, flip), 1.0),
    )


def _flip_of(dof: int, rot: list[int], flip: list[float]) -> Array:
    out = np.ones(dof)
    out[np.array(rot, dtype=np.intp)] = flip
    return out


def log_rotation(r: Array) -> Array:
    """Rotation vectors ``(M, 3)`` (axis * angle, rad) of rotations ``(M, 3, 3)``.

    Accurate near 0 (series) and near pi (axis from the symmetric part).
    """
    return log_rotation_angle(r)[0]


def log_rotation_angle(r: Array) -> tuple[Array, Array]:
    """:func:`log_rotation` and :func:`rotation_error_angle` of rotations ``(M, 3, 3)`` in
    one pass: rotation vectors ``(M, 3)`` and angles ``(M,)`` (rad)."""
    vee = np.empty((r.shape[0], 3))
    np.subtract(r[:, 2, 1], r[:, 1, 2], out=vee[:, 0])
    np.subtract(r[:, 0, 2], r[:, 2, 0], out=vee[:, 1])
    np.subtract(r[:, 1, 0], r[:, 0, 1], out=vee[:, 2])
    s2 = np.sqrt(np.einsum("ij,ij->i", vee, vee))  # 2 sin(angle)
    c = 0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1.0)
    ang = np.arctan2(0.5 * s2, c)
    # angle / (2 sin angle); its series near 0 (where the quotient loses its digits)
    fac = np.where(s2 > 1e-8, ang / np.maximum(s2, 1e-300), 0.5 + ang * ang / 12.0)
    out = vee * fac[:, None]
    near_pi = (c < 0.0) & (s2 < 1e-5)
    if np.any(near_pi):
        idx = np.flatnonzero(near_pi)
        sym = 0.5 * (r[idx] + np.swapaxes(r[idx], 1, 2) + np.eye(3))  # ~ a a^T (1 - cos) / 2
        col = np.argmax(np.diagonal(sym, axis1=1, axis2=2), axis=1)
        a = sym[np.arange(idx.size), :, col]
        a /= np.linalg.norm(a, axis=-1, keepdims=True)
        flip = np.sum(a * vee[idx], axis=-1) < 0.0
        a[flip] *= -1.0
        out[idx] = a * ang[idx, None]
    return out, ang


def rotation_error_angle(r: Array) -> Array:
    """Angle (rad) of rotations ``(M, 3, 3)``, as :func:`r3kin.rotation.rotation_angle`."""
    vee = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0],
                    r[:, 1, 0] - r[:, 0, 1]], axis=-1)
    return np.arctan2(0.5 * np.linalg.norm(vee, axis=-1),
                      0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1.0))


def gauss_newton(chain: Chain, q: Array, targets: Array, steps: int, *, window: float,
                 above: float, free: Array | None = None) -> Array:
    """Up to ``steps`` undamped Gauss-Newton steps on the pose error of the rows of ``q``
    (M, dof) against ``targets`` (M, 4, 4), each step on the rows whose error (largest
    component, m or rad) is below ``window`` and above ``above``; only the joints ``free``
    (indices; default all) move. For making near-exact closed-form candidates exact."""
    ker = pose_kernel(chain)
    cols = np.arange(q.shape[1]) if free is None else free
    q = q.copy()
    rows = np.arange(q.shape[0])
    for _ in range(steps):
        if rows.size == 0:
            break
        p, r, j = ker.pose_jacobian(q[rows], jac=True)
        assert j is not None
        e = np.concatenate([targets[rows, :3, 3] - p,
                            log_rotation(targets[rows, :3, :3] @ np.swapaxes(r, 1, 2))], axis=1)
        size = np.max(np.abs(e), axis=1)
        near = (size < window) & (size > above)
        rows, e, j = rows[near], e[near], j[near][:, :, cols]
        if rows.size == 0:
            break
        jt = np.swapaxes(j, 1, 2)
        step = np.linalg.solve(jt @ j + 1e-14 * np.eye(cols.size), jt @ e[:, :, None])
        q[rows[:, None], cols] += step[..., 0]
    return q
