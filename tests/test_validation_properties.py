"""Property-based cross-checks against Pinocchio (hypothesis).

* every bundled robot, at random configurations, agrees with its reference models;
* random NVO tables (random unit vectors and lengths, zero-length rows, ball joints,
  telescopes, rotary+telescope rows, signs, offsets, tool rotations) exported with
  ``Robot.to_urdf`` and loaded by Pinocchio agree with r3kin, kink point by kink point;
* random DH tables converted with ``from_dh`` agree with the DH product and with a Pinocchio
  model built from the same rows.
"""

from __future__ import annotations

import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import nvo_tables

import r3kin
from r3kin import Robot
from r3kin.convert.dh import from_dh
from r3kin_validation import dh_reference as dh
from r3kin_validation.cases import Case, build_case, export_case
from r3kin_validation.checks import compare
from r3kin_validation.pinocchio_model import PinocchioReference
from r3kin_validation.results import CheckResult, Thresholds
from r3kin_validation.sampling import sampling_box

TH = Thresholds()
_WORK = tempfile.TemporaryDirectory(prefix="r3kin-test-validate-")


@cache
def bundled_case(name: str) -> Case:
    return build_case(name, Path(_WORK.name))


def assert_all_pass(checks: list[CheckResult]) -> None:
    bad = [c.describe() for c in checks if not c.passed]
    assert not bad, "\n".join(bad)


@st.composite
def configurations(draw: st.DrawFn, robot: Robot, n: int = 3) -> np.ndarray:
    """``(n, dof)`` joint values inside the sampling box (continuous joints to +-3 pi)."""
    box = sampling_box(robot)
    return np.array([[draw(st.floats(lo, hi, allow_nan=False)) for lo, hi in box]
                     for _ in range(n)])


@pytest.mark.parametrize("name", r3kin.robots())
@settings(max_examples=15)
@given(data=st.data())
def test_bundled_robot_agrees_with_its_references(name: str, data: st.DataObject) -> None:
    case = bundled_case(name)
    assert not case.mapping_errors, case.mapping_errors
    assert case.references, f"{name}: no reference model"
    q = data.draw(configurations(case.robot))
    for label, ref in case.references.items():
        assert_all_pass(compare(case.robot, q, ref.evaluate(q), label, TH))


def test_every_bundled_robot_has_a_pinocchio_reference() -> None:
    kinds = {}
    for name in r3kin.robots():
        case = bundled_case(name)
        assert any(isinstance(r, PinocchioReference) for r in case.references.values()), name
        kinds[name] = case.kind
    assert {"urdf", "export"} <= set(kinds.values())


@given(table=nvo_tables(max_rows=8), data=st.data())
def test_random_tables_exported_to_urdf_agree_with_pinocchio(table: object,
                                                             data: st.DataObject) -> None:
    robot = Robot(table)  # type: ignore[arg-type]
    with tempfile.TemporaryDirectory() as tmp:
        case = export_case(robot, "random", Path(tmp))
        assert not case.mapping_errors, case.mapping_errors
        ref = case.references["pinocchio-export"]
        q = data.draw(configurations(robot, n=2))
        checks = compare(robot, q, ref.evaluate(q), "pinocchio-export", TH)
    names = {c.name for c in checks}
    assert {"tcp_position", "point_position", "point_rotation", "jacobian_linear"} <= names
    points = next(c for c in checks if c.name == "point_position")
    assert points.items == robot.table.n_rows + 1  # every kink point, A to the TCP
    assert_all_pass(checks)


@st.composite
def dh_rows(draw: st.DrawFn) -> list[dict[str, object]]:
    n = draw(st.integers(1, 7))
    length = st.floats(-1.0, 1.0, allow_nan=False)
    angle = st.one_of(st.floats(-np.pi, np.pi), st.sampled_from([0.0, np.pi / 2, -np.pi / 2]))
    rows = []
    for i in range(n):
        row: dict[str, object] = {"a": draw(length), "alpha": draw(angle), "d": draw(length),
                                  "theta": draw(angle), "type": draw(st.sampled_from("RRRP")),
                                  "name": f"q{i}"}
        if draw(st.booleans()):
            row["offset"] = draw(st.floats(-1.0, 1.0))
        if draw(st.booleans()):
            row["flip"] = True
        rows.append(row)
    return rows


@given(rows=dh_rows(), convention=st.sampled_from(dh.CONVENTIONS), data=st.data())
def test_random_dh_tables_agree_with_dh_product_and_pinocchio(
        rows: list[dict[str, object]], convention: str, data: st.DataObject) -> None:
    tool = np.eye(4)
    tool[:3, 3] = [0.01, -0.02, 0.05]
    robot = from_dh(rows, convention, tool=tool)
    ref_rows = dh.rows_from_dicts(rows)
    q = data.draw(configurations(robot, n=2))
    product = dh.DHProductReference(ref_rows, convention, None, tool,
                                    frame_names=robot.frame_names)
    model = dh.pinocchio_model_from_dh(ref_rows, convention, None, tool, robot.joint_names)
    pin_ref = PinocchioReference(model, robot.joint_names, "tcp",
                                 frame_names=list(robot.frame_names))
    checks = compare(robot, q, product.evaluate(q), "dh-product", TH)
    checks += compare(robot, q, pin_ref.evaluate(q), "pinocchio-dh", TH)
    assert any(c.name == "frame_position" and c.items == len(rows) + 1 for c in checks)
    assert_all_pass(checks)


@given(rows=dh_rows(), convention=st.sampled_from(dh.CONVENTIONS), data=st.data())
def test_the_two_dh_references_agree(rows: list[dict[str, object]], convention: str,
                                     data: st.DataObject) -> None:
    ref_rows = dh.rows_from_dicts(rows)
    q = np.array([[data.draw(st.floats(-7.0, 7.0)) for _ in ref_rows] for _ in range(2)])
    tcp, frames = dh.dh_product(ref_rows, q, convention)
    model = dh.pinocchio_model_from_dh(ref_rows, convention)
    ref = PinocchioReference(model, [r.name for r in ref_rows], "tcp",
                             frame_names=[f"dh_{i}" for i in range(len(ref_rows) + 1)])
    res = ref.evaluate(q, jacobian=False)
    np.testing.assert_allclose(res.tcp, tcp, atol=1e-12)
    for i in range(len(ref_rows) + 1):
        np.testing.assert_allclose(res.frames[f"dh_{i}"], frames[:, i], atol=1e-12)
