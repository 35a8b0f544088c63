"""URDF -> NVO table (``from_urdf``), parsed with yourdfpy; meshes are never loaded.

Conventions (docs/converters.md):

* the CCR is the URDF's root link frame, every joint off the chain at its zero;
* point A is the origin of ``base_link``; the TCP is the origin of ``tip_link`` and the tool
  axes are its frame's axes at zero;
* joint values are the URDF's own, in URDF chain order: ``robot.fk(q)`` is the pose of
  ``tip_link`` for the URDF configuration ``q`` (every other joint at zero);
* each URDF joint on the chain keeps its name (``JointSpec.name``), each link on the chain is
  a :class:`~r3kin.table.Frame` named like the link, at the kink point of its origin.
"""

from __future__ import annotations

import difflib
import io
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from ..errors import MissingDependency
from ..robot import Robot
from ..table import JointSpec, Mimic, TableError
from .compact import Axis, FrameSpec, Waypoint, build_table
from .urdf_mimic import chain_mimics
from .urdf_rules import check_joint_geometry, joint_limits
from .xacro import description_stem, expand_xacro, is_xacro, xacro_source

_KINDS = {"revolute": "rotary", "continuous": "rotary", "prismatic": "telescope"}


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4)
    axis: np.ndarray  # (3,)
    limits: tuple[float, float] | None
    mimic: Mimic | None


def _check_xml(path: Path, text: str | None = None) -> None:
    """Raise :class:`TableError` naming ``path`` unless it (or the URDF ``text`` expanded
    from it) is well-formed XML with a ``<robot>`` root (yourdfpy would otherwise "recover"
    a broken file silently)."""
    try:
        if text is None:
            root = ElementTree.parse(path).getroot()
        else:
            root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        line, col = exc.position
        raise TableError(f"not a URDF file or it does not parse: not well-formed XML at "
                         f"line {line}, column {col + 1} (a binary, "
                         "truncated or non-UTF-8 file?)", file=str(path)) from None
    except OSError as exc:
        raise TableError(f"cannot read file: {exc.strerror or exc}", file=str(path)) from None
    if root.tag != "robot":
        raise TableError(f"not a URDF file: the root element is <{root.tag}>, not <robot>",
                         file=str(path))


def _load(path: Path, text: str | None = None) -> tuple[str, list[str], list[_Joint]]:
    """Robot name, link names and joints of the URDF at ``path`` (yourdfpy, no meshes), or
    of the URDF ``text`` expanded from the xacro file ``path``."""
    try:
        import yourdfpy
    except ImportError as exc:  # pragma: no cover - exercised only without yourdfpy
        raise MissingDependency("yourdfpy", "urdf", "Reading URDF files") from exc
    _check_xml(path, text)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # NaN origins: refused below
            urdf = yourdfpy.URDF.load(
                str(path) if text is None else io.BytesIO(text.encode("utf-8")),
                build_scene_graph=False,
                build_collision_scene_graph=False,
                load_meshes=False,
                load_collision_meshes=False,
            )
    except Exception as exc:  # yourdfpy/lxml raise many kinds; all mean "not a usable URDF"
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise TableError(f"not a URDF file or it does not parse: {msg}", file=str(path)) from exc
    robot = urdf.robot
    if robot is None or not robot.links:
        raise TableError("not a URDF file: no <robot> with links", file=str(path))
    joints = []
    for j in robot.joints:
        lim = joint_limits(j.name, j.type, j.limit, str(path))
        origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        if axis.shape != (3,):
            raise TableError(f"joint {j.name!r}: <axis xyz> needs 3 numbers, got {axis.size}",
                             file=str(path))
        if origin.shape != (4, 4):
            raise TableError(f"joint {j.name!r}: <origin xyz/rpy> need 3 numbers each",
                             file=str(path))
        check_joint_geometry(j.name, origin, axis, str(path))
        joints.append(
            _Joint(j.name, j.type, j.parent, j.child, origin, axis, lim,
                   _mimic(j, str(path)))
        )
    return robot.name or path.stem, [link.name for link in robot.links], joints


def _mimic(j: Any, file: str) -> Mimic | None:
    """The ``<mimic joint= multiplier= offset=>`` of yourdfpy joint ``j`` (defaults 1, 0)."""
    if j.mimic is None:
        return None
    m = j.mimic
    try:
        mult = 1.0 if m.multiplier is None else float(m.multiplier)
        off = 0.0 if m.offset is None else float(m.offset)
    except (TypeError, ValueError):
        mult = off = float("nan")
    if not (np.isfinite(mult) and np.isfinite(off)):
        raise TableError(f"joint {j.name!r}: <mimic> multiplier and offset must be finite "
                         f"numbers, got {m.multiplier!r}, {m.offset!r}", file=file)
    return Mimic(str(m.joint), mult, off)


def _missing_link(name: str, links: list[str], role: str, file: str) -> TableError:
    close = difflib.get_close_matches(name, links, n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    return TableError(f"{role} link {name!r} is not a link of this URDF{hint}", file=file)


def _leaves_below(link: str, children: dict[str, list[_Joint]]) -> list[str]:
    out: list[str] = []
    stack = [link]
    while stack:
        current = stack.pop()
        kids = children.get(current, [])
        if not kids:
            out.append(current)
        stack.extend(j.child for j in reversed(kids))
    return out


def erd_relative(path: Path) -> tuple[str, str | None]:
    """``(file, package)`` for the table's ``source``: the path relative to the
    example-robot-data share folder when it lies there, else the path as given."""
    from .sources import erd_share_dir

    try:
        share = erd_share_dir()
    except FileNotFoundError:
        return str(path), None
    try:
        rel = path.resolve().relative_to(share.resolve())
    except ValueError:
        return str(path), None
    return rel.as_posix(), "example-robot-data"


def from_urdf(
    path: str | os.PathLike[str],
    base_link: str | None = None,
    tip_link: str | None = None,
    *,
    name: str | None = None,
    title: str | None = None,
    notes: str | None = None,
    packages: Mapping[str, str | os.PathLike[str]] | None = None,
    xacro_args: Mapping[str, Any] | None = None,
) -> Robot:
    """The NVO table of the chain ``base_link`` -> ``tip_link`` of a URDF file, as a Robot.

    Parameters
    ----------
    path : the URDF file, or a xacro file (``*.xacro``, expanded by
        :func:`r3kin.convert.xacro.expand_xacro`; needs ``r3kin[xacro]``).
    base_link : link whose origin is point A; default the URDF's root link.
    tip_link : link whose frame is the TCP; default the only leaf below ``base_link``
        (an error listing the candidates when the tree branches).
    name, title, notes : written to the table (defaults: file stem, a generated title).
    packages : xacro only: package name -> folder for ``$(find NAME)`` / ``package://``.
    xacro_args : xacro only: ``$(arg NAME)`` values.

    Raises
    ------
    TableError : naming the file and the link or joint, for an unparsable file, a missing
        link, a tip not below the base, a branching tree without a tip, a floating or
        planar joint on the chain, a mimic of an unknown or fixed joint or a mimic cycle,
        a revolute/prismatic joint without ``<limit>`` or a non-finite origin/axis anywhere
        (docs/formats/urdf.md); for xacro input an
        :class:`~r3kin.convert.xacro.XacroError` naming the file (and the package).
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such URDF file")
    file = str(p)
    text = None
    if is_xacro(p):
        text = expand_xacro(p, packages, xacro_args)
    robot_name, links, joints = _load(p, text)
    _check_names(links, joints, file)
    link_set = set(links)
    children: dict[str, list[_Joint]] = {}
    parent_joint: dict[str, _Joint] = {}
    for j in joints:
        for role, link in (("parent", j.parent), ("child", j.child)):
            if link not in link_set:
                raise TableError(f"joint {j.name!r} names {role} link {link!r}, which is not "
                                 "defined", file=file)
        if j.child in parent_joint:
            raise TableError(f"link {j.child!r} is the child of two joints "
                             f"({parent_joint[j.child].name!r}, {j.name!r})", file=file)
        children.setdefault(j.parent, []).append(j)
        parent_joint[j.child] = j
    _check_cycles(parent_joint, file)
    roots = [link for link in links if link not in parent_joint]
    if len(roots) != 1:
        raise TableError(f"expected one root link, found {len(roots)}: {', '.join(roots)}",
                         file=file)
    root = roots[0]
    base = root if base_link is None else base_link
    if base not in link_set:
        raise _missing_link(base, links, "base", file)
    if tip_link is None:
        leaves = _leaves_below(base, children)
        if len(leaves) != 1:
            raise TableError(
                f"the tree below base link {base!r} branches; choose the tip link "
                f"(--tip / tip_link=) among its {len(leaves)} leaves: {', '.join(leaves)}",
                file=file,
            )
        tip = leaves[0]
    else:
        tip = tip_link
        if tip not in link_set:
            raise _missing_link(tip, links, "tip", file)

    def path_from_root(link: str) -> list[_Joint]:
        out = []
        while link in parent_joint:
            j = parent_joint[link]
            out.append(j)
            link = j.parent
        return out[::-1]

    to_tip = path_from_root(tip)
    to_base = path_from_root(base)
    if [j.name for j in to_tip[: len(to_base)]] != [j.name for j in to_base] or tip == base:
        raise TableError(
            f"tip link {tip!r} is not below base link {base!r}"
            + ("" if tip != base else " (they are the same link)"),
            file=file,
        )
    chain = to_tip[len(to_base) :]
    for j in chain:
        if j.type in ("floating", "planar"):
            raise TableError(
                f"joint {j.name!r} on the chain {base!r} -> {tip!r} is {j.type}; an NVO "
                "table has rotary and telescope rows only",
                file=file,
            )
        if j.type not in ("fixed", *_KINDS):
            raise TableError(f"joint {j.name!r} has unknown type {j.type!r}", file=file)
    mimics, drivers = chain_mimics(chain, {j.name: j for j in joints}, file)

    pose = np.eye(4)
    for j in to_base:
        with np.errstate(all="ignore"):  # overflow is refused below
            pose = pose @ j.origin  # joints above the base at zero
    if not np.all(np.isfinite(pose)):
        raise TableError(f"the joints above base link {base!r} put it at non-finite "
                         "coordinates (overflowing <origin> values)", file=file)
    base_pose = pose.copy()
    steps: list[Axis | Waypoint] = []
    for j in chain:
        with np.errstate(all="ignore"):
            pose = pose @ j.origin
        if not np.all(np.isfinite(pose)):
            raise TableError(f"joint {j.name!r}: its <origin> puts link {j.child!r} at "
                             f"non-finite coordinates {_text(pose[:3, 3])} (m)", file=file)
        frame = FrameSpec(j.child, pose[:3, :3].copy())
        target = pose[:3, 3].copy()
        if j.type == "fixed":
            steps.append(Waypoint(target, frame))
            continue
        big = float(np.max(np.abs(j.axis)))
        n = float(np.linalg.norm(j.axis / big)) * big if big > 0 else 0.0  # no overflow
        if n == 0.0:
            raise TableError(f"joint {j.name!r}: <axis xyz> is zero", file=file)
        axis = pose[:3, :3] @ ((j.axis / big) / (n / big))
        steps.append(Axis(j.name, _KINDS[j.type], axis, target,  # type: ignore[arg-type]
                          j.limits if j.type != "continuous" else None, frame=frame,
                          mimic=mimics.get(j.name)))
    rel, package = erd_relative(p)
    source: dict[str, Any] = {"kind": "urdf", "file": rel}
    if package:
        source["package"] = package
    if text is not None:
        source |= xacro_source(packages, xacro_args)
    source |= {"robot": robot_name, "base_link": base, "tip_link": tip}
    if notes:
        source["notes"] = notes
    try:
        with np.errstate(all="ignore"):  # huge offsets overflow: the table check refuses them
            table = _table(base_pose, steps, pose, base, robot_name, p, name, title, source,
                           drivers)
    except TableError as exc:  # name the URDF joint, not only the table row
        joint = _row_joint(exc, steps)
        raise TableError(f"{joint}the chain {base!r} -> {tip!r} gives no valid table: "
                         f"{exc}", file=file) from None
    return Robot(table)


def _table(base_pose: np.ndarray, steps: list[Axis | Waypoint], pose: np.ndarray, base: str,
           robot_name: str, p: Path, name: str | None, title: str | None,
           source: dict[str, Any], drivers: list[Any]) -> Any:
    tip = source["tip_link"]
    return build_table(
        base_pose[:3, 3],
        steps,
        pose[:3, :3],
        base_frame=FrameSpec(base, base_pose[:3, :3]),
        name=name if name is not None else description_stem(p),
        title=title if title is not None else f"{robot_name}: {base} -> {tip} (from {p.name})",
        source=source,
        # mimic drivers off the chain: free joints that turn no row
        drivers=[JointSpec(d.name, _KINDS[d.type], d.limits) for d in drivers],  # type: ignore[arg-type]
    )


def _row_joint(exc: TableError, steps: list[Axis | Waypoint]) -> str:
    """``"joint 'x': "`` when the URDF joint of the failing row is known, else ``""``."""
    names = [s.name for s in steps if isinstance(s, Axis)]
    for n in names:
        if n in exc.detail:
            return f"joint {n!r}: "
    return ""


def _text(v: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(x)) for x in np.ravel(v)) + "]"


def _check_names(links: list[str], joints: list[_Joint], file: str) -> None:
    """Duplicate link or joint names are refused (Pinocchio refuses them too)."""
    for what, names in (("link", links), ("joint", [j.name for j in joints])):
        seen: set[str] = set()
        for n in names:
            if n in seen:
                raise TableError(f"two <{what}> elements are named {n!r}; URDF {what} names "
                                 "must be unique", file=file)
            seen.add(n)
    for j in joints:
        if not np.all(np.isfinite(j.origin)):
            raise TableError(f"joint {j.name!r}: <origin xyz/rpy> must be finite numbers "
                             "(NaN or inf found)", file=file)


def _check_cycles(parent_joint: dict[str, _Joint], file: str) -> None:
    """Refuse joints that form a loop (each link has one parent, so walking up from any link
    either reaches a root or comes back to a link already on the walk)."""
    done: set[str] = set()
    for start in parent_joint:
        walk: list[str] = []
        on_walk: set[str] = set()
        link = start
        while link in parent_joint and link not in done:
            if link in on_walk:
                loop = [*walk[walk.index(link):], link]
                joints = [parent_joint[k].name for k in loop[:-1]]
                raise TableError(
                    f"joints {', '.join(repr(j) for j in joints)} form a cycle "
                    f"({' <- '.join(loop)}); a URDF must be a tree", file=file)
            walk.append(link)
            on_walk.add(link)
            link = parent_joint[link].parent
        done.update(walk)
