"""Fuzz tests of every input format and of the command line (issue 11).

Property, for each generated input: it loads / converts (and then behaves: the table
round-trips through its file text), or it raises the project's typed error whose message
starts with the file's name — never another exception, never a hang (a hard per-example
time limit), never a written file on failure, never a changed mode of an existing file.

CI runs a modest derandomized number of examples; ``HYPOTHESIS_PROFILE=thorough`` runs
10,000 per fuzzer (see ``tests/fuzzing.py``).
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from xml.sax.saxutils import quoteattr

import pytest
from fuzzing import (
    fuzz_settings,
    mostly,
    odd_floats,
    odd_values,
    text,
    time_limit,
    toml_document,
)
from hypothesis import given
from hypothesis import strategies as st

import r3kin
from r3kin.cli import main
from r3kin.table import MOTIONS, TableError
from r3kin.tablefile import format_table, parse_table

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


@contextmanager
def workdir() -> Iterator[Path]:
    """A fresh empty folder per example (removed afterwards)."""
    with tempfile.TemporaryDirectory(prefix="r3kin-fuzz-") as d:
        yield Path(d)


def _listing(folder: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (stat.S_IMODE(p.stat().st_mode), p.read_bytes() if p.is_file() else b"")
            for p in folder.iterdir()}


def _expect_located(exc: TableError, file: Path) -> None:
    assert str(exc).startswith(f"{file}: "), str(exc)


# -- NVO table files -------------------------------------------------------------------------
names = st.sampled_from(["j1", "j2", "J 3", ""])
vectors = st.one_of(
    st.sampled_from([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.7071, 0.7071, 0.0], [0, 0, 0]]),
    st.lists(st.one_of(odd_floats, st.integers(-2, 2)), min_size=3, max_size=3),
    odd_values,
)
limits = st.one_of(st.lists(st.floats(-4, 4), min_size=2, max_size=2), odd_values)
rows = st.fixed_dictionaries(
    {"nvo": mostly(st.sampled_from([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]), vectors, 2),
     "length": mostly(st.floats(0, 2))},
    optional={
        "motion": mostly(st.sampled_from([*MOTIONS, "spin"]), odd_values, 8),
        "joint": st.one_of(names, st.lists(names, min_size=2, max_size=2), odd_values),
        "limits": st.one_of(limits, st.lists(limits, min_size=2, max_size=2)),
        "sign": st.one_of(st.sampled_from([1, -1, [1, -1], 2]), odd_values),
        "offset": st.one_of(st.floats(-1, 1), odd_values),
        "segment": st.one_of(st.sampled_from(["A/B", "B/C"]), text),
        "note": text,
    },
)
frames = st.fixed_dictionaries(
    {"name": st.one_of(st.sampled_from(["tool", "flange"]), odd_values),
     "point": st.one_of(st.sampled_from(["A", "B", "C", "ZZ"]), odd_values)},
    optional={"row": st.one_of(st.sampled_from(["base", "A/B", "B/C"]), odd_values),
              "x": vectors, "z": vectors},
)
units = st.one_of(
    st.fixed_dictionaries({}, optional={
        "length": mostly(st.sampled_from(["m", "mm", "cm", "inch"]), odd_values, 2),
        "angle": mostly(st.sampled_from(["rad", "deg", "grad"]), odd_values, 2)}),
    odd_values,
)
table_docs = st.fixed_dictionaries(
    {"table": mostly(st.fixed_dictionaries({"rows": st.lists(rows, min_size=1, max_size=4)}))},
    optional={
        "format": mostly(st.just("r3kin-nvo/1"), odd_values, 10),
        "name": st.one_of(text, odd_values),
        "units": units,
        "base": st.one_of(st.fixed_dictionaries({"position": vectors}), odd_values),
        "tool": st.one_of(st.fixed_dictionaries({}, optional={"x": vectors, "y": vectors,
                                                              "z": vectors}), odd_values),
        "source": st.one_of(st.dictionaries(text, odd_values, max_size=2), odd_values),
        "frame": st.one_of(st.lists(frames, max_size=2), odd_values),
    },
)


def check_table_file(path: Path) -> None:
    with time_limit():
        try:
            robot = r3kin.load(path)
        except TableError as exc:
            _expect_located(exc, path)
            return
        assert parse_table(format_table(robot.table), file="again") == robot.table
        robot.fk(robot.zero())


@fuzz_settings(300)
@given(doc=table_docs)
def test_fuzz_table_documents(doc):
    with workdir() as work:
        path = work / "fuzz.toml"
        path.write_text(toml_document(doc), encoding="utf-8")
        check_table_file(path)
        assert list(_listing(work)) == ["fuzz.toml"]


_SEED_TEXT = (ROBOTS / "brodtmann-fig3-scara.toml").read_bytes()


@fuzz_settings(200)
@given(data=st.one_of(
    st.binary(max_size=200),
    st.tuples(st.integers(0, len(_SEED_TEXT)), st.integers(0, 40), st.binary(max_size=6)).map(
        lambda t: _SEED_TEXT[:t[0]] + t[2] + _SEED_TEXT[t[0] + t[1]:]),
))
def test_fuzz_table_bytes(data):
    with workdir() as work:
        path = work / "bytes.toml"
        path.write_bytes(data)
        check_table_file(path)


# -- URDF documents ----------------------------------------------------------------------------
numbers = mostly(st.floats(-2, 2), odd_floats, 3)
triples = mostly(
    st.lists(numbers, min_size=3, max_size=3).map(lambda v: " ".join(repr(x) for x in v)),
    st.sampled_from(["0 0 0", "1 2", "a b c", "", "nan nan nan", "1e308 1e308 0"]), 6)
joint_types = mostly(st.sampled_from(["revolute", "continuous", "prismatic", "fixed"]),
                     st.sampled_from(["floating", "planar", "spherical", ""]), 8)


@st.composite
def urdf_documents(draw: st.DrawFn) -> tuple[str, list[str]]:
    """A URDF text, mostly a tree (joint k: an earlier link -> link k), with cycles,
    duplicate names, dangling links, missing or odd elements and truncation mixed in; and
    its link names."""
    n = draw(st.integers(1, 6))
    links = [f"l{k}" for k in range(n)]
    if not draw(st.integers(0, 6)):
        links.append(draw(st.sampled_from(links)))  # a duplicate link name
    body = "".join(f"<link name={quoteattr(x)}/>" for x in links)
    for k in range(1, n + draw(st.integers(0, 1))):
        child = links[k] if k < n else draw(st.sampled_from(links))
        parent = (draw(st.sampled_from(links[:k])) if draw(st.integers(0, 6))
                  else draw(st.sampled_from([*links, "ghost"])))  # cycles, self-loops
        name = f"j{k}" if draw(st.integers(0, 8)) else "j1"
        parts = [f"<joint name={quoteattr(name)} type={quoteattr(draw(joint_types))}>"]
        if draw(st.integers(0, 12)):
            parts.append(f"<parent link={quoteattr(parent)}/>")
        if draw(st.integers(0, 12)):
            parts.append(f"<child link={quoteattr(child)}/>")
        if draw(st.integers(0, 3)):
            parts.append(f"<origin xyz={quoteattr(draw(triples))} "
                         f"rpy={quoteattr(draw(triples))}/>")
        if draw(st.integers(0, 3)):
            parts.append(f"<axis xyz={quoteattr(draw(triples))}/>")
        if draw(st.integers(0, 3)):
            lo, hi = draw(numbers), draw(numbers)
            parts.append(f'<limit lower="{lo!r}" upper="{hi!r}" effort="1" velocity="1"/>')
        if not draw(st.integers(0, 8)):
            parts.append(f"<mimic joint={quoteattr(draw(st.sampled_from(['j1', 'zz'])))}/>")
        body += "".join(parts) + "</joint>"
    if not draw(st.integers(0, 20)):  # a truncated document
        body = body[:draw(st.integers(0, len(body)))]
    root = "robot" if draw(st.integers(0, 20)) else "html"
    return f'<{root} name="fuzz">{body}</{root}>', links


@fuzz_settings(300)
@given(doc=urdf_documents(), tip=st.one_of(st.none(), st.sampled_from(["l1", "l3", "l5"])),
       base=mostly(st.none(), st.sampled_from(["l0", "l2", "nope"]), 3))
def test_fuzz_urdf_documents(doc, tip, base):
    pytest.importorskip("yourdfpy")
    from r3kin.convert import from_urdf

    text, links = doc
    with workdir() as work:
        path = work / "fuzz.urdf"
        path.write_text(text, encoding="utf-8")
        with time_limit():
            try:
                robot = from_urdf(path, base, tip)
            except TableError as exc:
                _expect_located(exc, path)
            else:
                assert parse_table(format_table(robot.table), file="again") == robot.table
                assert len(set(links)) == len(links)  # duplicate link names are refused
        assert list(_listing(work)) == ["fuzz.urdf"]


# -- DH tables ---------------------------------------------------------------------------------
dh_rows = st.fixed_dictionaries(
    {"a": st.one_of(st.floats(-1, 1), odd_values), "alpha": st.one_of(st.floats(-4, 4),
                                                                      odd_values),
     "d": st.one_of(st.floats(-1, 1), odd_values), "theta": st.one_of(st.floats(-4, 4),
                                                                      odd_values),
     "type": st.one_of(st.sampled_from(["R", "P"]), odd_values)},
    optional={"offset": st.one_of(st.floats(-1, 1), odd_values),
              "flip": st.one_of(st.booleans(), odd_values),
              "qlim": st.one_of(st.lists(st.floats(-3, 3), min_size=2, max_size=2), odd_values),
              "name": st.one_of(st.sampled_from(["q1", "q2"]), odd_values),
              "alfa": odd_values},
)
dh_docs = st.fixed_dictionaries(
    {"convention": st.one_of(st.sampled_from(["standard", "modified"]), odd_values),
     "rows": st.one_of(st.lists(dh_rows, max_size=4), odd_values)},
    optional={"units": st.one_of(st.fixed_dictionaries({}, optional={
        "length": st.one_of(st.sampled_from(["m", "mm", "ft"]), odd_values),
        "angle": st.one_of(st.sampled_from(["rad", "deg"]), odd_values)}), odd_values),
        "base": st.one_of(st.fixed_dictionaries({}, optional={"position": vectors,
                                                              "x": vectors}), odd_values),
        "tool": st.one_of(st.fixed_dictionaries({}, optional={"position": vectors,
                                                              "z": vectors}), odd_values),
        "name": odd_values, "format": st.one_of(st.just("r3kin-dh/1"), odd_values),
        "notes": odd_values, "extra": odd_values},
)


@fuzz_settings(300)
@given(doc=dh_docs)
def test_fuzz_dh_files(doc):
    from r3kin.convert.dh import from_dh_file

    with workdir() as work:
        path = work / "dh.toml"
        path.write_text(toml_document(doc), encoding="utf-8")
        with time_limit():
            try:
                robot = from_dh_file(path)
            except TableError as exc:
                _expect_located(exc, path)
            else:
                assert parse_table(format_table(robot.table), file="again") == robot.table
        assert list(_listing(work)) == ["dh.toml"]


# -- the command line ----------------------------------------------------------------------------
robot_args = mostly(st.sampled_from(["brodtmann-fig3-scara", "brodtmann-fig2", "ur5"]),
                    st.sampled_from(["nope", "missing.toml", "bad.toml"]), 4)
values = st.one_of(st.sampled_from(["0", "-1", "1", "2", "nan", "inf", "1e400", "x", "",
                                    "3.5", "q:1,2", "0,0,0", "1,2,3,0,0,0", "8x8", "64x48",
                                    "q:0,0,0,0,0,0", "-30,18", "a,b,c", "0.3,0.1,0.4",
                                    "300,400,100", "q:-30,90,60,50,10,-20", "5000,0,0",
                                    "0.4,0.1,0.3,3.14159,0,0", "scara", "numeric", "auto",
                                    "position", "pose"]),
                   st.floats(-1e3, 1e3).map(repr))
outputs = st.sampled_from(["out.csv", "out.json", "out.png", "out.txt", "out.toml", "old.csv",
                           "dir", "sub/new.csv", "plain/x.csv", "ro.csv", "out.gif",
                           "out.html"])
OPTIONS = {
    "show": ["--json", "--list"],
    "fk": ["--q", "--si", "--check-limits", "--json"],
    "ik": ["--target", "--pose-file", "--strategy", "--all", "--q0", "--mode", "--json"],
    "path": ["--from", "--to", "--steps", "--strategy", "--q0", "--mode", "--dt", "-o"],
    "render": ["--q", "--si", "--view", "--plan", "--fov", "--size", "--labels", "--path",
               "-o", "--every", "--fps", "--target", "--html", "--deviation"],
    "convert-dh": ["-o", "--name", "--toml"],
}
FLAGS = {"--json", "--list", "--si", "--check-limits", "--all", "--plan", "--labels",
         "--toml", "--deviation"}


@st.composite
def argvs(draw: st.DrawFn) -> list[str]:
    command = draw(st.sampled_from(sorted(OPTIONS)))
    argv = [command]
    if command == "convert-dh":
        argv.append(draw(st.sampled_from([str(ROBOTS / "dh" / "puma560.toml"), "bad.toml",
                                          "missing.toml"])))
    elif not (command == "show" and draw(st.booleans())):
        argv.append(draw(robot_args))
    required = {"path": ["--from", "--to", "-o"], "ik": ["--target"]}.get(command, [])
    chosen = [o for o in required if draw(st.integers(0, 9))]
    chosen += [o for o in draw(st.lists(st.sampled_from(OPTIONS[command]), max_size=4,
                                        unique=True)) if o not in chosen]
    for opt in chosen:
        if opt in FLAGS:
            argv.append(opt)
        elif opt in ("-o", "--html"):
            argv += [opt, draw(outputs)]
        elif opt in ("--steps", "--every"):
            argv.append(f"{opt}={draw(st.sampled_from(['0', '1', '2', '3', '-5', 'x']))}")
        elif opt == "--size":
            argv.append(f"{opt}={draw(st.sampled_from(['64x48', '8x8', '32x9000', 'x']))}")
        elif opt in ("--path", "--pose-file"):
            argv += [opt, draw(st.sampled_from(["old.csv", "missing.csv", "bad.toml"]))]
        elif opt in ("--q", "--q0"):
            argv.append(opt)
            argv += draw(st.lists(values, min_size=1, max_size=3))
        else:
            argv.append(f"{opt}={draw(values)}")
    return argv


def _seed_workdir(work: Path) -> None:
    (work / "bad.toml").write_text("format = 1\n")
    (work / "old.csv").write_text("step,time\n0,0.0\n")
    (work / "old.csv").chmod(0o640)
    (work / "dir").mkdir()
    (work / "plain").write_text("a file")
    (work / "ro.csv").write_text("read-only")
    (work / "ro.csv").chmod(0o444)


@fuzz_settings(80)
@given(argv=argvs())
def test_fuzz_command_lines(argv):
    with workdir() as work:
        _seed_workdir(work)
        before = _listing(work)
        cwd = os.getcwd()
        os.chdir(work)
        try:
            with time_limit(60.0):
                try:
                    code = main(argv)
                except SystemExit as exc:  # argparse: 2 on a refused argument, 0 for --help
                    code = int(exc.code or 0)
        finally:
            os.chdir(cwd)
        assert code in (0, 1, 2), (argv, code)
        after = _listing(work)
        for name, (mode, data) in before.items():
            assert after[name][0] == mode, (argv, name)  # no mode ever changes
            if code != 0:
                assert after[name][1] == data, (argv, name)  # nothing rewritten on failure
        if code != 0:
            assert set(after) == set(before), (argv, sorted(set(after) - set(before)))
