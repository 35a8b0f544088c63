"""``Robot``: the public face of an NVO table — SI units, argument checks, batches.

The kernels live in :mod:`r3kin.kernels` (called through :mod:`r3kin.kinematics`); this
class validates arguments once and reshapes batches (the kernels map source joint values
to NVO values: sign, offset, couplings). Everything is in the one frame, the CCR: there is
no ``frame=`` argument anywhere. IK lives in :mod:`r3kin.ik`, which sees a robot only
through :class:`r3kin.ik.model.RobotModel` and never imports this module (so this module
imports it at the top, without a cycle).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kinematics
from .chain import Array, Chain, compile_chain
from .ik import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    IKResult,
    IKSolutions,
    IKSolutionSet,
    solve,
    solve_all,
    solve_all_batch,
)
from .ik.dispatch import quick_ik, solve_general
from .ik.solutions import quick_all, solve_all_general
from .table import NvoTable

if TYPE_CHECKING:
    from .ik.path import Motion


_F64 = np.dtype(np.float64)
_ND = np.ndarray
_empty = np.empty


class Robot:
    """A serial chain described by an :class:`~r3kin.table.NvoTable`.

    Joint values ``q`` are the source's own (URDF / DH / table joint values), in SI:
    radians for rotary joints, metres for telescope joints, ordered as :attr:`joint_names`.
    Every method takes ``q`` of shape ``(dof,)`` or a batch ``(..., dof)`` and returns arrays
    with the same leading shape.
    """

    def __init__(self, table: NvoTable, *, path: str | os.PathLike[str] | None = None) -> None:
        self.table = table
        self.path = None if path is None else os.fspath(path)
        self.chain: Chain = compile_chain(table)
        self._dof = self.chain.dof

    # -- description -------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.table.name

    @property
    def dof(self) -> int:
        """Number of free joints (coupled ones are not counted)."""
        return self.chain.dof

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The free joints, the order of ``q`` (coupled joints: :attr:`coupled_joints`)."""
        return self.table.joint_names

    @property
    def coupled_joints(self) -> tuple[str, ...]:
        """Names of the coupled (mimic) joints: not in ``q``, they follow their drivers."""
        return tuple(j.name for j in self.table.coupled_joints)

    def coupled_values(self, q: ArrayLike) -> Array:
        """Source values ``(..., n_coupled)`` (SI) of :attr:`coupled_joints` for ``q``
        ``(..., dof)``: ``multiplier * q_driver + offset``."""
        from .coupling import resolve, values

        return values(self.chain.workspace.get(("coupling",), lambda: resolve(self.table)),
                      np.asarray(q, dtype=float))

    @property
    def point_names(self) -> tuple[str, ...]:
        """Kink point labels ``A``, ``B``, ...; the last one is the TCP."""
        return self.table.point_names

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Named frames carried by the table (e.g. URDF link frames)."""
        return tuple(f.name for f in self.table.frames)

    @cached_property
    def limits(self) -> Array:
        """Joint limits ``(dof, 2)`` in SI (rad, m); ``-inf``/``inf`` for unlimited joints."""
        out = np.empty((self.dof, 2))
        for i, j in enumerate(self.table.joints):
            scale = self.table.units.joint_scale(j.kind)
            out[i] = (-np.inf, np.inf) if j.limits is None else np.array(j.limits) * scale
        out.setflags(write=False)
        return out

    @cached_property
    def is_rotary(self) -> NDArray[np.bool_]:
        """``(dof,)`` True for rotary joints, False for telescope joints."""
        return self.chain.is_rotary

    @cached_property
    def extent(self) -> float:
        """A length scale (m) of the arm: the sum of home lengths plus the largest finite
        telescope strokes (unlimited strokes count 0; see :attr:`reach` for the bound)."""
        total = float(np.sum(self.chain.length))
        for i in range(self.dof):
            if not self.chain.is_rotary[i]:
                lo, hi = self.limits[i]
                stroke = max(abs(lo), abs(hi)) if np.isfinite([lo, hi]).all() else 0.0
                total += stroke
        from .coupling import resolve

        for c in resolve(self.table).values():  # coupled strokes over the driver's range
            lo, hi = self.limits[c.driver]
            if c.kind == "telescope" and np.isfinite([lo, hi]).all():
                total += max(abs(c.multiplier * lo + c.offset), abs(c.multiplier * hi + c.offset))
        return total

    @cached_property
    def reach(self) -> float:
        """Upper bound (m) of the distance from A to the TCP: :attr:`extent`, or ``inf``
        when a telescope joint's stroke is unlimited (its limits omitted)."""
        for i in range(self.dof):
            if not self.chain.is_rotary[i] and not np.isfinite(self.limits[i]).all():
                return float("inf")
        return self.extent

    def __repr__(self) -> str:
        src = f" from {self.path}" if self.path else ""
        name = self.name or "unnamed"
        return f"<Robot {name!r}: {self.dof} joints, {self.table.n_rows} rows{src}>"

    # -- argument handling -------------------------------------------------------------
    def _q(self, q: ArrayLike, check_limits: bool = False) -> tuple[Array, tuple[int, ...]]:
        """``q`` as a flat C-contiguous float64 batch ``(M, dof)`` and its leading shape.
        Finiteness is checked by the kernels as they run (one pass), or here first when
        the limits are to be checked."""
        if type(q) is np.ndarray and (q.dtype is _F64 or q.dtype == _F64):
            arr = q
        else:
            arr = np.asarray(q)
            if arr.dtype != np.float64:
                if arr.dtype.kind == "c":
                    raise ValueError(f"Expected real `q` (rad, m), got complex values "
                                     f"(dtype {arr.dtype}); pass q.real if that is meant")
                arr = np.asarray(arr, dtype=float)
        shape = arr.shape
        dof = self._dof
        if not shape or shape[-1] != dof:
            raise ValueError(
                f"Expected `q` to have shape (..., {self.dof}) for {self.dof} joints "
                f"{list(self.joint_names)}, got {shape}"
            )
        if check_limits:
            kinematics.raise_not_finite(arr)
            self.check_limits(arr)
        if len(shape) == 1:
            flat, lead = arr.reshape(1, dof), ()
        else:
            lead = shape[:-1]
            m = 1
            for d in lead:
                m *= d
            flat = arr.reshape(m, dof)
        if not flat.flags.c_contiguous:
            flat = np.ascontiguousarray(flat)
        return flat, lead

    def within_limits(self, q: ArrayLike, *, tol: float = 0.0) -> Array:
        """Boolean ``(...)``: every joint of ``q`` inside its limits (widened by ``tol``)."""
        arr = np.asarray(q, dtype=float)
        lo, hi = self.limits[:, 0] - tol, self.limits[:, 1] + tol
        return np.all((arr >= lo) & (arr <= hi), axis=-1)

    def check_limits(self, q: ArrayLike) -> None:
        """Raise ``ValueError`` naming the first joint of ``q`` outside its limits."""
        arr = np.asarray(q, dtype=float)
        arr = arr.reshape(int(np.prod(arr.shape[:-1])), self.dof)
        bad = (arr < self.limits[:, 0]) | (arr > self.limits[:, 1])
        if np.any(bad):
            sample, joint = np.argwhere(bad)[0]
            lo, hi = (float(v) for v in self.limits[joint])
            raise ValueError(
                f"joint {self.joint_names[joint]!r} = {float(arr[sample, joint])!r} is outside "
                f"its limits [{lo!r}, {hi!r}]"
                + (f" (sample {int(sample)})" if arr.shape[0] > 1 else "")
            )

    # -- kinematics --------------------------------------------------------------------
    def fk(self, q: ArrayLike, *, check_limits: bool = False) -> Array:
        """TCP pose in the CCR: ``(4, 4)`` for ``q`` (dof,), ``(..., 4, 4)`` for a batch."""
        if type(q) is _ND and (q.dtype is _F64 or q.dtype == _F64) and q.ndim == 1:
            # one float64 configuration: the compiled kernel checks its size, finiteness
            # and (check_limits) limits; on a non-zero status the general path below
            # raises the ValueError that names what was expected
            out = _empty((4, 4))
            if check_limits:
                status = kinematics.tcp_one_limited(q, self.chain.model, self.limits, out)
            else:
                status = kinematics.tcp_one(q, self.chain.model, out)
            if not status:
                return out
            if status == 2:
                kinematics.raise_not_finite(q)
        flat, lead = self._q(q, check_limits)
        out = kinematics.tcp(self.chain, flat)
        return out[0] if not lead else out.reshape(*lead, 4, 4)

    def forward(self, q: ArrayLike, *, check_limits: bool = False) -> kinematics.ForwardResult:
        """Every kink point, cumulative rotation and row direction, with ``q``'s leading
        shape like every method: ``points`` ``(..., n + 1, 3)``, ``rotations``
        ``(..., n + 1, 3, 3)``, ``directions`` ``(..., n, 3)`` (no leading axis for one
        ``q`` of shape ``(dof,)``)."""
        flat, lead = self._q(q, check_limits)
        fwd = kinematics.forward(self.chain, flat)
        return kinematics.ForwardResult(fwd.points.reshape(*lead, *fwd.points.shape[1:]),
                                        fwd.rotations.reshape(*lead, *fwd.rotations.shape[1:]),
                                        fwd.directions.reshape(*lead,
                                                               *fwd.directions.shape[1:]))

    def points(self, q: ArrayLike, *, check_limits: bool = False) -> Array:
        """Kink points A, B, ... ``(n_points, 3)`` (m) or ``(..., n_points, 3)``."""
        flat, lead = self._q(q, check_limits)
        return kinematics.points(self.chain, flat).reshape(*lead, self.table.n_rows + 1, 3)

    def frames(self, q: ArrayLike, *, check_limits: bool = False) -> Array:
        """Poses of the named frames ``(n_frames, 4, 4)`` or ``(..., n_frames, 4, 4)``."""
        flat, lead = self._q(q, check_limits)
        fwd = kinematics.forward(self.chain, flat)
        return kinematics.frame_poses(self.chain, fwd).reshape(*lead, len(self.frame_names), 4, 4)

    def jacobian(self, q: ArrayLike, *, check_limits: bool = False) -> Array:
        """Geometric TCP Jacobian ``(6, dof)`` or ``(..., 6, dof)`` in the CCR.

        Rows are (linear velocity in m/s; angular velocity in rad/s) of the TCP point (the
        last kink point) per unit rate of each source joint value.
        """
        flat, lead = self._q(q, check_limits)
        return kinematics.jacobian(self.chain, flat).reshape(*lead, 6, self.dof)

    # -- conveniences ------------------------------------------------------------------
    def zero(self) -> Array:
        """The source joint values of mechanical zero: ``q`` with ``sign * q + offset = 0``."""
        return -self.chain.offset * self.chain.sign

    def to_si(self, values: Sequence[float] | ArrayLike) -> Array:
        """Joint values ``(dof,)`` or ``(..., dof)`` in the table's declared units (deg/mm,
        ...) -> SI (rad/m)."""
        return self._unit_values(values, "values") * self._unit_scale

    def from_si(self, q: ArrayLike) -> Array:
        """Joint values in SI ``(dof,)`` or ``(..., dof)`` -> the table's declared units."""
        return self._unit_values(q, "q") / self._unit_scale

    @cached_property
    def _unit_scale(self) -> Array:
        return np.array([self.table.units.joint_scale(j.kind) for j in self.table.joints])

    def _unit_values(self, values: Any, what: str) -> Array:
        arr = np.asarray(values)
        if arr.dtype.kind == "c":
            raise ValueError(f"Expected real `{what}`, got complex values")
        arr = np.asarray(arr, dtype=float)
        if arr.ndim == 0 or arr.shape[-1] != self.dof:
            raise ValueError(f"Expected `{what}` to have shape (..., {self.dof}) for "
                             f"{self.dof} joints {list(self.joint_names)}, got {arr.shape}")
        return arr

    # The common keywords are named (typed Any, as the options a caller passes in one
    # ``**dict``; dispatch checks them): the calls below need no ``**``.
    def ik(self, target: ArrayLike, *, strategy: Any = None,
           position_tol: Any = DEFAULT_POSITION_TOL,
           orientation_tol: Any = DEFAULT_ORIENTATION_TOL, **options: Any) -> IKResult:
        """Inverse kinematics for a pose ``(4, 4)`` or a batch ``(N, 4, 4)`` in the CCR.

        Keyword options: ``q0``, ``strategy`` (a :class:`~r3kin.ik.StrategyName` or its
        string; see ``r3kin.ik.STRATEGIES``), ``mode`` (``"pose"``, ``"position"``,
        ``"position+yaw"``), ``position_tol`` (m), ``orientation_tol`` (rad), and the
        strategy's own declared options (``r3kin.ik.STRATEGIES[name].options``; anything
        else raises ``TypeError`` naming the valid ones). ``success`` is measured by FK and
        the joint limits after the solve; unreachable targets return ``success=False`` with
        the closest ``q`` and a ``reason``, never an exception. ``strategy`` of the result
        is the solver that produced ``q`` (``info["requested"]`` when that differs).
        """
        # without ``**`` when there is nothing else: the cheaper call (~1 us of the
        # single-target quick path)
        if options:
            return solve(self, target, strategy=strategy, position_tol=position_tol,
                         orientation_tol=orientation_tol, **options)
        # one C-contiguous float pose: the strategy's quick path, if any
        got = quick_ik(self, target, None, strategy, position_tol, orientation_tol)
        if got is not None:
            return got
        return solve_general(self, target, None, strategy, "pose", position_tol,
                             orientation_tol, {})

    def ik_all(self, target: ArrayLike, *, strategy: Any = None,
               position_tol: Any = DEFAULT_POSITION_TOL,
               orientation_tol: Any = DEFAULT_ORIENTATION_TOL,
               **options: Any) -> IKSolutionSet | IKSolutions:
        """Every IK solution, each FK-checked and labelled by its silhouette; options as for
        :meth:`ik` plus the strategy's ``all_options``. The return type follows the target:

        * one pose ``(4, 4)`` -> one :class:`~r3kin.ik.result.IKSolutionSet`, the distinct
          solutions as arrays (``q`` ``(k, dof)``, ``success``, ``within_limits``, the
          errors ``(k,)``, ``labels``) and an immutable sequence of
          :class:`~r3kin.ik.result.IKResult` (``len(sols)``, ``sols[0].q``,
          ``for s in sols``; solutions outside the limits with ``success=False``; empty,
          and equal to ``[]``, when none is found);
        * a batch ``(N, 4, 4)`` -> one :class:`~r3kin.ik.result.IKSolutions` with ``q``
          ``(N, S, dof)`` in ``S`` slots (one per silhouette, ``labels``), masks ``valid``
          (converged, FK-checked, duplicates masked), ``within_limits`` and ``success``,
          and the errors ``(N, S)``; vectorized over the targets (strategies with
          ``all_batch``, e.g. ``analytic``; others raise ``ValueError``);
          ``solution_set(i)`` gives target ``i``'s as an ``IKSolutionSet``.
        """
        if not options:  # one C-contiguous float pose: the strategy's quick_all, if any
            got = quick_all(self, target, strategy, position_tol, orientation_tol)
            if got is not None:
                return got
        if (target.ndim if type(target) is _ND else np.ndim(target)) == 3:
            return solve_all_batch(self, target, strategy=strategy, position_tol=position_tol,
                                   orientation_tol=orientation_tol, **options)
        if options:  # as in ik: the keywords by name
            return solve_all(self, target, strategy=strategy, position_tol=position_tol,
                             orientation_tol=orientation_tol, **options)
        return solve_all_general(self, target, None, strategy, "pose", position_tol,
                                 orientation_tol, {})

    def follow(self, poses: ArrayLike, **options: Any) -> Motion:
        """Joint trajectory through ``poses`` ``(N, 4, 4)`` with one strategy, each step
        from the previous one; see :func:`r3kin.ik.path.follow` (options ``strategy``,
        ``q0``, ``mode`` and the strategy's own)."""
        from .ik.path import follow

        return follow(self, poses, **options)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the table to ``path`` (TOML, exact round trip)."""
        from .tablefile import save_table

        save_table(self.table, path)

    def to_urdf(self, path: str | os.PathLike[str]) -> None:
        """Write the chain as a URDF to ``path`` (see :mod:`r3kin.urdf_export`; atomic)."""
        from .urdf_export import save_urdf

        save_urdf(self, path)


def load(path_or_name: str | os.PathLike[str]) -> Robot:
    """Load a robot from a table file, or a bundled robot by name (see :func:`robots`)."""
    from .catalog import resolve
    from .tablefile import load_table

    path = resolve(path_or_name)
    return Robot(load_table(path), path=path)
