"""The ``ltlsynth`` command: argument parsing, dispatch and the one error handler.

Each subcommand lives in its own module of this package, which defines
``add_parser(subparsers)``; the parser it adds sets ``handler`` to a function
``(args) -> int``. Heavy imports (torch, opencv) happen inside handlers, so
``ltlsynth parse`` and ``ltlsynth compile`` start without the learning stack.

Exit codes (DESIGN.md): 0 success, 1 user error, 2 usage error, 3 internal error,
130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence

from ltlsynth import __version__
from ltlsynth.errors import LtlsynthError

__all__ = ["main", "build_parser", "COMMANDS"]

COMMANDS: tuple[str, ...] = (
    "parse",
    "compile",
    "map",
    "synthesize",
    "bound",
    "evaluate",
    "render",
    "plot",
)
"""Subcommand modules of ``ltlsynth.cli``, in the order ``--help`` lists them."""

EXIT_OK, EXIT_USER, EXIT_USAGE, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="ltlsynth",
        description="Temporal-logic missions to limit-deterministic Büchi automata and trained "
        "modular DDPG policies.",
    )
    parser.add_argument("--version", action="version", version=f"ltlsynth {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"ltlsynth.cli.{name}_cmd").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI on ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors and 0 on --help/--version
        return int(exc.code or 0)
    try:
        return int(args.handler(args) or 0)
    except LtlsynthError as exc:
        print(f"ltlsynth: error: {exc}", file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        print("ltlsynth: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # the one place that turns bugs into exit code 3
        if os.environ.get("LTLSYNTH_DEBUG"):
            traceback.print_exc()
        print(
            f"ltlsynth: internal error: {type(exc).__name__}: {exc} "
            "(please report it; set LTLSYNTH_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
