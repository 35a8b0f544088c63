"""Argument types shared by the sub-commands: argparse refuses a bad value with exit 2 and
a message naming the option (``argument --fov: ...``)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from ..errors import CommandError

if TYPE_CHECKING:
    from ..robot import Robot


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def finite_float(text: str) -> float:
    """A finite number (no ``nan``/``inf``)."""
    x = _number(text)
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def positive_float(what: str = "") -> Callable[[str], float]:
    """A finite number > 0; ``what`` (e.g. ``"m"``) is named in the message."""
    def parse(text: str) -> float:
        x = _number(text)
        if not (math.isfinite(x) and x > 0):
            unit = f" {what}" if what else ""
            raise argparse.ArgumentTypeError(f"expected a finite number > 0{unit}, got {text!r}")
        return x
    return parse


def float_in(lo: float, hi: float, what: str, *, open_interval: bool = False
             ) -> Callable[[str], float]:
    """A number in ``[lo, hi]`` (``(lo, hi)`` with ``open_interval``)."""
    def parse(text: str) -> float:
        x = _number(text)
        ok = (lo < x < hi) if open_interval else (lo <= x <= hi)
        if not (math.isfinite(x) and ok):
            span = f"({lo:g}, {hi:g})" if open_interval else f"[{lo:g}, {hi:g}]"
            raise argparse.ArgumentTypeError(f"{what} must lie in {span}, got {text!r}")
        return x
    return parse


def int_in(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """An integer ``>= lo`` (and ``<= hi`` when given)."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if n < lo or (hi is not None and n > hi):
            span = f">= {lo}" if hi is None else f"in {lo}..{hi}"
            raise argparse.ArgumentTypeError(f"expected an integer {span}, got {text!r}")
        return n
    return parse


def check_strategy(robot: Robot, name: str | None) -> None:
    """Raise :class:`CommandError` unless ``name`` (``None``/``"auto"`` included) is an IK
    strategy that applies to ``robot``."""
    from ..ik import STRATEGIES, auto_strategies

    try:
        auto = auto_strategies(robot)  # also loads every strategy module
    except ValueError as exc:  # no strategy applies to this robot
        raise CommandError(str(exc)) from None
    if name is None or name == "auto":
        return
    if name not in STRATEGIES:
        usable = [n for n, s in sorted(STRATEGIES.items()) if s.applies(robot)]
        raise CommandError(f"--strategy: unknown IK strategy {name!r}; for robot "
                           f"{robot.name!r} choose among {', '.join(usable)}")
    if not STRATEGIES[name].applies(robot):
        raise CommandError(f"--strategy: {name!r} does not apply to robot {robot.name!r} "
                           f"({STRATEGIES[name].description}); the automatic chain here is "
                           f"{', '.join(auto)}")
