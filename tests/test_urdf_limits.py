"""URDF limit conventions, as Pinocchio reads them: ``lower > upper`` is unlimited (with a
warning naming file and joint); a revolute/prismatic joint without ``<limit>`` is refused
(the URDF spec requires it and Pinocchio rejects the file); non-finite origins are refused."""

from __future__ import annotations

import numpy as np
import pytest

from r3kin.convert import from_urdf
from r3kin.convert.urdf_rules import URDFLimitWarning
from r3kin.table import TableError

pin = pytest.importorskip("pinocchio")

LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'


def urdf(tmp_path, j2_limit: str, j2_type: str = "revolute", origin: str = "0.3 0 0.1"):
    path = tmp_path / "pb.urdf"
    path.write_text(f"""<robot name="pb"><link name="base"/><link name="a"/><link name="b"/>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <joint name="j2" type="{j2_type}"><parent link="a"/><child link="b"/>
    <origin xyz="{origin}"/><axis xyz="0 1 0"/>{j2_limit}</joint>
  <joint name="fix" type="fixed"><parent link="b"/><child link="tool"/>
    <origin xyz="0.2 0 0"/></joint></robot>""")
    return path


def test_lower_above_upper_reads_unlimited_with_a_warning(tmp_path):
    path = urdf(tmp_path, '<limit lower="1" upper="-1" effort="1" velocity="1"/>')
    with pytest.warns(URDFLimitWarning, match=r"pb\.urdf: joint 'j2' has lower 1 > upper -1"):
        robot = from_urdf(path)
    assert np.isinf(robot.limits[1]).all() and robot.limits[0].tolist() == [-2, 2]
    # Pinocchio loads the same file; FK agrees beyond the (meaningless) 'limits'.
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    tip = model.getFrameId("tool", pin.FrameType.BODY)
    for q in ([0.3, 2.5], [-1.0, -3.0]):
        pin.framesForwardKinematics(model, data, np.array(q))
        assert np.abs(data.oMf[tip].homogeneous - robot.fk(np.array(q))).max() <= 1e-12


@pytest.mark.parametrize("kind", ["revolute", "prismatic"])
def test_joint_without_limit_is_refused_like_pinocchio(tmp_path, kind):
    path = urdf(tmp_path, "", kind)
    with pytest.raises(ValueError):
        pin.buildModelFromUrdf(str(path))  # the reference rejects it too
    with pytest.raises(TableError, match=rf"pb\.urdf: {kind} joint 'j2' has no <limit>"):
        from_urdf(path)


def test_non_finite_origin_is_refused(tmp_path):
    path = urdf(tmp_path, LIMIT, origin="0.3 nan 0.1")
    with pytest.raises(TableError, match=r"pb\.urdf: joint 'j2': <origin xyz/rpy> must be finite"):
        from_urdf(path)


def test_zero_axis_is_refused(tmp_path):
    path = urdf(tmp_path, LIMIT)
    path.write_text(path.read_text().replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>'))
    with pytest.raises(TableError, match=r"pb\.urdf: joint 'j2': <axis xyz> is zero"):
        from_urdf(path)
