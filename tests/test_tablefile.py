"""The NVO table file: exact round trips and a clear error for every kind of bad table."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given
from strategies import nvo_tables

import r3kin
from r3kin import NvoTable, Robot, Row, TableError, Units
from r3kin.errors import OutputError
from r3kin.tablefile import format_table, load_table, parse_table

BUNDLED = r3kin.robots()


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_tables_round_trip_exactly(name, tmp_path):
    robot = r3kin.load(name)
    path = tmp_path / f"{name}.toml"
    robot.save(path)
    again = load_table(path)
    assert again == robot.table
    assert format_table(again) == path.read_text()


@given(nvo_tables())
def test_random_tables_round_trip_exactly(table):
    assert parse_table(format_table(table)) == table


def test_units_are_converted_on_load_only():
    robot = r3kin.load("brodtmann-fig2")
    assert robot.table.units == Units("mm", "deg")
    assert robot.table.rows[0].length == 150.0  # the document keeps declared units
    assert robot.chain.length[0] == pytest.approx(0.150, abs=0)  # the engine is SI
    assert robot.limits[0, 1] == pytest.approx(3.141592653589793, abs=1e-15)


def test_save_leaves_no_partial_file_on_failure(tmp_path):
    robot = r3kin.load("brodtmann-fig2")
    (tmp_path / "a-file").write_text("x")
    target = tmp_path / "a-file" / "x.toml"
    with pytest.raises(OutputError, match="a-file is a file"):
        robot.save(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


GOOD_ROW = '{ segment = "A/B", nvo = [0.0, 0.0, 1.0], length = 1.0, motion = "rotary", joint = "j1" }'


def table_text(*rows: str, header: str = "") -> str:
    return (f'format = "r3kin-nvo/1"\n{header}\n[units]\nlength = "m"\nangle = "rad"\n'
            "[table]\nrows = [\n  " + ",\n  ".join(rows) + ",\n]\n")


def second(row: str) -> str:
    return table_text(GOOD_ROW, row)


BAD = [
    # (file text, message regex) — every message must name the row and the field.
    (second('{ segment = "B/C", nvo = [0.0, 0.0, 0.0], length = 1.0 }'),
     r"row 2 \(B/C\): field 'nvo': vector is zero"),
    (second('{ segment = "B/C", nvo = [0.0, nan, 1.0], length = 1.0 }'),
     r"row 2 \(B/C\): field 'nvo': expected a finite number"),
    (second('{ segment = "B/C", nvo = [0.0, 0.5, 1.0], length = 1.0 }'),
     r"row 2 \(B/C\): field 'nvo': vector .* has length 1.11803, not 1"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0], length = 1.0 }'),
     r"row 2 \(B/C\): field 'nvo': expected \[x, y, z\]"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = -1.0 }'),
     r"row 2 \(B/C\): field 'length': length must be a finite number >= 0"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = inf }'),
     r"row 2 \(B/C\): field 'length': expected a finite number"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "swivel", joint = "j2" }'),
     r"row 2 \(B/C\): field 'motion': unknown motion 'swivel'"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "rotary", joint = "j1" }'),
     r"row 2 \(B/C\): field 'joint': duplicate joint name 'j1' \(also on row 1, A/B\)"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "rotary" }'),
     r"row 2 \(B/C\): field 'joint': a rotary row needs a joint name"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "rotary", joint = "j2", limits = [1.0, -1.0] }'),
     r"row 2 \(B/C\): field 'limits': limits are inverted: lower 1.0 > upper -1.0"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], lenght = 1.0 }'),
     r"row 2 \(B/C\): field 'lenght': unknown key 'lenght'; did you mean 'length'\?"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0] }'),
     r"row 2 \(B/C\): field 'length': missing"),
    (second('{ segment = "C/D", nvo = [0.0, 1.0, 0.0], length = 1.0 }'),
     r"row 2 \(B/C\): field 'segment': segment 'C/D' is out of sequence"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, joint = "x" }'),
     r"row 2 \(B/C\): field 'joint': a fixed row takes no 'joint'"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "rotary", joint = "j2", sign = 2 }'),
     r"row 2 \(B/C\): field 'sign': sign must be 1 or -1"),
    (second('{ segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 1.0, motion = "rotary+telescope", joint = "j2" }'),
     r"row 2 \(B/C\): field 'joint': a rotary\+telescope row takes a pair"),
    (table_text(GOOD_ROW).replace('length = "m"', 'length = "inch"'),
     r"field 'units.length': unsupported length unit 'inch'"),
    (table_text(GOOD_ROW).replace('angle = "rad"', 'angle = "grad"'),
     r"field 'units.angle': unsupported angle unit 'grad'"),
    (table_text(GOOD_ROW, header='nmae = "x"'),
     r"field 'nmae': in the file: unknown key 'nmae'; did you mean 'name'\?"),
    (table_text(GOOD_ROW) + '[tool]\nx = [1.0, 0.0, 0.0]\ny = [0.0, 0.0, 1.0]\nz = [0.0, 1.0, 0.0]\n',
     r"field 'tool': axes are left-handed"),
    (table_text(GOOD_ROW) + '[tool]\nx = [1.0, 0.0, 0.0]\ny = [1.0, 0.0, 0.0]\nz = [0.0, 0.0, 1.0]\n',
     r"field 'tool': axes are not orthogonal"),
    ('format = "r3kin-nvo/1"\n[table]\nrows = [\n', r"not valid TOML"),
    ('format = "r3kin-nvo/1"\n', r"field 'table': missing section \[table\]"),
    (table_text(GOOD_ROW).replace('r3kin-nvo/1', 'r3kin-nvo/9'), r"field 'format': unsupported format 'r3kin-nvo/9'"),
]


@pytest.mark.parametrize(("text", "message"), BAD, ids=[m[:40] for _, m in BAD])
def test_bad_tables_name_file_row_and_field(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(TableError, match=re.escape(str(path)) + ": " + message):
        load_table(path)


def test_paper_rounding_is_accepted_and_normalised():
    table = NvoTable(rows=(Row.fixed((0.7071, 0, 0.7071), 1.0),), units=Units("m", "rad"))
    assert table.rows[0].nvo == (0.7071, 0.0, 0.7071)  # the document as written
    u = Robot(table).chain.u[0]
    assert abs(u @ u - 1.0) < 1e-15


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(TableError, match=r"nope.toml: cannot read file"):
        load_table(tmp_path / "nope.toml")


def test_unknown_robot_name_lists_the_bundled_ones():
    with pytest.raises(FileNotFoundError, match=r"brodtmann-fig9.*did you mean brodtmann-fig2"):
        r3kin.load("brodtmann-fig9")


def test_robots_lists_the_bundled_tables():
    names = r3kin.robots()
    assert {"brodtmann-fig2", "brodtmann-fig3-scara", "brodtmann-fig1b-footpoint",
            "brodtmann-fig2-gantry"} <= set(names)
    for name in names:
        assert Path(r3kin.load(name).path).name == f"{name}.toml"
