"""Regression tests of issue 11 for bad input files: every one is refused with a typed
error naming the file and the element (URDF joint/link, table field, DH key), fast."""

from __future__ import annotations

import pytest

import r3kin
from r3kin.cli import main
from r3kin.convert.dh import from_dh, from_dh_file
from r3kin.table import TableError
from r3kin.tablefile import parse_table

pytest.importorskip("yourdfpy")
from r3kin.convert import from_urdf

LIM = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def urdf(tmp_path, body: str, links=("base", "l1", "l2"), name="bad.urdf"):
    p = tmp_path / name
    p.write_text('<robot name="t">' + "".join(f'<link name="{n}"/>' for n in links)
                 + body + "</robot>")
    return p


def joint(name, parent, child, *, xyz="0 0 0.1", axis="0 0 1", kind="revolute"):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>{LIM}</joint>')


# -- URDF ----------------------------------------------------------------------------------
def test_a_cycle_off_the_root_is_refused_not_looped(tmp_path, capsys):
    p = urdf(tmp_path, joint("j1", "l1", "l2") + joint("j2", "l2", "l1"))
    with pytest.raises(TableError, match=r"bad\.urdf: joints 'j\d', 'j\d' form a cycle"):
        from_urdf(p, tip_link="l2")
    assert main(["convert", str(p), "--tip", "l2"]) == 2
    assert "form a cycle" in capsys.readouterr().err


def test_a_longer_cycle_names_every_joint(tmp_path):
    p = urdf(tmp_path, joint("a", "l1", "l2") + joint("b", "l2", "l3") + joint("c", "l3", "l1")
             + joint("d", "base", "l4"), links=("base", "l1", "l2", "l3", "l4"))
    with pytest.raises(TableError, match=r"joints .*'a'.*form a cycle") as exc:
        from_urdf(p)
    assert all(f"'{j}'" in str(exc.value) for j in "abc")


def test_duplicate_link_names_are_refused(tmp_path):
    p = urdf(tmp_path, joint("j1", "base", "l1"), links=("base", "l1", "l1"))
    with pytest.raises(TableError, match=r"bad\.urdf: two <link> elements are named 'l1'"):
        from_urdf(p)


def test_duplicate_joint_names_name_the_urdf_joint(tmp_path):
    p = urdf(tmp_path, joint("j1", "base", "l1") + joint("j1", "l1", "l2"))
    with pytest.raises(TableError, match=r"bad\.urdf: two <joint> elements are named 'j1'"):
        from_urdf(p)


@pytest.mark.parametrize("text", ['<robot name="a"><link name="a"/></robot', "\x00\x01\xff",
                                  "<robot><link name='a'></robot>"])
def test_unparsable_xml_is_reported_as_such(tmp_path, text):
    p = tmp_path / "broken.urdf"
    p.write_bytes(text.encode("latin-1"))
    with pytest.raises(TableError, match=r"broken\.urdf: .*not well-formed XML at line 1"):
        from_urdf(p, tip_link="a")


def test_a_nan_axis_is_called_nan(tmp_path):
    p = urdf(tmp_path, joint("j1", "base", "l1", axis="nan 0 1"), links=("base", "l1"))
    with pytest.raises(TableError, match=r"bad\.urdf: joint 'j1': <axis xyz> must be finite"):
        from_urdf(p)
    p = urdf(tmp_path, joint("j1", "base", "l1", axis="0 0 0"), links=("base", "l1"))
    with pytest.raises(TableError, match=r"joint 'j1': <axis xyz> is zero"):
        from_urdf(p)


def test_an_axis_of_two_numbers_names_the_joint(tmp_path):  # found by the URDF fuzzer
    p = urdf(tmp_path, joint("j1", "base", "l1", axis="1 2"), links=("base", "l1"))
    with pytest.raises(TableError, match=r"bad\.urdf: joint 'j1': <axis xyz> needs 3 numbers"):
        from_urdf(p)


def test_a_huge_axis_is_normalized_without_overflow(tmp_path):
    p = urdf(tmp_path, joint("j1", "base", "l1", axis="1e308 0 1e308"), links=("base", "l1"))
    robot = from_urdf(p)
    assert robot.table.rows[-1].nvo == pytest.approx((2**-0.5, 0.0, 2**-0.5), abs=1e-15)


@pytest.mark.parametrize("xyz", ["nan 0 0", "0 inf 0", "0 0 -inf"])
def test_non_finite_origins_name_file_and_joint(tmp_path, xyz):
    p = urdf(tmp_path, joint("j0", "base", "l1") + joint("j1", "l1", "l2", xyz=xyz))
    with pytest.raises(TableError, match=r"bad\.urdf: joint 'j1': <origin xyz/rpy> must be "
                                         "finite"):
        from_urdf(p)


def test_an_overflowing_chain_names_the_joint(tmp_path):
    p = urdf(tmp_path, joint("j0", "base", "l1", xyz="1e308 0 0")
             + joint("j1", "l1", "l2", xyz="1e308 0 0"))
    with pytest.raises(TableError, match=r"bad\.urdf: joint 'j1': .*non-finite coordinates"):
        from_urdf(p)


# -- table files ---------------------------------------------------------------------------
TABLE = '''format = "r3kin-nvo/1"
[units]
length = "m"
angle = {angle}
[table]
rows = [{{ nvo = [0.0, 0.0, 1.0], length = 1.0, motion = "rotary", joint = "j1" }}]
'''


@pytest.mark.parametrize("angle", ['["deg"]', "{ a = 1 }", "3", "true"])
def test_units_must_be_strings(angle):
    with pytest.raises(TableError, match=r"t\.toml: field 'units\.angle': expected a string"):
        parse_table(TABLE.format(angle=angle), file="t.toml")


def test_a_binary_table_file_is_named(tmp_path):
    p = tmp_path / "blob.toml"
    p.write_bytes(b"\x00\x9f\xff binary")
    with pytest.raises(TableError, match=r"blob\.toml: not a UTF-8 text file"):
        r3kin.load(p)


def test_an_integer_beyond_float_range_is_a_table_error():
    text = TABLE.format(angle='"rad"').replace("length = 1.0", "length = " + "9" * 400)
    with pytest.raises(TableError, match="field 'length'"):
        parse_table(text, file="t.toml")


# -- DH tables -------------------------------------------------------------------------------
def test_a_misspelt_dh_key_gets_a_did_you_mean():
    with pytest.raises(TableError, match=r"unknown key 'alfa'; did you mean 'alpha'\?"):
        from_dh([{"a": 0.0, "alfa": 0.0, "d": 0.1, "theta": 0.0, "type": "R"}])


DH_ROWS = 'rows = [{ a = 0.0, alpha = 0.0, d = 0.1, theta = 0.0, type = "R" }]\n'


@pytest.mark.parametrize(("text", "word"), [
    ('convention = "standard"\n' + DH_ROWS + '[base]\nposition = "here"\n', "base.position"),
    ('convention = "standard"\n' + DH_ROWS + "[tool]\nx = [1, 0]\n", "tool.x"),
    ('convention = "standard"\nunits = "mm"\n' + DH_ROWS, "units"),
    ('convnetion = "standard"\n' + DH_ROWS, "did you mean 'convention'"),
])
def test_bad_dh_file_sections_are_located(tmp_path, text, word):
    p = tmp_path / "arm.toml"
    p.write_text(text)
    with pytest.raises(TableError, match=r"arm\.toml: .*") as exc:
        from_dh_file(p)
    assert word in str(exc.value)


def test_a_binary_dh_file_is_named(tmp_path):
    p = tmp_path / "dh.toml"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(TableError, match=r"dh\.toml: not a UTF-8 text file"):
        from_dh_file(p)


@pytest.mark.parametrize("key", ["point", "row"])
def test_a_list_as_frame_point_or_row_is_located(key):  # found by the table fuzzer
    text = TABLE.format(angle='"rad"') + '[[frame]]\nname = "tool"\npoint = "B"\n'
    text = text.replace(f'{key} = "B"', f'{key} = ["deg"]') if key == "point" else \
        text + 'row = ["deg"]\n'
    with pytest.raises(TableError, match=r"t\.toml: field 'frame 'tool''"):
        parse_table(text, file="t.toml")
