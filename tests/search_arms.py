"""Synthetic 6-axis arms without a closed form, one per case of :mod:`r3kin.ik.strategies.search`
(shared by tests/test_ik_search.py and benchmarks/ik_search.py)."""

from __future__ import annotations

import math

from r3kin import NvoTable, Robot, Row

LIM = dict(limits=(-3.1, 3.1))
C, S = math.cos(math.radians(12)), math.sin(math.radians(12))
TILT = (0.0, C, S)  # an axis 12 degrees off y: no three parallel axes, no spherical wrist


def arm(kind: str) -> Robot:
    """Synthetic 6R arms, one per case of the search (axes 5 and 6 meet, or 1 and 2)."""
    wrist = [Row.fixed((1, 0, 0), 0.1), Row.rotary((0, 0, 1), 0.1, "j5", **LIM),
             Row.rotary((0, 1, 0), 0.0, "j6", **LIM), Row.fixed((1, 0, 0), 0.08)]
    if kind == "parallel-23":
        rows = [Row.rotary((0, 0, 1), 0.15, "j1", **LIM), Row.rotary((0, 1, 0), 0.0, "j2", **LIM),
                Row.fixed((0, 0, 1), 0.4), Row.rotary((0, 1, 0), 0.0, "j3", **LIM),
                Row.fixed((0, 0, 1), 0.35), Row.rotary(TILT, 0.0, "j4", **LIM), *wrist]
    elif kind == "intersect-12":
        rows = [Row.rotary((0, 0, 1), 0.2, "j1", **LIM), Row.fixed((1, 0, 0), 0.05),
                Row.rotary((0, 1, 0), 0.0, "j2", **LIM), Row.rotary((1, 0, 0), 0.0, "j3", **LIM),
                Row.fixed((0, 0, 1), 0.4), Row.rotary(TILT, 0.0, "j4", **LIM), *wrist]
    elif kind == "intersect-23":
        rows = [Row.rotary((0, 0, 1), 0.2, "j1", **LIM), Row.fixed((1, 0, 0), 0.05),
                Row.rotary((0, 1, 0), 0.0, "j2", **LIM), Row.fixed((0, 0, 1), 0.4),
                Row.fixed((1, 0, 0), 0.03),
                Row.rotary((0, 0, 1), 0.0, "j3", **LIM), Row.rotary((0, 1, 0), 0.0, "j4", **LIM),
                Row.fixed(TILT, 0.3), *wrist]
    else:  # backwards: axes 1 and 2 meet, 4 and 5 parallel, 5 and 6 do not meet
        rows = [Row.rotary((0, 0, 1), 0.1, "j1", **LIM), Row.rotary((0, 1, 0), 0.0, "j2", **LIM),
                Row.fixed((1, 0, 0), 0.08), Row.rotary(TILT, 0.0, "j3", **LIM),
                Row.fixed((0, 0, 1), 0.35), Row.rotary((0, 1, 0), 0.0, "j4", **LIM),
                Row.fixed((0, 0, 1), 0.4), Row.rotary((0, 1, 0), 0.0, "j5", **LIM),
                Row.fixed((0, 0, 1), 0.1), Row.fixed((1, 0, 0), 0.05),
                Row.rotary((0, 0, 1), 0.1, "j6", **LIM)]
    return Robot(NvoTable(rows=tuple(rows), name=f"search-{kind}"))


KINDS = {"parallel-23": (False, "parallel-23"), "intersect-12": (False, "intersect-12"),
         "intersect-23": (False, "intersect-23"), "backwards": (True, "parallel-23")}


