"""MuJoCo as the independent reference of the MJCF tests: ``mj_kinematics`` poses and
``mj_jacSite`` / ``mj_jacBody`` Jacobians, called directly (not through r3kin's harness)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
# The tests compile models directly too: MuJoCo's warnings become Python warnings rather
# than a MUJOCO_LOG.TXT in the working folder.
mujoco.set_mju_user_warning(lambda msg: warnings.warn(f"MuJoCo: {msg}", stacklevel=1))


def mj_worst(robot, model, q, *, site: str | None = None, body: str | None = None,
             jacobian: bool = True, relations=None) -> float:
    """Largest deviation of r3kin's TCP pose and Jacobian from MuJoCo's at each ``q``
    (K, dof); joints not in the table at qpos 0 (hinge/slide) or qpos0 (ball/free).
    ``relations``: joint1 -> (joint2, a0, a1), MuJoCo's linear joint equality ``y - y0 = a0
    + a1 (x - x0)`` (y0, x0: qpos0) applied to joint1 (joint2 a table joint), its Jacobian
    column added to joint2's times a1."""
    data = mujoco.MjData(model)
    names = [model.joint(j).name for j in range(model.njnt)]
    jids = [names.index(n) for n in robot.joint_names]
    qadr = [int(model.jnt_qposadr[j]) for j in jids]
    vadr = [int(model.jnt_dofadr[j]) for j in jids]
    coupled = [(int(model.jnt_qposadr[names.index(y)]), int(model.jnt_dofadr[names.index(y)]),
                robot.joint_names.index(x), a0, a1)
               for y, (x, a0, a1) in (relations or {}).items()]
    zero = np.array(model.qpos0)
    for j in range(model.njnt):
        if model.jnt_type[j] in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            zero[model.jnt_qposadr[j]] = 0.0
    tcp = robot.fk(q)
    jac = robot.jacobian(q) if jacobian else None
    worst = 0.0
    for k, qk in enumerate(q):
        data.qpos[:] = zero
        data.qpos[qadr] = qk
        for ya, _, xi, a0, a1 in coupled:
            data.qpos[ya] = model.qpos0[ya] + a0 + a1 * (qk[xi] - model.qpos0[qadr[xi]])
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        jp, jr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        if site is not None:
            i = model.site(site).id
            pos, rot = data.site_xpos[i], data.site_xmat[i].reshape(3, 3)
            mujoco.mj_jacSite(model, data, jp, jr, i)
        else:
            i = model.body(body).id
            pos, rot = data.xpos[i], data.xmat[i].reshape(3, 3)
            mujoco.mj_jacBody(model, data, jp, jr, i)
        worst = max(worst, np.abs(tcp[k, :3, 3] - pos).max(), np.abs(tcp[k, :3, :3] - rot).max())
        if jac is not None:
            ref = np.vstack([jp[:, vadr], jr[:, vadr]])
            for _, yv, xi, _, a1 in coupled:
                ref[:, xi] += a1 * np.concatenate([jp[:, yv], jr[:, yv]])
            worst = max(worst, np.abs(jac[k] - ref).max(initial=0.0))
    return worst
