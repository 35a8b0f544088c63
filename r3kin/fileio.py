"""Writing files so that a failure never leaves a partial or damaged one behind.

Policy for every output (``-o``, reports, plots): missing parent folders are created; an
output that is an existing folder, a read-only file, or lies below a file is refused with an
:class:`~r3kin.errors.OutputError` naming it. A rewritten file keeps its permission bits; a
new file gets the usual ``0o666`` less the umask. Nothing is written when the writer fails.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import OutputError


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def check_output(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`Path` if it can be written (nothing is created).

    Raises :class:`OutputError` for a folder, a read-only file or a parent that is a file.
    """
    target = Path(path)
    if target.is_dir():
        raise OutputError(f"{target}: is a directory; give a file name")
    if target.exists() and (not os.access(target, os.W_OK)
                            or not target.stat().st_mode & 0o222):  # root ignores access()
        raise OutputError(f"{target}: the file is read-only; nothing written")
    folder = target.parent
    for up in (folder, *folder.parents):
        if up.exists():
            if not up.is_dir():
                raise OutputError(f"{target}: {up} is a file, not a directory")
            break
    return target


def prepare_output(path: str | os.PathLike[str]) -> Path:
    """:func:`check_output`, then create the missing parent folders."""
    target = check_output(path)
    folder = target.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{target}: cannot create directory {folder}: "
                          f"{exc.strerror or exc}") from None
    return target


def check_folder(path: str | os.PathLike[str]) -> Path:
    """An output folder that exists or can be created; :class:`OutputError` if it (or a
    parent) is a file."""
    folder = Path(path)
    for up in (folder, *folder.parents):
        if up.exists():
            if not up.is_dir():
                what = "is a file" if up == folder else f"lies below the file {up}"
                raise OutputError(f"{folder}: {what}, expected a directory")
            break
    return folder


def prepare_folder(path: str | os.PathLike[str]) -> Path:
    """:func:`check_folder`, then create it with its parents."""
    folder = check_folder(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create directory: {exc.strerror or exc}") from None
    return folder


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], object]) -> None:
    """Let ``writer(tmp)`` write a temporary file beside ``path`` (same suffix), then move
    it into place. On any failure the temporary file is removed and ``path`` is untouched."""
    target = prepare_output(path)
    mode = (stat.S_IMODE(target.stat().st_mode) if target.exists()
            else 0o666 & ~_umask())
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{target.suffix}",
                                   dir=target.parent)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write in {target.parent}: "
                          f"{exc.strerror or exc}") from None
    os.close(fd)
    try:
        writer(Path(tmp))
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_atomic(path: str | os.PathLike[str], text: str | bytes) -> None:
    """Write ``text`` (UTF-8 when a ``str``) to ``path`` via :func:`write_with`.

    Either the whole new file is there afterwards or the old state is untouched.
    """
    data = text.encode("utf-8") if isinstance(text, str) else text
    write_with(path, lambda tmp: tmp.write_bytes(data))
