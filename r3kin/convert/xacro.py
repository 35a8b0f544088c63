"""xacro -> URDF text, through the ROS ``xacro`` package (optional extra ``r3kin[xacro]``).

:func:`expand_xacro` runs xacro's own processor (macros, properties, ``$(arg)``,
``xacro:include``, ``$(find PKG)``, ``$(dirname)``) on a file and returns the expanded URDF
text. ROS is not needed: package names resolve through the map ``packages={"name": dir}``
only, for ``$(find NAME)`` and for ``package://NAME/...`` in ``xacro:include`` filenames and
in mesh/texture filenames of the result (rewritten to absolute paths). A package that is not
in the map raises :class:`XacroError` naming the package and the file that asks for it.

Why ``xacro`` and not ``xacrodoc``: xacrodoc is a convenience layer over xacro (it vendors
the same processor) that replaces package lookup by rospkg/ament searches and a global
package cache, and re-runs xacro to a fixed point; r3kin needs exactly one expansion with an
explicit package map, which xacro's hooks give directly, with one dependency less (rospkg).
See docs/formats/xacro.md.

xacro keeps its state in module globals; :func:`expand_xacro` sets and restores them, so it
is not thread-safe (neither is xacro).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from ..errors import InputError, MissingDependency
from ..table import TableError

#: File names read as xacro (``robot.xacro``, ``robot.urdf.xacro``).
XACRO_SUFFIX = ".xacro"

_PACKAGE_URI = re.compile(r"package://([^/\s\"']*)(/?)")


class XacroError(TableError):
    """A xacro file that does not expand; the message names the file (and the package)."""


def is_xacro(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` names a xacro file (its name ends in ``.xacro``)."""
    return os.fspath(path).lower().endswith(XACRO_SUFFIX)


def description_stem(path: str | os.PathLike[str]) -> str:
    """The file's stem, ``.xacro`` removed first: ``arm.urdf.xacro`` -> ``arm``,
    ``arm.urdf`` -> ``arm``, ``arm.xml`` -> ``arm``."""
    name = Path(path).name
    if is_xacro(name) and len(name) > len(XACRO_SUFFIX):
        name = name[: -len(XACRO_SUFFIX)]
    return Path(name).stem


def parse_package_map(items: list[str] | None) -> dict[str, str]:
    """``["NAME=DIR", ...]`` (the CLI's ``--package``) -> ``{"NAME": "DIR"}``."""
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, folder = item.partition("=")
        if not sep or not name.strip() or not folder.strip():
            raise InputError(f"--package {item!r}: expected NAME=DIR")
        out[name.strip()] = folder.strip()
    return out


def parse_xacro_args(items: list[str] | None) -> dict[str, str]:
    """``["k:=v", ...]`` (the CLI's ``--xacro-arg``, xacro's own syntax) -> ``{"k": "v"}``."""
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition(":=")
        if not sep or not key.strip():
            raise InputError(f"--xacro-arg {item!r}: expected NAME:=VALUE")
        out[key.strip()] = value
    return out


def _package_dirs(packages: Mapping[str, str | os.PathLike[str]] | None, file: str
                  ) -> dict[str, Path]:
    out = {}
    for name, folder in (packages or {}).items():
        p = Path(folder).expanduser()
        if not p.is_dir():
            raise XacroError(f"package {name!r} maps to {str(p)!r}, which is not a folder",
                             file=file)
        out[str(name)] = p.resolve()
    return out


def _unknown_package(name: str, asking: str | None, dirs: Mapping[str, Path]) -> XacroError:
    known = ", ".join(sorted(dirs)) or "none"
    return XacroError(
        f"package {name!r} is not resolved (asked for by {asking or 'the xacro text'}); "
        f"map it with packages={{'{name}': DIR}} / --package {name}=DIR (mapped: {known})",
        file=asking,
    )


def resolve_package_uri(uri: str, dirs: Mapping[str, Path], asking: str | None) -> str:
    """``package://NAME/rest`` -> ``DIR/rest`` from the package map; other text unchanged."""
    m = _PACKAGE_URI.match(uri)
    if not m:
        return uri
    name = m.group(1)
    if name not in dirs:
        raise _unknown_package(name, asking, dirs)
    return str(dirs[name] / uri[m.end():])


@contextlib.contextmanager
def _hooks(xacro: Any, dirs: Mapping[str, Path]) -> Iterator[None]:
    """Route xacro's ``$(find)`` and include filenames through the package map."""
    from xacro import substitution_args as sa

    def current_file() -> str | None:
        """The file whose text is being evaluated: inside a macro, the file that defines
        the macro (xacro records it), else the file being read."""
        macros = getattr(xacro, "macrostack", None) or []
        for m in reversed(macros):
            history = getattr(m, "history", None)
            if history and history[-1] and history[-1][-1]:
                return str(history[-1][-1])
        stack = getattr(xacro, "filestack", None) or [None]
        return None if stack[-1] is None else str(stack[-1])

    def find(name: str) -> str:
        if name not in dirs:
            raise _unknown_package(name, current_file(), dirs)
        return str(dirs[name])

    original_abs = xacro.abs_filename_spec

    def abs_filename_spec(spec: str) -> str:
        return str(original_abs(resolve_package_uri(spec, dirs, current_file())))

    saved_find = sa._eval_find
    sa._eval_find = find
    xacro.abs_filename_spec = abs_filename_spec
    try:
        yield
    finally:
        sa._eval_find = saved_find
        xacro.abs_filename_spec = original_abs
        xacro.substitution_args_context["arg"] = {}


def _rewrite_package_uris(doc: Any, dirs: Mapping[str, Path], file: str) -> None:
    """Mesh/texture ``filename="package://NAME/..."`` -> absolute paths (in place)."""
    stack = [doc.documentElement]
    while stack:
        el = stack.pop()
        if el.hasAttribute("filename"):
            value = el.getAttribute("filename")
            if value.startswith("package://"):
                el.setAttribute("filename", resolve_package_uri(value, dirs, file))
        stack.extend(c for c in el.childNodes if c.nodeType == c.ELEMENT_NODE)


def _message(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def expand_xacro(
    path: str | os.PathLike[str],
    packages: Mapping[str, str | os.PathLike[str]] | None = None,
    args: Mapping[str, Any] | None = None,
) -> str:
    """The URDF text xacro makes of the file at ``path``.

    Parameters
    ----------
    path : the ``.xacro`` / ``.urdf.xacro`` file.
    packages : package name -> folder, for ``$(find NAME)`` and ``package://NAME/...``.
    args : xacro arguments (``$(arg NAME)``), values converted with ``str``.

    Raises
    ------
    XacroError : naming the file (the included file where xacro knows it) and the cause:
        an unresolved package, an undefined argument, a macro or expression error, bad XML.
    MissingDependency : the ``xacro`` package is not installed (``pip install r3kin[xacro]``).
    """
    try:
        import xacro
    except ImportError as exc:
        raise MissingDependency("xacro", "xacro", "Reading xacro files") from exc
    p = Path(path)
    file = str(p)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such xacro file")
    dirs = _package_dirs(packages, file)
    mappings = {str(k): str(v) for k, v in (args or {}).items()}
    chatter = io.StringIO()
    with _hooks(xacro, dirs), contextlib.redirect_stderr(chatter):
        try:
            doc = xacro.process_file(file, mappings=mappings, verbosity=0)
        except XacroError:
            raise
        except Exception as exc:  # xacro raises XacroException, ArgException, XML, OS errors
            inner = _inner_xacro_error(exc)
            if inner is not None:
                raise inner from None
            where = _failing_file(xacro) or file
            arg = _undefined_arg(exc)
            detail = (f"undefined xacro argument {arg!r} (give it with xacro_args= / "
                      f"--xacro-arg {arg}:=VALUE)" if arg is not None else _message(exc))
            msg = f"xacro cannot expand it: {detail}"
            if where != file:
                msg += f" (while expanding {file})"
            raise XacroError(msg, file=where) from exc
    notes = [ln for ln in chatter.getvalue().splitlines() if ln.startswith("warning")]
    if notes:
        warnings.warn(f"{file}: xacro: {'; '.join(sorted(set(notes)))}", stacklevel=2)
    _rewrite_package_uris(doc, dirs, file)
    text: str = doc.toprettyxml(indent="  ")
    return text


def _inner_xacro_error(exc: BaseException) -> XacroError | None:
    """Our own error raised inside xacro (it wraps exceptions in its own)."""
    seen = 0
    cur: Any = exc
    while cur is not None and seen < 20:
        if isinstance(cur, XacroError):
            return cur
        seen += 1
        cur = getattr(cur, "exc", None) or cur.__cause__ or cur.__context__
    return None


def _undefined_arg(exc: BaseException) -> str | None:
    """The argument name when xacro failed on an undefined ``$(arg NAME)``."""
    cur: Any = exc
    for _ in range(20):
        if cur is None:
            return None
        if type(cur).__name__ == "ArgException":
            return _message(cur)
        cur = getattr(cur, "exc", None) or cur.__cause__ or cur.__context__
    return None


def _failing_file(xacro: Any) -> str | None:
    """The innermost file xacro was reading when it failed (it keeps a stack)."""
    stack = [f for f in (getattr(xacro, "filestack", None) or []) if f]
    return str(stack[-1]) if stack else None


def xacro_source(packages: Mapping[str, str | os.PathLike[str]] | None,
                 args: Mapping[str, Any] | None) -> dict[str, Any]:
    """What a table's ``[source]`` records to expand its xacro file again (``r3kin validate``):
    ``xacro_args = ["k:=v", ...]`` and ``packages = ["NAME=DIR", ...]`` (absolute folders),
    in the CLI's syntax (read back by :func:`parse_xacro_args`, :func:`parse_package_map`)."""
    out: dict[str, Any] = {}
    if args:
        out["xacro_args"] = [f"{k}:={v}" for k, v in args.items()]
    if packages:
        out["packages"] = [f"{k}={Path(v).expanduser().resolve()}"
                           for k, v in packages.items()]
    return out
