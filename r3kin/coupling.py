"""Coupled (mimic) joints: each one resolved to a free driver, in SI.

A coupled joint's source value is ``multiplier * q_driver + offset`` (declared units, see
:class:`r3kin.table.Mimic`). A chain of couplings (``c`` follows ``b``, which follows
``a``) is composed into one relation to the free joint at its end. Pure, no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .table import JointSpec, NvoTable

if TYPE_CHECKING:
    from .chain import Chain

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Coupling:
    """A coupled joint in SI: ``q = multiplier * q[driver] + offset``.

    name : the coupled joint's name; kind : ``"rotary"`` or ``"telescope"``.
    driver : index of the free joint it follows (in the robot's ``joint_names``).
    multiplier : SI units of the coupled joint per SI unit of the driver (rad/rad, rad/m,
        m/rad, m/m); offset : rad or m.
    """

    name: str
    kind: str
    driver: int
    multiplier: float
    offset: float


def resolve(table: NvoTable) -> dict[str, Coupling]:
    """Every coupled joint of ``table`` (validated: drivers exist, no cycles) resolved to
    the free joint at the end of its chain of couplings, in SI."""
    specs = {j.name: j for j in table.all_joints}
    free = {j.name: i for i, j in enumerate(table.joints)}
    units = table.units
    out: dict[str, Coupling] = {}

    def one(spec: JointSpec) -> tuple[int, float, float]:
        """(free index, multiplier, offset) of ``spec``'s SI value."""
        if spec.mimic is None:
            return free[spec.name], 1.0, 0.0
        drv = specs[spec.mimic.joint]
        idx, m_d, o_d = one(drv)
        s_c, s_d = units.joint_scale(spec.kind), units.joint_scale(drv.kind)
        m = spec.mimic.multiplier * s_c / s_d  # SI per SI
        return idx, m * m_d, m * o_d + spec.mimic.offset * s_c

    for spec in table.coupled_joints:
        idx, m, o = one(spec)
        out[spec.name] = Coupling(spec.name, spec.kind, idx, m, o)
    return out


def coupled_rows(chain: Chain) -> NDArray[np.bool_]:
    """Boolean ``(n,)``: rows whose rotation or stroke is coupled to a joint of another row
    (or of another kind). Structure detections of the closed-form IK strategies refuse such
    chains (they read one free joint per moving row)."""
    n = chain.n_rows
    out = np.zeros(n, dtype=bool)
    for k in range(n):
        r, t = int(chain.rot_joint[k]), int(chain.tel_joint[k])
        if r >= 0 and (chain.joint_row[r] != k or not chain.is_rotary[r]):
            out[k] = True
        if t >= 0 and (chain.joint_row[t] != k or chain.is_rotary[t]):
            out[k] = True
        if r >= 0 and (chain.model[k, 4], chain.model[k, 5]) != (chain.sign[r], chain.offset[r]):
            out[k] = True
        if t >= 0 and (chain.model[k, 6], chain.model[k, 7]) != (chain.sign[t], chain.offset[t]):
            out[k] = True
    return out


def has_coupling(chain: Chain) -> bool:
    """True when any row of ``chain`` is coupled (see :func:`coupled_rows`)."""
    return bool(coupled_rows(chain).any())


def values(couplings: dict[str, Coupling], q: Array) -> Array:
    """Source values ``(..., n_coupled)`` (SI) of the coupled joints for free ``q``
    ``(..., dof)``, in the order of ``couplings``."""
    q = np.asarray(q, dtype=float)
    cols = [c.multiplier * q[..., c.driver] + c.offset for c in couplings.values()]
    return np.stack(cols, axis=-1) if cols else np.zeros((*q.shape[:-1], 0))
