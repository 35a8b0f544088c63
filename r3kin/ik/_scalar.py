"""Scalar (pure-Python floats) pose + Jacobian of one configuration, for single targets.

The same stages as :class:`r3kin.ik._kernel.PoseKernel`, evaluated with Python floats: for
one configuration this is several times faster than numpy calls on ``(1, ...)`` arrays,
whose per-call overhead dominates at that size. The stages are unrolled once per chain into
straight-line Python (:func:`generate`; constants folded), ~4x faster than the loop kept as
:meth:`ScalarKernel.pose_jacobian_reference`. Used by the single-target paths of
:mod:`r3kin.ik.numeric` and :mod:`r3kin.ik.analytic`; batches keep the vectorized kernel.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ._kernel import PoseKernel, _Stage

Vec = list[float]


@dataclass(frozen=True, eq=False)
class ScalarKernel:
    """Lists extracted from a :class:`PoseKernel` (see there for the meaning)."""

    dof: int
    stages: list[tuple[float, float, float]]  # w_s
    tels: list[list[tuple[int, float, float, float]]]  # per stage: (joint, u)
    rots: list[tuple[int, int, float, float, float, float]]  # (joint, axis, flip, ux, uy, uz)
    sign: list[float]
    offset: list[float]
    base: tuple[float, float, float]
    tool: list[list[float]]
    plan: tuple[_Stage, ...] = ()  # the PoseKernel's stages in per-joint bases
    jac_sign: list[float] = field(default_factory=list)  # (dof,) as PoseKernel.jac_sign
    _pj: Callable[[Vec], Any] = field(init=False, repr=False)
    _pose: Callable[[Vec], Any] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_pj", generate(self, jac=True))
        object.__setattr__(self, "_pose", generate(self, jac=False))

    def pose_jacobian(self, q: Vec, jac: bool = True) -> tuple[Vec, list[Vec], list[Vec]]:
        """Position (3,), rotation rows (3, 3) and Jacobian columns (dof, 6) at ``q``
        (``jac=False``: no columns, an empty list). Straight-line generated code (see
        :func:`generate`), ~4x faster than :meth:`pose_jacobian_reference`."""
        return self._pj(q) if jac else self._pose(q)

    @staticmethod
    def from_kernel(k: PoseKernel) -> ScalarKernel:
        n_st = k.n_rot + 1
        tels: list[list[tuple[int, float, float, float]]] = [[] for _ in range(n_st)]
        for i in range(k.tel.shape[0]):
            u = k.u_tel[i]
            tels[int(k.tel_stage[i])].append((int(k.tel[i]), float(u[0]), float(u[1]),
                                              float(u[2])))
        rots = [(int(k.rot[j]), int(k.axis[j]), float(k.flip[j]), float(k.u_rot[j, 0]),
                 float(k.u_rot[j, 1]), float(k.u_rot[j, 2])) for j in range(k.n_rot)]
        return ScalarKernel(
            dof=k.dof,
            stages=[(float(w[0]), float(w[1]), float(w[2])) for w in k.w],
            tels=tels,
            rots=rots,
            sign=[float(x) for x in k.sign],
            offset=[float(x) for x in k.offset],
            base=(float(k.base[0]), float(k.base[1]), float(k.base[2])),
            tool=[[float(x) for x in row] for row in k.tool],
            plan=k.plan,
            jac_sign=[float(x) for x in k.jac_sign],
        )

    def pose_jacobian_reference(self, q: Vec, jac: bool = True
                                ) -> tuple[Vec, list[Vec], list[Vec]]:
        """:meth:`pose_jacobian` by a loop over the stages (the reference of the generated
        code)."""
        th = [q[i] * self.sign[i] + self.offset[i] for i in range(self.dof)]
        # Columns of the cumulative rotation.
        c = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        px, py, pz = self.base
        pts: list[tuple[float, float, float]] = []
        dirs: list[tuple[float, float, float]] = []
        tel_dirs: list[tuple[int, float, float, float]] = []
        rots = self.rots
        nr = len(rots)
        for s in range(nr + 1):
            wx, wy, wz = self.stages[s]
            c0, c1, c2 = c
            if wx != 0.0 or wy != 0.0 or wz != 0.0:
                px += wx * c0[0] + wy * c1[0] + wz * c2[0]
                py += wx * c0[1] + wy * c1[1] + wz * c2[1]
                pz += wx * c0[2] + wy * c1[2] + wz * c2[2]
            for j, ux, uy, uz in self.tels[s]:
                dx = ux * c0[0] + uy * c1[0] + uz * c2[0]
                dy = ux * c0[1] + uy * c1[1] + uz * c2[1]
                dz = ux * c0[2] + uy * c1[2] + uz * c2[2]
                tel_dirs.append((j, dx, dy, dz))
                t = th[j]
                px += t * dx
                py += t * dy
                pz += t * dz
            if s == nr:
                break
            pts.append((px, py, pz))
            j, ax, fl, ux, uy, uz = rots[s]
            a = th[j]
            ca = math.cos(a)
            sa = math.sin(a)
            if ax >= 0:
                d = c[ax]
                dirs.append((fl * d[0], fl * d[1], fl * d[2]))
                if fl < 0:
                    sa = -sa
                i1, i2 = ((1, 2), (2, 0), (0, 1))[ax]
                e1, e2 = c[i1], c[i2]
                c[i1] = [e1[0] * ca + e2[0] * sa, e1[1] * ca + e2[1] * sa, e1[2] * ca + e2[2] * sa]
                c[i2] = [e2[0] * ca - e1[0] * sa, e2[1] * ca - e1[1] * sa, e2[2] * ca - e1[2] * sa]
            else:
                dirs.append((ux * c0[0] + uy * c1[0] + uz * c2[0],
                             ux * c0[1] + uy * c1[1] + uz * c2[1],
                             ux * c0[2] + uy * c1[2] + uz * c2[2]))
                v = 1.0 - ca
                m = ((ux * ux * v + ca, ux * uy * v - uz * sa, ux * uz * v + uy * sa),
                     (uy * ux * v + uz * sa, uy * uy * v + ca, uy * uz * v - ux * sa),
                     (uz * ux * v - uy * sa, uz * uy * v + ux * sa, uz * uz * v + ca))
                c = [[c0[r] * m[0][k] + c1[r] * m[1][k] + c2[r] * m[2][k] for r in range(3)]
                     for k in range(3)]
        tl = self.tool
        c0, c1, c2 = c
        rot = [[c0[r] * tl[0][k] + c1[r] * tl[1][k] + c2[r] * tl[2][k] for k in range(3)]
               for r in range(3)]
        if not jac:
            return [px, py, pz], rot, []
        cols: list[Vec] = [[0.0] * 6 for _ in range(self.dof)]
        for s in range(nr):
            j = rots[s][0]
            dx, dy, dz = dirs[s]
            qx, qy, qz = pts[s]
            rx, ry, rz = px - qx, py - qy, pz - qz
            sg = self.sign[j]
            cols[j] = [sg * (dy * rz - dz * ry), sg * (dz * rx - dx * rz),
                       sg * (dx * ry - dy * rx), sg * dx, sg * dy, sg * dz]
        for j, dx, dy, dz in tel_dirs:
            sg = self.sign[j]
            cols[j] = [sg * dx, sg * dy, sg * dz, 0.0, 0.0, 0.0]
        return [px, py, pz], rot, cols


# ---------------------------------------------------------------------------------------
# Straight-line code: the stages unrolled for one chain into a Python function, with the
# constants folded (zero entries of the rotation dropped, unit ones not multiplied). Same
# arithmetic as :meth:`ScalarKernel.pose_jacobian` up to the order of the additions.
# ---------------------------------------------------------------------------------------

Entry = float | str  # a known constant or the name of a generated variable


class _Emitter:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.n = 0

    def var(self, expr: str) -> str:
        name = f"v{self.n}"
        self.n += 1
        self.lines.append(f"    {name} = {expr}")
        return name

    def lin(self, terms: list[tuple[float, list[Entry]]]) -> Entry:
        """``sum k * prod(factors)``: a constant when every factor is, else a variable."""
        const = 0.0
        parts: list[str] = []
        for k, factors in terms:
            names = []
            for f in factors:
                if isinstance(f, str):
                    names.append(f)
                else:
                    k *= f
            if k == 0.0:
                continue
            if not names:
                const += k
                continue
            prod = "*".join(names)
            parts.append(prod if k == 1.0 else f"-{prod}" if k == -1.0 else f"{k!r}*{prod}")
        if not parts:
            return const
        if const != 0.0:
            parts.append(repr(const))
        if len(parts) == 1 and parts[0].isidentifier():
            return parts[0]
        return self.var(" + ".join(parts))


def _src(x: Entry) -> str:
    return x if isinstance(x, str) else repr(float(x))


def generate(sk: ScalarKernel, jac: bool) -> Callable[[Vec], Any]:
    """Compile ``q -> (p, rot rows[, Jacobian columns])`` for ``sk`` (see the section note).

    Follows :class:`r3kin.ik._kernel._Stage`: the rotation is carried in the basis of the
    last joint, each turn mixes two columns after a constant change of basis (folded to a
    renaming between axis-aligned joints), the joint axis is the basis' third column."""
    em = _Emitter()
    e: list[list[Entry]] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]  # columns
    p: list[Entry] = list(sk.base)
    pts: list[list[Entry]] = []
    dirs: list[list[Entry]] = []
    tel_dirs: list[tuple[int, list[Entry]]] = []

    def theta(j: int) -> str:
        sg, off = sk.sign[j], sk.offset[j]
        expr = f"q[{j}]" if sg == 1.0 else f"-q[{j}]" if sg == -1.0 else f"q[{j}]*{sg!r}"
        return em.var(expr if off == 0.0 else f"{expr} + {off!r}")

    def combine(k: tuple[float, float, float]) -> list[Entry]:
        return [em.lin([(k[0], [e[0][r]]), (k[1], [e[1][r]]), (k[2], [e[2][r]])])
                for r in range(3)]

    for s, st in enumerate(sk.plan):
        if st.w:
            p = [em.lin([(1.0, [p[r]])] + [(wc, [e[c][r]]) for c, wc in st.w])
                 for r in range(3)]
        for j, u in st.tels:
            d = combine(u)
            tel_dirs.append((j, d))
            t = theta(j)
            p = [em.lin([(1.0, [p[r]]), (1.0, [t, d[r]])]) for r in range(3)]
        if st.k is None:
            break
        if st.perm is not None:
            d0, d1, d2 = e[st.perm[0]], e[st.perm[1]], e[st.perm[2]]
        else:
            d0, d1, d2 = (combine(col) for col in st.k)
        pts.append(list(p))
        dirs.append(d2)
        j, _, fl = sk.rots[s][:3]
        a = theta(j)
        ca = em.var(f"_cos({a})")
        sa = em.var(f"_sin({a})" if fl > 0 else f"-_sin({a})")
        e = [[em.lin([(1.0, [ca, d0[r]]), (1.0, [sa, d1[r]])]) for r in range(3)],
             [em.lin([(1.0, [ca, d1[r]]), (-1.0, [sa, d0[r]])]) for r in range(3)],
             d2]
    tool = sk.plan[-1].tool
    assert tool is not None
    rot = [[em.lin([(tool[k][i], [e[i][r]]) for i in range(3)]) for k in range(3)]
           for r in range(3)]
    ret = (f"[{', '.join(map(_src, p))}], "
           f"[{', '.join('[' + ', '.join(map(_src, row)) + ']' for row in rot)}]")
    if jac:
        cols: list[list[Entry]] = [[0.0] * 6 for _ in range(sk.dof)]
        for s in range(len(pts)):
            j = sk.rots[s][0]
            sg = sk.jac_sign[j]
            d = dirs[s]
            r_ = [em.lin([(1.0, [p[i]]), (-1.0, [pts[s][i]])]) for i in range(3)]
            cols[j] = [em.lin([(sg, [d[1], r_[2]]), (-sg, [d[2], r_[1]])]),
                       em.lin([(sg, [d[2], r_[0]]), (-sg, [d[0], r_[2]])]),
                       em.lin([(sg, [d[0], r_[1]]), (-sg, [d[1], r_[0]])]),
                       *(em.lin([(sg, [d[i]])]) for i in range(3))]
        for j, d in tel_dirs:
            sg = sk.sign[j]
            cols[j] = [*(em.lin([(sg, [d[i]])]) for i in range(3)), 0.0, 0.0, 0.0]
        ret += f", [{', '.join('[' + ', '.join(map(_src, col)) + ']' for col in cols)}]"
    else:
        ret += ", []"
    src = "def _f(q):\n" + "\n".join(em.lines) + f"\n    return {ret}\n"
    scope: dict[str, Any] = {"_cos": math.cos, "_sin": math.sin}
    exec(compile(src, f"<r3kin scalar kernel dof={sk.dof}>", "exec"), scope)
    return scope["_f"]
