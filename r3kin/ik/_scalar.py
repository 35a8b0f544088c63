"""Scalar (pure-Python floats) pose + Jacobian of one configuration, for single targets.

The same stages as :class:`r3kin.ik._kernel.PoseKernel`, evaluated with Python floats: for
one configuration this is several times faster than numpy calls on ``(1, ...)`` arrays,
whose per-call overhead dominates at that size. Used by the single-target path of
:mod:`r3kin.ik.numeric`; the batch path keeps the vectorized kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._kernel import PoseKernel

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
        )

    def pose_jacobian(self, q: Vec, jac: bool = True) -> tuple[Vec, list[Vec], list[Vec]]:
        """Position (3,), rotation rows (3, 3) and Jacobian columns (dof, 6) at ``q``
        (``jac=False``: no columns, an empty list)."""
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
