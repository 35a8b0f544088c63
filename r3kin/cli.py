"""The ``r3kin`` command line. ``build_parser()`` and ``main(argv) -> int`` so tests drive it.

Each sub-command lives in ``r3kin/commands/NAME.py`` with ``register(subparsers)`` and an
integer ``ORDER`` (its place in ``--help``); modules there are discovered, not listed.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import traceback
import warnings
from collections.abc import Sequence

from . import __version__
from .errors import CommandError, InputError, MissingDependency, OutputError
from .table import TableError

#: Exit status of a usage error (bad argument, bad input file, unwritable output).
EXIT_USAGE = 2
#: Exit status of an internal error (a bug in r3kin: the traceback is printed, please report).
EXIT_INTERNAL = 70

__all__ = ["EXIT_INTERNAL", "EXIT_USAGE", "CommandError", "build_parser", "command_modules",
           "main"]


def command_modules() -> list[str]:
    """Names of the sub-command modules under ``r3kin.commands``, in ``--help`` order."""
    from . import commands

    mods = [importlib.import_module(f"r3kin.commands.{m.name}")
            for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_")]
    return [m.__name__.rsplit(".", 1)[1] for m in sorted(mods, key=lambda m: m.ORDER)]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="r3kin",
        description="DH-free robot kinematics with NVO tables (Brodtmann & Schilberg), "
        "cross-checked against Pinocchio. ROBOT is a table file or a bundled robot's name "
        "(r3kin show --list).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"r3kin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in command_modules():
        importlib.import_module(f"r3kin.commands.{name}").register(sub)
    return parser


def _warning_line(message: Warning | str, category: type[Warning], *_: object,
                  **__: object) -> str:
    """Converter warnings (they name the file and element) as one line, no source excerpt."""
    return f"r3kin: warning: {message}\n"


def user_errors() -> tuple[type[BaseException], ...]:
    """The exception types that mean "the user's input or arguments are wrong" (exit 2).

    Anything else escaping a command is a bug in r3kin and is reported as an internal error.
    """
    from .render.protocol import ProtocolError

    return (TableError, CommandError, OutputError, InputError, MissingDependency,
            FileNotFoundError, ProtocolError)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 a check or solve failed,
    2 usage error, 70 internal error, 130 interrupted)."""
    warnings.formatwarning = _warning_line
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except user_errors() as exc:
        print(f"r3kin {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # output piped into `head` and friends: not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("r3kin: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: never disguise it as the user's mistake
        traceback.print_exc()
        print(f"r3kin {args.command}: internal error ({type(exc).__name__}: {exc}); this is a "
              "bug in r3kin, please report it with the command line and the traceback above",
              file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
