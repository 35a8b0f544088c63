"""PNG plots of the error distributions (matplotlib, imported only when plots are asked for).

Per robot: histograms of log10 of the FK position and rotation errors of every check, and,
when IK ran, of the IK position error (Pinocchio FK of r3kin's answer) per strategy and a bar
of the time per solve (the batched call's wall time over the number of targets: per-target
times do not exist for a batched solve).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from r3kin.errors import MissingDependency
from r3kin.fileio import prepare_folder, write_with

from .results import Array, RobotReport
from .runner import RunReport

#: Errors below this are drawn at this value (log scale; exact zeros are common).
FLOOR = 1e-18


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingDependency("matplotlib", "plot", "r3kin validate --plots") from exc
    return plt


def _stairs(ax: Any, err: Array, bins: int, label: str) -> None:
    """A histogram of log10 ``err`` drawn as one outline (far cheaper than bar patches)."""
    counts, edges = np.histogram(np.log10(np.maximum(err, FLOOR)), bins=bins)
    ax.stairs(counts, edges, fill=True, alpha=0.5, label=label)


def _log_hist(ax: Any, series: dict[str, Array], threshold: float, unit: str) -> None:
    for label, err in series.items():
        if err.size:
            _stairs(ax, err, 40, label)
    ax.axvline(np.log10(threshold), color="red", linestyle="--", label="threshold")
    ax.set_xlabel(f"log10 error ({unit}); exact zeros at {np.log10(FLOOR):.0f}")
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)


def robot_plots(rep: RobotReport, folder: Path) -> list[Path]:
    """Write the plots of one robot to ``folder``; returns the files written."""
    plt = _pyplot()
    prepare_folder(folder)
    written: list[Path] = []
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in rep.name)
    pos = {c.key: c.errors for c in rep.checks if c.unit == "m" and c.errors.size}
    rot = {c.key: c.errors for c in rep.checks if c.unit == "rad" and c.errors.size}
    if pos or rot:
        fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
        _log_hist(axes[0], pos, rep.position_tol, "m")
        axes[0].set_title(f"{rep.name}: position / linear errors")
        _log_hist(axes[1], rot, rep.rotation_tol, "rad")
        axes[1].set_title(f"{rep.name}: rotation / angular errors")
        fig.subplots_adjust(left=0.06, right=0.99, bottom=0.14, top=0.91, wspace=0.18)
        path = folder / f"{safe}-fk.png"
        write_with(path, lambda tmp: fig.savefig(tmp, dpi=80, format="png"))
        plt.close(fig)
        written.append(path)
    done = [s for s in rep.ik if s.available and s.n]
    if done:
        fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
        for s in done:
            _stairs(axes[0], s.position_errors, 30, s.strategy)
            axes[1].bar(s.strategy, s.time_per_solve * 1e3)
        axes[0].set_xlabel("log10 IK position error (m), Pinocchio FK")
        axes[0].set_ylabel("targets")
        axes[0].legend(fontsize=7)
        axes[0].set_title(f"{rep.name}: IK error")
        axes[1].set_ylabel("ms per solve (batched call / targets)")
        axes[1].tick_params(axis="x", labelrotation=30)
        axes[1].set_title(f"{rep.name}: IK time")
        fig.subplots_adjust(left=0.06, right=0.99, bottom=0.24, top=0.91, wspace=0.18)
        path = folder / f"{safe}-ik.png"
        write_with(path, lambda tmp: fig.savefig(tmp, dpi=80, format="png"))
        plt.close(fig)
        written.append(path)
    return written


def write_plots(report: RunReport, folder: str | Path) -> dict[str, list[Path]]:
    """Plots of every robot; returns ``robot name -> files``."""
    out = Path(folder)
    return {r.name: robot_plots(r, out) for r in report.robots}
