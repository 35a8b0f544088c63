"""Which robot description a file is (URDF, xacro, MJCF) and the converter for it.

The CLI's ``convert`` and ``validate`` take any of them; :func:`description_format` decides
by the name (``*.xacro``) and else by the XML root element (``<robot>``: URDF,
``<mujoco>``: MJCF), so ``robot.xml`` works for both.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from ..errors import InputError
from ..robot import Robot
from ..table import TableError
from .xacro import is_xacro

Format = Literal["urdf", "xacro", "mjcf"]


def description_format(path: str | os.PathLike[str]) -> Format:
    """``"xacro"`` for ``*.xacro``, else ``"mjcf"`` / ``"urdf"`` by the XML root element.

    Raises ``FileNotFoundError`` for a missing file and :class:`~r3kin.table.TableError`
    naming the file when it is not XML or its root is neither ``<robot>`` nor ``<mujoco>``.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such robot description file")
    if is_xacro(p):
        return "xacro"
    try:
        for _event, elem in ET.iterparse(p, events=("start",)):
            root = elem.tag.rsplit("}", 1)[-1]
            break
        else:  # pragma: no cover - iterparse raises on an empty document
            root = ""
    except (ET.ParseError, UnicodeDecodeError, OSError) as exc:
        raise TableError(f"not an XML robot description: {exc}", file=str(p)) from exc
    if root == "mujoco":
        return "mjcf"
    if root == "robot":
        return "urdf"
    raise TableError(f"root element <{root}> is neither <robot> (URDF) nor <mujoco> (MJCF)",
                     file=str(p))


def load_description(
    path: str | os.PathLike[str],
    base: str | None = None,
    tip: str | None = None,
    *,
    tip_site: str | None = None,
    packages: Mapping[str, str | os.PathLike[str]] | None = None,
    xacro_args: Mapping[str, Any] | None = None,
    name: str | None = None,
    title: str | None = None,
) -> Robot:
    """The chain ``base`` -> ``tip`` of a URDF, xacro or MJCF file (links or bodies)."""
    fmt = description_format(path)
    if fmt == "mjcf":
        if packages or xacro_args:
            raise InputError(f"{path}: --package / --xacro-arg apply to xacro files only")
        from .mjcf import from_mjcf

        return from_mjcf(path, base, tip, tip_site, name=name, title=title)
    if tip_site is not None:
        raise InputError(f"{path}: --tip-site applies to MJCF files only")
    if fmt == "urdf" and (packages or xacro_args):
        raise InputError(f"{path}: --package / --xacro-arg apply to xacro files only "
                         "(name it *.xacro)")
    from .urdf import from_urdf

    return from_urdf(path, base, tip, name=name, title=title, packages=packages,
                     xacro_args=xacro_args)
