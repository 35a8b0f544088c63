"""MJCF (MuJoCo XML) -> NVO table (``from_mjcf``), read through MuJoCo's own compiler.

The file is compiled by ``mujoco.MjModel.from_xml_path`` (optional extra ``r3kin[mujoco]``)
and the chain is read from the compiled model, not from the XML: MuJoCo has then applied
``<compiler angle/eulerseq>``, default classes and ``childclass``, ``pos``/``quat``/
``euler``/``axisangle``/``xyaxes``/``zaxis``, ``<frame>``, ``<include>`` and ``<replicate>``
exactly as it simulates them — a second XML reader would be a second interpretation of the
format that could only disagree with MuJoCo. See docs/formats/mjcf.md.

Conventions:

* the CCR is MuJoCo's world frame; point A is the origin of ``base_body`` (default the
  world body); the TCP is ``tip_site`` (its frame) or the origin and frame of ``tip_body``;
* mechanical zero is ``qpos = 0`` for every hinge and slide joint (so a joint's ``ref`` is
  where MuJoCo draws the model, not the table's zero); joint values are MuJoCo's ``qpos``
  (rad, m); ball and free joints off the chain stay at their ``qpos0``;
* each hinge/slide joint on the chain keeps its name (unnamed joints are called
  ``BODY_joint0``, ``BODY_joint1``... in the body's order); each named body on the chain is a
  named frame at its origin, and so is the tip site;
* an active linear ``<equality><joint>`` makes joint1 a coupled row following joint2
  (:mod:`r3kin.convert.mjcf_equality`).
"""

from __future__ import annotations

import contextlib
import difflib
import os
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import MissingDependency
from ..robot import Robot
from ..table import TableError
from .compact import Axis, FrameSpec, Waypoint, build_table
from .mjcf_equality import chain_equalities

Array = NDArray[np.float64]

#: MuJoCo joint types (mjtJoint): free, ball, slide, hinge.
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_TYPE_NAMES = {_FREE: "free", _BALL: "ball", _SLIDE: "slide", _HINGE: "hinge"}


def import_mujoco(purpose: str = "Reading MJCF files") -> Any:
    """The ``mujoco`` module, or :class:`~r3kin.errors.MissingDependency`."""
    try:
        import mujoco
    except ImportError as exc:
        raise MissingDependency("mujoco", "mujoco", purpose) from exc
    return mujoco


def compile_mjcf(path: str | os.PathLike[str]) -> Any:
    """MuJoCo's compiled model (``mjModel``) of the MJCF file ``path``.

    Raises :class:`~r3kin.table.TableError` naming the file with MuJoCo's message (which
    names the element and line) when it does not compile.
    """
    mujoco = import_mujoco()
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such MJCF file")
    try:
        with mujoco_warnings(str(p)):
            return mujoco.MjModel.from_xml_path(str(p))
    except Exception as exc:  # MuJoCo raises ValueError for every compile error
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise TableError(f"MuJoCo cannot compile it: {text}", file=str(p)) from exc


@contextlib.contextmanager
def mujoco_warnings(file: str) -> Iterator[None]:
    """MuJoCo's compiler warnings as Python warnings naming ``file`` (instead of MuJoCo's
    default, a ``MUJOCO_LOG.TXT`` in the working folder)."""
    mujoco = import_mujoco()
    caught: list[str] = []
    saved = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda msg: caught.append(" ".join(str(msg).split())))
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(saved)
        for msg in dict.fromkeys(caught):
            warnings.warn(f"{file}: MuJoCo: {msg}", stacklevel=3)


def model_name(model: Any, path: Path) -> str:
    """``<mujoco model="...">`` (MuJoCo stores it first in ``names``), else the file stem."""
    name = bytes(model.names).split(b"\0", 1)[0].decode("utf-8", "replace")
    return name if name and name != "MuJoCo Model" else path.stem


def body_name(model: Any, body: int) -> str:
    """Name of body ``body``; ``"world"`` for 0, ``"body<ID>"`` when it has none."""
    name = str(model.body(body).name)
    return name or ("world" if body == 0 else f"body{body}")


def joint_name(model: Any, joint: int) -> str:
    """Name of joint ``joint``, or ``BODY_jointK`` (K its index in the body) when unnamed."""
    name = str(model.joint(joint).name)
    if name:
        return name
    b = int(model.jnt_bodyid[joint])
    return f"{body_name(model, b)}_joint{joint - int(model.body_jntadr[b])}"


def zero_configuration(model: Any) -> Array:
    """``qpos`` of mechanical zero: 0 for hinge and slide joints, ``qpos0`` for ball/free."""
    q = np.array(model.qpos0, dtype=float)
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in (_HINGE, _SLIDE):
            q[int(model.jnt_qposadr[j])] = 0.0
    return q


def find_body(model: Any, name: str, role: str, file: str) -> int:
    """Id of the body named ``name`` (``"world"`` is body 0), or a located error."""
    names = [body_name(model, b) for b in range(model.nbody)]
    if name in names:
        return names.index(name)
    close = difflib.get_close_matches(name, names, n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise TableError(f"{role} body {name!r} is not a body of this MJCF{hint}", file=file)


def find_site(model: Any, name: str, file: str) -> int:
    """Id of the site named ``name``, or a located error."""
    names = [str(model.site(s).name) for s in range(model.nsite)]
    if name in names:
        return names.index(name)
    close = difflib.get_close_matches(name, names, n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise TableError(f"tip site {name!r} is not a site of this MJCF{hint}", file=file)


def leaves_below(model: Any, base: int) -> list[int]:
    """Bodies below ``base`` (included) without child bodies, in body order."""
    parent = [int(p) for p in model.body_parentid]
    kids: dict[int, list[int]] = {}
    for b in range(1, model.nbody):
        kids.setdefault(parent[b], []).append(b)
    out, stack = [], [base]
    while stack:
        b = stack.pop()
        if b not in kids:
            out.append(b)
        stack.extend(reversed(kids.get(b, [])))
    return out


@dataclass(frozen=True)
class MjcfChain:
    """The chain ``base`` -> ``tip`` of a compiled model: body ids (base excluded, tip
    included) and the hinge/slide joint ids on it in MuJoCo's order."""

    base: int
    tip: int
    site: int | None
    bodies: tuple[int, ...]
    joints: tuple[int, ...]


def resolve_chain(model: Any, file: str, base_body: str | None = None,
                  tip_body: str | None = None, tip_site: str | None = None) -> MjcfChain:
    """Base, tip and the joints between them; located errors for every refusal."""
    base = 0 if base_body is None else find_body(model, base_body, "base", file)
    site = None if tip_site is None else find_site(model, tip_site, file)
    if site is not None:
        tip = int(model.site_bodyid[site])
        if tip_body is not None and find_body(model, tip_body, "tip", file) != tip:
            raise TableError(f"tip site {tip_site!r} is on body {body_name(model, tip)!r}, "
                             f"not on tip body {tip_body!r}", file=file)
    elif tip_body is not None:
        tip = find_body(model, tip_body, "tip", file)
    else:
        leaves = leaves_below(model, base)
        if len(leaves) != 1:
            names = ", ".join(body_name(model, b) for b in leaves)
            raise TableError(f"the tree below base body {body_name(model, base)!r} branches; "
                             f"choose the tip body or site (--tip / --tip-site) among its "
                             f"{len(leaves)} leaves: {names}", file=file)
        tip = leaves[0]
    bodies: list[int] = []
    b = tip
    while b != base and b != 0:
        bodies.append(b)
        b = int(model.body_parentid[b])
    if b != base or (tip == base and site is None):
        raise TableError(f"tip body {body_name(model, tip)!r} is not below base body "
                         f"{body_name(model, base)!r}"
                         + (" (they are the same body)" if tip == base else ""), file=file)
    bodies.reverse()
    joints: list[int] = []
    for body in bodies:
        first, count = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        for j in range(first, first + count):
            kind = int(model.jnt_type[j])
            if kind in (_FREE, _BALL):
                raise TableError(
                    f"body {body_name(model, body)!r} on the chain has a {_TYPE_NAMES[kind]} "
                    f"joint {joint_name(model, j)!r}; an NVO table has hinge (rotary) and "
                    "slide (telescope) rows only (choose a base body below it)", file=file)
            joints.append(j)
    return MjcfChain(base, tip, site, tuple(bodies), tuple(joints))


def from_mjcf(
    path: str | os.PathLike[str],
    base_body: str | None = None,
    tip_body: str | None = None,
    tip_site: str | None = None,
    *,
    name: str | None = None,
    title: str | None = None,
    notes: str | None = None,
) -> Robot:
    """The NVO table of the chain ``base_body`` -> ``tip_body`` / ``tip_site`` of an MJCF file.

    Parameters
    ----------
    path : the MJCF file (compiled by MuJoCo; needs ``r3kin[mujoco]``).
    base_body : body whose origin is point A; default the world body.
    tip_body : body whose origin and frame are the TCP; default the body of ``tip_site``, or
        the only leaf body below the base.
    tip_site : site whose position and frame are the TCP.
    name, title, notes : written to the table (defaults: file stem, a generated title).

    Raises
    ------
    TableError : naming the file and the body, joint or site: the file does not compile
        (MuJoCo's message names the element and line), a missing body or site, a tip not
        below the base, a branching tree without a tip, a ball or free joint on the chain,
        a joint equality on the chain that is not linear (see
        :mod:`r3kin.convert.mjcf_equality`).
    """
    mujoco = import_mujoco()
    p = Path(path)
    file = str(p)
    model = compile_mjcf(p)
    chain = resolve_chain(model, file, base_body, tip_body, tip_site)
    mimics, drivers = chain_equalities(model, chain.joints, file)
    data = mujoco.MjData(model)
    data.qpos[:] = zero_configuration(model)
    mujoco.mj_kinematics(model, data)

    def rot(x: Any) -> Array:
        return np.asarray(x, dtype=float).reshape(3, 3).copy()

    steps: list[Axis | Waypoint] = []
    joint_set = set(chain.joints)
    for body in chain.bodies:
        first, count = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        for j in range(first, first + count):
            if j not in joint_set:
                continue
            kind = "rotary" if int(model.jnt_type[j]) == _HINGE else "telescope"
            lo, hi = (float(x) for x in model.jnt_range[j])
            limits = (lo, hi) if bool(model.jnt_limited[j]) else None
            steps.append(Axis(joint_name(model, j), kind,  # type: ignore[arg-type]
                              np.array(data.xaxis[j], dtype=float),
                              np.array(data.xanchor[j], dtype=float), limits,
                              mimic=mimics.get(joint_name(model, j))))
        named = bool(model.body(body).name)
        steps.append(Waypoint(np.array(data.xpos[body], dtype=float),
                              FrameSpec(body_name(model, body), rot(data.xmat[body]))
                              if named else None))
    tool = rot(data.xmat[chain.tip])
    tip_label = body_name(model, chain.tip)
    if chain.site is not None:
        tip_label = str(model.site(chain.site).name)
        tool = rot(data.site_xmat[chain.site])
        taken = {body_name(model, b) for b in chain.bodies}
        steps.append(Waypoint(np.array(data.site_xpos[chain.site], dtype=float),
                              None if tip_label in taken else FrameSpec(tip_label, tool)))
    base_name = body_name(model, chain.base)
    source: dict[str, Any] = {"kind": "mjcf", "file": file, "model": model_name(model, p),
                              "base_body": base_name, "tip_body": body_name(model, chain.tip)}
    if chain.site is not None:
        source["tip_site"] = tip_label
    if notes:
        source["notes"] = notes
    table = build_table(
        np.array(data.xpos[chain.base], dtype=float), steps, tool,
        base_frame=FrameSpec(base_name, rot(data.xmat[chain.base])),
        name=name if name is not None else p.stem,
        title=title if title is not None else
        f"{source['model']}: {base_name} -> {tip_label} (from {p.name})",
        source=source,
        drivers=drivers,  # joint-equality drivers off the chain: free joints that turn no row
    )
    return Robot(table)
