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
  ``segment_P_Q_rotor`` (revolute first). A coupled row's joint carries
  ``<mimic joint= multiplier= offset=>`` naming its free driver (a chain of couplings
  resolved to one relation, in SI); a table driver (a free joint that turns no row) is a
  joint from link ``drivers`` (fixed to ``ccr``) to a link ``driver_<name>`` of its own.
  The offset goes into the joint origin (a turn about ``u``, or extra length), so the URDF
  joint value equals r3kin's ``q``;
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
              limits: tuple[float, float] | None = None,
              mimic: tuple[str, float, float] | None = None) -> None:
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
        if mimic is not None:
            ET.SubElement(j, "mimic", joint=mimic[0], multiplier=_f(mimic[1]),
                          offset=_f(mimic[2]))
        taken.add(jname)

    point_links = [f"point_{point_label(i)}" for i in range(table.n_rows + 1)]
    link("ccr")
    specs = _joint_specs(robot)
    # A driver turns no row: a joint on a link of its own, in a subtree that comes before
    # the chain's (Pinocchio's mimic model wants a mimicked joint before its mimic joints;
    # urdfdom orders a link's children by joint name: "ccr_drivers" < "ccr_to_point_A").
    if table.drivers:
        link("drivers")
        joint("ccr_drivers", "fixed", "ccr", "drivers", np.zeros(3))
    for d in table.drivers:
        _, _, lim, _ = specs[d.name]
        kind = "prismatic" if d.kind == "telescope" else "revolute" if lim else "continuous"
        dlink = link(f"driver_{d.name}")
        joint(d.name, kind, "drivers", dlink, np.zeros(3), None, np.array([0.0, 0.0, 1.0]), lim)
    link(point_links[0])
    joint("ccr_to_point_A", "fixed", "ccr", point_links[0], chain.base)
    rotor: dict[int, str] = {}
    for k, row in enumerate(table.rows):
        u = chain.u[k]
        parent, child = point_links[k], point_links[k + 1]
        seg = f"segment_{point_label(k)}_{point_label(k + 1)}"
        rs, ts = row.rotary_joint, row.telescope_joint
        length = chain.length[k]
        if rs is None and ts is None:
            link(child)
            joint(seg, "fixed", parent, child, length * u)
            continue
        if rs is not None:
            sign, off, lim, mim = specs[rs.name]
            kind = "revolute" if lim is not None else "continuous"
            turn = r3_unchecked(u, np.asarray(off))
            if ts is not None:
                rotor[k] = link(f"{seg}_rotor")
                joint(rs.name, kind, parent, rotor[k], np.zeros(3), turn, sign * u, lim, mim)
                parent = rotor[k]
            else:
                link(child)
                joint(rs.name, kind, parent, child, length * u, turn, sign * u, lim, mim)
                continue
        assert ts is not None
        sign, off, lim, mim = specs[ts.name]
        link(child)
        joint(ts.name, "prismatic", parent, child, (length + off) * u, None, sign * u, lim, mim)
    link("tcp")
    joint("tcp_joint", "fixed", point_links[-1], "tcp", np.zeros(3), chain.tool)

    # Named frames, rigid with the link after row `after_row`, placed at mechanical zero
    # (every NVO value 0: the points are the home vectors' sums; a coupled row need not be
    # at zero for any q).
    home = np.vstack([chain.base, chain.base + np.cumsum(chain.length[:, None] * chain.u,
                                                         axis=0)])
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


def _joint_specs(robot: Robot) -> dict[str, tuple[float, float, tuple[float, float] | None,
                                                 tuple[str, float, float] | None]]:
    """Per joint name (free and coupled): sign, offset (SI), finite limits (SI) or None,
    and for a coupled joint its ``<mimic>`` (the free driver, multiplier, offset; a chain of
    couplings resolved, as Pinocchio's mimic model takes one level only)."""
    from .coupling import resolve

    chain, table = robot.chain, robot.table
    out: dict[str, tuple[float, float, tuple[float, float] | None,
                         tuple[str, float, float] | None]] = {}
    for i, name in enumerate(robot.joint_names):
        lim = (float(robot.limits[i, 0]), float(robot.limits[i, 1]))
        out[name] = (float(chain.sign[i]), float(chain.offset[i]),
                     lim if np.all(np.isfinite(lim)) else None, None)
    couplings = resolve(table)
    for spec in table.coupled_joints:
        scale = table.units.joint_scale(spec.kind)
        c = couplings[spec.name]
        clim = None if spec.limits is None else (spec.limits[0] * scale, spec.limits[1] * scale)
        if clim is not None and not np.all(np.isfinite(clim)):
            clim = None
        out[spec.name] = (float(spec.sign), spec.offset * scale, clim,
                          (robot.joint_names[c.driver], c.multiplier, c.offset))
    return out


def urdf_text(robot: Robot, *, name: str | None = None) -> str:
    """The URDF text of ``robot``'s table."""
    root = urdf_element(robot, name=name)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def save_urdf(robot: Robot, path: str | os.PathLike[str], *, name: str | None = None) -> None:
    """Write ``robot`` as a URDF to ``path`` atomically (no partial file on failure)."""
    write_atomic(path, urdf_text(robot, name=name))
