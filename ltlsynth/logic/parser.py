"""Parse LTL text in Spot's syntax into the hash-consed AST of :mod:`ltlsynth.logic.formula`.

The grammar (``grammars/ltl.lark``, shipped as package ``ltlsynth.grammars``) is LALR(1);
the AST is built during parsing (no parse tree), so parsing is linear and never recurses,
however deep the formula. Every malformed input raises :class:`SpecError` whose message
reads ``FILE:LINE:COL: what is wrong``, then the source line, a caret under the column and
what was expected there.
"""

from __future__ import annotations

import functools
import re
from os import PathLike
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ltlsynth.errors import SpecError
from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)

__all__ = ["format_error", "parse", "parse_file"]

_OPERAND = "expected an operand (a proposition, a constant, '(' or a unary operator)"
_BINARY = "a binary operator (& | xor -> <-> U R W M)"
_UNARY_TERMINALS = frozenset(
    {"NOT", "NEXT", "FINALLY", "GLOBALLY", "NEXT_N", "FINALLY_RANGE", "GLOBALLY_RANGE"}
)
_MAX_BOUND = 10_000  # largest n, m of X[n], F[n..m], G[n..m] (each expands to ~n nodes)
_OPERAND_TERMINALS = (
    frozenset({"NAME", "QUOTED", "TRUE", "FALSE", "ONE", "ZERO", "TOP", "BOTTOM", "LPAR"})
    | _UNARY_TERMINALS
)
_OPERATOR_CHARS = frozenset("-<>=/\\[]|&^!~*+%")

# Words users type for an operator; a proposition token spelled like this gets a hint.
_WORD_HINTS: dict[str, str] = {
    "u": "U",
    "r": "R",
    "v": "V",
    "w": "W",
    "m": "M",
    "until": "U",
    "release": "R",
    "and": "&",
    "or": "|",
    "implies": "->",
    "iff": "<->",
    "equiv": "<->",
}
_UNARY_WORD_HINTS: dict[str, str] = {
    "x": "X",
    "f": "F",
    "g": "G",
    "not": "!",
    "next": "X",
    "finally": "F",
    "eventually": "F",
    "always": "G",
    "globally": "G",
}


class _Build(Transformer):
    """Turns each reduced grammar rule straight into a formula node (used inline by LALR)."""

    def start(self, children: list) -> Formula:
        return children[0]

    def true(self, _children: list) -> Formula:
        return TRUE

    def false(self, _children: list) -> Formula:
        return FALSE

    def name(self, children: list) -> Formula:
        return Atom(str(children[0]))

    def quoted(self, children: list) -> Formula:
        token: Token = children[0]
        name = _unescape(str(token)[1:-1])
        if not name:
            raise _SemanticError(
                token, 'an empty quoted proposition ""', "expected a name between the quotes"
            )
        return Atom(name)

    def group(self, children: list) -> Formula:
        return children[1]

    def not_(self, children: list) -> Formula:
        return Not(children[1])

    def next(self, children: list) -> Formula:
        return Next(children[1])

    def finally_(self, children: list) -> Formula:
        return Finally(children[1])

    def globally(self, children: list) -> Formula:
        return Globally(children[1])

    def next_n(self, children: list) -> Formula:
        (n,) = _bounds(children[0], ranged=False)
        return _repeat_next(children[1], n)

    def finally_range(self, children: list) -> Formula:
        return _bounded(children[0], children[1], Finally, Or)

    def globally_range(self, children: list) -> Formula:
        return _bounded(children[0], children[1], Globally, And)

    def implies(self, children: list) -> Formula:
        return Implies(children[0], children[2])

    def equiv(self, children: list) -> Formula:
        return Equiv(children[0], children[2])

    def or_(self, children: list) -> Formula:
        return Or(children[0], children[2])

    def xor(self, children: list) -> Formula:
        return Xor(children[0], children[2])

    def and_(self, children: list) -> Formula:
        return And(children[0], children[2])

    def until(self, children: list) -> Formula:
        return Until(children[0], children[2])

    def release(self, children: list) -> Formula:
        return Release(children[0], children[2])

    def weak_until(self, children: list) -> Formula:
        return WeakUntil(children[0], children[2])

    def strong_release(self, children: list) -> Formula:
        return StrongRelease(children[0], children[2])


def _bounds(token: Token, ranged: bool) -> tuple[int, ...]:
    """The numbers of ``X[n]`` or ``F[n..m]``/``G[n..]`` (checked against ``_MAX_BOUND``)."""
    numbers = tuple(int(x) for x in re.findall(r"\d+", str(token)))
    if any(n > _MAX_BOUND for n in numbers):
        raise _SemanticError(
            token, f"bound too large in '{token}'", f"expected bounds up to {_MAX_BOUND}"
        )
    if ranged and len(numbers) == 2 and numbers[1] < numbers[0]:
        raise _SemanticError(
            token, f"empty range in '{token}'", "expected [n..m] with n <= m, or [n..]"
        )
    return numbers


def _repeat_next(f: Formula, n: int) -> Formula:
    for _ in range(n):
        f = Next(f)
    return f


def _bounded(token: Token, arg: Formula, unbounded: type, junction: type) -> Formula:
    """Spot's F[n..m] a = X^n (a | X (a | ... X a)), G[n..m] with &; F[n..] a = X^n F a."""
    numbers = _bounds(token, ranged=True)
    if len(numbers) == 1:
        return _repeat_next(unbounded(arg), numbers[0])
    low, high = numbers
    inner = arg
    for _ in range(high - low):
        inner = junction(arg, Next(inner))
    return _repeat_next(inner, low)


class _SemanticError(Exception):
    """A token that lexes and parses but cannot be a formula (e.g. an empty quoted name)."""

    def __init__(self, token: Token, message: str, expected: str) -> None:
        super().__init__(message)
        self.token, self.message, self.expected = token, message, expected


def _unescape(body: str) -> str:
    """Drop the backslash of each ``\\x`` escape in a quoted proposition."""
    if "\\" not in body:
        return body
    out: list[str] = []
    chars = iter(body)
    for ch in chars:
        out.append(next(chars, "\\") if ch == "\\" else ch)
    return "".join(out)


@functools.cache
def _parser() -> Lark:
    """The LALR parser, built once (tests check the grammar has no LALR conflicts)."""
    return Lark.open_from_package(
        "ltlsynth.grammars",
        "ltl.lark",
        parser="lalr",
        lexer="basic",
        propagate_positions=False,
        maybe_placeholders=False,
        transformer=_Build(),
    )


@functools.cache
def _lexer() -> Lark:
    """A lexer-only view of the same grammar, used to explain errors."""
    return Lark.open_from_package("ltlsynth.grammars", "ltl.lark", parser="lalr", lexer="basic")


def parse(text: str, source: str = "<formula>") -> Formula:
    """Parse one LTL formula (any number of lines, ``#`` comments) in Spot's syntax.

    Raises :class:`SpecError` with a ``source:line:col`` message for any malformed input.
    """
    if not isinstance(text, str):
        raise SpecError(f"{source}: a formula must be text, not {type(text).__name__}")
    if text.startswith("\ufeff"):
        text = text[1:]
    parser = _parser()
    try:
        return parser.parse(text)
    except _SemanticError as exc:
        raise SpecError(
            format_error(source, text, exc.token.start_pos, exc.message, exc.expected)
        ) from None
    except UnexpectedInput as exc:
        raise SpecError(_explain(exc, text, source)) from None
    except LarkError as exc:  # any other parser failure is still the input's fault
        raise SpecError(format_error(source, text, 0, f"cannot parse: {exc}", _OPERAND)) from None
    except RecursionError:
        raise SpecError(
            format_error(source, text, 0, "formula nested too deeply", "a shallower formula")
        ) from None


def parse_file(path: str | PathLike[str]) -> Formula:
    """Read and parse a ``.ltl`` file (UTF-8, one formula, ``#`` comments, blank lines)."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise SpecError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise SpecError(f"{source}: is a directory, not a .ltl file") from None
    except OSError as exc:
        raise SpecError(f"{source}: cannot read: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(_explain_encoding(source, data, exc)) from None
    return parse(text, source)


def format_error(
    source: str, text: str, pos: int, message: str, expected: str, hint: str = ""
) -> str:
    """``source:line:col: message``, the source line, a caret under ``pos``, ``expected``,
    and a ``hint:`` line where one helps."""
    pos = max(0, min(pos, len(text)))
    line_start = text.rfind("\n", 0, pos) + 1
    line_end = text.find("\n", pos)
    if line_end < 0:
        line_end = len(text)
    line_no = text.count("\n", 0, pos) + 1
    col = pos - line_start + 1
    shown, caret = _display(text[line_start:line_end], pos - line_start)
    out = f"{source}:{line_no}:{col}: {message}\n  {shown}\n  {caret}^\n{expected}"
    return f"{out}\nhint: {hint}" if hint else out


_WINDOW = 72  # longest source excerpt shown under an error


def _display(line: str, offset: int) -> tuple[str, str]:
    """The line (cut to a window around ``offset`` if long) with tabs and control characters
    made visible, and the caret's left padding."""
    line = line.rstrip("\r")
    if len(line) > _WINDOW:
        start = max(0, min(offset - _WINDOW // 2, len(line) - _WINDOW))
        cut = line[start : start + _WINDOW]
        head, tail = ("..." if start > 0 else ""), ("..." if start + _WINDOW < len(line) else "")
        shown, pad = _display(cut, offset - start)
        return head + shown + tail, " " * len(head) + pad
    shown: list[str] = []
    pad = ""
    for i, ch in enumerate(line):
        piece = "    " if ch == "\t" else (ch if ch.isprintable() else "?")
        if i < offset:
            pad += " " * len(piece)
        shown.append(piece)
    return "".join(shown), pad


def _describe_token(token: Token) -> str:
    if token.type == "$END":
        return "end of input"
    value = str(token)
    if len(value) > 30:
        value = value[:27] + "..."
    return f"'{value}'"


def _tokens_before(text: str, pos: int) -> list[Token]:
    """The tokens of ``text`` that start before ``pos`` (stops quietly at a lexing error)."""
    found: list[Token] = []
    try:
        for token in _lexer().lex(text):
            if token.start_pos >= pos:
                break
            found.append(token)
    except LarkError:
        pass
    return found


def _open_paren(tokens: list[Token]) -> Token | None:
    """The innermost '(' among ``tokens`` still waiting for its ')'."""
    stack: list[Token] = []
    for token in tokens:
        if token.type == "LPAR":
            stack.append(token)
        elif token.type == "RPAR" and stack:
            stack.pop()
    return stack[-1] if stack else None


def _where(text: str, pos: int) -> str:
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return f"{line}:{col}"


def _explain(exc: UnexpectedInput, text: str, source: str) -> str:
    """Turn a Lark error into the project's message: what went wrong and what was expected."""
    if isinstance(exc, UnexpectedCharacters):
        return _explain_character(exc, text, source)
    if isinstance(exc, UnexpectedToken):
        return _explain_token(exc, text, source)
    pos = getattr(exc, "pos_in_stream", None) or len(text)
    return format_error(source, text, pos, "unexpected end of input", _OPERAND)


def _explain_character(exc: UnexpectedCharacters, text: str, source: str) -> str:
    pos = exc.pos_in_stream
    ch = text[pos]
    if ch == '"':
        return format_error(
            source,
            text,
            pos,
            "unterminated quoted proposition",
            "expected a closing '\"' (write \\\" for a quote inside the name)",
        )
    if ch.isalpha() and ch.isupper():
        word = _word_at(text, pos)
        return format_error(
            source,
            text,
            pos,
            f"unknown operator '{ch}'",
            "expected a proposition, a constant, an operator or a parenthesis",
            "the upper-case letters X F G U R V W M are operators; a proposition starts with "
            f'a lower-case letter or is quoted: "{word}"',
        )
    if ch in _OPERATOR_CHARS:
        end = pos
        while end < len(text) and text[end] in _OPERATOR_CHARS:
            end += 1
        op = text[pos:end]
        return format_error(
            source,
            text,
            pos,
            f"unknown operator '{op}'",
            "expected one of ! ~ & | ^ xor -> <-> X F G U R W M V <> [] ( )",
            _operator_hint(op),
        )
    shown = ch if ch.isprintable() and not ch.isspace() else f"U+{ord(ch):04X}"
    return format_error(
        source,
        text,
        pos,
        f"unknown character '{shown}'",
        "a formula holds propositions, constants, operators, parentheses and # comments",
    )


def _word_at(text: str, pos: int) -> str:
    end = pos
    while end < len(text) and (text[end].isalnum() or text[end] in "_."):
        end += 1
    return text[pos:end]


def _operator_hint(op: str) -> str:
    hints = {
        "=": "for equivalence write '<->', for implication '->'",
        "==": "for equivalence write '<->'",
        "<-": "implication is written '->' (left to right)",
        "-": "implication is written '->'",
        "&&&": "conjunction is '&' or '&&'",
        "*": "Spot's SERE operators are not supported, only LTL",
        "[": "brackets only appear in [] (= G), X[!], X[n], F[n..m] and G[n..m]",
        "]": "brackets only appear in [] (= G), X[!], X[n], F[n..m] and G[n..m]",
    }
    return hints.get(op, "")


def _explain_token(exc: UnexpectedToken, text: str, source: str) -> str:
    token: Token = exc.token
    expected = set(exc.expected or ())
    at_end = token.type == "$END"
    pos = len(text) if at_end else token.start_pos
    before = _tokens_before(text, pos)
    if at_end and not before:
        return format_error(
            source,
            text,
            pos,
            "no formula: the input is empty or holds only comments",
            "expected one LTL formula, e.g. F (t1 & F t2)",
        )
    if at_end:
        pos = before[-1].end_pos
    previous = before[-1] if before else None
    wants_operand = bool(expected & _OPERAND_TERMINALS)
    if token.type == "RPAR" and not wants_operand and _open_paren(before) is None:
        return format_error(
            source, text, pos, "unmatched ')'", "expected a binary operator or the end of input"
        )
    if wants_operand:
        message = f"missing operand before {_describe_token(token)}"
        if previous is not None and previous.type == "LPAR" and token.type == "RPAR":
            message = "empty parentheses '()'"
        return format_error(source, text, pos, message, _OPERAND, _previous_word_hint(previous))
    opener = _open_paren(before)
    if at_end and opener is not None:
        return format_error(
            source,
            text,
            pos,
            f"missing ')' to close the '(' at {_where(text, opener.start_pos)}",
            f"expected ')' or {_BINARY}",
        )
    hint = ""
    if token.type == "NAME":
        hint = _word_hint(str(token)) or _previous_word_hint(previous)
    closing = "')'" if opener is not None else "the end of input"
    if token.type == "LPAR" and previous is not None and previous.type == "NAME":
        hint = "a proposition cannot be applied like a function"
    message = f"unexpected {_describe_token(token)} after a complete formula"
    if opener is not None:
        message = f"unexpected {_describe_token(token)} inside the '(' at "
        message += _where(text, opener.start_pos)
    return format_error(source, text, pos, message, f"expected {_BINARY} or {closing}", hint)


def _word_hint(word: str) -> str:
    if word in _WORD_HINTS:
        return (
            f"'{word}' is read as a proposition; did you mean the operator '{_WORD_HINTS[word]}'?"
        )
    return ""


def _previous_word_hint(previous: Token | None) -> str:
    if previous is not None and previous.type == "NAME":
        word = str(previous)
        if word in _UNARY_WORD_HINTS:
            wanted = _UNARY_WORD_HINTS[word]
            return f"'{word}' is read as a proposition; did you mean the operator '{wanted}'?"
        if word in _WORD_HINTS:
            return _word_hint(word)
    return ""


def _explain_encoding(source: str, data: bytes, exc: UnicodeDecodeError) -> str:
    start = exc.start
    line_no = data.count(b"\n", 0, start) + 1
    line_start = data.rfind(b"\n", 0, start) + 1
    line_end = data.find(b"\n", start)
    if line_end < 0:
        line_end = len(data)
    prefix = data[line_start:start].decode("utf-8", errors="replace")
    line = data[line_start:line_end].decode("utf-8", errors="replace")
    shown, caret = _display(line, len(prefix))
    return (
        f"{source}:{line_no}:{len(prefix) + 1}: the file is not valid UTF-8 "
        f"(byte 0x{data[start]:02x})\n  {shown}\n  {caret}^\n"
        "expected a UTF-8 text file; re-save it as UTF-8"
    )
