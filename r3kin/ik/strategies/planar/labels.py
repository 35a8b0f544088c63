"""Silhouette labels and branch signatures of parallel-plane configurations (numpy; the
labels are measured in the compiled snap, :func:`.snap_kernel.label_bits`).

A silhouette names the branch a snap took: ``front|back`` (the yaw), the catching arms'
shape (``convex`` / ``concave`` / ``zigzag-a`` / ``zigzag-b``, or ``elbow-up`` /
``elbow-down`` with two catching arms) and ``wrist+|wrist-``. The signature is the vector
of branch signs that semi-automatic keeps.
"""

from __future__ import annotations

import math

import numpy as np

from ....chain import Array
from .structure import PlanarStructure


def _ang(v: Array) -> Array:
    """Planar angle of (x, z) vectors, measured from +z towards +x (rad), (...,)."""
    return np.arctan2(v[..., 0], v[..., 1])


def _rot(phi: Array, v: Array) -> Array:
    """Rotate in-plane vectors ``v`` (..., 2) by ``phi`` (...,): the swivel rotation."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([v[..., 0] * c + v[..., 1] * s, -v[..., 0] * s + v[..., 1] * c], axis=-1)


def link_angles(st: PlanarStructure, theta: Array) -> Array:
    """Absolute swivel angles ``Phi_i`` (N, m) of the parallel arms for NVO values."""
    return np.cumsum(theta[:, st.par_joints] * st.par_sign, axis=1)


def arm_points(st: PlanarStructure, theta: Array) -> Array:
    """In-plane points (N, m + 1, 2): C, then the end of every parallel arm."""
    phis = link_angles(st, theta)
    vecs = _rot(phis, np.broadcast_to(st.links, (theta.shape[0], *st.links.shape)))
    pts = np.concatenate([np.broadcast_to(st.start, (theta.shape[0], 1, 2)), vecs], axis=1)
    return np.cumsum(pts, axis=1)


def wrist_zero(st: PlanarStructure) -> float:
    """The wrist's reference angle of the silhouette signature (rad)."""
    k = float(st.w1 @ st.w2)
    return math.atan2(float(st.p @ np.cross(st.w1, st.w2)),
                      float(st.p @ st.w2) - k * float(st.p @ st.w1))


def signature(st: PlanarStructure, theta: Array) -> Array:
    """Branch signs (N, k) of NVO values: front/back (in-plane x of ``W``), the turn of every
    swivel arm relative to the previous one, and the wrist. ``0`` marks a configuration on a
    singular value (collinear arms, wrist aligned, ``W`` on the yaw plane): "don't care"."""
    phis = link_angles(st, theta)
    nz = np.linalg.norm(st.links, axis=1) > 1e-12
    psi = (phis + _ang(st.links))[:, nz]
    turns = np.sin(np.diff(psi, axis=1))
    wr = np.sin(theta[:, st.w1_joint] - wrist_zero(st))
    x = arm_points(st, theta)[:, -1, 0]
    raw = np.concatenate([x[:, None], turns, wr[:, None]], axis=1)
    return np.where(np.abs(raw) < 1e-9, 0.0, np.sign(raw))


_SHAPE = {(True, True): "convex", (False, False): "concave", (True, False): "zigzag-a",
          (False, True): "zigzag-b"}


def label_table(n_catch: int) -> list[str]:
    """Silhouette labels indexed by the bits of :func:`.snap_kernel.label_bits`."""
    out = []
    for bits in range(16):
        sd, sg = bool(bits & 2), bool(bits & 1)
        shape = ("elbow-up" if sd else "elbow-down") if n_catch == 2 else _SHAPE[sd, sg]
        out.append(f"{'front' if bits & 8 else 'back'}/{shape}/"
                   f"{'wrist+' if bits & 4 else 'wrist-'}")
    return out
