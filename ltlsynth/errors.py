"""The project's exception hierarchy: every user-facing failure is a ``LtlsynthError``.

The CLI maps ``LtlsynthError`` to exit code 1 and prints its message alone (no
traceback); anything else is an internal error (exit 3).
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = [
    "LtlsynthError",
    "SpecError",
    "AutomatonError",
    "TooManyStatesError",
    "PictureError",
    "GraphvizMissingError",
    "MapError",
    "ConfigError",
    "CheckpointError",
    "TrainingError",
    "WriteError",
    "Interrupted",
]


class LtlsynthError(Exception):
    """A problem with the user's input or environment, reported without a traceback."""


class SpecError(LtlsynthError):
    """A malformed LTL formula or ``.ltl`` file; the message has file:line:col and a caret."""


class AutomatonError(LtlsynthError):
    """An automaton that cannot be built, read or used as asked (malformed HOA, bad alphabet)."""


class TooManyStatesError(AutomatonError):
    """A translation stopped because it exceeded ``--max-states``."""


class PictureError(AutomatonError):
    """A picture of an automaton (.svg/.png/.pdf) that cannot be drawn: Graphviz is missing,
    or cannot lay the automaton out in reasonable time."""


class GraphvizMissingError(PictureError):
    """The Graphviz ``dot`` program that draws automata (.svg/.png/.pdf) is not installed."""


class MapError(LtlsynthError):
    """A labelled map (image or legend) that is missing, unreadable or at odds with the spec."""


class ConfigError(LtlsynthError):
    """An unknown or ill-typed configuration key or command-line value."""


class CheckpointError(LtlsynthError):
    """A checkpoint or run folder that is missing, corrupt or from an incompatible run."""


class TrainingError(LtlsynthError):
    """Training cannot go on (e.g. a diverged module); the message says what was kept."""


class WriteError(LtlsynthError):
    """An output file that cannot be written (full disk, no permission); the old one stays."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped the command after it saved what it had (exit 128 + signum).

    ``restore`` (when set) puts back the signal handlers the stopped code replaced: until it is
    called, further signals are only noted, so an exiting program stays quiet.
    """

    def __init__(self, signum: int, restore: Callable[[], None] | None = None) -> None:
        super().__init__(signum)
        self.signum = signum
        self.restore = restore or (lambda: None)
