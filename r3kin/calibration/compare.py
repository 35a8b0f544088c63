"""``compare``: one robot description against another, or against measurements.

B's joints are mapped onto A's (by name, then by order, or explicitly), A's random
configurations drive both, and the residuals are measured per kink point (when both tables
have the same rows), per named frame both carry, and at the TCP. ``fit`` fits constant
transforms (``base``, ``tool``), joint zero ``offsets`` and joint ``signs`` of A to B first.
Pure numpy, no I/O.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..robot import Robot
from ..rotation import Array
from ..table import point_label, segment_label
from .fit import CalibrationResult, Change, calibrate
from .identify import Held
from .model import Model
from .plan import random_configurations
from .rigid import log_so3, pose
from .solver import Measurements

FIT_CHOICES = ("base", "tool", "offsets", "signs")


@dataclass(frozen=True)
class JointPair:
    """B's joint ``b`` is driven by A's joint ``a`` times ``sign``."""

    a: str
    b: str
    sign: int = 1


@dataclass(frozen=True)
class Item:
    """Residuals of one compared point, frame or the TCP over the configurations.

    position (K,) m; rotation (K,) rad or None (points); note says where it sits.
    """

    name: str
    kind: str
    position: Array
    rotation: Array | None = None
    note: str = ""

    def max_position(self) -> float:
        return float(np.max(self.position)) if len(self.position) else 0.0

    def max_rotation(self) -> float:
        return float(np.max(self.rotation)) if self.rotation is not None else 0.0

    def rms_position(self) -> float:
        return float(np.sqrt(np.mean(self.position**2)))

    def rms_rotation(self) -> float:
        return 0.0 if self.rotation is None else float(np.sqrt(np.mean(self.rotation**2)))

    def worst(self) -> int:
        """Index of the configuration with the largest residual (position first)."""
        return int(np.argmax(self.position))

    def passed(self, pos_tol: float, rot_tol: float) -> bool:
        return self.max_position() <= pos_tol and self.max_rotation() <= rot_tol


@dataclass
class Comparison:
    """What :func:`compare` found; ``q`` (K, dof) are A's configurations (SI)."""

    a: str
    b: str
    items: list[Item]
    q: Array
    joints: list[JointPair]
    fit: tuple[str, ...]
    pos_tol: float
    rot_tol: float
    seconds: float
    fitted: tuple[Change, ...] = ()
    held: tuple[Held, ...] = ()
    a_units: tuple[str, str] = ("m", "rad")
    notes: list[str] = field(default_factory=list)
    calibration: CalibrationResult | None = None

    @property
    def passed(self) -> bool:
        return all(i.passed(self.pos_tol, self.rot_tol) for i in self.items)

    @property
    def first_failure(self) -> Item | None:
        """The first failing item in chain order (points, frames, then the TCP)."""
        return next((i for i in self.items if not i.passed(self.pos_tol, self.rot_tol)), None)

    @property
    def tcp(self) -> Item:
        return self.items[-1]


def parse_map(text: str | None) -> dict[str, tuple[str, int]]:
    """``"a1=b1,a2=-b2"`` -> ``{"a1": ("b1", 1), "a2": ("b2", -1)}`` (``-``: flipped)."""
    out: dict[str, tuple[str, int]] = {}
    if not text:
        return out
    for part in text.split(","):
        if not part.strip():
            continue
        if "=" not in part:
            raise InputError(f"--map entry {part!r}: expected A_JOINT=B_JOINT")
        a, b = (s.strip() for s in part.split("=", 1))
        sign = -1 if b.startswith("-") else 1
        b = b.lstrip("-").strip()
        if not a or not b:
            raise InputError(f"--map entry {part!r}: expected A_JOINT=B_JOINT")
        out[a] = (b, sign)
    return out


def map_joints(a: Robot, b: Robot,
               explicit: Mapping[str, tuple[str, int]] | None = None) -> list[JointPair]:
    """B's joints in A's terms: ``explicit`` first, then equal names, then the order."""
    if a.dof != b.dof:
        raise InputError(f"A has {a.dof} joints, B has {b.dof}: they cannot be compared")
    explicit = dict(explicit or {})
    pairs: dict[str, JointPair] = {}
    for an, (bn, sign) in explicit.items():
        if an not in a.joint_names:
            raise InputError(f"--map: A has no joint {an!r} (joints: {', '.join(a.joint_names)})")
        if bn not in b.joint_names:
            raise InputError(f"--map: B has no joint {bn!r} (joints: {', '.join(b.joint_names)})")
        if any(p.b == bn for p in pairs.values()):
            raise InputError(f"--map: B's joint {bn!r} is mapped twice")
        pairs[an] = JointPair(an, bn, sign)
    used_b = {p.b for p in pairs.values()}
    for an in a.joint_names:
        if an not in pairs and an in b.joint_names and an not in used_b:
            pairs[an] = JointPair(an, an)
            used_b.add(an)
    rest_a = [n for n in a.joint_names if n not in pairs]
    rest_b = [n for n in b.joint_names if n not in used_b]
    for an, bn in zip(rest_a, rest_b):
        pairs[an] = JointPair(an, bn)
    kinds_a = {j.name: j.kind for j in a.table.joints}
    kinds_b = {j.name: j.kind for j in b.table.joints}
    for p in pairs.values():
        if kinds_a[p.a] != kinds_b[p.b]:
            raise InputError(f"joint {p.a!r} of A is {kinds_a[p.a]} but {p.b!r} of B is "
                             f"{kinds_b[p.b]}; map them differently (--map)")
    return [pairs[n] for n in a.joint_names]


def _b_configs(a: Robot, b: Robot, pairs: Sequence[JointPair], q: Array) -> Array:
    qb = np.zeros_like(q)
    for i, p in enumerate(pairs):
        qb[:, b.joint_names.index(p.b)] = p.sign * q[:, i]
    return qb


def _pose_errors(pred: Array, ref: Array) -> tuple[Array, Array]:
    pos = np.linalg.norm(pred[:, :3, 3] - ref[:, :3, 3], axis=1)
    rot = np.linalg.norm(log_so3(ref[:, :3, :3] @ np.swapaxes(pred[:, :3, :3], -1, -2)),
                         axis=1)
    return pos, rot


def compare(a: Robot, b: Robot | Measurements, *, fit: Sequence[str] = (),
            joint_map: Mapping[str, tuple[str, int]] | None = None, samples: int = 1000,
            seed: int = 0, pos_tol: float = 1e-9, rot_tol: float = 1e-9,
            fit_samples: int = 200, a_name: str = "A", b_name: str = "B") -> Comparison:
    """Compare robot ``a`` with robot ``b`` (or with measurements of ``a``'s joints).

    fit : any of ``base``, ``tool``, ``offsets``, ``signs`` (fitted on the first
        ``fit_samples`` configurations, judged on all ``samples``).
    joint_map : A's joint -> (B's joint, sign), see :func:`parse_map`.
    pos_tol, rot_tol : m, rad: the verdict's limits for every item.
    """
    t0 = time.perf_counter()
    for f in fit:
        if f not in FIT_CHOICES:
            raise InputError(f"unknown --fit entry {f!r}; expected a subset of "
                             f"{', '.join(FIT_CHOICES)}")
    if samples < 1:
        raise InputError("samples must be >= 1")
    groups = tuple(g for g in ("base", "tool", "offsets") if g in fit)
    if isinstance(b, Measurements):
        if "signs" in fit:
            raise InputError("joint signs cannot be fitted against measurements (the file "
                             "gives A's own joint values)")
        return _against_measurements(a, b, groups, pos_tol, rot_tol, a_name, b_name, t0)
    pairs = map_joints(a, b, joint_map)
    q = random_configurations(a, samples, seed)
    q[0] = a.zero()
    q_fit = q[: max(1, min(fit_samples, samples))]
    notes: list[str] = []
    if "signs" in fit:
        pairs = _fit_signs(a, b, pairs, q_fit, groups)
    model = Model(a.table)
    cal = None
    if groups:
        ref = b.fk(_b_configs(a, b, pairs, q_fit))
        cal = calibrate(a, q_fit, ref, params=groups, robust=False, sigma=(1.0, 1.0))
        model = cal.model
        if not cal.converged:
            notes.append("the fit did not converge")
    qb = _b_configs(a, b, pairs, q)
    items: list[Item] = []
    if a.table.n_rows == b.table.n_rows:
        pa = model.robot.points(q) @ model.base[:3, :3].T + model.base[:3, 3]
        pb = b.points(qb)
        for k in range(a.table.n_rows + 1):
            note = "point A, the base" if k == 0 else f"end of row {segment_label(k - 1)}"
            items.append(Item(f"point {point_label(k)}", "point",
                              np.linalg.norm(pa[:, k] - pb[:, k], axis=1), None, note))
    else:
        notes.append(f"kink points not compared: A has {a.table.n_rows} rows, B "
                     f"{b.table.n_rows}")
    common = [n for n in a.frame_names if n in b.frame_names]
    if common:
        fa = model.base @ model.robot.frames(q)
        fb = b.frames(qb)
        for n in common:
            ia, ib = a.frame_names.index(n), b.frame_names.index(n)
            pos, rot = _pose_errors(fa[:, ia], fb[:, ib])
            items.append(Item(f"frame {n}", "frame", pos, rot, "named frame in both"))
    pos, rot = _pose_errors(model.poses(q), b.fk(qb))
    items.append(Item("tcp", "tcp", pos, rot, "TCP pose" + (" (after the fit)" if groups
                                                           else "")))
    fitted = _fitted(cal, groups)
    return Comparison(a_name, b_name, items, q, list(pairs), tuple(fit), pos_tol, rot_tol,
                      time.perf_counter() - t0, fitted, cal.held if cal else (),
                      (a.table.units.length, a.table.units.angle), notes, cal)


def _fitted(cal: CalibrationResult | None, groups: tuple[str, ...]) -> tuple[Change, ...]:
    if cal is None:
        return ()
    names = {p.name for p in cal.fitted}
    return tuple(c for c in cal.changes if c.name in names)


def _fit_signs(a: Robot, b: Robot, pairs: list[JointPair], q: Array,
               groups: tuple[str, ...]) -> list[JointPair]:
    """Flip B's joints one at a time while that lowers the fitted TCP residual."""
    def cost(ps: list[JointPair]) -> float:
        ref = b.fk(_b_configs(a, b, ps, q))
        if groups:
            res = calibrate(a, q, ref, params=groups, robust=False, sigma=(1.0, 1.0),
                            max_iter=30)
            stats = res.after.stats()
        else:
            pos, rot = _pose_errors(a.fk(q), ref)
            stats = {"position_rms": float(np.sqrt(np.mean(pos**2))),
                     "rotation_rms": float(np.sqrt(np.mean(rot**2)))}
        return stats["position_rms"] + stats.get("rotation_rms", 0.0)

    best = list(pairs)
    best_cost = cost(best)
    for _ in range(len(best)):
        improved = False
        for i in range(len(best)):
            trial = list(best)
            trial[i] = JointPair(trial[i].a, trial[i].b, -trial[i].sign)
            c = cost(trial)
            if c < (1.0 - 1e-9) * best_cost:
                best, best_cost, improved = trial, c, True
        if not improved:
            break
    return best


def _against_measurements(a: Robot, meas: Measurements, groups: tuple[str, ...],
                          pos_tol: float, rot_tol: float, a_name: str, b_name: str,
                          t0: float) -> Comparison:
    model = Model(a.table)
    cal = None
    if groups:
        target = (meas.positions if meas.rotations is None
                  else pose(meas.rotations, meas.positions))
        cal = calibrate(a, meas.q, target, params=groups, robust=False, sigma=(1.0, 1.0))
        model = cal.model
    pred = model.poses(meas.q)
    pos = np.linalg.norm(pred[:, :3, 3] - meas.positions, axis=1)
    rot = None
    if meas.rotations is not None:
        rot = np.linalg.norm(log_so3(meas.rotations @ np.swapaxes(pred[:, :3, :3], -1, -2)),
                             axis=1)
    item = Item("tcp", "tcp", pos, rot, "measured " + ("pose" if rot is not None else
                                                        "position"))
    pairs = [JointPair(n, n) for n in a.joint_names]
    return Comparison(a_name, b_name, [item], meas.q, pairs, groups, pos_tol, rot_tol,
                      time.perf_counter() - t0, _fitted(cal, groups),
                      cal.held if cal else (), (a.table.units.length, a.table.units.angle),
                      [], cal)
