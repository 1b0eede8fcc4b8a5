"""Reading a mission (a file or ``-`` for stdin) with universal newlines: an LTL formula
(``.ltl``) or an automaton (HOA: a ``.hoa`` file, or text that starts with ``HOA:``).

A file saved with old-Mac line ends (CR only) would otherwise read as one line, so a ``#``
comment on its first line would swallow the formula; CR LF and CR become LF before parsing.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ltlsynth.automata.io.hoa import looks_like_hoa
from ltlsynth.errors import SpecError
from ltlsynth.logic.formula import Formula
from ltlsynth.logic.parser import parse, parse_file

__all__ = ["is_hoa", "read_source", "read_spec", "universal_newlines"]


def universal_newlines(text: str) -> str:
    """``text`` with every CR LF and lone CR turned into LF."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def read_source(source: str | Path) -> tuple[str, str]:
    """The text of the mission in file ``source`` (``-``: stdin) and the name its errors use;
    SpecError for anything unreadable or not UTF-8."""
    if str(source) == "-":
        data = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else None
        if data is None:
            return universal_newlines(sys.stdin.read()), "<stdin>"
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise SpecError(f"<stdin>: not UTF-8 text (byte {exc.start})") from None
        return universal_newlines(text), "<stdin>"
    try:
        data = Path(source).read_bytes()
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        if isinstance(exc, UnicodeDecodeError) and is_hoa(source, ""):
            line = data.count(b"\n", 0, exc.start) + 1
            col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
            byte = data[exc.start]
            raise SpecError(f"{source}:{line}:{col}: not UTF-8 text (byte {byte:#04x})") from None
        parse_file(source)  # its SpecError says what is wrong with the file
        raise SpecError(f"{source}: cannot read") from None
    return universal_newlines(text), str(source)


def is_hoa(source: str | Path, text: str) -> bool:
    """Is the mission an automaton: a ``.hoa`` file, or text starting with ``HOA:``?"""
    return Path(str(source)).suffix.lower() == ".hoa" or looks_like_hoa(text)


def read_spec(source: str | Path) -> Formula:
    """Parse the mission in file ``source`` (``-``: stdin); SpecError for anything unreadable."""
    text, where = read_source(source)
    return parse(text, where)
