"""Measurement files (CSV, JSON): round trip, located errors, fuzzing; the calibrate CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from calibration_truth import perturbed
from hypothesis import given
from hypothesis import strategies as st

import r3kin
from r3kin.cli import main
from r3kin.measurements import (
    MeasurementError,
    format_csv,
    load_measurements,
    parse_measurements,
    save_csv,
)

FIG2 = r3kin.load("brodtmann-fig2")  # declared in mm / deg


def _csv(n: int = 4, points: bool = False) -> str:
    q = np.random.default_rng(0).uniform(-1, 1, (n, FIG2.dof))
    m = FIG2.fk(q)
    return format_csv(FIG2, q, m[:, :3, 3] if points else m)


def test_csv_round_trip_in_table_units():
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, (5, FIG2.dof))
    poses = FIG2.fk(q)
    text = format_csv(FIG2, q, poses, comment="tracker run 3")
    assert text.startswith("# tracker run 3\n")
    header = text.splitlines()[1].split(",")
    assert header[-7:] == ["x", "y", "z", "qw", "qx", "qy", "qz"]
    # the file is in mm and deg: the first joint value is q[0, 0] in degrees
    assert abs(float(text.splitlines()[2].split(",")[0]) - np.rad2deg(q[0, 0])) < 1e-9
    m = parse_measurements(text, FIG2)
    assert np.abs(m.q - q).max() < 1e-12
    assert np.abs(m.positions - poses[:, :3, 3]).max() < 1e-12
    assert np.abs(m.rotations - poses[:, :3, :3]).max() < 1e-12
    pts = parse_measurements(_csv(points=True), FIG2)
    assert pts.rotations is None and pts.positions.shape == (4, 3)


def test_json_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    q = rng.uniform(-1, 1, (3, FIG2.dof))
    poses = FIG2.fk(q)
    m = parse_measurements(_csv(), FIG2)
    from r3kin.calibration.rigid import quat_from_matrix

    doc = {"format": "r3kin-measurements/1", "joints": list(FIG2.joint_names)[::-1],
           "samples": [{"q": list(FIG2.from_si(qi)[::-1]),
                        "position": list(p[:3, 3] / 1e-3),
                        "quaternion": list(quat_from_matrix(p[:3, :3]))}
                       for qi, p in zip(q, poses)]}
    path = tmp_path / "m.json"
    path.write_text(json.dumps(doc))
    m = load_measurements(path, FIG2)
    assert np.abs(m.q - q).max() < 1e-12
    assert np.abs(m.positions - poses[:, :3, 3]).max() < 1e-12


@pytest.mark.parametrize(("edit", "where"), [
    (lambda t: t.replace(",x,", ",xx,"), "line 1: column 'xx': unknown column; did you mean 'x'"),
    (lambda t: t.replace(",z,", ",", 1), "column 'z': missing column"),
    (lambda t: t.replace(t.splitlines()[2].split(",")[3], "abc", 1), "line 3: column 'F/G'"),
    (lambda t: t + "1,2\n", "line 6: expected 15 cells"),
    (lambda t: t.replace(t.splitlines()[1].split(",")[-4], "2.0", 1), "not 1"),
    (lambda t: "", "no header"),
])
def test_csv_errors_name_line_and_column(edit, where):
    with pytest.raises(MeasurementError) as exc:
        parse_measurements(edit(_csv()), FIG2, file="m.csv")
    assert str(exc.value).startswith("m.csv")
    assert where in str(exc.value)


def test_json_errors_name_sample_and_key():
    good = {"samples": [{"q": [0.0] * FIG2.dof, "position": [1, 2, 3]}]}
    cases = [
        (json.dumps({**good, "units": {"length": "m", "angle": "rad"}}), "column 'units'"),
        ("{", "line 1"),
        (json.dumps({"samples": [{"q": [0.0], "position": [1, 2, 3]}]}), "sample 1: column 'q'"),
        (json.dumps({**good, "extra": 1}), "column 'extra'"),
        (json.dumps({"samples": [*good["samples"], {"q": [0.0] * FIG2.dof, "position": [1, 2, 3],
                                                    "quaternion": [1, 0, 0, 0]}]}),
         "sample 2: column 'quaternion'"),
        (json.dumps({"samples": [{"q": [0.0] * FIG2.dof, "position": [1, "x", 3]}]}),
         "column 'position': expected a number"),
    ]
    for text, where in cases:
        with pytest.raises(MeasurementError, match=r"m\.json") as exc:
            parse_measurements(text, FIG2, file="m.json", kind="json")
        assert where in str(exc.value), str(exc.value)


@given(st.text(max_size=400))
def test_fuzz_csv_text_raises_only_measurement_errors(text):
    try:
        m = parse_measurements(text, FIG2, file="f.csv")
    except MeasurementError as exc:
        assert str(exc).startswith("f.csv")
    else:
        assert np.all(np.isfinite(m.q))


@given(st.data())
def test_fuzz_valid_file_with_one_cell_replaced(data):
    lines = _csv(3).splitlines()
    row = data.draw(st.integers(1, len(lines) - 1))
    cells = lines[row].split(",")
    col = data.draw(st.integers(0, len(cells) - 1))
    cells[col] = data.draw(st.one_of(st.text(max_size=8), st.sampled_from(
        ["nan", "inf", "", "1e999", "-0", "0x10", "1,5"])))
    lines[row] = ",".join(cells)
    text = "\n".join(lines) + "\n"
    try:
        parse_measurements(text, FIG2, file="f.csv")
    except MeasurementError as exc:
        assert "f.csv" in str(exc)


@given(st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
                    lambda c: st.lists(c, max_size=4) | st.dictionaries(
                        st.sampled_from(["format", "joints", "samples", "q", "position",
                                         "quaternion", "x"]), c, max_size=4), max_leaves=20))
def test_fuzz_json_documents_raise_only_measurement_errors(doc):
    try:
        text = json.dumps(doc)
    except ValueError:
        return
    try:
        parse_measurements(text, FIG2, file="f.json", kind="json")
    except MeasurementError as exc:
        assert str(exc).startswith("f.json")


def test_calibrate_cli_writes_a_table_that_keeps_names_and_comments(tmp_path, capsys):
    truth = perturbed("ur5", seed=6)
    q = truth.configurations(120, 1)
    nominal = tmp_path / "ur5.toml"
    text = r3kin.tablefile.format_table(truth.nominal.table)
    nominal.write_text("# our UR5, serial 42\n" + text)
    save_csv(tmp_path / "m.csv", truth.nominal, q, truth.poses(q))
    out = tmp_path / "cal.toml"
    code = main(["calibrate", str(nominal), str(tmp_path / "m.csv"), "-o", str(out),
                 "--holdout", "0.25", "--json", str(tmp_path / "c.json"),
                 "--urdf", str(tmp_path / "c.urdf"), "--plots", str(tmp_path / "plots"),
                 "--no-progress"])
    report = capsys.readouterr().out
    assert code == 0, report
    assert "held parameters" in report and "condition number" in report
    written = out.read_text()
    assert written.startswith("# our UR5, serial 42\n# calibrated by r3kin calibrate")
    cal = r3kin.load(out)
    assert cal.joint_names == truth.nominal.joint_names
    assert cal.table.units == truth.nominal.table.units
    qf = truth.configurations(200, 9)
    assert np.abs(cal.fk(qf)[:, :3, 3] - truth.poses(qf)[:, :3, 3]).max() < 1e-8
    doc = json.loads((tmp_path / "c.json").read_text())
    assert doc["holdout_measurements"] == 30
    exported = r3kin.from_urdf(tmp_path / "c.urdf", tip_link="tcp")  # it moves the same way
    assert np.abs(exported.fk(qf) - cal.fk(qf)).max() < 1e-9
    png = tmp_path / "plots" / "ur5-calibration.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_calibrate_cli_plan_and_errors(tmp_path, capsys):
    assert main(["calibrate", "ur5", "--plan", "12", "-o", str(tmp_path / "p.csv")]) == 0
    lines = [ln for ln in (tmp_path / "p.csv").read_text().splitlines()
             if not ln.startswith("#")]
    assert len(lines) == 13 and lines[0].startswith("shoulder_pan_joint")
    bad = tmp_path / "bad.csv"
    bad.write_text("shoulder_pan_joint,x\n1,2\n")
    assert main(["calibrate", "ur5", str(bad)]) == 2
    assert "missing column" in capsys.readouterr().err
    assert main(["calibrate", "ur5"]) == 2
