"""MuJoCo as a second reference: its compiled model of an MJCF or a URDF, mapped onto the
r3kin chain, queried with ``mj_kinematics`` (``xpos``/``xmat`` of bodies and sites,
``xanchor``/``xaxis`` of joints) and ``mj_jacSite`` / ``mj_jacBody`` (after ``mj_comPos``).

Joint values: r3kin's ``q`` is MuJoCo's ``qpos`` of the mapped hinge/slide joints; every
other hinge/slide joint is at 0 and ball/free joints at ``qpos0`` — the converters'
mechanical zero (docs/formats/mjcf.md).

For a URDF, MuJoCo compiles a copy without ``<visual>``/``<collision>`` (meshes are not
needed for kinematics and ``package://`` paths would not resolve) and without
``<inertial>`` (MuJoCo rejects inertias that violate the triangle inequality, which some
URDFs carry, and inertia plays no part in kinematics), with
``<compiler fusestatic="false">`` so that links behind fixed joints stay bodies and
``boundmass``/``boundinertia`` so that the massless links compile. Any chain link or frame that
MuJoCo's model still lacks is reported by :func:`missing_bodies`, never skipped silently.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from r3kin.convert.mjcf import joint_name, zero_configuration

from .pinocchio_model import MappingError, ReferenceResult
from .results import Array
from .urdf_mimic import Mimics, joint_map

#: MuJoCo joint types (mjtJoint) r3kin maps.
_SLIDE, _HINGE = 2, 3

#: Added to a URDF before MuJoCo compiles it (kinematics only; see the module docstring).
URDF_COMPILER = {"fusestatic": "false", "discardvisual": "true", "boundmass": "1e-6",
                 "boundinertia": "1e-9", "strippath": "false"}


def _mujoco() -> Any:
    from r3kin.convert.mjcf import import_mujoco

    return import_mujoco("MuJoCo as a validation reference")


def model_from_mjcf(path: str | os.PathLike[str]) -> Any:
    """MuJoCo's compiled model of an MJCF file (same compile as ``r3kin.from_mjcf``)."""
    from r3kin.convert.mjcf import compile_mjcf

    return compile_mjcf(path)


def mjcf_mimics(model: Any) -> dict[str, tuple[str, float, float]]:
    """The compiled model's active linear joint equalities as mimic relations about
    ``qpos = 0``: joint1 -> (joint2, a1, y0 + a0 - a1 x0), from MuJoCo's ``y - y0 = a0 +
    a1 (x - x0)`` with ``y0, x0`` the joints' ``qpos0`` (read here from ``eq_data``, not
    from r3kin). Locks (no joint2) and higher-order polynomials are left out."""
    out: dict[str, tuple[str, float, float]] = {}
    for e in range(model.neq):
        y, x = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        a = np.asarray(model.eq_data[e, :5], dtype=float)
        if int(model.eq_type[e]) != 2 or not model.eq_active0[e] or x < 0 or a[2:].any():
            continue  # 2: mjEQ_JOINT
        y0, x0 = (float(model.qpos0[int(model.jnt_qposadr[j])]) for j in (y, x))
        out[joint_name(model, y)] = (joint_name(model, x), float(a[1]),
                                     y0 + float(a[0]) - float(a[1]) * x0)
    return out


def urdf_for_mujoco(text: str) -> str:
    """The URDF ``text`` with geometry removed and the MuJoCo compiler options above."""
    root = ET.fromstring(text)
    for link in root.iter("link"):
        for tag in ("visual", "collision", "inertial"):
            for el in link.findall(tag):
                link.remove(el)
    for old in root.findall("mujoco"):
        root.remove(old)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", URDF_COMPILER)
    return ET.tostring(root, encoding="unicode")


def model_from_urdf_text(text: str, file: str = "URDF") -> Any:
    """MuJoCo's compiled model of a URDF (given as text; see :func:`urdf_for_mujoco`);
    ``file`` names it in warnings."""
    from r3kin.convert.mjcf import mujoco_warnings

    mujoco = _mujoco()
    try:
        with mujoco_warnings(file):
            return mujoco.MjModel.from_xml_string(urdf_for_mujoco(text))
    except Exception as exc:
        raise MappingError(f"MuJoCo cannot compile the URDF: {' '.join(str(exc).split())}"
                           ) from exc


def model_from_urdf(path: str | os.PathLike[str]) -> Any:
    """MuJoCo's compiled model of a URDF file."""
    return model_from_urdf_text(Path(path).read_text(encoding="utf-8"), str(path))


def body_names(model: Any) -> list[str]:
    return [str(model.body(b).name) for b in range(model.nbody)]


def missing_bodies(model: Any, names: Sequence[str]) -> list[str]:
    """Which of ``names`` (links, frames) are neither a body nor a site of ``model``."""
    have = set(body_names(model)) | {str(model.site(s).name) for s in range(model.nsite)}
    return [n for n in names if n not in have]


class MujocoReference:
    """A MuJoCo model with the r3kin chain's joints, tip and named frames mapped onto it.

    Parameters
    ----------
    model : MuJoCo's compiled model (``mjModel``).
    joint_names : r3kin joint names in chain order, each a hinge or slide joint of ``model``
        (unnamed joints as :func:`r3kin.convert.mjcf.joint_name` calls them).
    tip : the body (``tip_is_site=False``) or site whose frame is r3kin's TCP.
    frame_names : r3kin named frames to compare; each must be a body or a site of ``model``
        (those that are not are left out and listed in :attr:`unmapped_frames`).
    label : for reports (e.g. ``"mujoco-mjcf"``).
    """

    def __init__(self, model: Any, joint_names: Sequence[str], tip: str, *,
                 tip_is_site: bool = False, frame_names: Sequence[str] = (),
                 label: str = "mujoco", mimics: Mimics | None = None) -> None:
        mujoco = _mujoco()
        self.mujoco = mujoco
        self.model = model
        self.data = mujoco.MjData(model)
        self.label = label
        self.joint_names = tuple(joint_names)
        names = {joint_name(model, j): j for j in range(model.njnt)}
        # URDF mimic followers (MuJoCo keeps them as joints with an equality constraint,
        # which kinematics ignores): set by the URDF's relation, Jacobian by the chain rule.
        self.map = joint_map(self.joint_names, mimics or {}, list(names))
        self.joint_ids: list[int] = []
        for n in self.map.names:
            if n not in names:
                raise MappingError(f"joint {n!r} of the r3kin table is not in the MuJoCo model "
                                   f"(its joints: {', '.join(names) or 'none'})")
            j = names[n]
            if int(model.jnt_type[j]) not in (_HINGE, _SLIDE):
                raise MappingError(f"joint {n!r} is not a MuJoCo hinge or slide joint")
            self.joint_ids.append(j)
        self.hinge = [int(model.jnt_type[j]) == _HINGE for j in self.joint_ids]
        self.qadr = np.array([int(model.jnt_qposadr[j]) for j in self.joint_ids], dtype=np.intp)
        self.vadr = np.array([int(model.jnt_dofadr[j]) for j in self.joint_ids], dtype=np.intp)
        bodies = body_names(model)
        sites = [str(model.site(s).name) for s in range(model.nsite)]
        self.tip_is_site = tip_is_site
        pool = sites if tip_is_site else bodies
        if tip not in pool:
            raise MappingError(f"tip {'site' if tip_is_site else 'body'} {tip!r} is not in the "
                               "MuJoCo model")
        self.tip_id = pool.index(tip)
        # Named frames: bodies first (a URDF link), else sites (an MJCF tip site).
        self.frame_bodies = {n: bodies.index(n) for n in frame_names if n in bodies}
        self.frame_sites = {n: sites.index(n) for n in frame_names
                            if n not in self.frame_bodies and n in sites}
        self.unmapped_frames = [n for n in frame_names
                                if n not in self.frame_bodies and n not in self.frame_sites]
        self.q_zero = zero_configuration(model)

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def _pose(self, pos: Any, mat: Any) -> Array:
        out = np.eye(4)
        out[:3, :3] = np.asarray(mat).reshape(3, 3)
        out[:3, 3] = pos
        return out

    def tcp(self, q: Array) -> Array:
        """TCP poses ``(K, 4, 4)`` for ``q`` (K, dof)."""
        return self.evaluate(q, jacobian=False).tcp

    def evaluate(self, q: Array, *, jacobian: bool = True) -> ReferenceResult:
        """Everything mapped, for ``q`` (K, dof) (rad, m)."""
        mj, m, d = self.mujoco, self.model, self.data
        k = q.shape[0]
        tcp = np.empty((k, 4, 4))
        frames = {n: np.empty((k, 4, 4)) for n in [*self.frame_bodies, *self.frame_sites]}
        origins = {n: np.empty((k, 3)) for n in self.joint_names}
        axes = {n: np.empty((k, 3)) for n in self.joint_names}
        jac = np.empty((k, 6, self.dof)) if jacobian else None
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for s in range(k):
            d.qpos[:] = self.q_zero
            d.qpos[self.qadr] = self.map.a @ q[s] + self.map.b
            mj.mj_kinematics(m, d)
            if self.tip_is_site:
                tcp[s] = self._pose(d.site_xpos[self.tip_id], d.site_xmat[self.tip_id])
            else:
                tcp[s] = self._pose(d.xpos[self.tip_id], d.xmat[self.tip_id])
            for n, b in self.frame_bodies.items():
                frames[n][s] = self._pose(d.xpos[b], d.xmat[b])
            for n, i in self.frame_sites.items():
                frames[n][s] = self._pose(d.site_xpos[i], d.site_xmat[i])
            for c, n in enumerate(self.joint_names):  # the free joints come first
                origins[n][s] = d.xanchor[self.joint_ids[c]]
                axes[n][s] = d.xaxis[self.joint_ids[c]]
            if jac is not None:
                mj.mj_comPos(m, d)
                if self.tip_is_site:
                    mj.mj_jacSite(m, d, jp, jr, self.tip_id)
                else:
                    mj.mj_jacBody(m, d, jp, jr, self.tip_id)
                jac[s, :3] = jp[:, self.vadr] @ self.map.a
                jac[s, 3:] = jr[:, self.vadr] @ self.map.a
        return ReferenceResult(tcp, frames, {}, {}, origins, axes, jac)


def versions() -> dict[str, str]:
    """Version of the MuJoCo in use ("" when it is not installed)."""
    try:
        import mujoco
    except ImportError:
        return {}
    return {"mujoco": str(mujoco.__version__)}
