"""The command line, driven in-process through ``r3kin.cli.main``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import r3kin
from r3kin.cli import build_parser, main


def test_show_prints_the_paper_layout(capsys):
    assert main(["show", "brodtmann-fig2"]) == 0
    out = capsys.readouterr().out
    assert "units: length mm, angle deg" in out
    # Row B/C of the paper's Fig. 2 table: 0.00 | 1.00 | 0.00, 100.00 mm, a rotary axis.
    line = next(ln for ln in out.splitlines() if ln.startswith("C ") and "B/C" in ln)
    assert line.split()[:7] == ["C", "B/C", "0.00", "1.00", "0.00", "100.00", "rotary"]


def test_show_json_and_list(capsys):
    assert main(["show", "brodtmann-fig3-scara", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["rows"][4]["motion"] == "rotary+telescope"
    assert main(["show", "--list"]) == 0
    assert "brodtmann-fig2" in capsys.readouterr().out.split()


def test_fk_json_matches_the_api(capsys):
    assert main(["fk", "brodtmann-fig2", "--q", "90", "0", "0", "0", "0", "0", "0", "0",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    robot = r3kin.load("brodtmann-fig2")
    q = robot.to_si([90, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(doc["tcp_pose"], robot.fk(q), atol=1e-15)
    np.testing.assert_allclose(doc["points"]["C"], [-0.1, 0.0, 0.15], atol=1e-15)


def test_fk_text_in_declared_units(capsys):
    assert main(["fk", "brodtmann-fig2"]) == 0
    out = capsys.readouterr().out
    assert "2400.0000" in out  # J and later at 2400 mm height at mechanical zero


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fk", "brodtmann-fig2", "--q", "1", "2"], "expected 8 joint values"),
        (["fk", "no-such-robot"], "not a file and not a bundled robot"),
        (["fk", "brodtmann-fig3-scara", "--q", "0", "0", "0", "200", "0", "0", "--check-limits"],
         "outside its limits"),
    ],
)
def test_errors_are_one_line_and_nonzero(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_bad_table_file_error_names_file_row_field(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    good = Path(str(r3kin.load("brodtmann-fig2").path)).read_text()
    bad.write_text(good.replace("length = 500.0", "length = -500.0", 1))
    assert main(["show", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: row 3 (C/D): field 'length'" in err


def test_help_explains_each_command_with_an_example():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():  # type: ignore[union-attr]
        assert "example" in (p.epilog or ""), f"r3kin {name} --help has no example"
