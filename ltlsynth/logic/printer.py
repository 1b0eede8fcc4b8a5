"""Print formulas in Spot's syntax with the fewest parentheses that re-parse to the same AST.

Binary operators follow Spot's precedence (``grammars/ltl.lark``): ``-> <->`` (right
associative) < ``|`` < ``xor`` < ``&`` (left associative) < ``U R W M`` (right
associative) < prefix operators. A child is parenthesised only where the parser would
otherwise group it differently, e.g. ``And(a, And(b, c))`` prints ``a & (b & c)``.
Propositions that are not plain identifiers (or spell a keyword) are double-quoted.
Printing walks the formula with an explicit stack, in time linear in the text: any depth
prints. A formula is a DAG (equal subformulas are one node), and its text can be
exponentially longer than it: the negation normal form of ``p0 <-> (p1 <-> …)`` holds each
operand twice per level. ``printed_length`` tells the length without printing, and
``to_string``'s ``limit`` and ``Abbreviator`` cut the text.
"""

from __future__ import annotations

import re

from ltlsynth.logic.formula import (
    And,
    Atom,
    Binary,
    Const,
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
    Unary,
    Until,
    WeakUntil,
    Xor,
    postorder,
)

__all__ = ["NAME_LIMIT", "Abbreviator", "printed_length", "quote_atom", "to_string"]

NAME_LIMIT = 1000
"""A state name made from a formula is cut to this many characters and ``…``: the states of
a chain 10,000 deep would otherwise carry 10⁸ characters of names."""

_PLAIN_NAME = re.compile(r"[a-z_][a-zA-Z0-9_.]*\Z")
_KEYWORDS = frozenset({"true", "false", "xor"})

# Binding strength of each node's operator: higher binds tighter.
_LEVEL_IMPLIES, _LEVEL_OR, _LEVEL_XOR, _LEVEL_AND, _LEVEL_TEMPORAL = 1, 2, 3, 4, 5
_LEVEL_UNARY, _LEVEL_ATOM = 6, 7
_BINARY_LEVEL: dict[type, int] = {
    Implies: _LEVEL_IMPLIES,
    Equiv: _LEVEL_IMPLIES,
    Or: _LEVEL_OR,
    Xor: _LEVEL_XOR,
    And: _LEVEL_AND,
    Until: _LEVEL_TEMPORAL,
    Release: _LEVEL_TEMPORAL,
    WeakUntil: _LEVEL_TEMPORAL,
    StrongRelease: _LEVEL_TEMPORAL,
}
_RIGHT_ASSOCIATIVE = frozenset({_LEVEL_IMPLIES, _LEVEL_TEMPORAL})

_ASCII: dict[type, str] = {
    Not: "!",
    Next: "X",
    Finally: "F",
    Globally: "G",
    And: " & ",
    Or: " | ",
    Xor: " xor ",
    Implies: " -> ",
    Equiv: " <-> ",
    Until: " U ",
    Release: " R ",
    WeakUntil: " W ",
    StrongRelease: " M ",
}
_UNICODE: dict[type, str] = {
    Not: "¬",
    Next: "◯",
    Finally: "◇",
    Globally: "□",
    And: " ∧ ",
    Or: " ∨ ",
    Xor: " ⊕ ",
    Implies: " → ",
    Equiv: " ↔ ",
    Until: " U ",
    Release: " R ",
    WeakUntil: " W ",
    StrongRelease: " M ",
}


def quote_atom(name: str) -> str:
    """The proposition as the parser reads it: bare if a plain identifier, else quoted."""
    if _PLAIN_NAME.match(name) and name not in _KEYWORDS:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _level(node: Formula) -> int:
    if isinstance(node, Binary):
        return _BINARY_LEVEL[type(node)]
    if isinstance(node, Unary):
        return _LEVEL_UNARY
    return _LEVEL_ATOM


def _template(node: Formula, symbols: dict[type, str], unicode: bool) -> list[str | Formula]:
    """What ``node`` prints as, left to right: texts, and the operands printed in their places
    (parenthesised only where the parser would group them otherwise)."""
    match node:
        case Const(value):
            return [("⊤" if value else "⊥") if unicode else ("true" if value else "false")]
        case Atom(name):
            return [quote_atom(name)]
        case Unary(arg):
            if _level(arg) < _LEVEL_UNARY:
                return [symbols[type(node)], "(", arg, ")"]
            if unicode and type(node) is not Not:
                return [symbols[type(node)], " ", arg]
            return [symbols[type(node)], arg]
        case Binary(left, right):
            level = _BINARY_LEVEL[type(node)]
            right_assoc = level in _RIGHT_ASSOCIATIVE
            left_level, right_level = _level(left), _level(right)
            out: list[str | Formula] = []
            if left_level < level or (right_assoc and left_level == level):
                out += ["(", left, ")"]
            else:
                out.append(left)
            out.append(symbols[type(node)])
            if right_level < level or (not right_assoc and right_level == level):
                out += ["(", right, ")"]
            else:
                out.append(right)
            return out
    raise TypeError(f"not a formula node: {node!r}")


def to_string(formula: Formula, unicode: bool = False, limit: int | None = None) -> str:
    """Spot syntax for ``formula`` (``parse(to_string(f)) is f``); ``unicode``: ¬ ∧ ∨ ◇ □ …,
    which parses back too.
    With ``limit``, a text longer than ``limit`` characters is cut there and ends in ``…``
    (the time is then linear in ``limit``, whatever the length of the whole text)."""
    symbols = _UNICODE if unicode else _ASCII
    # pre-order with an explicit stack of text pieces (str) and nodes still to write:
    # linear in the output, any depth
    pieces: list[str] = []
    stack: list[Formula | str] = [formula]
    room = limit if limit is not None else -1  # characters still to write (-1: any)
    while stack:
        node = stack.pop()
        if not isinstance(node, str):
            stack += reversed(_template(node, symbols, unicode))
        elif room < 0:
            pieces.append(node)
        elif len(node) <= room:
            pieces.append(node)
            room -= len(node)
        else:
            return "".join(pieces) + node[:room] + "…"
    return "".join(pieces)


def printed_length(formula: Formula, unicode: bool = False) -> int:
    """``len(to_string(formula, unicode))``, without printing: each distinct subformula is
    measured once (a node prints the same wherever it stands), so the time is linear in the
    formula, not in its text."""
    symbols = _UNICODE if unicode else _ASCII
    length: dict[Formula, int] = {}
    for node in postorder(formula, lambda n: () if n in length else n.children):
        if node not in length:
            length[node] = sum(
                len(piece) if isinstance(piece, str) else length[piece]
                for piece in _template(node, symbols, unicode)
            )
    return length[formula]


class Abbreviator:
    """``to_string`` cut to ``limit`` characters (then ``…``), for labels such as state names.

    The prefixes of every subformula are kept between calls, so naming the n states of a
    chain (``X X … X a``, ``a U b U …``) costs O(n · limit), not the O(n²) of full texts.
    """

    def __init__(self, limit: int = NAME_LIMIT, unicode: bool = False) -> None:
        self.limit = limit
        self.unicode = unicode
        self._symbols = _UNICODE if unicode else _ASCII
        self._prefix: dict[Formula, str] = {}  # at most limit + 1 characters: longer = cut

    def __call__(self, formula: Formula) -> str:
        """The text of ``formula``, or its first ``limit`` characters and ``…``."""
        prefix, cap = self._prefix, self.limit + 1
        if formula not in prefix:
            for node in postorder(formula, lambda n: () if n in prefix else n.children):
                if node in prefix:
                    continue
                text = ""
                for piece in _template(node, self._symbols, self.unicode):
                    text += piece if isinstance(piece, str) else prefix[piece]
                    if len(text) >= cap:
                        text = text[:cap]
                        break
                prefix[node] = text
        text = prefix[formula]
        return text if len(text) <= self.limit else text[: self.limit] + "…"
