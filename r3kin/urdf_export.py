"""NVO table -> URDF (stdlib XML only), so any table can be loaded by Pinocchio or yourdfpy.

Layout of the exported URDF (documented in docs/converters.md):

* root link ``ccr`` is the CCR; fixed joint ``ccr_to_point_A`` places link ``point_A`` at
  the base point;
* every kink point ``X`` is a link ``point_X``. Its frame is the NVO body frame: at
  mechanical zero it is aligned with the CCR axes, and it turns with every rotary row
  before ``X``;
* row ``k`` (``P/Q``) is one joint from ``point_P`` to ``point_Q`` named like the row's
  joint (fixed rows: ``segment_P_Q``), with origin ``length * u`` and axis ``sign * u``:
  ``revolute`` (limited) or ``continuous`` (unlimited) for rotary rows, ``prismatic`` for
  telescope rows. A ``rotary+telescope`` row is two joints through the extra link
  ``segment_P_Q_rotor`` (revolute first). The offset goes into the joint origin (a turn
  about ``u``, or extra length), so the URDF joint value equals r3kin's ``q``;
* link ``tcp`` (fixed joint ``tcp_joint``) is the TCP with the table's tool axes;
* each :class:`~r3kin.table.Frame` of the table is a link of the same name (``frame_``
  prefixed if the name is taken) on a fixed joint ``<name>_frame_joint``.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

import numpy as np

from .fileio import write_atomic
from .rotation import r3_unchecked
from .table import point_label

if TYPE_CHECKING:
    from .robot import Robot


def rpy_from_matrix(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw (rad) of a rotation ``rot`` (3, 3) = Rz(yaw) Ry(pitch) Rx(roll)."""
    r = np.asarray(rot, dtype=float)
    cp = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cp)
    # Near pitch = +-pi/2 roll is ill-conditioned; whatever error it has is a turn about the
    # (almost) common axis, which yaw absorbs when it is read from R Rx(roll)^T Ry(pitch)^T.
    roll = math.atan2(r[2, 1], r[2, 2]) if cp > 0.0 else 0.0
    cr, sr, cpi, spi = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cpi, 0.0, spi], [0.0, 1.0, 0.0], [-spi, 0.0, cpi]])
    m = r @ rx.T @ ry.T
    yaw = math.atan2(m[1, 0] - m[0, 1], m[0, 0] + m[1, 1])
    return (roll, pitch, yaw)


def _f(x: float) -> str:
    return repr(float(x) + 0.0)


def _vec(v: np.ndarray) -> str:
    return " ".join(_f(x) for x in v)


def urdf_element(robot: Robot, *, name: str | None = None) -> ET.Element:
    """The ``<robot>`` element of ``robot``'s table (see the module docstring)."""
    chain = robot.chain
    table = robot.table
    root = ET.Element("robot", name=name or table.name or "r3kin_robot")
    taken: set[str] = set()

    def link(link_name: str) -> str:
        ET.SubElement(root, "link", name=link_name)
        taken.add(link_name)
        return link_name

    def joint(jname: str, kind: str, parent: str, child: str, xyz: np.ndarray,
              rot: np.ndarray | None = None, axis: np.ndarray | None = None,
              limits: tuple[float, float] | None = None) -> None:
        j = ET.SubElement(root, "joint", name=jname, type=kind)
        ET.SubElement(j, "parent", link=parent)
        ET.SubElement(j, "child", link=child)
        rpy = (0.0, 0.0, 0.0) if rot is None else rpy_from_matrix(rot)
        ET.SubElement(j, "origin", xyz=_vec(xyz), rpy=_vec(np.array(rpy)))
        if axis is not None:
            ET.SubElement(j, "axis", xyz=_vec(axis))
        if kind in ("revolute", "prismatic"):
            attrs = {"effort": "0", "velocity": "0"}
            if limits is not None:
                attrs = {"lower": _f(limits[0]), "upper": _f(limits[1]), **attrs}
            ET.SubElement(j, "limit", attrs)
        taken.add(jname)

    point_links = [f"point_{point_label(i)}" for i in range(table.n_rows + 1)]
    link("ccr")
    link(point_links[0])
    joint("ccr_to_point_A", "fixed", "ccr", point_links[0], chain.base)
    rotor: dict[int, str] = {}
    names = table.joint_names
    for k in range(table.n_rows):
        u = chain.u[k]
        parent, child = point_links[k], point_links[k + 1]
        seg = f"segment_{point_label(k)}_{point_label(k + 1)}"
        jr, jt = int(chain.rot_joint[k]), int(chain.tel_joint[k])
        length = chain.length[k]
        if jr < 0 and jt < 0:
            link(child)
            joint(seg, "fixed", parent, child, length * u)
            continue
        if jr >= 0:
            lim = tuple(robot.limits[jr])
            bounded = bool(np.all(np.isfinite(lim)))
            kind = "revolute" if bounded else "continuous"
            turn = r3_unchecked(u, np.asarray(chain.offset[jr]))
            if jt >= 0:
                rotor[k] = link(f"{seg}_rotor")
                joint(names[jr], kind, parent, rotor[k], np.zeros(3), turn,
                      chain.sign[jr] * u, lim if bounded else None)
                parent = rotor[k]
            else:
                link(child)
                joint(names[jr], kind, parent, child, length * u, turn,
                      chain.sign[jr] * u, lim if bounded else None)
                continue
        lim = tuple(robot.limits[jt])
        bounded = bool(np.all(np.isfinite(lim)))
        link(child)
        joint(names[jt], "prismatic", parent, child, (length + chain.offset[jt]) * u,
              None, chain.sign[jt] * u, lim if bounded else None)
    link("tcp")
    joint("tcp_joint", "fixed", point_links[-1], "tcp", np.zeros(3), chain.tool)

    # Named frames, rigid with the link after row `after_row`, placed at mechanical zero.
    home = robot.forward(robot.zero()).points
    for i, f in enumerate(table.frames):
        k = f.after_row
        if k < f.point:
            parent, origin = point_links[k + 1], home[f.point] - home[k + 1]
        elif k == f.point and chain.tel_joint[k] < 0:
            parent, origin = point_links[k + 1], home[f.point] - home[k + 1]
        elif k == f.point:
            parent, origin = rotor.get(k, point_links[k]), np.zeros(3)
        else:
            raise ValueError(
                f"frame {f.name!r} at point {point_label(f.point)} follows row "
                f"{point_label(k)}/{point_label(k + 1)} beyond it; it cannot be exported"
            )
        fname = f.name if f.name not in taken else f"frame_{f.name}"
        link(fname)
        joint(f"{fname}_frame_joint", "fixed", parent, fname, origin, chain.frame_rot[i])
    return root


def urdf_text(robot: Robot, *, name: str | None = None) -> str:
    """The URDF text of ``robot``'s table."""
    root = urdf_element(robot, name=name)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def save_urdf(robot: Robot, path: str | os.PathLike[str], *, name: str | None = None) -> None:
    """Write ``robot`` as a URDF to ``path`` atomically (no partial file on failure)."""
    write_atomic(path, urdf_text(robot, name=name))
