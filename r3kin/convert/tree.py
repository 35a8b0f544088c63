"""Whole URDF trees: every base -> leaf chain (``r3kin validate --all-chains``) and one table
per tip (``r3kin convert --tip A --tip B -o DIR``).

A leaf is a link without child joints. Leaves can be skipped by name pattern (``fnmatch``,
e.g. ``*_camera_*`` for sensor frames); a leaf whose chain has no moving joint (a frame
fixed to the base) is skipped too, and every skipped leaf is listed with its reason — none
is dropped silently.
"""

from __future__ import annotations

import fnmatch
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..robot import Robot
from ..table import TableError
from .urdf import _leaves_below, _load, from_urdf
from .xacro import description_stem, expand_xacro, is_xacro


@dataclass(frozen=True)
class Chain:
    """One base -> tip chain of a tree and the moving joints on it, in chain order."""

    base: str
    tip: str
    joints: tuple[str, ...]


@dataclass
class TreeChains:
    """The chains of one file: those to use, and ``skipped`` leaf -> reason."""

    file: str
    base: str
    chains: list[Chain] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)


def urdf_chains(
    path: str | os.PathLike[str],
    base_link: str | None = None,
    skip_leaf: Sequence[str] = (),
    *,
    packages: Mapping[str, str | os.PathLike[str]] | None = None,
    xacro_args: Mapping[str, Any] | None = None,
) -> TreeChains:
    """Every chain from ``base_link`` (default the root) to a leaf below it.

    Raises :class:`~r3kin.table.TableError` naming the file for an unparsable file or an
    unknown base link.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such URDF file")
    file = str(p)
    text = expand_xacro(p, packages, xacro_args) if is_xacro(p) else None
    _, links, joints = _load(p, text)
    children: dict[str, list[Any]] = {}
    parent_joint: dict[str, Any] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
        parent_joint[j.child] = j
    roots = [link for link in links if link not in parent_joint]
    if base_link is None and len(roots) != 1:
        raise TableError(f"expected one root link, found {len(roots)}: {', '.join(roots)}",
                         file=file)
    base = roots[0] if base_link is None else base_link
    if base not in set(links):
        raise TableError(f"base link {base!r} is not a link of this URDF", file=file)
    out = TreeChains(file, base)
    for leaf in _leaves_below(base, children):
        pattern = next((pat for pat in skip_leaf if fnmatch.fnmatchcase(leaf, pat)), None)
        if pattern is not None:
            out.skipped[leaf] = f"matches --skip-leaf {pattern!r}"
            continue
        moving: list[str] = []
        link = leaf
        while link != base and link in parent_joint:
            j = parent_joint[link]
            if j.type != "fixed":
                moving.append(j.name)
            link = j.parent
        if not moving:
            out.skipped[leaf] = "no moving joint between the base and this leaf"
            continue
        out.chains.append(Chain(base, leaf, tuple(reversed(moving))))
    return out


def convert_tips(
    path: str | os.PathLike[str],
    tips: Sequence[str],
    out_dir: str | os.PathLike[str],
    base_link: str | None = None,
    *,
    packages: Mapping[str, str | os.PathLike[str]] | None = None,
    xacro_args: Mapping[str, Any] | None = None,
) -> list[tuple[Path, Robot]]:
    """Write ``out_dir/STEM-TIP.toml`` for each tip link; returns ``(path, robot)`` pairs.

    Every chain is converted before anything is written, so a tip that fails leaves no
    file behind; ``out_dir`` is created when missing.
    """
    if len(set(tips)) != len(tips):
        raise InputError(f"{path}: a tip is given twice: {', '.join(tips)}")
    stem = description_stem(path)
    robots = []
    for tip in tips:
        name = f"{stem}-{tip}"
        robots.append((name, from_urdf(path, base_link, tip, name=name, packages=packages,
                                       xacro_args=xacro_args)))
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder}: -o must be a folder when several --tip are given")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, robot in robots:
        target = folder / f"{name}.toml"
        robot.save(target)
        written.append((target, robot))
    return written
