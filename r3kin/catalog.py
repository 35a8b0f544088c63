"""The bundled robots: ``robots/NAME.toml`` in the checkout, ``r3kin/_robots`` in a wheel."""

from __future__ import annotations

import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def robots_dir() -> Path:
    """Folder holding the bundled NVO tables (installed wheel first, then the checkout)."""
    for candidate in (_HERE / "_robots", _HERE.parent / "robots"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        "the bundled robots folder is missing: expected r3kin/_robots (installed) or "
        "robots/ beside the r3kin package (checkout)"
    )


def robots() -> list[str]:
    """Names of the bundled robots, sorted."""
    return sorted(p.stem for p in robots_dir().glob("*.toml"))


def resolve(path_or_name: str | os.PathLike[str]) -> Path:
    """A table file path: an existing path as given, else a bundled robot's name."""
    p = Path(path_or_name)
    if p.suffix == ".toml" or p.exists() or os.sep in str(path_or_name):
        if not p.exists():
            raise FileNotFoundError(f"{p}: no such table file")
        return p
    bundled = robots_dir() / f"{path_or_name}.toml"
    if bundled.exists():
        return bundled
    names = robots()
    import difflib

    close = difflib.get_close_matches(str(path_or_name), names, n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise FileNotFoundError(
        f"{path_or_name!s}: not a file and not a bundled robot{hint} "
        f"(bundled: {', '.join(names) if names else 'none'})"
    )
