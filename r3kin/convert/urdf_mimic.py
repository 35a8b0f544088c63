"""Mimic joints of a URDF chain: which ones become coupled NVO rows, and their drivers.

A moving joint on the chain with ``<mimic joint="D" multiplier="m" offset="o">`` becomes a
coupled row, ``q = m * q_D + o`` (:class:`r3kin.table.Mimic`):

* ``D`` on the same chain: the relation as written (a chain of mimics is resolved by the
  table);
* ``D`` off the chain (the sibling finger of a parallel gripper, say): ``D``'s own mimics
  are followed, off the chain, to the first joint that is on the chain or free; the composed
  relation couples the row to it, and a free joint off the chain becomes a table *driver*
  (:attr:`r3kin.table.NvoTable.drivers`), a variable of the robot that turns no row itself.

Refused, naming the file and the joints: a mimic of an unknown or a non-moving joint, and a
cycle of mimics. See docs/formats/urdf.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..table import Mimic, TableError

_MOVING = ("revolute", "continuous", "prismatic")


def chain_mimics(chain: Sequence[Any], joints: Mapping[str, Any], file: str
                 ) -> tuple[dict[str, Mimic], list[Any]]:
    """The coupling of every moving joint of ``chain`` that mimics another (name ->
    :class:`Mimic`), and the off-chain free joints they need as drivers (the URDF joints,
    in order of first use). ``joints`` maps every URDF joint's name to it; a joint's
    ``mimic`` is a :class:`Mimic` or None."""
    on_chain = {j.name for j in chain if j.type in _MOVING}
    out: dict[str, Mimic] = {}
    drivers: list[Any] = []
    for j in chain:
        if j.mimic is None or j.type not in _MOVING:
            continue
        mult, off = j.mimic.multiplier, j.mimic.offset
        seen = [j.name]
        cur = _driver(j.name, j.mimic.joint, joints, file)
        while cur.name not in on_chain and cur.mimic is not None:  # follow it off the chain
            if cur.name in seen:  # (a cycle back to j itself is caught below)
                raise TableError("mimic joints form a cycle: "
                                 + " -> ".join(repr(n) for n in [*seen, cur.name]), file=file)
            seen.append(cur.name)
            mult, off = mult * cur.mimic.multiplier, mult * cur.mimic.offset + off
            cur = _driver(cur.name, cur.mimic.joint, joints, file)
        if cur.name == j.name:  # back to j through joints off the chain
            raise TableError("mimic joints form a cycle: "
                             + " -> ".join(repr(n) for n in [*seen, cur.name]), file=file)
        out[j.name] = Mimic(cur.name, mult, off)
        if cur.name not in on_chain and all(d.name != cur.name for d in drivers):
            drivers.append(cur)
    return out, drivers


def _driver(name: str, driver: str, joints: Mapping[str, Any], file: str) -> Any:
    if driver not in joints:
        raise TableError(f"joint {name!r} mimics {driver!r}, which is not a joint of this URDF",
                         file=file)
    d = joints[driver]
    if d.type not in _MOVING:
        raise TableError(f"joint {name!r} mimics {driver!r}, a {d.type} joint; a mimic driver "
                         "must be revolute, continuous or prismatic", file=file)
    return d
