"""The snap strategies' branch tables: the combinations (shape, base, wrist, sides) each
strategy tries, the reasons of the compiled snap's failure codes and the small per-chain
helpers the batch path (:mod:`.strategies`) and the quick path (:mod:`.quick`) share."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ....chain import Array, per_chain
from . import snap_kernel as K
from .labels import _ang, label_table, link_angles
from .structure import PlanarStructure, structure

if TYPE_CHECKING:
    from ...model import RobotModel as Robot

#: Sides (D, G) of the line C -> H' for the three-arm silhouettes.
SHAPES: dict[str, tuple[float, float]] = {
    "convex": (1.0, 1.0),
    "concave": (-1.0, -1.0),
    "zigzag-a": (1.0, -1.0),
    "zigzag-b": (-1.0, 1.0),
}
SHAPE_CODE = {"same": K.SAME, "zig": K.ZIG, "two": K.TWO, "held": K.HELD, "semi": K.SEMI}
#: The silhouettes ``parallel-plane`` tries, in order (two catching arms: the first two).
AUTO_ORDER = ("convex", "concave", "zigzag-a", "zigzag-b")
REFUSED = ("reaching the target would change q0's silhouette (a joint crosses a singular "
           "value)")

_BASE = {"front": 1.0, "back": -1.0}
_WRIST = {"+": 1.0, "-": -1.0, "wrist+": 1.0, "wrist-": -1.0}
_ELBOW = {"up": 1.0, "down": -1.0}


@per_chain
def chain_labels(robot: Robot) -> list[str]:
    """The silhouette label of each branch bit pattern of the compiled snap."""
    st = structure(robot)
    assert st is not None
    return label_table(st.n_catch)


def theta_ref(robot: Robot, q: Array) -> Array:
    """NVO joint values of source values ``q``."""
    return np.asarray(robot.chain.joint_values(q), dtype=float)


def auto_shapes(robot: Robot) -> tuple[str, ...]:
    st = structure(robot)
    return AUTO_ORDER if st is not None and st.n_catch == 3 else AUTO_ORDER[:2]


def prepare(robot: Robot, targets: Array, q0: Array | None, mode: str) -> tuple[Array, Array]:
    """The targets (mode ``position``: with the orientation of ``q0``) and ``q0`` per
    target (N, dof), mechanical zero without it."""
    n = targets.shape[0]
    ref = np.empty((n, robot.dof))
    ref[:] = robot.zero() if q0 is None else q0
    if mode == "position":  # orientation free: keep the one of q0 (or mechanical zero)
        targets = targets.copy()
        targets[:, :3, :3] = robot.fk(ref)[:, :3, :3]
    return targets, ref


def g_angle(st: PlanarStructure, theta: Array) -> Array:
    """Absolute in-plane angle (rad, from +z towards +x) of the third arm G/H."""
    return link_angles(st, theta)[:, 2] + _ang(st.links[2])


def failure_reasons(st: PlanarStructure, code: NDArray[np.int64], rho: Array, pts: Array,
            semi: bool) -> list[str]:
    """Reason texts of the failure codes of :mod:`.snap_kernel` (first failure wins)."""
    if not code.any():
        return [""] * code.shape[0]
    out = []
    reach = float(np.sum(np.linalg.norm(st.links[:3], axis=1)))
    for i, c in enumerate(code.tolist()):
        if c == 0:
            out.append("")
        elif c == 1:
            out.append(f"target inside the base column (wrist point {rho[i]:.6g} m from the "
                       f"yaw axis, lateral offset {abs(st.lateral):.6g} m)")
        elif c == 2:
            out.append("orientation out of the wrist's reach")
        else:
            dist = float(np.linalg.norm(pts[i, 3] - pts[i, 0]))
            if semi and dist <= reach:
                out.append(f"no closing pose keeps q0's silhouette (C to H' {dist:.6g} m)")
            else:
                out.append(f"target out of reach for this silhouette (C to H' {dist:.6g} m)")
    return out


def _branch(value: Any, name: str, words: dict[str, float]) -> list[float]:
    if value is None or value == "auto":
        return list(dict.fromkeys(words.values()))
    if value in words:
        return [words[value]]
    if name == "elbow" and value in ("left", "right"):
        raise ValueError(f"Expected `elbow` to be 'up' or 'down' (D above / below the line "
                         f"C -> H'), got {value!r}: 'left'/'right' name a SCARA elbow side")
    raise ValueError(f"Expected `{name}` to be one of {sorted(words)} or None, got {value!r}")


def _group(st: PlanarStructure, strategy: str, base: str | None, wrist: str | None,
           elbow: str | None) -> list[tuple[float, float, float, float, float]]:
    """The branch combinations (shape code, base, wrist, side of D, side of G) a strategy
    tries; "above" is the world's up side, front and back: the sides flip with the base."""
    bases = _branch(base, "base", _BASE)
    wrists = _branch(wrist, "wrist", _WRIST)
    sides: list[tuple[float, float]] = [(1.0, 1.0)]
    if strategy in SHAPES:
        sides = [SHAPES[strategy]]
        if st.n_catch == 3:
            shape = "same" if SHAPES[strategy][0] == SHAPES[strategy][1] else "zig"
        else:
            shape = "two"
    elif strategy in ("parallel", "telescope"):
        shape = "held"
        sides = [(e, e) for e in _branch(elbow, "elbow", _ELBOW)]
    elif strategy == "semi-automatic":
        shape = "semi" if st.n_catch == 3 else "two"
        if shape == "two":
            sides = [(e, e) for e in _branch(elbow, "elbow", _ELBOW)]
    else:  # pragma: no cover - guarded by the registry
        raise ValueError(f"unknown planar strategy {strategy!r}")
    code = float(SHAPE_CODE[shape])
    return [(code, b, w, sd * b, sg * b) for b in bases for w in wrists for sd, sg in sides]


_COMBOS: dict[tuple[Any, ...], tuple[Array, NDArray[np.int64]]] = {}


def branch_combos(st: PlanarStructure, strategies: tuple[str, ...], base: str | None,
           wrist: str | None, elbow: str | None) -> tuple[Array, NDArray[np.int64]]:
    """:func:`_group` of each strategy stacked (K, 5) and the group bounds (G + 1,),
    memoised per option set (the arrays are read-only)."""
    key = (st.n_catch, strategies, base, wrist, elbow)
    hashable = all(isinstance(v, str | None) for v in key[2:])
    hit = _COMBOS.get(key) if hashable else None
    if hit is None:
        groups = [_group(st, name, base, wrist, elbow) for name in strategies]
        table = np.array([c for g in groups for c in g])
        bounds = np.cumsum([0] + [len(g) for g in groups]).astype(np.int64)
        table.flags.writeable = bounds.flags.writeable = False
        hit = (table, bounds)
        if hashable:
            _COMBOS[key] = hit
    return hit
