"""Regression tests of issue 11 for the command line: typed user errors exit 2 with one
located line, internal errors are not disguised, outputs follow one policy (parents
created; a folder, a read-only file or a path below a file refused; modes kept) and nothing
is written on failure."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import r3kin
from r3kin import cli
from r3kin.cli import EXIT_INTERNAL, main
from r3kin.errors import OutputError
from r3kin.fileio import write_atomic


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def usage_error(capsys, *argv: str) -> str:
    """Run ``argv``, expect exit 2 with a message and no traceback; return stderr."""
    try:
        code, _, err = run(capsys, *argv)
    except SystemExit as exc:  # argparse refuses the value itself
        code, err = int(exc.code or 0), capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and err.strip()
    return err


# -- exit status contract ----------------------------------------------------------------
def test_an_internal_error_is_not_a_usage_error(capsys, monkeypatch):
    def broken(args):
        raise ValueError("a bug deep inside")
    real = cli.build_parser

    def parser():
        p = real()
        for action in p._subparsers._group_actions:  # type: ignore[union-attr]
            action.choices["show"].set_defaults(run=broken)
        return p
    monkeypatch.setattr(cli, "build_parser", parser)
    code, _, err = run(capsys, "show", "brodtmann-fig2")
    assert code == EXIT_INTERNAL != 2
    assert "Traceback" in err and "internal error" in err and "a bug deep inside" in err


# -- argument values -----------------------------------------------------------------------
@pytest.mark.parametrize(("argv", "word"), [
    (["validate", "ur5", "--seed", "-1"], "--seed"),
    (["validate", "ur5", "--pos-tol", "nan"], "--pos-tol"),
    (["validate", "ur5", "--pos-tol", "-1"], "--pos-tol"),
    (["validate", "ur5", "--rot-tol", "inf"], "--rot-tol"),
    (["validate", "ur5", "--ik-min-success", "1.5"], "--ik-min-success"),
    (["render", "ur5", "--fov", "0", "-o", "x.png"], "field of view"),
    (["render", "ur5", "--fov", "-10", "-o", "x.png"], "field of view"),
    (["render", "ur5", "--q", "nan", "0", "0", "0", "0", "0", "-o", "x.png"], "finite"),
    (["path", "ur5", "--from", "q:0,0,0,0,0,0", "--to", "0.3,0.1,0.4", "--steps",
      "2000000", "-o", "m.csv"], "--steps"),
    (["path", "ur5", "--from", "q:0,0,0,0,0,0", "--to", "0.3,0.1,0.4", "--dt", "0",
      "-o", "m.csv"], "--dt"),
    (["path", "ur5", "--from", "q:0,0,0,0,0,0", "--to", "0.3,0.1,0.4", "--strategy",
      "bogus", "-o", "m.csv"], "unknown IK strategy 'bogus'"),
    (["convert", "--erd", "ur55"], "did you mean ur5"),
])
def test_bad_argument_values_are_refused_by_name(capsys, tmp_path, monkeypatch, argv, word):
    monkeypatch.chdir(tmp_path)
    assert word in usage_error(capsys, *argv)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_validate_seed_zero_and_large_work(capsys):
    pytest.importorskip("pinocchio")
    code, _, err = run(capsys, "validate", "brodtmann-fig3-scara", "--samples", "5",
                       "--ik-samples", "2", "--seed", str(2**40), "--no-progress")
    assert code == 0, err


# -- outputs ---------------------------------------------------------------------------------
def _protocol(tmp_path: Path) -> Path:
    out = tmp_path / "m.csv"
    assert main(["path", "brodtmann-fig3-scara", "--from", "q:-30,90,60,50,10,-20",
                 "--to=-106,787,16", "--steps", "4", "-o", str(out)]) == 0
    return out


def _commands(tmp_path: Path, out: Path) -> dict[str, list[str]]:
    dh = Path(__file__).resolve().parents[1] / "robots" / "dh" / "puma560.toml"
    return {
        "convert": ["convert", "--erd", "ur5", "-o", str(out.with_suffix(".toml"))],
        "convert-dh": ["convert-dh", str(dh), "-o", str(out.with_suffix(".toml"))],
        "path": ["path", "brodtmann-fig3-scara", "--from", "q:-30,90,60,50,10,-20",
                 "--to=-106,787,16", "--steps", "3", "-o", str(out.with_suffix(".csv"))],
        "render": ["render", "brodtmann-fig3-scara", "--size", "64x48", "-o",
                   str(out.with_suffix(".png"))],
        "validate": ["validate", "brodtmann-fig3-scara", "--samples", "4", "--ik-samples",
                     "2", "--no-progress", "--json", str(out.with_suffix(".json"))],
    }


@pytest.mark.parametrize("command", ["convert", "convert-dh", "path", "render", "validate"])
def test_every_command_creates_a_missing_output_directory(capsys, tmp_path, command):
    if command in ("convert", "validate"):
        pytest.importorskip("pinocchio" if command == "validate" else "yourdfpy")
    if command == "convert":
        from r3kin.convert.sources import erd_share_dir

        try:
            erd_share_dir()
        except FileNotFoundError:
            pytest.skip("example-robot-data is not installed")
    if command == "render":
        pytest.importorskip("matplotlib")
    out = tmp_path / "new" / "deeper" / "x"
    argv = _commands(tmp_path, out)[command]
    code, _, err = run(capsys, *argv)
    assert code == 0, err
    written = Path(argv[argv.index("-o") + 1] if "-o" in argv else argv[-1])
    assert written.is_file()
    assert [p.name for p in written.parent.iterdir()] == [written.name]  # no temp left


@pytest.mark.parametrize("command", ["convert-dh", "path", "render"])
@pytest.mark.parametrize("case", ["directory", "read-only", "below-a-file"])
def test_unwritable_outputs_are_clear_errors(capsys, tmp_path, command, case):
    if command == "render":
        pytest.importorskip("matplotlib")
    ext = {"convert-dh": ".toml", "path": ".csv", "render": ".png"}[command]
    if case == "directory":
        target = tmp_path / f"dir{ext}"
        target.mkdir()
        word = "is a directory"
    elif case == "read-only":
        target = tmp_path / f"ro{ext}"
        target.write_text("keep me")
        target.chmod(0o444)
        word = "read-only"
    else:
        (tmp_path / "plain").write_text("a file")
        target = tmp_path / "plain" / f"x{ext}"
        word = "is a file"
    argv = _commands(tmp_path, tmp_path / "x")[command]
    argv[argv.index("-o") + 1] = str(target)
    err = usage_error(capsys, *argv)
    assert str(target) in err and word in err
    if case == "read-only":
        assert target.read_text() == "keep me"
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_validate_plots_pointing_at_a_file_is_refused_before_the_run(capsys, tmp_path):
    pytest.importorskip("pinocchio")
    f = tmp_path / "plots"
    f.write_text("a file")
    err = usage_error(capsys, "validate", "ur5", "--plots", str(f))
    assert str(f) in err and "is a file" in err


def test_path_to_an_unreachable_target_leaves_the_old_protocol(capsys, tmp_path):
    out = _protocol(tmp_path)
    before = out.read_bytes()
    code, _, err = run(capsys, "path", "brodtmann-fig3-scara", "--from",
                       "q:-30,90,60,50,10,-20", "--to=5000,0,0", "--steps", "3", "-o",
                       str(out))
    assert code == 1 and "nothing written" in err
    assert out.read_bytes() == before


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_new_files_get_the_umask_mode(tmp_path, umask):
    old = os.umask(umask)
    try:
        write_atomic(tmp_path / "new.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.txt").stat().st_mode) == 0o666 & ~umask


@pytest.mark.parametrize("mode", [0o664, 0o600, 0o640])
def test_rewriting_keeps_the_existing_mode(tmp_path, mode):
    f = tmp_path / "old.txt"
    f.write_text("old")
    f.chmod(mode)
    write_atomic(f, "new")
    assert f.read_text() == "new" and stat.S_IMODE(f.stat().st_mode) == mode


def test_a_failing_writer_leaves_nothing(tmp_path):
    from r3kin.fileio import write_with

    f = tmp_path / "old.txt"
    f.write_text("old")

    def boom(tmp: Path) -> None:
        tmp.write_text("half")
        raise OSError(28, "No space left on device")
    with pytest.raises(OutputError, match="No space left"):
        write_with(f, boom)
    assert f.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["old.txt"]


# -- progress --------------------------------------------------------------------------------
def test_validate_off_a_terminal_prints_a_line_per_robot(capsys):
    pytest.importorskip("pinocchio")
    code, _, err = run(capsys, "validate", "brodtmann-fig3-scara", "brodtmann-fig2",
                       "--samples", "4", "--ik-samples", "2")
    assert code == 0
    lines = [ln for ln in err.splitlines() if ": PASS (" in ln]
    assert [ln.split(":")[0] for ln in lines] == ["brodtmann-fig3-scara", "brodtmann-fig2"]


def test_gif_rendering_reports_its_frames(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("PIL")
    proto = _protocol(tmp_path)
    code, _, err = run(capsys, "render", "brodtmann-fig3-scara", "--path", str(proto),
                       "--size", "64x48", "-o", str(tmp_path / "m.gif"))
    assert code == 0
    assert "frame 4/4" in err


# -- r3kin ik ----------------------------------------------------------------------------------
def test_ik_solves_a_target_and_reports_json(capsys):
    robot = r3kin.load("brodtmann-fig2")
    code, out, _ = run(capsys, "ik", "brodtmann-fig2", "--target",
                       "q:10,30,-60,40,-20,0,30,40", "--json", "--all")
    assert code == 0
    doc = json.loads(out)
    assert doc["solved"] and doc["joint_names"] == list(robot.joint_names)
    target = robot.fk(robot.to_si([10, 30, -60, 40, -20, 0, 30, 40]))
    sols = doc["results"][0]["solutions"]
    assert len(sols) >= 2
    for s in sols:
        np.testing.assert_allclose(robot.fk(np.array(s["q_si"])), target, atol=1e-9)
        np.testing.assert_allclose(robot.to_si(s["q"]), s["q_si"], atol=1e-12)


def test_ik_position_target_in_table_units(capsys):
    robot = r3kin.load("brodtmann-fig3-scara")
    code, out, _ = run(capsys, "ik", "brodtmann-fig3-scara", "--target=300,400,100", "--json")
    assert code == 0, out
    q = np.array(json.loads(out)["results"][0]["solutions"][0]["q_si"])
    np.testing.assert_allclose(robot.fk(q)[:3, 3], [0.3, 0.4, 0.1], atol=1e-9)  # mm -> m


def test_ik_unreachable_exits_1_with_the_reason(capsys):
    code, out, err = run(capsys, "ik", "ur5", "--target=5,0,0", "--json")
    assert code == 1
    assert json.loads(out)["solved"] is False and "out of reach" in err


def test_ik_pose_file_errors_name_the_line(capsys, tmp_path):
    f = tmp_path / "targets.txt"
    f.write_text("# targets\n0.4,0.1,0.3\n\n0.3,0.1\n")
    err = usage_error(capsys, "ik", "ur5", "--pose-file", str(f))
    assert f"{f}: line 4" in err
    f.write_text("0.4,0.1,0.3\n0.3,0.1,0.3,3.14159,0,0\n")
    code, out, _ = run(capsys, "ik", "ur5", "--pose-file", str(f), "--json")
    assert code == 0 and [r["target"] for r in json.loads(out)["results"]] == [1, 2]


@pytest.mark.parametrize(("argv", "word"), [
    (["ik", "no-such-robot", "--target", "1,2,3"], "not a bundled robot"),
    (["ik", "ur5", "--target", "1,x,3"], "--target"),
    (["ik", "ur5", "--target", "1,2,3,4"], "--target"),
    (["ik", "ur5", "--target", "1,2,nan"], "finite"),
    (["ik", "ur5", "--target", "1,2,3", "--strategy", "scara"], "does not apply"),
    (["ik", "ur5", "--target", "1,2,3", "--q0", "q:1,2"], "--q0"),
    (["ik", "ur5", "--pose-file", "/no/such/file"], "no such file"),
])
def test_ik_usage_errors(capsys, argv, word):
    assert word in usage_error(capsys, *argv)


def test_render_writes_no_html_when_the_picture_fails(capsys, tmp_path):
    # found by the thorough command-line fuzzer: --html was written before --view failed
    usage_error(capsys, "render", "brodtmann-fig3-scara", "--html", str(tmp_path / "v.html"),
                "-o", str(tmp_path / "x.png"), "--view=0")
    assert list(tmp_path.iterdir()) == []
