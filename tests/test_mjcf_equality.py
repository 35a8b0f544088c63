"""MJCF joint equalities (``<equality><joint joint1= joint2= polycoef=>``) as coupled rows,
against MuJoCo: its kinematics with the relation applied (set here from the polycoef the
test writes), and MuJoCo's own constraint residual, which must vanish at those values."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mj_reference import mujoco
from test_kinematics import numeric_jacobian

from r3kin.cli import main
from r3kin.convert.mjcf import from_mjcf
from r3kin.kinematics import cascade_reference
from r3kin.table import TableError

# An arm, a slide "lift" (ref 0.01), a hinge "wrist" (ref 0.3) coupled to the lift on the
# chain, and a gripper: "left" (ref 0.005) off the chain drives "right" on it.
GRIPPER = """<mujoco model="g"><worldbody>
<body name="b1" pos="0 0 0.1"><joint name="j1" axis="0 0 1"/><geom size=".05"/>
 <body name="b2" pos="0 0.1 0.3" euler="0.2 0 0.1">
  <joint name="lift" type="slide" axis="0 0 1" ref="0.01"/><geom size=".05"/>
  <body name="b3" pos="0.2 0 0"><joint name="wrist" axis="1 0 0" ref="0.3"/>
   <geom size=".05"/>
   <body name="lfinger" pos="0 0.02 0.05">
    <joint name="left" type="slide" axis="0 1 0" ref="0.005"/><geom size=".01"/></body>
   <body name="rfinger" pos="0 -0.02 0.05">
    <joint name="right" type="slide" axis="0 -1 0" range="0 0.04"/><geom size=".01"/>
    <site name="tip" pos="0 0 0.03"/></body>
  </body></body></body></worldbody>
<equality>{eqs}</equality></mujoco>"""

#: joint1 -> (joint2, polycoef a0..a4)
RELATIONS = {"wrist": ("lift", (0.1, -2.5, 0, 0, 0)), "right": ("left", (0.002, 1.5, 0, 0, 0))}


def write(tmp_path, relations=RELATIONS, extra="", name="g.xml"):
    eqs = "".join(f'<joint joint1="{y}" joint2="{x}" polycoef="{" ".join(map(str, c))}"/>'
                  for y, (x, c) in relations.items()) + extra
    path = tmp_path / name
    path.write_text(GRIPPER.format(eqs=eqs))
    return path


def mujoco_with_relations(model, robot, q, relations):
    """MuJoCo's TCP pose (K, 4, 4) at ``q``: free joints as given, each joint1 from MuJoCo's
    documented ``y - y0 = a0 + a1 (x - x0)`` (y0, x0: qpos0); the largest equality residual
    MuJoCo itself computes (``efc_pos``) at those configurations."""
    data = mujoco.MjData(model)
    adr = {model.joint(j).name: int(model.jnt_qposadr[j]) for j in range(model.njnt)}
    out, residual = [], 0.0
    for qk in q:
        data.qpos[:] = 0.0
        for n, v in zip(robot.joint_names, qk):
            data.qpos[adr[n]] = v
        for y, (x, c) in relations.items():
            y0, x0 = model.qpos0[adr[y]], model.qpos0[adr[x]]
            data.qpos[adr[y]] = y0 + c[0] + c[1] * (data.qpos[adr[x]] - x0)
        mujoco.mj_forward(model, data)
        eq = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        residual = max(residual, float(np.abs(data.efc_pos[eq]).max(initial=0.0)))
        i = model.site("tip").id
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = data.site_xmat[i].reshape(3, 3), data.site_xpos[i]
        out.append(pose)
    return np.array(out), residual


def test_linear_joint_equalities_are_coupled_rows_and_agree_with_mujoco(tmp_path):
    path = write(tmp_path)
    robot = from_mjcf(path, tip_site="tip")
    assert robot.joint_names == ("j1", "lift", "left")  # "left": a table driver
    assert robot.coupled_joints == ("wrist", "right")
    assert [d.name for d in robot.table.drivers] == ["left"]
    model = mujoco.MjModel.from_xml_path(str(path))
    q = np.random.default_rng(3).uniform(-0.5, 0.5, size=(40, robot.dof))
    want, residual = mujoco_with_relations(model, robot, q, RELATIONS)
    assert residual <= 1e-12  # MuJoCo agrees the relation holds there
    assert np.abs(robot.fk(q) - want).max() <= 1e-12
    for qi, w in zip(q[:5], want):
        np.testing.assert_allclose(cascade_reference(robot.chain, qi)[1], w, atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(q[0]), numeric_jacobian(robot, q[0]), atol=1e-6)


def test_validate_applies_the_equalities(tmp_path, capsys):
    path = write(tmp_path)
    assert main(["validate", str(path), "--tip-site", "tip", "--samples", "20",
                 "--ik-samples", "2", "--no-progress"]) == 0
    assert "PASS" in capsys.readouterr().out


def test_inactive_equalities_and_locks_are_not_applied(tmp_path):
    path = write(tmp_path, {}, '<joint joint1="wrist" joint2="lift" active="false"/>'
                 '<joint joint1="right"/>')
    robot = from_mjcf(path, tip_site="tip")
    assert robot.coupled_joints == () and robot.joint_names == ("j1", "lift", "wrist", "right")


@pytest.mark.parametrize(("relations", "extra", "message"), [
    ({"wrist": ("lift", (0, 1, 0.5, 0, 0))}, "",
     "joint 'wrist' (body 'b3'): joint equality to 'lift' has polycoef 0.0 1.0 0.5 0.0 0.0; "
     "only a linear coupling"),
    ({"right": ("left", (0, 1, 0, 0, 0))}, '<joint joint1="right" joint2="j1"/>',
     "joint 'right' (body 'rfinger') is joint1 of 2 active joint equalities"),
    ({"right": ("left", (0, 1, 0, 0, 0)), "left": ("right", (0, 1, 0, 0, 0))}, "",
     "mimic joints form a cycle"),
])
def test_refusals_name_file_body_and_joint(tmp_path, relations, extra, message):
    path = write(tmp_path, relations, extra)
    with pytest.raises(TableError, match=re.escape(message)) as err:
        from_mjcf(path, tip_site="tip")
    assert str(path) in str(err.value)


def test_a_nonlinear_equality_off_the_chain_is_not_needed(tmp_path):
    path = write(tmp_path, {"left": ("j1", (0, 1, 0.3, 0, 0))})
    robot = from_mjcf(path, tip_site="tip")
    assert robot.coupled_joints == ()


_coef = st.sampled_from([0.0, 0.0, 1.0, -2.0, 0.5, 1e-3])


@settings(max_examples=25, deadline=None)
@given(st.tuples(*[_coef] * 5), st.tuples(*[_coef] * 5),
       st.sampled_from(["lift", "j1", "left"]))
def test_fuzz_polycoef_converts_right_or_is_located(tmp_path_factory, c1, c2, driver):
    relations = {"wrist": (driver, c1), "right": ("left", c2)}
    path = write(tmp_path_factory.mktemp("eq"), relations)
    try:
        robot = from_mjcf(path, tip_site="tip")
    except TableError as exc:
        assert str(path) in str(exc) and "polycoef" in str(exc)
        assert any(c[2:] != (0.0, 0.0, 0.0) for c in (c1, c2))
        return
    assert all(c[2:] == (0.0, 0.0, 0.0) for c in (c1, c2))
    model = mujoco.MjModel.from_xml_path(str(path))
    q = np.random.default_rng(0).uniform(-0.5, 0.5, size=(5, robot.dof))
    want, residual = mujoco_with_relations(model, robot, q, relations)
    assert residual <= 1e-12
    assert np.abs(robot.fk(q) - want).max() <= 1e-12
