"""One robot from a command-line argument: a bundled name, an NVO table, a DH table or a
URDF, xacro or MJCF file (``compare`` and ``calibrate`` take any of them)."""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from pathlib import Path

from .errors import InputError
from .robot import Robot, load

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

#: File suffixes that hold measurements rather than a robot.
MEASUREMENT_SUFFIXES = (".csv", ".json")
#: File suffixes of robot descriptions (URDF, xacro, MJCF), read by
#: :func:`r3kin.convert.formats.load_description`.
DESCRIPTION_SUFFIXES = (".urdf", ".xacro", ".xml", ".mjcf")


def is_measurement_file(spec: str) -> bool:
    return Path(spec).suffix.lower() in MEASUREMENT_SUFFIXES


def is_dh_file(path: Path) -> bool:
    """A ``.toml`` whose ``format`` is ``r3kin-dh/1`` or that declares a DH ``convention``."""
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False  # the table loader reports the problem
    return bool(doc.get("format") == "r3kin-dh/1" or "convention" in doc)


def is_description_file(spec: str) -> bool:
    """True when ``spec`` names a URDF, xacro or MJCF file by its suffix."""
    return Path(spec).suffix.lower() in DESCRIPTION_SUFFIXES


def load_robot(spec: str, *, base_link: str | None = None,
               tip_link: str | None = None, tip_site: str | None = None,
               packages: Mapping[str, str | os.PathLike[str]] | None = None,
               xacro_args: Mapping[str, str] | None = None) -> Robot:
    """The robot ``spec`` names: a URDF, xacro or MJCF file (converted with
    ``base_link``/``tip_link``, links or bodies; ``tip_site`` for MJCF, ``packages`` and
    ``xacro_args`` for xacro), a DH table file, an NVO table file or a bundled robot's name."""
    p = Path(spec)
    if is_description_file(spec):
        from .convert.formats import load_description

        return load_description(p, base_link, tip_link, tip_site=tip_site,
                                packages=packages, xacro_args=xacro_args)
    if base_link or tip_link:
        raise InputError(f"{spec}: --base/--tip apply to URDF, xacro and MJCF files only")
    if tip_site:
        raise InputError(f"{spec}: --tip-site applies to MJCF files only")
    if packages or xacro_args:
        raise InputError(f"{spec}: --package / --xacro-arg apply to xacro files only")
    if p.suffix.lower() == ".toml" and p.is_file() and is_dh_file(p):
        from .convert.dh import from_dh_file

        robot = from_dh_file(p)
        robot.path = str(p)
        return robot
    return load(spec)
