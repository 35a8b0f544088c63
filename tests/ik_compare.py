"""Field-by-field equality of two :class:`IKResult` (the quick single-target paths against
the general one)."""

from __future__ import annotations

from typing import Any

import numpy as np

from r3kin.ik.result import IKResult


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (type(a) is type(b) and a.dtype == b.dtype and a.shape == b.shape
                and bool(np.array_equal(a, b)))
    if isinstance(a, dict):
        return (isinstance(b, dict) and a.keys() == b.keys()
                and all(_same(a[k], b[k]) for k in a))
    return type(a) is type(b) and bool(a == b)


def same_result(x: IKResult, y: IKResult) -> bool:
    """Equal q (bit for bit), errors, verdict, reason, strategy and info, each of the same
    type (but numeric's wall-clock ``info["time"]``)."""
    def fields(r: IKResult) -> dict[str, Any]:
        return {**r.__dict__, "info": {k: v for k, v in r.info.items() if k != "time"}}
    return _same(fields(x), fields(y))
