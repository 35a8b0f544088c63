"""Declared IK options: what each strategy accepts, checked before any solver runs.

A strategy declares its keyword options as ``{name: Option(kind, default, doc)}`` in its
:class:`~r3kin.ik.dispatch.Strategy` registration. :func:`check` refuses a name no strategy
of the request declares (``TypeError`` naming the valid ones, with a "did you mean") and a
value of the wrong kind (``TypeError``); the solvers then receive only their own declared
options. The common keywords of :meth:`Robot.ik` (``q0``, ``strategy``, ``mode``,
``position_tol``, ``orientation_tol``) are not options; their checks are here too
(:func:`word`, :func:`check_tolerance`, :func:`check_q0`, :func:`common_options`).
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from .model import RobotModel as Robot
    from .result import Array

#: Option kinds: a Python type, or one of these names.
KINDS = ("int", "float", "bool", "str", "mapping", "joint_values", "array", "joint", "any")


@dataclass(frozen=True)
class Option:
    """One keyword option of a strategy.

    kind : ``"int"``, ``"float"``, ``"bool"``, ``"str"`` (a word; an enum class in
        ``choices`` documents the words), ``"mapping"``, ``"joint_values"`` (``{joint name
        or index: finite number}``), ``"array"`` (a number or array),
        ``"joint"`` (a joint name or index) or ``"any"``.
    default : the value used when the option is not given (None: unset / automatic).
    doc : one line, with the unit.
    choices : the :mod:`r3kin.ik.names` enum of the accepted words, for ``"str"`` options.
    """

    kind: str
    default: Any
    doc: str
    choices: Any = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown option kind {self.kind!r}; expected one of {KINDS}")


def _ok(kind: str, value: Any) -> bool:
    if kind == "any":
        return True
    if kind == "int":
        return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
    if kind == "float":
        return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    if kind == "bool":
        return isinstance(value, (bool, np.bool_))
    if kind == "str":
        return isinstance(value, str)
    if kind == "mapping":
        return isinstance(value, Mapping)
    if kind == "joint_values":
        return isinstance(value, Mapping) and all(
            _ok("joint", k) and _ok("float", v) and math.isfinite(v) for k, v in value.items())
    if kind == "joint":
        return isinstance(value, (str, numbers.Integral)) and not isinstance(value, bool)
    # "array": a number or anything numpy reads as a real array
    if isinstance(value, (str, bytes, Mapping)):
        return False
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return arr.dtype.kind == "f"


def check(options: Mapping[str, Any], declared: Iterable[tuple[str, Mapping[str, Option]]],
          ) -> dict[str, dict[str, Any]]:
    """Split ``options`` among the strategies ``declared`` (``(name, options)`` pairs, in
    the order they run): ``{strategy: {option: value}}`` with each strategy's own options.

    Raises ``TypeError`` for a name none of them declares, naming the valid options, and for
    a value of the wrong kind (None is accepted where the default is None).
    """
    pairs = list(declared)
    if not options:  # the common call: nothing to check
        return {name: {} for name, _ in pairs}
    valid: dict[str, Option] = {}
    for _, opts in pairs:
        for key, opt in opts.items():
            valid.setdefault(key, opt)
    for key, value in options.items():
        if key not in valid:
            names = [n for n, _ in pairs]
            who = (f"strategy {names[0]!r}" if len(names) == 1 else
                   f"the strategies tried ({', '.join(repr(n) for n in names)})")
            near = difflib.get_close_matches(key, list(valid), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise TypeError(f"unknown IK option {key!r} for {who}{hint}; valid options: "
                            f"{', '.join(sorted(valid)) or 'none'} (and the common q0, "
                            f"strategy, mode, position_tol, orientation_tol)")
        opt = valid[key]
        if value is None and opt.default is None:
            continue
        if not _ok(opt.kind, value):
            words = "" if opt.choices is None else \
                f" (one of {', '.join(repr(str(c.value)) for c in opt.choices)})"
            kind = "{joint name or index: finite number}" if opt.kind == "joint_values" \
                else opt.kind
            raise TypeError(f"IK option {key!r} expects {kind}{words}, got "
                            f"{type(value).__name__} {value!r}")
    return {name: {k: _plain(v) for k, v in options.items() if k in opts}
            for name, opts in pairs}


def _plain(value: Any) -> Any:
    """Enum members as their plain string (the solvers compare with plain words)."""
    return str.__str__(value) if isinstance(value, str) else value


def check_tolerance(name: str, value: Any) -> float:
    """A tolerance (m or rad): a real number, finite or +inf, and >= 0."""
    if type(value) is float and value >= 0.0:  # the common call (NaN fails the comparison)
        return value
    if not _ok("float", value):
        raise TypeError(f"Expected `{name}` to be a number, got {type(value).__name__} "
                        f"{value!r}")
    v = float(value)
    if math.isnan(v) or v < 0.0:
        raise ValueError(f"Expected `{name}` to be >= 0 (m or rad), got {v!r}")
    return v


def word(value: Any, what: str) -> str:
    """``strategy=`` / ``mode=`` as a plain string (an enum member or a str)."""
    if not isinstance(value, str):
        raise TypeError(f"Expected `{what}` to be a string, got {type(value).__name__} "
                        f"{value!r}")
    return str.__str__(value)


def check_q0(robot: Robot, q0: ArrayLike | None, n: int | None) -> Array | None:
    """``q0`` as ``(dof,)`` or, for ``n`` targets, ``(n, dof)``; finite."""
    if q0 is None:
        return None
    arr = np.asarray(q0)
    if arr.dtype.kind == "c":
        raise ValueError("Expected a real `q0`, got complex values")
    arr = np.asarray(arr, dtype=float)
    want = (robot.dof,) if n is None else (n, robot.dof)
    if arr.shape not in (want, (robot.dof,)):
        raise ValueError(f"Expected `q0` to have shape {want} or ({robot.dof},), got "
                         f"{arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("Expected a finite `q0`")
    return arr


def common_options(mode: Any, position_tol: Any, orientation_tol: Any) -> dict[str, Any]:
    """The keywords every strategy receives, checked: mode and the two tolerances."""
    return dict(mode=word(mode, "mode"),
                position_tol=check_tolerance("position_tol", position_tol),
                orientation_tol=check_tolerance("orientation_tol", orientation_tol))


def describe(opts: Mapping[str, Option]) -> list[str]:
    """One ``name (kind, default): doc`` line per option, for docs and ``--help``."""
    return [f"{k} ({o.kind}, default {o.default!r}): {o.doc}" for k, o in sorted(opts.items())]
