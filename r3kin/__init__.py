"""r3kin — DH-free robot kinematics with NVO tables and cascaded R3 rotations.

Everything is expressed in one right-handed world frame (the paper's CCR), in SI units
(metres, radians). See ``docs/conventions.md``.
"""

from __future__ import annotations

from .calibration import CalibrationResult, calibrate
from .calibration.compare import Comparison, compare
from .catalog import robots
from .convert import from_dh, from_mjcf, from_urdf
from .robot import Robot, load
from .rotation import r3
from .table import Frame, JointSpec, NvoTable, Row, TableError, Units

__version__ = "0.1.0"

__all__ = [
    "CalibrationResult",
    "Comparison",
    "Frame",
    "JointSpec",
    "NvoTable",
    "Robot",
    "Row",
    "TableError",
    "Units",
    "__version__",
    "calibrate",
    "compare",
    "from_dh",
    "from_mjcf",
    "from_urdf",
    "load",
    "r3",
    "robots",
]
