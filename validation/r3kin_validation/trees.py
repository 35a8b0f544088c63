"""``r3kin validate --all-chains``: one validation job per base -> leaf chain of each URDF
or xacro tree, and the report grouped by file (which leaves were skipped and why)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from r3kin.convert.tree import TreeChains, urdf_chains
from r3kin.convert.xacro import description_stem

from .runner import RunConfig, RunReport


@dataclass
class ChainJobs:
    """The jobs to run and, per file, what :func:`r3kin.convert.tree.urdf_chains` found."""

    jobs: list[tuple[str, RunConfig]]
    trees: dict[str, TreeChains]


def chain_jobs(specs: Sequence[str], config: RunConfig, skip_leaf: Sequence[str] = ()
               ) -> ChainJobs:
    """Every chain of every URDF/xacro spec; other specs (tables, MJCF) pass unchanged.

    A file that cannot be read becomes one job (it then fails with its located error).
    """
    jobs: list[tuple[str, RunConfig]] = []
    trees: dict[str, TreeChains] = {}
    for spec in specs:
        if not spec.lower().endswith((".urdf", ".xacro")):
            jobs.append((spec, config))
            continue
        try:
            tree = urdf_chains(spec, config.base_link, skip_leaf, packages=config.packages,
                               xacro_args=config.xacro_args)
        except Exception:
            jobs.append((spec, config))
            continue
        trees[spec] = tree
        stem = description_stem(spec)
        for chain in tree.chains:
            jobs.append((spec, replace(config, base_link=chain.base, tip_link=chain.tip,
                                       name=f"{stem}:{chain.tip}")))
    return ChainJobs(jobs, trees)


def group_lines(report: RunReport, found: ChainJobs) -> list[str]:
    """Per file: chains passing / validated, and every skipped leaf with its reason."""
    out = []
    for spec, tree in found.trees.items():
        prefix = f"{description_stem(spec)}:"
        mine = [r for r in report.robots if r.name.startswith(prefix)]
        ok = sum(r.passed for r in mine)
        out.append(f"{Path(spec).name}: {ok} of {len(mine)} chains from {tree.base!r} pass"
                   + ("" if ok == len(mine) else "; failing: "
                      + ", ".join(r.name[len(prefix):] for r in mine if not r.passed)))
        for leaf, why in tree.skipped.items():
            out.append(f"  skipped leaf {leaf}: {why}")
    return out


def print_groups(report: RunReport, found: ChainJobs, console: Any) -> None:
    for line in group_lines(report, found):
        console.print(line, highlight=False, markup=False)


def markdown_groups(report: RunReport, found: ChainJobs) -> str:
    """:func:`group_lines` as a Markdown list (for the ``--md`` job summary)."""
    return "".join(f"{'  ' if line.startswith('  ') else ''}- {line.strip()}\n"
                   for line in group_lines(report, found))
