"""Plain-text and dict views of a :class:`~r3kin.calibration.fit.CalibrationResult`."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .fit import CalibrationResult, Residuals


def _fmt(x: float) -> str:
    return "0" if x == 0.0 else f"{x:.3g}"


def _line(label: str, r: Residuals, ls: float, lu: str, an: float, au: str) -> str:
    s = r.stats()
    out = (f"{label:<22} position RMS {_fmt(s['position_rms'] / ls)} {lu}, max "
           f"{_fmt(s['position_max'] / ls)} {lu}")
    if "rotation_rms" in s:
        out += (f"; rotation RMS {_fmt(s['rotation_rms'] / an)} {au}, max "
                f"{_fmt(s['rotation_max'] / an)} {au}")
    return out


def summary_text(res: CalibrationResult) -> str:
    """The report ``r3kin calibrate`` prints: residuals, identifiability, fitted values."""
    units = res.nominal.table.units
    ls, an, lu, au = units.length_scale, units.angle_scale, units.length, units.angle
    idn = res.identifiability
    out = [f"calibration of {res.nominal.name or 'unnamed'}: {res.n_fit} "
           f"{res.options.get('measurements', 'poses')} fitted"
           + (f", {res.n_holdout} held out" if res.n_holdout else "")
           + f"; {len(idn.kept)} of {len(res.params)} parameters identifiable; "
           f"{res.iterations} iterations, {'converged' if res.converged else 'NOT converged'}"
           f" ({res.seconds:.2f} s)",
           f"condition number {idn.condition:.3g}, observability index O1 "
           f"{idn.observability:.3g}"
           + (f"; {res.outliers} poses down-weighted as outliers" if res.outliers else ""),
           _line("fit set before:", res.before, ls, lu, an, au),
           _line("fit set after:", res.after, ls, lu, an, au)]
    if res.holdout_before is not None and res.holdout_after is not None:
        out += [_line("hold-out before:", res.holdout_before, ls, lu, an, au),
                _line("hold-out after:", res.holdout_after, ls, lu, an, au)]
    if res.held:
        out.append("held parameters (not fitted):")
        out += [f"  {h.describe()}" for h in res.held]
    fitted = {p.name.split(".")[0] if p.group == "directions" else p.name
              for p in res.fitted}
    shown = [c for c in res.changes if c.name in fitted and c.value != 0.0]
    if shown:
        out.append("fitted values (change from the nominal table):")
        out += [f"  {c.name:<36} {c.value:+.6g} {c.unit}" for c in shown]
    return "\n".join(out)


def result_dict(res: CalibrationResult) -> dict[str, Any]:
    """Every figure of ``res`` as plain values (SI residuals, table-unit changes)."""
    idn = res.identifiability
    d: dict[str, Any] = {
        "robot": res.nominal.name,
        "fit_measurements": res.n_fit,
        "holdout_measurements": res.n_holdout,
        "options": res.options,
        "iterations": res.iterations,
        "converged": res.converged,
        "outliers": res.outliers,
        "seconds": res.seconds,
        "condition_number": idn.condition if math.isfinite(idn.condition) else None,
        "observability_index": idn.observability,
        "singular_values": [float(s) for s in idn.singular_values],
        "fitted": [p.name for p in res.fitted],
        "held": [{"name": h.param.name, "reason": h.reason, "with": list(h.partners)}
                 for h in res.held],
        "changes": [{"name": c.name, "value": c.value, "unit": c.unit} for c in res.changes],
        "residuals_m_rad": {"fit_before": res.before.stats(), "fit_after": res.after.stats()},
    }
    if res.holdout_before is not None and res.holdout_after is not None:
        d["residuals_m_rad"] |= {"holdout_before": res.holdout_before.stats(),
                                 "holdout_after": res.holdout_after.stats()}
    return d
