"""Shared parts of the fuzz tests: example counts per profile, a hard per-example time
limit (a hang fails the example instead of stalling the suite), a TOML writer for generated
documents, and hypothesis strategies for odd values.

``HYPOTHESIS_PROFILE=thorough`` runs :data:`THOROUGH_EXAMPLES` examples per fuzzer with fresh
randomness; the default (CI) profile runs a modest, derandomized number.
"""

from __future__ import annotations

import json
import math
import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

THOROUGH = os.environ.get("HYPOTHESIS_PROFILE") == "thorough"
#: Examples per fuzzer in a thorough run.
THOROUGH_EXAMPLES = 10_000
#: Seconds one example may take before it counts as a hang.
TIME_LIMIT = 20.0


def fuzz_settings(ci_examples: int) -> Any:
    """``@settings`` of a fuzzer: ``ci_examples`` in CI, 10,000 in a thorough run.

    Hypothesis' own deadline stays off (the machines are shared and noisy); the hard limit
    is :func:`time_limit`, which also catches a true hang (a deadline only fires after the
    example returns)."""
    return settings(
        max_examples=THOROUGH_EXAMPLES if THOROUGH else ci_examples,
        deadline=None,
        derandomize=not THOROUGH,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                               HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
    )


class Hang(Exception):
    """An example ran longer than :data:`TIME_LIMIT`."""


@contextmanager
def time_limit(seconds: float = TIME_LIMIT) -> Iterator[None]:
    """Raise :class:`Hang` in the block after ``seconds`` (SIGALRM; main thread, POSIX)."""
    if not hasattr(signal, "setitimer"):  # pragma: no cover - Windows
        yield
        return

    def on_alarm(signum: int, frame: Any) -> None:
        raise Hang(f"example ran longer than {seconds} s")
    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# -- TOML -------------------------------------------------------------------------------------
def toml_value(v: Any) -> str:
    """``v`` (bool, int, float incl. nan/inf, str, list, dict) as a TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {toml_value(x)}"
                                for k, x in v.items()) + " }"
    raise TypeError(type(v))


def toml_document(doc: dict[str, Any]) -> str:
    """A TOML document: plain values first, then one ``[section]`` per dict value."""
    out = [f"{json.dumps(k)} = {toml_value(v)}" for k, v in doc.items()
           if not isinstance(v, dict)]
    for k, v in doc.items():
        if isinstance(v, dict):
            out.append(f"[{json.dumps(k)}]")
            out += [f"{json.dumps(str(kk))} = {toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(out) + "\n"


# -- odd values ---------------------------------------------------------------------------------
#: Printable text (TOML needs control characters escaped; that is not under test).
text = st.text(st.characters(min_codepoint=32, max_codepoint=0x2FF, exclude_characters='"\\'),
               max_size=8)
odd_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, 1.7e308, math.nan, math.inf]),
)
odd_ints = st.one_of(st.integers(-3, 3), st.sampled_from([2**63 - 1, -(2**63)]))
scalars = st.one_of(st.booleans(), odd_ints, odd_floats, text)
#: Any value a generated document may hold where a particular one is expected.
odd_values = st.one_of(
    st.sampled_from([["deg"], {"a": 1}, [], {}, [1.0, 2.0, 3.0], [[0.0]], None]).filter(
        lambda v: v is not None),
    scalars,
    st.lists(scalars, max_size=4),
    st.dictionaries(text, scalars, max_size=3),
    st.lists(st.lists(scalars, max_size=3), max_size=2),
)


def mostly(good: st.SearchStrategy[Any], bad: st.SearchStrategy[Any] = odd_values,
           odds: int = 5) -> st.SearchStrategy[Any]:
    """``good`` ``odds`` times out of ``odds + 1``, else ``bad`` (so that a document gets past
    its first field often enough to exercise the later ones)."""
    return st.integers(0, odds).flatmap(lambda k: bad if k == odds else good)
