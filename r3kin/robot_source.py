"""One robot from a command-line argument: a bundled name, an NVO table, a DH table or a
URDF file (``compare`` and ``calibrate`` take any of them)."""

from __future__ import annotations

import sys
from pathlib import Path

from .errors import InputError
from .robot import Robot, load

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

#: File suffixes that hold measurements rather than a robot.
MEASUREMENT_SUFFIXES = (".csv", ".json")


def is_measurement_file(spec: str) -> bool:
    return Path(spec).suffix.lower() in MEASUREMENT_SUFFIXES


def is_dh_file(path: Path) -> bool:
    """A ``.toml`` whose ``format`` is ``r3kin-dh/1`` or that declares a DH ``convention``."""
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False  # the table loader reports the problem
    return bool(doc.get("format") == "r3kin-dh/1" or "convention" in doc)


def load_robot(spec: str, *, base_link: str | None = None,
               tip_link: str | None = None) -> Robot:
    """The robot ``spec`` names: ``.urdf`` (converted with ``base_link``/``tip_link``), a
    DH table file, an NVO table file or a bundled robot's name."""
    p = Path(spec)
    if p.suffix.lower() == ".urdf":
        from .convert import from_urdf

        return from_urdf(p, base_link, tip_link)
    if base_link or tip_link:
        raise InputError(f"{spec}: --base/--tip apply to URDF files only")
    if p.suffix.lower() == ".toml" and p.is_file() and is_dh_file(p):
        from .convert.dh import from_dh_file

        robot = from_dh_file(p)
        robot.path = str(p)
        return robot
    return load(spec)
