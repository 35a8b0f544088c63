"""Errors shared by the optional parts of r3kin."""

from __future__ import annotations


class MissingDependency(ImportError):
    """An optional dependency is not installed; the message says how to install it."""

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the optional package {package!r}; install it with "
            f"pip install 'r3kin[{extra}]'"
        )
