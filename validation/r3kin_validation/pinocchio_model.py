"""Pinocchio as the reference: a model, the map from r3kin joints to it, and batched queries.

Everything returned is in Pinocchio's world frame, which for a URDF model is the URDF root
link frame — r3kin's CCR for URDF-sourced tables. Joints of the Pinocchio model that r3kin's
chain does not drive stay at zero (their neutral configuration).

A loop over samples calling Pinocchio is fine here: Pinocchio is the reference, not the
code under test.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .urdf_mimic import Mimics, joint_map

Array = NDArray[np.float64]

#: Pinocchio joint kinds whose configuration is (cos, sin) of the angle (nq = 2, nv = 1).
_UNBOUNDED = ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
              "JointModelRevoluteUnboundedUnaligned")
_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
             *_UNBOUNDED)


class MappingError(ValueError):
    """The reference model cannot be matched to the r3kin table (names, joint kinds)."""


@dataclass(frozen=True)
class ReferenceResult:
    """What a reference computes for ``K`` configurations (every array in the CCR, SI).

    tcp : (K, 4, 4) pose of the tip frame.
    frames : name -> (K, 4, 4) pose of each mapped named frame.
    points : kink point index -> (K, 3) position of each mapped kink point.
    point_rotations : kink point index -> (K, 3, 3) rotation of the body frame at each mapped
        kink point (the NVO body frame: CCR-aligned at mechanical zero, turned by every
        rotary row before the point).
    joint_origins : joint name -> (K, 3) origin of each mapped joint.
    joint_axes : joint name -> (K, 3) unit joint axis (rotation axis or stroke direction).
    jacobian : (K, 6, dof) TCP Jacobian (linear; angular), or None.
    """

    tcp: Array
    frames: dict[str, Array] = field(default_factory=dict)
    points: dict[int, Array] = field(default_factory=dict)
    point_rotations: dict[int, Array] = field(default_factory=dict)
    joint_origins: dict[str, Array] = field(default_factory=dict)
    joint_axes: dict[str, Array] = field(default_factory=dict)
    jacobian: Array | None = None


class PinocchioReference:
    """A Pinocchio model with the r3kin chain's joints, tip, frames and points mapped onto it.

    Parameters
    ----------
    model : the Pinocchio model (fixed base).
    joint_names : r3kin joint names in chain order; each must name a 1-dof revolute or
        prismatic joint of ``model`` (continuous joints included).
    tip_frame : name of the Pinocchio frame whose origin and axes are r3kin's TCP.
    frame_names : r3kin named frames to compare, each a Pinocchio frame of the same name, or
        a mapping ``r3kin frame name -> Pinocchio frame name``.
    point_frames : kink point index -> Pinocchio frame name whose origin is that point.
    label : what the model was built from, for reports (e.g. ``"pinocchio (URDF)"``).
    """

    def __init__(
        self,
        model: pin.Model,
        joint_names: Sequence[str],
        tip_frame: str,
        *,
        frame_names: Sequence[str] | Mapping[str, str] = (),
        point_frames: Mapping[int, str] | None = None,
        label: str = "pinocchio",
        mimics: Mimics | None = None,
    ) -> None:
        self.model = model
        self.data = model.createData()
        self.label = label
        self.joint_names = tuple(joint_names)
        # Mimic followers that are ordinary joints of ``model``, set by the URDF's relation.
        present = [n for n in list(model.names)[1:]
                   if model.joints[model.getJointId(n)].shortname() != "JointModelMimic"]
        self.map = joint_map(self.joint_names, mimics or {}, present)
        self.driven = self.map.names  # free joints, then the followers
        self.joint_ids: list[int] = []
        self.idx_q: list[int] = []
        self.idx_v: list[int] = []
        self.unbounded: list[bool] = []
        self.revolute: list[bool] = []
        for name in self.driven:
            if not model.existJointName(name):
                raise MappingError(
                    f"joint {name!r} of the r3kin table is not in the Pinocchio model "
                    f"(its joints: {', '.join(list(model.names)[1:]) or 'none'})"
                )
            jid = model.getJointId(name)
            jm = model.joints[jid]
            kind = jm.shortname()
            if kind not in _REVOLUTE + _PRISMATIC:
                raise MappingError(
                    f"joint {name!r} is a Pinocchio {kind}; r3kin maps only 1-dof revolute, "
                    "continuous and prismatic joints"
                )
            self.joint_ids.append(jid)
            self.idx_q.append(jm.idx_q)
            self.idx_v.append(jm.idx_v)
            self.unbounded.append(kind in _UNBOUNDED)
            self.revolute.append(kind in _REVOLUTE)
        self.tip_id = self._frame_id(tip_frame, "tip")
        self.tip_frame = tip_frame
        pairs = (frame_names.items() if isinstance(frame_names, Mapping)
                 else ((n, n) for n in frame_names))
        self.frame_ids = {mine: self._frame_id(theirs, f"named frame {mine!r}: frame")
                          for mine, theirs in pairs}
        self.point_ids = {i: self._frame_id(n, f"kink point {i}")
                          for i, n in (point_frames or {}).items()}
        self.q_neutral = pin.neutral(model)

    def _frame_id(self, name: str, what: str) -> int:
        """Id of frame ``name``: the link (BODY) frame when a joint of the same name exists
        too (URDFs may name a joint like its child link), else the only frame so named."""
        model = self.model
        if model.existFrame(name, pin.FrameType.BODY):
            return int(model.getFrameId(name, pin.FrameType.BODY))
        matches = [i for i, f in enumerate(model.frames) if f.name == name]
        if not matches:
            raise MappingError(f"{what} {name!r} is not a frame of the Pinocchio model")
        if len(matches) > 1:
            kinds = ", ".join(str(model.frames[i].type) for i in matches)
            raise MappingError(f"{what} {name!r} names {len(matches)} Pinocchio frames "
                               f"({kinds}) and none is a link")
        return matches[0]

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def configuration(self, q: Array) -> Array:
        """Pinocchio configuration ``(nq,)`` for r3kin joint values ``q`` (dof,) (rad, m);
        mimic followers of the model set by the URDF's relation."""
        out = self.q_neutral.copy()
        values = self.map.a @ q + self.map.b
        for j in range(len(self.driven)):
            i = self.idx_q[j]
            if self.unbounded[j]:
                out[i], out[i + 1] = np.cos(values[j]), np.sin(values[j])
            else:
                out[i] = values[j]
        return out

    def tcp(self, q: Array) -> Array:
        """TCP poses ``(K, 4, 4)`` for ``q`` (K, dof): forward kinematics only."""
        out = np.empty((q.shape[0], 4, 4))
        for s in range(q.shape[0]):
            pin.framesForwardKinematics(self.model, self.data, self.configuration(q[s]))
            out[s] = self.data.oMf[self.tip_id].homogeneous
        return out

    def evaluate(self, q: Array, *, jacobian: bool = True) -> ReferenceResult:
        """Everything mapped, for ``q`` (K, dof)."""
        k = q.shape[0]
        model, data = self.model, self.data
        tcp = np.empty((k, 4, 4))
        frames = {n: np.empty((k, 4, 4)) for n in self.frame_ids}
        points = {i: np.empty((k, 3)) for i in self.point_ids}
        point_rot = {i: np.empty((k, 3, 3)) for i in self.point_ids}
        origins = {n: np.empty((k, 3)) for n in self.joint_names}
        axes = {n: np.empty((k, 3)) for n in self.joint_names}
        jac = np.empty((k, 6, self.dof)) if jacobian else None
        cols = np.asarray(self.idx_v, dtype=np.intp)  # free joints, then the followers
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for s in range(k):
            qp = self.configuration(q[s])
            pin.forwardKinematics(model, data, qp)
            pin.updateFramePlacements(model, data)
            tcp[s] = data.oMf[self.tip_id].homogeneous
            for n, fid in self.frame_ids.items():
                frames[n][s] = data.oMf[fid].homogeneous
            for i, fid in self.point_ids.items():
                points[i][s] = data.oMf[fid].translation
                point_rot[i][s] = data.oMf[fid].rotation
            pin.computeJointJacobians(model, data, qp)
            for j, name in enumerate(self.joint_names):
                jid = self.joint_ids[j]
                origins[name][s] = data.oMi[jid].translation
                # (6, nv); Pinocchio returns a flat (6,) array when nv == 1.
                col = np.reshape(pin.getJointJacobian(model, data, jid, lwa),
                                 (6, -1))[:, self.idx_v[j]]
                axes[name][s] = col[3:] if self.revolute[j] else col[:3]
            if jac is not None:
                full = pin.computeFrameJacobian(model, data, qp, self.tip_id, lwa)
                jac[s] = np.reshape(full, (6, -1))[:, cols] @ self.map.a  # chain rule
        return ReferenceResult(tcp, frames, points, point_rot, origins, axes, jac)


def model_from_urdf(path: str | os.PathLike[str]) -> pin.Model:
    """Pinocchio's own model of a URDF file (fixed base; meshes are not loaded)."""
    return pin.buildModelFromUrdf(os.fspath(path))


def versions() -> dict[str, str]:
    """Version of the Pinocchio in use."""
    return {"pinocchio": str(pin.__version__)}
