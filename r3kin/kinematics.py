"""Forward kinematics and the Jacobian of a :class:`~r3kin.chain.Chain` (pure numpy).

Every kernel here takes *NVO joint values* ``theta`` (rad for rotary, m for telescope joints)
of shape ``(M, dof)`` — a flat batch; :class:`r3kin.robot.Robot` handles source values,
signs, offsets, shapes and checks. Loops run over the rows of the chain, never over samples.

Two forms of the same kinematics (docs/conventions.md, "Kinematics"):

* :func:`cascade_reference` — the paper's building blocks, literally: rotate every later
  vector about the current one. O(n^2) per configuration; kept as the reference.
* the product form — ``R_k = R_{k-1} R3(u_k, theta_k)`` with the *home* vector ``u_k`` and
  ``P_k = P_{k-1} + L_k(q) R_{k-1} u_k`` — in :func:`forward` (every point and rotation) and
  :class:`TcpKernel` (TCP pose only, the fast path).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .chain import Array, Chain
from .rotation import r3_unchecked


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


def forward(chain: Chain, theta: Array) -> ForwardResult:
    """Product-form FK of every kink point and cumulative rotation; ``theta`` (M, dof)."""
    m = theta.shape[0]
    n = chain.n_rows
    points = np.empty((m, n + 1, 3))
    rotations = np.empty((m, n + 1, 3, 3))
    directions = np.empty((m, n, 3))
    rot = np.broadcast_to(np.eye(3), (m, 3, 3)).copy()
    pos = np.broadcast_to(chain.base, (m, 3)).copy()
    points[:, 0] = pos
    rotations[:, 0] = rot
    for k in range(n):
        d = rot @ chain.u[k]  # (M, 3)
        directions[:, k] = d
        length = chain.length[k]
        if chain.tel_joint[k] >= 0:
            pos = pos + (length + theta[:, chain.tel_joint[k]])[:, None] * d
        elif length != 0.0:
            pos = pos + length * d
        if chain.rot_joint[k] >= 0:
            rot = rot @ r3_unchecked(chain.u[k], theta[:, chain.rot_joint[k]])
        points[:, k + 1] = pos
        rotations[:, k + 1] = rot
    return ForwardResult(points, rotations, directions)


def tcp_from_forward(chain: Chain, fwd: ForwardResult) -> Array:
    """TCP poses ``(M, 4, 4)`` from a :class:`ForwardResult`."""
    m = fwd.points.shape[0]
    out = np.zeros((m, 4, 4))
    out[:, :3, :3] = fwd.rotations[:, -1] @ chain.tool
    out[:, :3, 3] = fwd.points[:, -1]
    out[:, 3, 3] = 1.0
    return out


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


def jacobian(chain: Chain, fwd: ForwardResult) -> Array:
    """Geometric Jacobian ``(M, 6, dof)`` of the TCP in the CCR w.r.t. NVO joint values.

    Rows are (linear; angular). A rotary row k contributes ``[d_k x (P_n - P_k); d_k]``
    (``P_k`` the row's start point, on its axis), a telescope row ``[d_k; 0]``.
    """
    m = fwd.points.shape[0]
    jac = np.zeros((m, 6, chain.dof))
    tip = fwd.points[:, -1]
    for j in range(chain.dof):
        k = chain.joint_row[j]
        d = fwd.directions[:, k]
        if chain.is_rotary[j]:
            jac[:, :3, j] = np.cross(d, tip - fwd.points[:, k])
            jac[:, 3:, j] = d
        else:
            jac[:, :3, j] = d
    return jac


def cascade_reference(chain: Chain, theta: Array) -> tuple[Array, Array]:
    """The paper's building-block cascade for one configuration ``theta`` (dof,).

    Start with all home vectors; for row k in order: ``P_k = P_{k-1} + L_k v_k``; if row k is
    rotary, rotate every later vector and the tool axes by ``R3(v_k, theta_k)`` about the
    *current* vector ``v_k``. Returns the points ``(n + 1, 3)`` and the TCP pose ``(4, 4)``.
    """
    vectors = chain.u.copy()
    tool = chain.tool.T.copy()  # rows: tool axes, rotated like every other vector
    pos = chain.base.copy()
    points = [pos.copy()]
    for k in range(chain.n_rows):
        length = chain.length[k]
        if chain.tel_joint[k] >= 0:
            length = length + theta[chain.tel_joint[k]]
        pos = pos + length * vectors[k]
        points.append(pos.copy())
        if chain.rot_joint[k] >= 0:
            rot = r3_unchecked(vectors[k], np.asarray(theta[chain.rot_joint[k]]))
            vectors[k + 1 :] = vectors[k + 1 :] @ rot.T
            tool = tool @ rot.T
    pose = np.eye(4)
    pose[:3, :3] = tool.T
    pose[:3, 3] = pos
    return np.array(points), pose


# ---------------------------------------------------------------------------------------
# The fast TCP kernel.
#
# The NVO structure makes most R3 products sparse: home vectors are mostly +-x, +-y, +-z, and
# right-multiplying R by R3(+-e_i, a) mixes only two of R's columns. Consecutive fixed rows
# collapse to one home-frame offset. The batch is processed in cache-sized chunks with the
# rotation kept as three (3, chunk) column arrays, so every numpy call is a contiguous
# vector operation.
# ---------------------------------------------------------------------------------------

#: Columns (a, b) of R mixed by a right-multiplied rotation about e_x, e_y, e_z.
_MIXED_COLUMNS = ((1, 2), (2, 0), (0, 1))


@dataclass(frozen=True)
class _Move:
    w: Array  # (3,) home-frame offset added as R @ w


@dataclass(frozen=True)
class _Stroke:
    joint: int
    u: Array  # (3,) home direction, scaled by theta[joint]


@dataclass(frozen=True)
class _Turn:
    slot: int  # index into the precomputed cos/sin rows
    axis: int  # 0, 1, 2 for +-e_x, +-e_y, +-e_z; -1 for a general axis
    flip: float  # -1.0 for -e_i (R3(-e, a) = R3(e, -a))
    u: Array  # (3,) home axis, used when axis == -1


def _compile(chain: Chain) -> tuple[list[_Move | _Stroke | _Turn], NDArray[np.intp]]:
    ops: list[_Move | _Stroke | _Turn] = []
    rot_joints: list[int] = []
    w = np.zeros(3)
    for k in range(chain.n_rows):
        w = w + chain.length[k] * chain.u[k]
        if chain.tel_joint[k] >= 0 or chain.rot_joint[k] >= 0:
            if np.any(w != 0.0):
                ops.append(_Move(w))
            w = np.zeros(3)
        if chain.tel_joint[k] >= 0:
            ops.append(_Stroke(int(chain.tel_joint[k]), chain.u[k]))
        if chain.rot_joint[k] >= 0:
            u = chain.u[k]
            nz = np.flatnonzero(u)
            axis, flip = -1, 1.0
            if nz.size == 1 and abs(u[nz[0]]) == 1.0:
                axis, flip = int(nz[0]), float(u[nz[0]])
            ops.append(_Turn(len(rot_joints), axis, flip, u))
            rot_joints.append(int(chain.rot_joint[k]))
    if np.any(w != 0.0):
        ops.append(_Move(w))
    return ops, np.array(rot_joints, dtype=np.intp)


class TcpKernel:
    """Batched TCP pose ``(M, 4, 4)`` of a chain, the fast path of :meth:`Robot.fk`.

    Unlike the other kernels it takes *source* joint values ``q`` (M, dof) and applies the
    sign and offset itself, per joint row after the transpose (cheaper than on (M, dof)).

    Parameters
    ----------
    chain : the compiled chain.
    chunk : configurations per cache-sized block.
    threads : worker threads for large batches (numpy releases the GIL in its loops).
    """

    def __init__(self, chain: Chain, *, chunk: int = 2048, threads: int | None = None) -> None:
        self.chain = chain
        self.ops, self.rot_joints = _compile(chain)
        self.chunk = chunk
        self.threads = threads if threads is not None else 1
        self._tool_is_identity = bool(np.array_equal(chain.tool, np.eye(3)))
        self._rot_sign = chain.sign[self.rot_joints][:, None]
        self._rot_offset = chain.offset[self.rot_joints][:, None]
        self._single = _generate_single(
            self._scalar_program(), tuple(chain.base.tolist()),
            None if self._tool_is_identity else chain.tool.tolist())

    def __call__(self, q: Array) -> Array:
        """TCP poses ``(M, 4, 4)`` for source joint values ``q`` (M, dof)."""
        m = q.shape[0]
        if m == 1:
            return self.single(q[0])[None]
        out = np.empty((m, 4, 4))
        starts = range(0, m, self.chunk)
        if self.threads > 1 and m >= 4 * self.chunk:
            # One contiguous span per thread, each processed chunk by chunk.
            spans = np.array_split(np.arange(len(starts)), self.threads)
            with ThreadPoolExecutor(self.threads) as pool:
                list(pool.map(lambda s: self._span(q, out, s), spans))
        else:
            self._span(q, out, np.arange(len(starts)))
        return out

    def single(self, q: Array) -> Array:
        """TCP pose ``(4, 4)`` of one configuration ``q`` (dof,), in plain Python floats.

        The same op list as the batched blocks, unrolled once per chain into straight-line
        Python with the constants folded (:func:`_generate_single`): for one configuration
        the ~100 numpy calls of a block cost far more than the arithmetic.
        """
        return np.array(self._single(q.tolist())).reshape(4, 4)

    def _scalar_program(self) -> list[tuple[int, int, float, float, tuple[Any, ...]]]:
        ch = self.chain
        prog: list[tuple[int, int, float, float, tuple[Any, ...]]] = []
        for op in self.ops:
            if isinstance(op, _Turn):
                j = int(self.rot_joints[op.slot])
                data: tuple[Any, ...] = (
                    (*_MIXED_COLUMNS[op.axis], op.flip) if op.axis >= 0 else (-1, tuple(op.u))
                )
                prog.append((0, j, float(ch.sign[j]), float(ch.offset[j]), data))
            elif isinstance(op, _Move):
                prog.append((1, -1, 1.0, 0.0, tuple(op.w.tolist())))
            else:
                j = op.joint
                prog.append((2, j, float(ch.sign[j]), float(ch.offset[j]), tuple(op.u.tolist())))
        return prog

    def _span(self, q: Array, out: Array, blocks: NDArray[np.intp]) -> None:
        for b in blocks:
            lo = int(b) * self.chunk
            hi = min(lo + self.chunk, q.shape[0])
            self._block(q[lo:hi], out[lo:hi])

    def _block(self, q: Array, out: Array) -> None:
        m = q.shape[0]
        ch = self.chain
        ang = q[:, self.rot_joints].T * self._rot_sign + self._rot_offset  # (n_rot, m)
        cos, sin = _cos_sin(ang)
        cols = [np.zeros((3, m)) for _ in range(3)]
        for i in range(3):
            cols[i][i] = 1.0
        identity = True  # R is still I: the first turn is written, not multiplied
        pos = np.empty((3, m))
        pos[:] = ch.base[:, None]
        tmp = np.empty((3, m))
        tmp2 = np.empty((3, m))
        for op in self.ops:
            if isinstance(op, _Turn):
                c = cos[op.slot]
                s = sin[op.slot] if op.flip > 0 else -sin[op.slot]
                if op.axis >= 0:
                    a, b = _MIXED_COLUMNS[op.axis]
                    ca, cb = cols[a], cols[b]
                    if identity:
                        # I @ R3(e, t): columns a, b become (c e_a + s e_b), (c e_b - s e_a)
                        ca[a], ca[b] = c, s
                        cb[b], cb[a] = c, -s
                    else:
                        # [ca, cb] <- [c ca + s cb, c cb - s ca]
                        np.multiply(ca, c, out=tmp)
                        np.multiply(cb, s, out=tmp2)
                        tmp += tmp2
                        cb *= c
                        np.multiply(ca, s, out=tmp2)
                        cb -= tmp2
                        cols[a], tmp = tmp, ca
                else:
                    cols = _turn_general(cols, op.u, c, s)
                identity = False
            elif isinstance(op, _Move):
                for i in range(3):
                    if op.w[i] != 0.0:
                        pos += op.w[i] * cols[i]
            else:
                d = q[:, op.joint] * ch.sign[op.joint] + ch.offset[op.joint]
                for i in range(3):
                    if op.u[i] != 0.0:
                        np.multiply(cols[i], d * op.u[i], out=tmp2)
                        pos += tmp2
        # Assemble (4, 4, m) contiguously, then one transposed copy into (m, 4, 4).
        block = np.empty((4, 4, m))
        if self._tool_is_identity:
            for j in range(3):
                block[:3, j] = cols[j]
        else:
            t = ch.tool
            for j in range(3):
                block[:3, j] = cols[0] * t[0, j] + cols[1] * t[1, j] + cols[2] * t[2, j]
        block[:3, 3] = pos
        block[3, :3] = 0.0
        block[3, 3] = 1.0
        out[...] = block.transpose(2, 0, 1)


_Entry = float | str  # a folded constant, or the name of a local in the generated code


def _generate_single(
    prog: list[tuple[int, int, float, float, tuple[Any, ...]]],
    base: tuple[float, ...],
    tool: list[list[float]] | None,
) -> Callable[[list[float]], list[float]]:
    """Straight-line Python for one TCP pose: ``f(q) -> 16 floats`` (row-major 4x4).

    ``prog`` is :meth:`TcpKernel._scalar_program`. R starts as the identity and every entry
    is tracked as a constant until an operation makes it depend on q, so zero and unit
    factors of the NVO structure never reach the generated code.
    """
    lines: list[str] = []
    counter = iter(range(1 << 30))

    def emit(expr: str) -> str:
        name = f"v{next(counter)}"
        lines.append(f"    {name} = {expr}")
        return name

    def prod(x: _Entry, y: _Entry) -> _Entry:
        if isinstance(x, float) and isinstance(y, float):
            return x * y
        if isinstance(x, float):
            x, y = y, x
        if isinstance(y, float):
            if y == 0.0:
                return 0.0
            return x if y == 1.0 else f"{x}*{y!r}"
        return f"{x}*{y}"

    def total(items: list[_Entry]) -> _Entry:
        const = 0.0
        exprs: list[str] = []
        for it in items:
            if isinstance(it, float):
                const += it
            else:
                exprs.append(it)
        if not exprs:
            return const
        if const != 0.0:
            exprs.append(repr(const))
        if len(exprs) == 1 and exprs[0].isidentifier():
            return exprs[0]
        return emit(" + ".join(exprs))

    def theta(j: int, sg: float, off: float) -> str:
        if sg == 1.0 and off == 0.0:
            return f"q[{j}]"
        return emit(f"q[{j}]*{sg!r} + {off!r}")

    r: list[list[_Entry]] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    p: list[_Entry] = [float(x) for x in base]
    for kind, j, sg, off, data in prog:
        if kind == 0:
            ang = theta(j, sg, off)
            c = emit(f"cos({ang})")
            if data[0] >= 0:
                a, b, flip = data
                s = emit(f"sin({ang})" if flip > 0 else f"-sin({ang})")
                ns = emit(f"-{s}")
                for row in r:
                    ra, rb = row[a], row[b]
                    row[a] = total([prod(c, ra), prod(s, rb)])
                    row[b] = total([prod(c, rb), prod(ns, ra)])
            else:
                x, y, z = (float(t) for t in data[1])
                s = emit(f"sin({ang})")
                v = emit(f"1.0 - {c}")
                m = [[total([prod(v, x * x), c]), total([prod(v, x * y), prod(s, -z)]),
                      total([prod(v, x * z), prod(s, y)])],
                     [total([prod(v, y * x), prod(s, z)]), total([prod(v, y * y), c]),
                      total([prod(v, y * z), prod(s, -x)])],
                     [total([prod(v, z * x), prod(s, -y)]), total([prod(v, z * y), prod(s, x)]),
                      total([prod(v, z * z), c])]]
                r = [[total([prod(row[0], m[0][k]), prod(row[1], m[1][k]),
                             prod(row[2], m[2][k])]) for k in range(3)] for row in r]
        else:  # move by R @ w (kind 1) or telescope stroke d * R @ u (kind 2)
            scale = None if kind == 1 else theta(j, sg, off)
            for i in range(3):
                dot = total([prod(r[i][k], float(data[k])) for k in range(3)])
                p[i] = total([p[i], dot if scale is None else prod(scale, dot)])
    rot = r if tool is None else [
        [total([prod(r[i][k], float(tool[k][jj])) for k in range(3)]) for jj in range(3)]
        for i in range(3)]
    cells = [*rot[0], p[0], *rot[1], p[1], *rot[2], p[2], 0.0, 0.0, 0.0, 1.0]
    src = "def _pose(q):\n" + "\n".join(lines) + (
        "\n    return [" + ", ".join(repr(x) if isinstance(x, float) else x for x in cells)
        + "]\n")
    scope: dict[str, Any] = {"cos": math.cos, "sin": math.sin}
    exec(compile(src, "<r3kin tcp kernel>", "exec"), scope)  # constants and q only
    fn: Callable[[list[float]], list[float]] = scope["_pose"]
    return fn


def _cos_sin(angle: Array) -> tuple[Array, Array]:
    """cos and sin from one ``tan`` of the half angle: t = tan(a/2), c = (1 - t^2)/(1 + t^2),
    s = 2t/(1 + t^2). Exact to a few ulp (also at a = pi, where t is huge), and one
    transcendental call instead of two."""
    t = np.tan(0.5 * angle)
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    np.multiply(t, 2.0 * inv, out=t)
    np.subtract(1.0, t2, out=t2)
    t2 *= inv
    return t2, t


def _turn_general(cols: list[Array], u: Array, c: Array, s: Array) -> list[Array]:
    """Columns of ``R @ R3(u, a)`` for a general unit axis ``u``, given cos/sin rows."""
    v = 1.0 - c
    x, y, z = u
    m = (
        (x * x * v + c, x * y * v - z * s, x * z * v + y * s),
        (y * x * v + z * s, y * y * v + c, y * z * v - x * s),
        (z * x * v - y * s, z * y * v + x * s, z * z * v + c),
    )
    return [cols[0] * m[0][j] + cols[1] * m[1][j] + cols[2] * m[2][j] for j in range(3)]
