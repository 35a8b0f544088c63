"""Writers for a :class:`~r3kin_validation.runner.RunReport`: terminal, Markdown, JSON, JUnit.

None of them computes anything; they format the figures the runner measured.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .results import (
    JACOBIAN_CHECKS,
    POSITION_CHECKS,
    ROTATION_CHECKS,
    CheckResult,
    IKSummary,
    RobotReport,
)
from .runner import RunReport


def fmt(x: float) -> str:
    """An error figure: ``0`` when exact, else 2 significant digits in e-notation."""
    if x is None or not np.isfinite(x):
        return "–"
    return "0" if x == 0.0 else f"{x:.1e}"


def header_lines(report: RunReport) -> list[str]:
    """The run's parameters: thresholds and their scaling, seed, samples, versions."""
    th = report.config.thresholds
    v = report.versions
    ik = (f"IK: {report.config.ik_samples} targets per robot, "
          + (f"required (success >= {th.ik_min_success:.0%} within {th.ik_position:g} m / "
             f"{th.ik_rotation:g} rad)" if th.ik_required
             else "reported only (does not count toward PASS/FAIL; use --ik-required)")
          if report.config.ik else "IK: not run (--no-ik)")
    return [
        f"Thresholds: position {th.position:g} m × max(1, reach / 1 m), rotation "
        f"{th.rotation:g} rad; Jacobian rows: linear against the position threshold, "
        "angular against the rotation threshold.",
        f"Samples: {report.config.samples} per robot (seed {report.config.seed}; mechanical "
        "zero, both limit corners, then uniform within the limits; continuous joints over "
        "±3π).",
        ik,
        f"Versions: r3kin {v.get('r3kin')}, pinocchio {v.get('pinocchio')}, numpy "
        f"{v.get('numpy')}, Python {v.get('python')}.",
    ]


def _ik_cell(rep: RobotReport, *, compact: bool = False) -> str:
    """The primary strategy (the one ``Robot.ik`` picks by itself): rate, p95 error, time."""
    done = [s for s in rep.ik if s.available]
    if not rep.ik:
        return "–"
    if not done:
        return "not available"
    best = next((s for s in done if s.primary), None) or max(done, key=lambda s: s.success_rate)
    more = f" (+{len(done) - 1})" if len(done) > 1 else ""
    if compact:
        return f"{best.strategy} {best.success_rate:.0%} {best.time_per_solve * 1e3:.2g} ms"
    return (f"{best.strategy}{more}: {best.success_rate:.0%}, p95 "
            f"{fmt(best.percentile('position', 95))} m, "
            f"{best.time_per_solve * 1e3:.2g} ms")


def summary_rows(report: RunReport, *, compact: bool = False) -> list[dict[str, str]]:
    """One row per robot: the columns of the terminal and Markdown summary tables."""
    rows = []
    for r in report.robots:
        rows.append({
            "robot": r.name,
            "kind": r.kind,
            "dof": str(r.dof) if r.dof else "–",
            "samples": str(r.samples) if r.samples else "–",
            "max pos (m)": fmt(r.largest(POSITION_CHECKS)),
            "median pos (m)": fmt(r.median_of(POSITION_CHECKS)),
            "max rot (rad)": fmt(r.largest(ROTATION_CHECKS)),
            "Jacobian": fmt(r.largest(JACOBIAN_CHECKS)),
            "batch": fmt(r.largest(("batch_vs_single",))),
            "IK": _ik_cell(r, compact=compact),
            "result": "PASS" if r.passed else "FAIL",
        })
    return rows


# -- terminal ----------------------------------------------------------------------------


def print_terminal(report: RunReport, *, details: bool = False, console: Any = None) -> None:
    """Summary table (one row per robot), then the check table of every failing robot (of
    every robot with ``details``), then one line per failure naming robot, check and error."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    con = console or Console()
    for line in header_lines(report):
        con.print(line, style="dim", highlight=False, markup=False)
    for r in report.robots:
        if details or not r.passed:
            con.print(_robot_table(r, Table))
    from rich import box

    engines = sorted({c.reference.split("-")[0] for r in report.robots for c in r.checks
                      if c.reference.startswith(("pinocchio", "mujoco")) and "~" not in
                      c.reference}) or ["Pinocchio"]
    names = {"pinocchio": "Pinocchio", "mujoco": "MuJoCo"}
    table = Table(title=f"r3kin vs {' and '.join(names.get(e, e) for e in engines)} "
                  f"({report.config.samples} samples per robot; "
                  "pos in m, rot in rad)",
                  title_justify="left", box=box.SIMPLE_HEAD, pad_edge=False,
                  padding=(0, 1), collapse_padding=True)
    cols = {"robot": "robot", "dof": "dof", "max pos (m)": "pos max",
            "median pos (m)": "pos med", "max rot (rad)": "rot max",
            "Jacobian": "Jac max", "IK": "IK (default strategy)", "result": "result"}
    if con.width < 96:  # no room for the IK column: it stays in --details, Markdown, JSON
        del cols["IK"]
        con.print("(IK column hidden: terminal narrower than 96 columns; see --details)",
                  style="dim", highlight=False)
    for head in cols.values():
        ik = head == "IK (default strategy)"
        table.add_column(head, justify="left" if ik or head == "robot" else "right",
                         no_wrap=not ik, overflow="fold")
    for row in summary_rows(report, compact=True):
        style = "green" if row["result"] == "PASS" else "bold red"
        cells = [escape(row[k]) for k in cols]
        cells[-1] = f"[{style}]{cells[-1]}[/]"
        table.add_row(*cells)
    con.print(table)
    for f in report.failures:
        con.print(f"FAIL {f}", style="red", highlight=False, soft_wrap=True, markup=False)
    n_fail = sum(not r.passed for r in report.robots)
    verdict = "PASS" if report.passed else "FAIL"
    con.print(f"{verdict}: {len(report.robots) - n_fail} of {len(report.robots)} robots pass "
              f"({report.seconds:.1f} s)", style="bold green" if report.passed else "bold red",
              highlight=False)


def _robot_table(r: RobotReport, table_cls: Any) -> Any:
    from rich.markup import escape

    t = table_cls(title=f"{escape(r.name)}: {r.kind}, {r.dof} dof, {r.samples} samples, reach "
                  f"{r.reach:.3g} m — {'PASS' if r.passed else 'FAIL'}", title_justify="left")
    for col in ("check", "max", "median", "limit", "worst at / note", "result"):
        t.add_column(col, justify="right" if col in ("max", "median", "limit") else "left",
                     overflow="fold")
    if r.error:
        t.add_row("load", "", "", "", escape(r.error.splitlines()[0]), "[bold red]FAIL[/]")
    for c in r.checks:
        t.add_row(escape(c.key), f"{fmt(c.max)} {c.unit}", fmt(c.median), f"{c.threshold:.2g}",
                  escape(c.message or c.worst_item),
                  "[green]PASS[/]" if c.passed else "[bold red]FAIL[/]")
    for s in r.ik:
        t.add_row(escape(f"ik:{s.strategy}") + (" (default)" if s.primary and s.available
                                                 else ""),
                  *(escape(x) for x in _ik_cells(s)),
                  "" if not (r.ik_required and s.primary) else
                  ("[green]PASS[/]" if s.passed else "[bold red]FAIL[/]"))
    return t


def _ik_cells(s: IKSummary) -> tuple[str, str, str, str]:
    if not s.available:
        return ("", "", "", f"not available: {s.reason}")
    return (f"{fmt(s.percentile('position', 100))} m", fmt(s.percentile("position", 50)),
            f"{s.min_success:.0%}", f"{s.success_rate:.0%} solved, "
            f"{s.time_per_solve * 1e3:.2g} ms/solve")


# -- Markdown ----------------------------------------------------------------------------


def to_markdown(report: RunReport, *, plots: Mapping[str, list[Path]] | None = None,
                relative_to: Path | None = None) -> str:
    """The report as GitHub-flavoured Markdown, fit for ``$GITHUB_STEP_SUMMARY``.

    ``plots`` maps robot names to PNG files, embedded as images (paths relative to
    ``relative_to``, the folder the Markdown file is written to).
    """
    verdict = "✅ PASS" if report.passed else "❌ FAIL"
    n_fail = sum(not r.passed for r in report.robots)
    out = [f"## r3kin validate — {verdict}", "",
           f"{len(report.robots) - n_fail} of {len(report.robots)} robots pass; "
           f"{report.seconds:.1f} s.", ""]
    out += [f"- {line}" for line in header_lines(report)]
    out.append("")
    rows = summary_rows(report)
    if rows:
        cols = list(rows[0])
        out.append("| " + " | ".join(cols) + " |")
        out.append("|" + "|".join("---" if c in ("robot", "kind", "IK") else "---:"
                                   for c in cols) + "|")
        for row in rows:
            cells = [_md(v) for v in row.values()]
            cells[-1] = "✅ PASS" if row["result"] == "PASS" else "❌ **FAIL**"
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    if report.failures:
        out += ["### Failures", ""]
        out += [f"- `{_md(f.splitlines()[0])}`" for f in report.failures]
        out.append("")
    out += ["### Checks per robot", ""]
    for r in report.robots:
        out += _md_robot(r, plots.get(r.name, []) if plots else [], relative_to)
    return "\n".join(out) + "\n"


def _fraction(x: float | None) -> str:
    return "—" if x is None else f"{x:.1%}"


def _md(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _md_robot(r: RobotReport, pngs: list[Path], relative_to: Path | None) -> list[str]:
    mark = "✅" if r.passed else "❌"
    out = [f"<details{'' if r.passed else ' open'}><summary>{mark} <b>{r.name}</b> — {r.kind}, "
           f"{r.dof} dof, {r.samples} samples, reach {r.reach:.3g} m, position threshold "
           f"{r.position_tol:.1e} m</summary>", ""]
    if r.source:
        out += [f"Source: `{_md(r.source)}`", ""]
    if r.error:
        out += ["```", r.error.strip(), "```", ""]
    if r.checks:
        out += ["| check | reference | max | median | p95 | threshold | worst at | result |",
                "|---|---|---:|---:|---:|---:|---|---|"]
        for c in r.checks:
            where = c.message or (f"{c.worst_item} (sample {c.worst_sample})" if c.worst_item
                                  else f"sample {c.worst_sample}")
            out.append(f"| {c.name} | {c.reference} | {fmt(c.max)} {c.unit} | {fmt(c.median)} | "
                       f"{fmt(c.p95)} | {c.threshold:.2g} | {_md(where)} | "
                       f"{'✅' if c.passed else '❌'} |")
        out.append("")
    if r.ik:
        out += ["| IK strategy | targets | solved | p50 / p95 / max position error (m) | "
                "max rotation error (rad) | outside limits | r3kin's verdict differs | "
                "ms per solve | ik_all solutions per target (in limits) | ik_all contains "
                "the generator |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for s in r.ik:
            if not s.available:
                out.append(f"| IK: not available | | | {_md(s.reason)} | | | | | | |")
                continue
            pos = " / ".join(fmt(s.percentile("position", p)) for p in (50, 95, 100))
            label = f"**{s.strategy}** (default)" if s.primary else s.strategy
            out.append(f"| {label} | {s.n} | {s.success_rate:.1%} | {pos} | "
                       f"{fmt(s.percentile('rotation', 100))} | {s.limit_violations} | "
                       f"{s.disagreements} | {s.time_per_solve * 1e3:.3g} | "
                       f"{s.solutions_text} | {_fraction(s.contains_generator)} |")
        out.append("")
    for png in pngs:
        rel = os.path.relpath(png, relative_to) if relative_to else str(png)
        out += [f"![{r.name}: {png.stem}]({Path(rel).as_posix()})", ""]
    out += ["</details>", ""]
    return out


# -- JSON ----------------------------------------------------------------------------------


def to_json(report: RunReport) -> str:
    """Every figure, the thresholds, the seed and the versions, as JSON."""
    return json.dumps(report.as_dict(), indent=2, allow_nan=False, default=_jsonable)


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"cannot serialise {type(x).__name__}")


# -- JUnit ---------------------------------------------------------------------------------


def to_junit(report: RunReport) -> str:
    """JUnit XML: one ``<testcase>`` per robot and check (``classname`` = the robot).

    A robot that did not load is one ``load`` test case with an ``<error>``. IK results are
    test cases too; only the default strategy with ``--ik-required`` can fail (a missing IK
    is ``<skipped>``).
    """
    suites = ET.Element("testsuites", name="r3kin validate")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for r in report.robots:
        suite = ET.SubElement(suites, "testsuite", name=f"r3kin.validate.{r.name}")
        counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
        cls = f"r3kin.validate.{r.name}"
        per_check = r.seconds / max(1, len(r.checks) + len(r.ik))
        if r.error:
            case = ET.SubElement(suite, "testcase", classname=cls, name="load", time="0")
            err = ET.SubElement(case, "error", message=r.error.splitlines()[0][:500],
                                type="LoadError")
            err.text = r.error
            counts["tests"] += 1
            counts["errors"] += 1
        for c in r.checks:
            case = ET.SubElement(suite, "testcase", classname=cls, name=c.key,
                                 time=f"{per_check:.4f}")
            counts["tests"] += 1
            if not c.passed:
                f = ET.SubElement(case, "failure", message=c.describe()[:500],
                                  type="ThresholdExceeded" if not c.message else "CheckError")
                f.text = _check_text(r, c)
                counts["failures"] += 1
            else:
                ET.SubElement(case, "system-out").text = c.describe()
        for s in r.ik:
            case = ET.SubElement(suite, "testcase", classname=cls, name=f"ik:{s.strategy}",
                                 time=f"{s.seconds:.4f}")
            counts["tests"] += 1
            if r.ik_required and s.primary and not s.passed:
                ET.SubElement(case, "failure", message=s.describe()[:500],
                              type="IKBelowThreshold").text = s.describe()
                counts["failures"] += 1
            elif not s.available:
                ET.SubElement(case, "skipped", message=s.describe()[:500])
                counts["skipped"] += 1
            else:
                ET.SubElement(case, "system-out").text = s.describe()
        for k, v in counts.items():
            suite.set(k, str(v))
            totals[k] += v
        suite.set("time", f"{r.seconds:.3f}")
    for k, v in totals.items():
        suites.set(k, str(v))
    suites.set("time", f"{report.seconds:.3f}")
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode")


def _check_text(r: RobotReport, c: CheckResult) -> str:
    lines = [f"robot: {r.name} ({r.kind}, {r.source})", f"check: {c.key}",
             c.describe()]
    if c.worst_q:
        lines.append(f"worst q (rad/m): {[round(v, 12) for v in c.worst_q]}")
    return "\n".join(lines)


def write(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` (UTF-8) atomically, creating the folder
    (:func:`r3kin.fileio.write_atomic`: an unwritable path raises ``OutputError``)."""
    from r3kin.fileio import write_atomic

    write_atomic(path, text)
