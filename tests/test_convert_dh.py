"""DH -> NVO (``r3kin.from_dh``) against a direct DH product written here, independently."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import r3kin
from r3kin.cli import main
from r3kin.convert import from_dh
from r3kin.convert.dh import from_dh_file, load_dh_file
from r3kin.table import TableError

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-12


# -- the reference: the textbook DH product --------------------------------------------------
def rot_z(t):
    return np.array([[math.cos(t), -math.sin(t), 0, 0], [math.sin(t), math.cos(t), 0, 0],
                     [0, 0, 1, 0], [0, 0, 0, 1]])


def rot_x(t):
    return np.array([[1, 0, 0, 0], [0, math.cos(t), -math.sin(t), 0],
                     [0, math.sin(t), math.cos(t), 0], [0, 0, 0, 1]])


def trans(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def dh_product(rows, convention, base, tool, q):
    """``base T_1 ... T_n tool`` and the frames after each ``T_i`` for joint values ``q``."""
    t = np.eye(4) if base is None else np.asarray(base)
    frames = [t]
    for r, qi in zip(rows, q):
        v = (-qi if r.get("flip", False) else qi) + r.get("offset", 0.0)
        theta = r["theta"] + (v if r["type"] == "R" else 0.0)
        d = r["d"] + (v if r["type"] == "P" else 0.0)
        if convention == "standard":
            t = t @ rot_z(theta) @ trans(0, 0, d) @ trans(r["a"], 0, 0) @ rot_x(r["alpha"])
        else:
            t = t @ rot_x(r["alpha"]) @ trans(r["a"], 0, 0) @ rot_z(theta) @ trans(0, 0, d)
        frames.append(t)
    return t @ (np.eye(4) if tool is None else np.asarray(tool)), frames


# -- random DH tables --------------------------------------------------------------------------
length = st.one_of(st.just(0.0), st.floats(-0.8, 0.8, allow_nan=False))
angle = st.one_of(st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]),
                  st.floats(-math.pi, math.pi, allow_nan=False))


@st.composite
def dh_rows(draw):
    rows = []
    for i in range(draw(st.integers(1, 7))):
        row = {"a": draw(length), "alpha": draw(angle), "d": draw(length),
               "theta": draw(angle), "type": draw(st.sampled_from(["R", "R", "P"]))}
        if draw(st.booleans()):
            row["offset"] = draw(st.floats(-1.5, 1.5, allow_nan=False))
        if draw(st.booleans()):
            row["flip"] = draw(st.booleans())
        if draw(st.booleans()):
            row["qlim"] = [-1.0, 1.0] if row["type"] == "P" else [-2.0, 2.5]
        row["name"] = f"q{i + 1}"
        rows.append(row)
    return rows


@st.composite
def poses(draw):
    if draw(st.booleans()):
        return None
    m = np.eye(4)
    rotvec = draw(st.tuples(*[st.floats(-2, 2, allow_nan=False)] * 3))
    m[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    m[:3, 3] = draw(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3))
    return m


@settings(max_examples=60)
@given(dh_rows(), st.sampled_from(["standard", "modified"]), poses(), poses(),
       st.integers(0, 2**31 - 1))
def test_random_dh_tables_equal_the_dh_product(rows, convention, base, tool, seed):
    robot = from_dh(rows, convention, base, tool)
    assert robot.joint_names == tuple(r["name"] for r in rows)
    q = np.random.default_rng(seed).uniform(-2, 2, (8, len(rows)))
    tcp = robot.fk(q)
    frames = robot.frames(q)
    names = robot.frame_names
    assert names == tuple(f"dh_{i}" for i in range(len(rows) + 1))
    for i, qi in enumerate(q):
        ref, ref_frames = dh_product(rows, convention, base, tool, qi)
        np.testing.assert_allclose(tcp[i], ref, atol=TOL)
        np.testing.assert_allclose(frames[i], np.array(ref_frames), atol=TOL)
    # The Jacobian follows from the same geometry: central differences of the product.
    q0, h = q[0], 1e-6
    num = np.empty((3, len(rows)))
    for j in range(len(rows)):
        dq = np.zeros(len(rows))
        dq[j] = h
        num[:, j] = (dh_product(rows, convention, base, tool, q0 + dq)[0][:3, 3]
                     - dh_product(rows, convention, base, tool, q0 - dq)[0][:3, 3]) / (2 * h)
    np.testing.assert_allclose(robot.jacobian(q0)[:3], num, atol=1e-7)


def test_limits_sign_and_offset_are_recorded():
    rows = [{"a": 0.0, "alpha": 0.0, "d": 0.2, "theta": 0.0, "type": "R", "flip": True,
             "offset": 0.5, "qlim": [-1.0, 2.0], "name": "base"},
            {"a": 0.3, "alpha": 0.0, "d": 0.0, "theta": 0.0, "type": "P", "qlim": [0.0, 0.4]}]
    robot = from_dh(rows, "standard")
    np.testing.assert_array_equal(robot.limits, [[-1.0, 2.0], [0.0, 0.4]])
    assert robot.joint_names == ("base", "joint2")
    rot = robot.table.rows[0].joints[0]
    assert (rot.sign, rot.offset) == (-1, 0.5)  # NVO value = -q + 0.5 about +z
    stroke = next(r for r in robot.table.rows if r.motion == "telescope").joints[0]
    assert (stroke.name, stroke.sign, stroke.limits) == ("joint2", 1, (0.0, 0.4))
    assert robot.table.source == {"kind": "dh", "convention": "standard"}


def test_puma560_at_zero_is_corkes_pose():
    # Corke, Robotics Toolbox: p560.fkine(qz) = [1 0 0 0.4521; 0 1 0 -0.1500; 0 0 1 0.4318].
    robot = r3kin.load("puma560")
    np.testing.assert_allclose(robot.fk(np.zeros(6)),
                               [[1, 0, 0, 0.4521], [0, 1, 0, -0.15005], [0, 0, 1, 0.4318],
                                [0, 0, 0, 1]], atol=1e-12)


@pytest.mark.parametrize("name", ["puma560", "panda-dh"])
def test_committed_dh_tables_are_up_to_date_and_equal_the_product(name):
    dh_file = ROOT / "robots" / "dh" / f"{name}.toml"
    robot = r3kin.load(name)
    assert robot.table.source["file"] == f"robots/dh/{name}.toml"
    assert from_dh_file(dh_file).table == robot.table
    doc = load_dh_file(dh_file)
    q = np.random.default_rng(1).uniform(robot.limits[:, 0], robot.limits[:, 1],
                                         (200, robot.dof))
    tcp = robot.fk(q)
    for i, qi in enumerate(q):
        ref, _ = dh_product(doc["rows"], doc["convention"], doc["base"], doc["tool"], qi)
        np.testing.assert_allclose(tcp[i], ref, atol=TOL)


def test_panda_dh_flange_equals_the_panda_urdf():
    pin = pytest.importorskip("pinocchio")
    from r3kin.convert.sources import CATALOG, erd_share_dir

    robot = r3kin.load("panda-dh")
    model = pin.buildModelFromUrdf(str(erd_share_dir() / CATALOG["panda"].file))
    data = model.createData()
    fid = model.getFrameId("panda_link8", pin.FrameType.BODY)
    q = np.random.default_rng(2).uniform(robot.limits[:, 0], robot.limits[:, 1], (200, 7))
    tcp = robot.fk(q)
    for i, qi in enumerate(q):
        x = pin.neutral(model)
        for n, v in zip(robot.joint_names, qi):
            x[model.joints[model.getJointId(n)].idx_q] = v
        pin.framesForwardKinematics(model, data, x)
        np.testing.assert_allclose(data.oMf[fid].homogeneous, tcp[i], atol=TOL)


# -- bad input ---------------------------------------------------------------------------------
GOOD = {"a": 0.1, "alpha": 0.0, "d": 0.0, "theta": 0.0, "type": "R"}


@pytest.mark.parametrize(("change", "message"), [
    ({"type": "X"}, r"DH row 1: type must be 'R' or 'P', got 'X'"),
    ({"a": "long"}, r"DH row 1: 'a' must be a finite number"),
    ({"d": math.nan}, r"DH row 1: 'd' must be a finite number"),
    ({"qlim": [1.0, -1.0]}, r"DH row 1: qlim must be \[lower, upper\]"),
    ({"flip": 1}, r"DH row 1: flip must be true or false"),
    ({"lenght": 1.0}, r"DH row 1: unknown key 'lenght'"),
])
def test_bad_dh_rows(change, message):
    with pytest.raises(TableError, match=message):
        from_dh([{**GOOD, **change}])


def test_missing_key_and_bad_convention_and_pose():
    row = dict(GOOD)
    del row["alpha"]
    with pytest.raises(TableError, match=r"DH row 1: missing 'alpha'"):
        from_dh([row])
    with pytest.raises(ValueError, match=r"'standard' or 'modified', got 'craig'"):
        from_dh([GOOD], "craig")
    with pytest.raises(ValueError, match=r"`base` to be a finite \(4, 4\) pose"):
        from_dh([GOOD], base=np.eye(3))
    with pytest.raises(ValueError, match=r"rotation of `tool` to be orthonormal"):
        from_dh([GOOD], tool=np.diag([2.0, 1, 1, 1]))


def test_dh_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "arm.toml"
    bad.write_text('convention = "craig"\nrows = [{a = 0.0, alpha = 0.0, d = 0.0, theta = 0.0,'
                   ' type = "R"}]\n')
    with pytest.raises(TableError, match=r"arm\.toml: field 'convention': convention must be"):
        from_dh_file(bad)
    bad.write_text("rows = [")
    with pytest.raises(TableError, match=r"arm\.toml: not valid TOML"):
        from_dh_file(bad)
    bad.write_text('convention = "standard"\nrows = [{a = 0.0, alpha = 0.0, d = 0.0, '
                   'type = "R"}]\n')
    with pytest.raises(TableError, match=r"arm\.toml: .*DH row 1: missing 'theta'"):
        from_dh_file(bad)


# -- the command line --------------------------------------------------------------------------
def test_cli_convert_dh(tmp_path, capsys):
    out = tmp_path / "puma.toml"
    assert main(["convert-dh", str(ROOT / "robots/dh/puma560.toml"), "-o", str(out)]) == 0
    assert "q1" in capsys.readouterr().out
    robot = r3kin.load(out)
    assert robot.name == "puma" and robot.table.rows == r3kin.load("puma560").table.rows


def test_cli_convert_dh_failure_writes_nothing(tmp_path, capsys):
    src = tmp_path / "bad.toml"
    src.write_text('convention = "standard"\nrows = [{a = 0.0, alpha = 0.0, d = 0.0, '
                   'theta = 0.0, type = "Q"}]\n')
    out = tmp_path / "out.toml"
    assert main(["convert-dh", str(src), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("r3kin convert-dh: error: ") and "type must be 'R' or 'P'" in err
    assert not out.exists()
