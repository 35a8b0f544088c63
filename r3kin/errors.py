"""Errors shared by the optional parts of r3kin and its command line.

Every error here is a *user* error: the CLI prints its message as one line and exits 2.
"""

from __future__ import annotations


class MissingDependency(ImportError):
    """An optional dependency is not installed; the message says how to install it."""

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the optional package {package!r}; install it with "
            f"pip install 'r3kin[{extra}]'"
        )


class CommandError(Exception):
    """A bad command-line argument or combination; the message names the option."""


class OutputError(Exception):
    """An output file that cannot be written; the message names the file and the reason."""


class InputError(ValueError):
    """A bad value handed to r3kin's API from the user's input (an option string, a joint
    map, a measurement file's kind, a catalog name); the message names it. A ``ValueError``
    for Python callers; the CLI prints it as one line and exits 2."""
