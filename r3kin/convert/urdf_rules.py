"""How a URDF joint's ``<limit>``, ``<origin>`` and ``<axis>`` read (the conventions
Pinocchio and pybullet follow).

* ``lower > upper`` means "no limit" (pybullet writes ``lower="1" upper="-1"``; Pinocchio
  loads it): the joint is unlimited and a warning names the file and the joint;
* a ``revolute`` or ``prismatic`` joint without ``<limit>`` is refused: the URDF spec
  requires the element and Pinocchio (urdfdom) rejects the file, so ``r3kin validate`` could
  only fail; an unlimited revolute joint is ``type="continuous"``.
* a non-finite number in ``<origin>`` or ``<axis>`` (``nan``, ``inf``, often an unset
  xacro argument) is refused naming the joint.

See docs/formats/urdf.md.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from ..table import TableError


class URDFLimitWarning(UserWarning):
    """A URDF limit read by convention (``lower > upper``: unlimited)."""


def joint_limits(name: str, kind: str, limit: Any, file: str) -> tuple[float, float] | None:
    """``(lower, upper)`` of joint ``name`` of type ``kind`` (SI), or ``None`` (unlimited).

    ``limit`` is yourdfpy's ``Limit`` (``lower``/``upper`` possibly ``None``) or ``None``.
    Raises :class:`~r3kin.table.TableError` naming ``file`` and the joint for a missing
    ``<limit>`` on a revolute/prismatic joint.
    """
    if kind not in ("revolute", "prismatic"):
        return None
    if limit is None:
        hint = "; an unlimited revolute joint is type=\"continuous\"" if kind == "revolute" \
            else ""
        raise TableError(f"{kind} joint {name!r} has no <limit> element (the URDF spec "
                         f"requires one; Pinocchio rejects the file){hint}", file=file)
    if limit.lower is None or limit.upper is None:
        return None
    lo, hi = float(limit.lower), float(limit.upper)
    if math.isnan(lo) or math.isnan(hi):
        raise TableError(f"joint {name!r}: <limit> lower/upper is NaN", file=file)
    if lo > hi:
        warnings.warn(f"{file}: joint {name!r} has lower {lo:g} > upper {hi:g}; read as "
                      "unlimited (the pybullet/Pinocchio convention)", URDFLimitWarning,
                      stacklevel=3)
        return None
    return lo, hi


def check_joint_geometry(name: str, origin: np.ndarray, axis: np.ndarray, file: str) -> None:
    """Refuse a joint whose ``<origin>`` (4, 4) or ``<axis>`` (3,) holds NaN or inf."""
    for what, value in (("<origin xyz/rpy>", origin), ("<axis xyz>", axis)):
        if not np.all(np.isfinite(value)):
            raise TableError(f"joint {name!r}: {what} must be finite, got a NaN or inf",
                             file=file)
