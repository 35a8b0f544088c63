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
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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


def _load(path: Path, text: str | None = None) -> tuple[str, list[str], list[_Joint]]:
    """Robot name, link names and joints of the URDF at ``path`` (yourdfpy, no meshes), or
    of the URDF ``text`` expanded from the xacro file ``path``."""
    try:
        import yourdfpy
    except ImportError as exc:  # pragma: no cover - exercised only without yourdfpy
        raise MissingDependency("yourdfpy", "urdf", "Reading URDF files") from exc
    try:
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
        pose = pose @ j.origin  # joints above the base at zero
    base_pose = pose.copy()
    steps: list[Axis | Waypoint] = []
    for j in chain:
        pose = pose @ j.origin
        frame = FrameSpec(j.child, pose[:3, :3].copy())
        target = pose[:3, 3].copy()
        if j.type == "fixed":
            steps.append(Waypoint(target, frame))
            continue
        n = float(np.linalg.norm(j.axis))
        if not np.isfinite(n) or n == 0.0:
            raise TableError(f"joint {j.name!r} has a zero axis", file=file)
        axis = pose[:3, :3] @ (j.axis / n)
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
    table = build_table(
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
    return Robot(table)
