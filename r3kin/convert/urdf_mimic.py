"""Mimic joints of a URDF chain: which ones become coupled NVO rows.

A moving joint on the chain with ``<mimic joint="D" multiplier="m" offset="o">`` becomes a
coupled row, ``q = m * q_D + o`` (:class:`r3kin.table.Mimic`), when ``D`` is a moving
joint on the same chain (a chain of mimics is resolved by the table). A driver off the
chain (the sibling finger of a parallel gripper, say) is refused naming both joints: the
chain's variables would lack it. See docs/formats/urdf.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..table import TableError

_MOVING = ("revolute", "continuous", "prismatic")


def check_mimics(chain: Sequence[Any], joints: Mapping[str, Any], base: str, tip: str,
                 file: str) -> None:
    """Raise :class:`~r3kin.table.TableError` naming ``file`` and the joints when a moving
    joint of ``chain`` (``base`` -> ``tip``) mimics a joint that is unknown, not moving, or
    off the chain."""
    on_chain = {j.name for j in chain if j.type in _MOVING}
    for j in chain:
        if j.mimic is None or j.type not in _MOVING:
            continue
        drv = j.mimic.joint
        if drv not in joints:
            raise TableError(f"joint {j.name!r} mimics {drv!r}, which is not a joint of this "
                             "URDF", file=file)
        if joints[drv].type not in _MOVING:
            raise TableError(f"joint {j.name!r} mimics {drv!r}, a {joints[drv].type} joint; "
                             "a mimic driver must be revolute, continuous or prismatic",
                             file=file)
        if drv not in on_chain:
            raise TableError(
                f"joint {j.name!r} on the chain {base!r} -> {tip!r} mimics {drv!r}, which is "
                f"not on this chain; a coupled row follows a joint of its own chain (choose "
                f"a tip whose chain holds {drv!r}, e.g. below link "
                f"{joints[drv].child!r})", file=file)
