"""The ``ltlsynth`` command: argument parsing, dispatch and the one error handler.

Each subcommand lives in its own module of this package, which defines
``add_parser(subparsers)``; the parser it adds sets ``handler`` to a function
``(args) -> int``. Heavy imports (torch, opencv, matplotlib) happen inside handlers, so
``ltlsynth parse`` and ``ltlsynth compile`` start without the learning stack.

Exit codes (docs/failure.md): 0 success, 1 user error, 2 usage error, 3 internal error,
130 interrupted by SIGINT (Ctrl-C), 143 stopped by SIGTERM. Both signals stop a command the
same way (``synthesize`` saves a final checkpoint first); once one arrived, further ones are
ignored, so the exit stays quiet.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import importlib
import os
import signal
import sys
import traceback
from collections.abc import Sequence
from typing import Any, NoReturn

from ltlsynth import __version__
from ltlsynth.cli.messages import one_line, one_line_warnings
from ltlsynth.errors import Interrupted, LtlsynthError, SpecError

__all__ = ["main", "entry", "build_parser", "COMMANDS"]

COMMANDS: tuple[str, ...] = (
    "parse",
    "compile",
    "map",
    "synthesize",
    "sweep",
    "bound",
    "evaluate",
    "render",
    "plot",
    "export",
)
"""Subcommand modules of ``ltlsynth.cli``, in the order ``--help`` lists them."""

EXIT_OK, EXIT_USER, EXIT_USAGE, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_TERMINATED = 128 + signal.SIGTERM
"""143: stopped by SIGTERM (the shell's convention, 128 + the signal number)."""


def _terminate(signum: int, frame: object) -> None:
    """SIGTERM outside training: stop like Ctrl-C (files being written are not left half)."""
    raise Interrupted(signum)


def _quiet() -> None:
    """Ignore further SIGINT/SIGTERM: the command is exiting and has saved what it had."""
    for s in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(ValueError):  # not the main thread
            signal.signal(s, signal.SIG_IGN)


def _restore(old_int: Any, old_term: Any) -> None:
    """Give SIGINT/SIGTERM back the handlers they had before the command (``_quiet`` and
    ``_terminate`` belong to this command only: a caller running several keeps Ctrl-C)."""
    with contextlib.suppress(ValueError):  # not the main thread: nothing was changed
        if old_int is not None and signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
            signal.signal(signal.SIGINT, old_int)
        ours = (_terminate, signal.SIG_IGN)
        if old_term is not None and signal.getsignal(signal.SIGTERM) in ours:
            signal.signal(signal.SIGTERM, old_term)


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
    old_int = signal.getsignal(signal.SIGINT)
    try:
        old_term = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave SIGTERM alone
        old_term = None
    try:
        with one_line_warnings():
            return int(args.handler(args) or 0)
    except LtlsynthError as exc:
        text = str(exc) if isinstance(exc, SpecError) else one_line(str(exc))  # carets: 3 lines
        print(f"ltlsynth: error: {text}", file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt as exc:
        _quiet()
        if getattr(exc, "signum", signal.SIGINT) == signal.SIGTERM:
            print("ltlsynth: terminated", file=sys.stderr)
            return EXIT_TERMINATED
        print("ltlsynth: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except MemoryError:
        print(
            "ltlsynth: error: out of memory; lower the input's size or the settings",
            file=sys.stderr,
        )
        return EXIT_USER
    except Exception as exc:  # the one place that turns bugs into exit code 3
        if os.environ.get("LTLSYNTH_DEBUG"):
            traceback.print_exc()
        print(
            f"ltlsynth: internal error: {type(exc).__name__}: {exc} "
            "(please report it; set LTLSYNTH_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    finally:
        _restore(old_int, old_term)


def entry() -> NoReturn:
    """The console script (and ``python -m ltlsynth``): ``main``, then exit with its code.
    The heap is frozen first (``gc.freeze``), so the interpreter's last collection does not
    walk every object left: the BDD tables of a large translation hold millions (half a
    second after the 1,000-term U chain). ``atexit`` handlers and flushing still run."""
    code = main()
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    entry()
