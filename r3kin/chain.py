"""The compiled chain: an :class:`~r3kin.table.NvoTable` as SI arrays for the kernels.

Pure numpy, no I/O. Built once per robot; read-only afterwards.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass
from functools import wraps
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from .table import NvoTable

Array = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class Chain:
    """SI arrays of a chain. ``n`` rows, ``dof`` joints, ``n + 1`` kink points.

    Attributes
    ----------
    u : (n, 3) home unit directions (normalised from the declared NVO entries).
    length : (n,) home lengths in metres.
    rot_joint : (n,) index of the joint turning each row, -1 for none.
    tel_joint : (n,) index of the joint extending each row, -1 for none.
    sign : (dof,) +1 or -1: NVO value = sign * q + offset.
    offset : (dof,) offsets in rad (rotary) or m (telescope).
    is_rotary : (dof,) True for rotary joints, False for telescope joints.
    joint_row : (dof,) row each joint drives.
    base : (3,) position of point A in metres.
    tool : (3, 3) TCP rotation at mechanical zero (columns: TCP axes in the CCR).
    frame_point, frame_row : (n_frames,) kink point and last row each named frame follows.
    frame_rot : (n_frames, 3, 3) home rotation of each named frame.
    """

    u: Array
    length: Array
    rot_joint: IntArray
    tel_joint: IntArray
    sign: Array
    offset: Array
    is_rotary: NDArray[np.bool_]
    joint_row: IntArray
    base: Array
    tool: Array
    frame_point: IntArray
    frame_row: IntArray
    frame_rot: Array

    @property
    def n_rows(self) -> int:
        return int(self.u.shape[0])

    @property
    def dof(self) -> int:
        return int(self.sign.shape[0])

    def joint_values(self, q: Array) -> Array:
        """NVO joint values ``sign * q + offset`` for source values ``q`` (..., dof)."""
        return q * self.sign + self.offset


def orthonormalize(m: Array) -> Array:
    """Nearest rotation to ``m`` (3, 3); returned unchanged when already orthonormal."""
    if np.max(np.abs(m.T @ m - np.eye(3))) < 1e-15 and np.linalg.det(m) > 0:
        return m
    u, _, vt = np.linalg.svd(m)
    r = u @ vt
    if np.linalg.det(r) < 0:  # cannot happen for a validated right-handed table
        u[:, -1] *= -1
        r = u @ vt
    return np.asarray(r, dtype=float)


def _unit(v: tuple[float, ...]) -> Array:
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a))
    return a if n == 1.0 else a / n


def compile_chain(table: NvoTable) -> Chain:
    """Convert a validated table to SI arrays (lengths in m, angles in rad)."""
    units = table.units
    n = table.n_rows
    u = np.array([_unit(r.nvo) for r in table.rows]).reshape(n, 3)
    length = np.array([r.length for r in table.rows], dtype=float) * units.length_scale
    rot_joint = np.full(n, -1, dtype=np.intp)
    tel_joint = np.full(n, -1, dtype=np.intp)
    sign: list[float] = []
    offset: list[float] = []
    is_rotary: list[bool] = []
    joint_row: list[int] = []
    j = 0
    for k, row in enumerate(table.rows):
        for spec in sorted(row.joints, key=lambda s: 0 if s.kind == "rotary" else 1):
            if spec.kind == "rotary":
                rot_joint[k] = j
            else:
                tel_joint[k] = j
            sign.append(float(spec.sign))
            offset.append(spec.offset * units.joint_scale(spec.kind))
            is_rotary.append(spec.kind == "rotary")
            joint_row.append(k)
            j += 1
    tool = orthonormalize(np.array(table.tool_axes, dtype=float).T)
    frames = table.frames
    frame_rot = np.array(
        [orthonormalize(np.array(f.axes, dtype=float).T) for f in frames]
    ).reshape(len(frames), 3, 3)
    return Chain(
        u=u,
        length=length,
        rot_joint=rot_joint,
        tel_joint=tel_joint,
        sign=np.array(sign, dtype=float),
        offset=np.array(offset, dtype=float),
        is_rotary=np.array(is_rotary, dtype=bool),
        joint_row=np.array(joint_row, dtype=np.intp),
        base=np.array(table.base, dtype=float) * units.length_scale,
        tool=tool,
        frame_point=np.array([f.point for f in frames], dtype=np.intp),
        frame_row=np.array([f.after_row for f in frames], dtype=np.intp),
        frame_rot=frame_rot,
    )


T = TypeVar("T")


def per_chain(fn: Callable[[Any], T]) -> Callable[[Any], T]:
    """Memoise ``fn(x)`` per :class:`Chain`, for ``x`` a chain or anything with ``.chain``
    (a Robot). Entries are weak: they go with the chain. For derived data that solvers
    build once per robot (structure detection, compiled kernels)."""
    cache: weakref.WeakKeyDictionary[Chain, T] = weakref.WeakKeyDictionary()

    @wraps(fn)
    def cached(x: Any) -> T:
        chain = x if isinstance(x, Chain) else x.chain
        try:
            return cache[chain]
        except KeyError:
            value = cache[chain] = fn(x)
            return value

    return cached
