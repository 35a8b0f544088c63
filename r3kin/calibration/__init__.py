"""Kinematic calibration and comparison on NVO tables (pure numpy, no I/O).

The NVO table is a product-of-exponentials parametrisation without DH's singular cases at
parallel axes: each row's length and direction (two angles, so it stays a unit vector), each
joint's zero offset, and a base and a tool transform are the identification parameters.
"""

from __future__ import annotations

from .fit import CalibrationResult, Change, Residuals, calibrate, parse_groups
from .identify import Held, Identifiability
from .model import GROUPS, Model, Param, parameters
from .plan import plan_configurations
from .solver import Measurements

__all__ = [
    "GROUPS",
    "CalibrationResult",
    "Change",
    "Held",
    "Identifiability",
    "Measurements",
    "Model",
    "Param",
    "Residuals",
    "calibrate",
    "parameters",
    "parse_groups",
    "plan_configurations",
]
