"""The compiled chain: an :class:`~r3kin.table.NvoTable` as SI arrays for the kernels.

Pure numpy, no I/O. Built once per robot; read-only afterwards.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, wraps
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from .coupling import resolve as resolve_couplings
from .table import NvoTable

Array = NDArray[np.float64]
T = TypeVar("T")
IntArray = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class Chain:
    """SI arrays of a chain. ``n`` rows, ``dof`` joints, ``n + 1`` kink points.

    Attributes
    ----------
    u : (n, 3) home unit directions (normalised from the declared NVO entries).
    length : (n,) home lengths in metres.
    rot_joint : (n,) index of the joint turning each row, -1 for none (a coupled row: its
        free driver's index; see :func:`r3kin.coupling.coupled_rows`).
    tel_joint : (n,) index of the joint extending each row, -1 for none (likewise).
    sign : (dof,) +1 or -1: NVO value = sign * q + offset.
    offset : (dof,) offsets in rad (rotary) or m (telescope).
    is_rotary : (dof,) True for rotary joints, False for telescope joints.
    joint_row : (dof,) row each joint drives (-1: a table driver, which drives coupled rows
        only).
    base : (3,) position of point A in metres.
    tool : (3, 3) TCP rotation at mechanical zero (columns: TCP axes in the CCR).
    frame_point, frame_row : (n_frames,) kink point and last row each named frame follows.
    frame_rot : (n_frames, 3, 3) home rotation of each named frame.
    model : (n + 4, 10) the kernels' view (see :mod:`r3kin.kernels.fk`): per row the home
        direction, length and the row-driven joint map (``rot_mul, rot_off, tel_mul,
        tel_off, rot_drv, tel_drv``); then point A with ``dof`` (column 3) and the tool
        rotation.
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
    model: Array

    @cached_property
    def workspace(self) -> Workspace:
        """What is built once per chain (seed libraries, solver setups, structure
        detections): see :class:`Workspace`."""
        return Workspace()

    @property
    def n_rows(self) -> int:
        return int(self.u.shape[0])

    @property
    def dof(self) -> int:
        return int(self.sign.shape[0])

    @property
    def row_map(self) -> Array:
        """(n, 4) the row-driven joint map ``rot_mul, rot_off, tel_mul, tel_off``: row k
        turns by ``rot_mul[k] * q[rot_joint[k]] + rot_off[k]`` (likewise extends)."""
        return self.model[: self.n_rows, 4:8]

    def joint_values(self, q: Array) -> Array:
        """NVO joint values ``sign * q + offset`` for source values ``q`` (..., dof)."""
        return q * self.sign + self.offset


class Workspace:
    """Per-chain data built once and reused (Pinocchio's Model/Data split: the
    :class:`Chain` is the model, this is its data). Lives and dies with its chain.

    ``get(key, factory)`` returns the entry ``key``, building it with ``factory()`` on first
    use. Keys are tuples starting with the owner's name (``("numeric.library", 4096)``).
    """

    def __init__(self) -> None:
        self._entries: dict[Any, Any] = {}
        #: ``peek(key)``: the entry ``key`` or ``KeyError`` — one C-level dict look-up, for
        #: the hot paths (``get`` builds its factory first).
        self.peek: Callable[[Any], Any] = self._entries.__getitem__

    def get(self, key: Any, factory: Callable[[], T]) -> T:
        try:
            value: T = self._entries[key]
        except KeyError:
            value = self._entries[key] = factory()
        return value

    def keys(self) -> list[Any]:
        """The entries built so far."""
        return list(self._entries)

    def __reduce__(self) -> tuple[Any, ...]:
        """A pickled or copied workspace comes back empty, rebuilt on use: its entries
        belong to this process (compiled solvers' addresses, among others)."""
        return (Workspace, ())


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
    """Convert a validated table to SI arrays (lengths in m, angles in rad).

    A coupled (mimic) row is mapped onto its free driver's index: ``rot_joint`` /
    ``tel_joint`` name the driver, and the model's multiplier and offset are the row's
    ``sign * (multiplier * q_driver + offset) + row offset`` (SI, see :mod:`r3kin.coupling`).
    """
    units = table.units
    n = table.n_rows
    u = np.array([_unit(r.nvo) for r in table.rows]).reshape(n, 3)
    length = np.array([r.length for r in table.rows], dtype=float) * units.length_scale
    rot_joint = np.full(n, -1, dtype=np.intp)
    tel_joint = np.full(n, -1, dtype=np.intp)
    row_map = np.zeros((n, 4))  # rot_mul, rot_off, tel_mul, tel_off
    sign: list[float] = []
    offset: list[float] = []
    is_rotary: list[bool] = []
    joint_row: list[int] = []
    couplings = resolve_couplings(table)
    j = 0
    for k, row in enumerate(table.rows):
        for spec in sorted(row.joints, key=lambda s: 0 if s.kind == "rotary" else 1):
            col = 0 if spec.kind == "rotary" else 2
            off = spec.offset * units.joint_scale(spec.kind)
            if spec.mimic is None:
                idx, mul = j, float(spec.sign)
                sign.append(float(spec.sign))
                offset.append(off)
                is_rotary.append(spec.kind == "rotary")
                joint_row.append(k)
                j += 1
            else:
                c = couplings[spec.name]
                idx, mul, off = c.driver, spec.sign * c.multiplier, spec.sign * c.offset + off
            (rot_joint if spec.kind == "rotary" else tel_joint)[k] = idx
            row_map[k, col:col + 2] = mul, off
    for spec in table.drivers:  # free joints driving coupled rows only (no row: -1)
        sign.append(1.0)
        offset.append(0.0)
        is_rotary.append(spec.kind == "rotary")
        joint_row.append(-1)
    tool = orthonormalize(np.array(table.tool_axes, dtype=float).T)
    frames = table.frames
    frame_rot = np.array(
        [orthonormalize(np.array(f.axes, dtype=float).T) for f in frames]
    ).reshape(len(frames), 3, 3)
    sign_a = np.array(sign, dtype=float)
    offset_a = np.array(offset, dtype=float)
    model = np.zeros((n + 4, 10))
    model[:n, :3] = u
    model[:n, 3] = length
    model[:n, 4:8] = row_map
    model[:n, 8] = rot_joint
    model[:n, 9] = tel_joint
    model[n, :3] = np.array(table.base, dtype=float) * units.length_scale
    model[n, 3] = len(sign)
    model[n + 1:, :3] = tool
    return Chain(
        u=u,
        length=length,
        rot_joint=rot_joint,
        tel_joint=tel_joint,
        sign=sign_a,
        offset=offset_a,
        is_rotary=np.array(is_rotary, dtype=bool),
        joint_row=np.array(joint_row, dtype=np.intp),
        base=np.array(table.base, dtype=float) * units.length_scale,
        tool=tool,
        frame_point=np.array([f.point for f in frames], dtype=np.intp),
        frame_row=np.array([f.after_row for f in frames], dtype=np.intp),
        frame_rot=frame_rot,
        model=model,
    )



def per_chain(fn: Callable[[Any], T]) -> Callable[[Any], T]:
    """Memoise ``fn(x)`` in the chain's :class:`Workspace`, for ``x`` a chain or anything
    with ``.chain`` (a Robot). For derived data that solvers build once per robot
    (structure detection, solver setups)."""
    key = (fn.__module__, fn.__qualname__)

    @wraps(fn)
    def cached(x: Any) -> T:
        chain = x if isinstance(x, Chain) else x.chain
        try:  # the common call: one dict look-up (no closure built)
            return chain.workspace.peek(key)
        except KeyError:
            return chain.workspace.get(key, lambda: fn(x))

    return cached
