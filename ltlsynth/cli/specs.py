"""Reading a ``.ltl`` mission (a file or ``-`` for stdin) with universal newlines.

A file saved with old-Mac line ends (CR only) would otherwise read as one line, so a ``#``
comment on its first line would swallow the formula; CR LF and CR become LF before parsing.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ltlsynth.errors import SpecError
from ltlsynth.logic.formula import Formula
from ltlsynth.logic.parser import parse, parse_file

__all__ = ["read_spec", "universal_newlines"]


def universal_newlines(text: str) -> str:
    """``text`` with every CR LF and lone CR turned into LF."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def read_spec(source: str | Path) -> Formula:
    """Parse the mission in file ``source`` (``-``: stdin); SpecError for anything unreadable."""
    if str(source) == "-":
        data = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else None
        if data is None:
            return parse(universal_newlines(sys.stdin.read()), "<stdin>")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise SpecError(f"<stdin>: not UTF-8 text (byte {exc.start})") from None
        return parse(universal_newlines(text), "<stdin>")
    try:
        text = Path(source).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return parse_file(source)  # its SpecError says what is wrong with the file
    return parse(universal_newlines(text), str(source))
