"""PNG histograms of calibration residuals before and after (matplotlib, imported lazily)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .calibration import CalibrationResult
from .errors import MissingDependency

#: Residuals below this are drawn at this value (log scale).
FLOOR = 1e-16


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingDependency("matplotlib", "plot", "r3kin calibrate --plots") from exc
    return plt


def write_histograms(res: CalibrationResult, path: str | os.PathLike[str], *,
                     title: str | None = None) -> None:
    """Histograms of log10 position (and rotation) residuals, before and after, to ``path``.

    The hold-out set's residuals after the fit are drawn too when there is one.
    """
    plt = _pyplot()
    panels = [("position", "m")] + ([("rotation", "rad")] if res.before.rotation is not None
                                   else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.6), squeeze=False)
    for ax, (kind, unit) in zip(axes[0], panels):
        series = {"before (fit set)": getattr(res.before, kind),
                  "after (fit set)": getattr(res.after, kind)}
        if res.holdout_after is not None:
            series["after (hold-out)"] = getattr(res.holdout_after, kind)
        values = [np.log10(np.maximum(v, FLOOR)) for v in series.values()]
        lo = min(float(v.min()) for v in values)
        hi = max(float(v.max()) for v in values)
        bins = np.linspace(lo - 0.1, hi + 0.1, 50)
        for (label, _), v in zip(series.items(), values):
            ax.hist(v, bins=bins, alpha=0.6, label=label)
        ax.set_xlabel(f"log10 {kind} residual ({unit})")
        ax.set_ylabel("poses")
        ax.legend(fontsize=7)
    fig.suptitle(title or f"calibration of {res.nominal.name or 'robot'}: residuals",
                 fontsize=10)
    fig.tight_layout()
    tmp = f"{os.fspath(path)}.tmp.png"
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
