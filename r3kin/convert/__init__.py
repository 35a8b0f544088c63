"""Converters to and from NVO tables: URDF and xacro (:func:`from_urdf`), MJCF
(:func:`from_mjcf`, through MuJoCo's compiler), DH (:func:`from_dh`).

The geometry (joint origins and axes in the CCR -> compact rows) lives in
:mod:`r3kin.convert.compact` and needs numpy only; yourdfpy is imported lazily by
:mod:`r3kin.convert.urdf`.
"""

from __future__ import annotations

from .dh import from_dh, from_dh_file
from .mjcf import from_mjcf
from .urdf import from_urdf

__all__ = ["from_dh", "from_dh_file", "from_mjcf", "from_urdf"]
