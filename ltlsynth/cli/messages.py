"""Messages on stderr as one clean line each: errors with control characters escaped, and
warnings as ``ltlsynth: warning: …``, each only once.

Python's default shows a warning's source line and, for a warning raised from two places
(``MapWarning`` from the command and again from the environment), prints it twice.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

__all__ = ["one_line", "one_line_warnings"]


def one_line(text: str) -> str:
    """``text`` with newlines and other control characters (from a file name, say) escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


@contextmanager
def one_line_warnings() -> Iterator[None]:
    """Within the block, show every distinct warning message once, on one line of stderr."""
    seen: set[str] = set()

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        text = one_line(" ".join(str(message).split()))
        if text in seen:
            return
        seen.add(text)
        print(f"ltlsynth: warning: {text}", file=file or sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield
