"""MJCF joint equalities (``<equality><joint joint1= joint2= polycoef=>``) as mimic relations.

MuJoCo's joint equality holds ``y - y0 = a0 + a1 (x - x0) + a2 (x - x0)^2 + ...`` for
``y = qpos(joint1)``, ``x = qpos(joint2)`` and their ``qpos0`` (the joints' ``ref``)
``y0, x0``. With ``a2 = a3 = a4 = 0`` it is a linear coupling of joint1 to joint2 about the
table's zero (``qpos = 0``): ``y = a1 x + (y0 + a0 - a1 x0)`` — a :class:`r3kin.table.Mimic`
(SI). Read from the compiled model, so defaults, ``<include>`` etc. are MuJoCo's.

Only *active* equalities (``active="true"``, MuJoCo's default) count, as in simulation. An
equality with joint1 only (it locks the joint) is not applied, as before. Refused, naming the
file, body and joint, when the chain needs it: a higher-order polycoef, two active equalities
on one joint1; the drivers are then resolved as for URDF mimics
(:func:`r3kin.convert.urdf_mimic.chain_mimics`: off-chain drivers followed to a joint on
the chain or a free one, which becomes a table driver; cycles refused).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..table import JointSpec, Mimic, TableError
from .urdf_mimic import chain_mimics

#: mjtEq's mjEQ_JOINT; MuJoCo joint types (mjtJoint) hinge, slide.
_EQ_JOINT, _SLIDE, _HINGE = 2, 2, 3


@dataclass(frozen=True)
class _Joint:
    """A MuJoCo joint in the shape :func:`chain_mimics` reads (URDF joint vocabulary)."""

    name: str
    type: str
    limits: tuple[float, float] | None
    relation: Mimic | None
    refusal: str | None
    file: str

    @property
    def mimic(self) -> Mimic | None:
        if self.refusal is not None:  # raised only when the chain needs this joint
            raise TableError(self.refusal, file=self.file)
        return self.relation


def _describe(model: Any, j: int) -> str:
    from .mjcf import body_name, joint_name

    return f"joint {joint_name(model, j)!r} (body {body_name(model, int(model.jnt_bodyid[j]))!r})"


def mjcf_joints(model: Any, file: str) -> dict[str, _Joint]:
    """Every joint of the compiled ``model`` by name, with its joint-equality relation."""
    from .mjcf import joint_name

    relations: dict[int, list[tuple[int, NDArray[np.float64]]]] = {}
    for e in range(model.neq):
        j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if int(model.eq_type[e]) != _EQ_JOINT or not bool(model.eq_active0[e]) or j2 < 0:
            continue
        relations.setdefault(j1, []).append((j2, np.array(model.eq_data[e, :5], dtype=float)))
    out: dict[str, _Joint] = {}
    for j in range(model.njnt):
        kind = int(model.jnt_type[j])
        urdf_type = {_HINGE: "revolute", _SLIDE: "prismatic"}.get(kind, "floating")
        limited = bool(model.jnt_limited[j]) and kind in (_HINGE, _SLIDE)
        limits = tuple(float(x) for x in model.jnt_range[j]) if limited else None
        relation, refusal = None, None
        found = relations.get(j, [])
        if len(found) > 1:
            refusal = (f"{_describe(model, j)} is joint1 of {len(found)} active joint "
                       "equalities; one relation per joint")
        elif found:
            j2, c = found[0]
            if np.any(c[2:] != 0.0):
                refusal = (f"{_describe(model, j)}: joint equality to {joint_name(model, j2)!r} "
                           f"has polycoef {' '.join(repr(float(x)) for x in c)}; only a linear "
                           "coupling (a0 + a1 q, a2 = a3 = a4 = 0) is a kinematic relation")
            elif not np.all(np.isfinite(c)):
                refusal = f"{_describe(model, j)}: joint equality polycoef must be finite"
            else:
                y0 = float(model.qpos0[int(model.jnt_qposadr[j])])
                x0 = float(model.qpos0[int(model.jnt_qposadr[j2])])
                relation = Mimic(joint_name(model, j2), float(c[1]),
                                 y0 + float(c[0]) - float(c[1]) * x0)
        out[joint_name(model, j)] = _Joint(joint_name(model, j), urdf_type,
                                           limits, relation, refusal, file)  # type: ignore[arg-type]
    return out


def chain_equalities(model: Any, chain_joints: Sequence[int], file: str
                     ) -> tuple[dict[str, Mimic], list[JointSpec]]:
    """The coupling of every joint of the chain (MuJoCo joint ids) that is joint1 of an
    active linear joint equality (name -> :class:`Mimic`, SI about ``qpos = 0``), and the
    table drivers (free joints off the chain) they need."""
    from .mjcf import joint_name

    joints = mjcf_joints(model, file)
    chain = [joints[joint_name(model, j)] for j in chain_joints]
    mimics, drivers = chain_mimics(chain, joints, file)
    kinds = {"revolute": "rotary", "prismatic": "telescope"}
    return mimics, [JointSpec(d.name, kinds[d.type], d.limits) for d in drivers]  # type: ignore[arg-type]
