"""A 7-axis arm for the middle-joint hold of :mod:`r3kin.ik.strategies.redundant` (shared by
tests/test_ik_redundant.py and benchmarks/ik_redundant.py)."""

from __future__ import annotations

import math

from r3kin import NvoTable, Robot, Row


def iiwa14() -> Robot:
    """KUKA LBR iiwa 14 geometry as an NVO table: 0.36 / 0.42 / 0.4 / 0.126 m along z, axes
    z, y, z, -y, z, y, z, the catalogue's limits (deg 170, 120, 170, 120, 170, 120, 175)."""
    axes = [(0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1)]
    lengths = [0.36, 0.0, 0.42, 0.0, 0.4, 0.0, 0.126]
    limits = [170, 120, 170, 120, 170, 120, 175]
    rows = tuple(Row.rotary(a, ln, f"a{i + 1}", limits=(-math.radians(x), math.radians(x)))
                 for i, (a, ln, x) in enumerate(zip(axes, lengths, limits)))
    return Robot(NvoTable(rows=rows, name="iiwa14"))
