"""The URDF's own ``<mimic>`` relations, for a Pinocchio model that ignores them.

Pinocchio's default URDF model (``mimic=False``) makes every mimic joint an independent
joint. The reference then sets each one from the URDF's relation ``q = multiplier *
q_driver + offset`` — read here from the file, composed here along chains of mimics, not
taken from r3kin — and its Jacobian is Pinocchio's times the chain rule ``dq / dq_free``.
Pinocchio's own mimic model (``mimic=True``, :func:`pinocchio_mimic_model`) is the
second, independent form where Pinocchio accepts the file (it refuses a mimic of a mimic).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: follower joint -> (driver joint, multiplier, offset), as the URDF states them.
Mimics = Mapping[str, tuple[str, float, float]]


def urdf_mimics(text: str) -> dict[str, tuple[str, float, float]]:
    """Every ``<joint><mimic joint= multiplier= offset=/>`` of the URDF ``text``."""
    out: dict[str, tuple[str, float, float]] = {}
    for joint in ET.fromstring(text).iter("joint"):
        m = joint.find("mimic")
        if m is None or joint.get("type") == "fixed":
            continue
        out[str(joint.get("name"))] = (str(m.get("joint")), float(m.get("multiplier", 1.0)),
                                       float(m.get("offset", 0.0)))
    return out


@dataclass(frozen=True)
class LinearMap:
    """Joint values of ``names`` as ``a @ q_free + b``: ``a`` (len(names), dof), ``b``."""

    names: tuple[str, ...]
    a: Array
    b: Array


def joint_map(free: Sequence[str], mimics: Mimics, present: Sequence[str]) -> LinearMap:
    """The free joints ``free`` and every mimic follower among ``present`` (joints of the
    reference model) whose chain of mimics ends in a free joint, as linear maps of the
    free values. Followers of joints the chain does not drive are left out (neutral)."""
    dof = len(free)
    rows: dict[str, tuple[Array, float]] = {n: (np.eye(dof)[i], 0.0) for i, n in enumerate(free)}

    def resolve(name: str, depth: int = 0) -> tuple[Array, float] | None:
        if name in rows:
            return rows[name]
        if name not in mimics or depth > len(mimics):
            return None
        drv, mult, off = mimics[name]
        got = resolve(drv, depth + 1)
        if got is None:
            return None
        rows[name] = (mult * got[0], mult * got[1] + off)
        return rows[name]

    names = list(free)
    for n in present:
        if n not in rows and resolve(n) is not None:
            names.append(n)
    a = np.array([rows[n][0] for n in names]).reshape(len(names), dof)
    b = np.array([rows[n][1] for n in names], dtype=float)
    return LinearMap(tuple(names), a, b)


def add_pinocchio_mimic(case: Any, robot: Any, text: str, tip: str) -> None:
    """For a chain with coupled joints: Pinocchio's own mimic model of the URDF ``text``
    (``JointModelMimic``, the relation applied by Pinocchio) as the reference
    ``pinocchio-mimic``; a note saying why when Pinocchio refuses the file."""
    import pinocchio as pin

    from .pinocchio_model import PinocchioReference

    if not robot.coupled_joints:
        return
    label = "pinocchio-mimic"
    try:
        model = pin.buildModelFromXML(text, mimic=True)
    except Exception as exc:  # Pinocchio refuses e.g. a mimic of a mimic
        msg = str(exc).strip().splitlines()
        why = next((ln for ln in msg if ln.startswith("hint:")), msg[-1] if msg else "")
        case.notes[label] = ("Pinocchio's mimic model (mimic=True) refuses this URDF "
                             f"({why.strip()}); compared with the URDF's relation applied "
                             "to its plain model only")
        return
    case.references[label] = PinocchioReference(model, robot.joint_names, tip,
                                                frame_names=robot.frame_names, label=label)
