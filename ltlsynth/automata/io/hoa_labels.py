"""HOA label expressions: exact over all of 2^AP when written, and their one parser.

``format_guard`` (``model.guards``) is exact *within* an alphabet; a HOA label must be exact
over all of 2^AP, so ``hoa_label`` spells out the exclusivity constraint (letters the
alphabet rules out are false, or true on an edge into the rejecting sink). ``LabelParser``
reads label expressions back into guards; ``io.hoa`` uses it for every label and alias of a
HOA file, and ``io.hoa.parse_hoa_label`` for a bare label, both over the HOA lexer's tokens.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import NamedTuple

from ltlsynth.automata.model.alphabet import BDD, Alphabet, Guard, bdd_variable, one_hot
from ltlsynth.automata.model.bdd import bits
from ltlsynth.automata.model.guards import cubes, isop

__all__ = [
    "FULL_SPACE_LIMIT",
    "LabelError",
    "LabelParser",
    "Token",
    "excluded_label",
    "hoa_label",
]

FULL_SPACE_LIMIT = 16
"""Up to this many propositions, exact HOA labels are minimised over the whole of 2^AP."""


# ---------------------------------------------------------------------------------------
# Writing labels


def _hoa_cube(lits: Iterable[tuple[int, bool]]) -> tuple[tuple[int, bool], ...]:
    return tuple(sorted((i, not positive) for i, positive in lits))


def _hoa_sum(terms: Iterable[tuple[tuple[int, bool], ...]]) -> str:
    """Join cubes (sorted literal tuples ``(index, negated)``) into a label, in sorted order."""
    items = sorted(set(terms))
    if not items:
        return "f"
    if () in items:
        return "t"
    return " | ".join("&".join(f"!{i}" if neg else str(i) for i, neg in c) for c in items)


def _full_space_label(node: int, alphabet: Alphabet) -> str:
    """The ISOP of a BDD over all of 2^AP (every proposition free, nothing excluded)."""
    out = []
    for c in isop(node, node, [bdd_variable(a) for a in alphabet.aps]):
        lits = [(i, True) for i in bits(c.pos)]
        lits += [(i, False) for i in bits(c.neg)]
        out.append(_hoa_cube(lits))
    return _hoa_sum(out)


def _structured_cubes(guard: Guard, alphabet: Alphabet) -> list[tuple[tuple[int, bool], ...]]:
    """Exact cubes over 2^AP: each ISOP cube with its choice set spelled out."""
    free, excl = alphabet.free, alphabet.excl
    nchoice = len(excl) + 1
    out = []
    for cube in cubes(guard, alphabet):
        lits = [(free[j], True) for j in bits(cube.pos)]
        lits += [(free[j], False) for j in bits(cube.neg)]
        chosen = [excl[c - 1] for c in range(1, nchoice) if cube.choices >> c & 1]
        banned = [(i, False) for i in excl if i not in chosen]
        if cube.choices & 1:  # at most one of ``chosen``
            if len(chosen) <= 1:
                out.append(_hoa_cube(lits + banned))
            else:
                for i in chosen:
                    others = [(k, False) for k in chosen if k != i]
                    out.append(_hoa_cube(lits + banned + others))
        else:  # exactly one of ``chosen``
            for i in chosen:
                others = [(k, False) for k in chosen if k != i]
                out.append(_hoa_cube([*lits, *banned, *others, (i, True)]))
    return out


def excluded_label(alphabet: Alphabet) -> str:
    """HOA label of the letters the exclusivity rules out (two or more exclusive APs true)."""
    return _hoa_sum(_pairs(alphabet.excl))


def _pairs(excl: Sequence[int]) -> list[tuple[tuple[int, bool], ...]]:
    return [((a, False), (b, False)) for n, a in enumerate(excl) for b in excl[n + 1 :]]


def hoa_label(guard: Guard, alphabet: Alphabet, *, with_excluded: bool = False) -> str:
    """HOA label expression over AP indices, exact over all of 2^AP.

    Letters outside an exclusive alphabet are false in the label, or — with
    ``with_excluded`` (an edge into the rejecting sink) — true.
    """
    excluded = with_excluded and len(alphabet.exclusive) >= 2
    if excluded and guard == alphabet.true:
        return "t"
    if len(alphabet.aps) <= FULL_SPACE_LIMIT:
        node = one_hot(guard.node, alphabet)
        if excluded:
            node = BDD.disj(node, BDD.neg(one_hot(alphabet.true.node, alphabet)))
        return _full_space_label(node, alphabet)
    exact = _structured_cubes(guard, alphabet)
    if excluded:
        exact += _pairs(alphabet.excl)
    return _hoa_sum(exact)


# ---------------------------------------------------------------------------------------
# Reading labels


class Token(NamedTuple):
    """A lexical token of HOA text: kind, text, and 1-based line and column."""

    kind: str  # INT, IDENT, STRING, ALIAS, HEADER, PUNCT, BODY, END, ABORT, EOF
    text: str
    line: int
    col: int


class LabelError(Exception):
    """A malformed label expression, located at ``token``."""

    def __init__(self, token: Token, message: str) -> None:
        super().__init__(message)
        self.token = token
        self.message = message


class LabelParser:
    """Parser of HOA label expressions into guards over an alphabet, by operator precedence
    on an explicit stack: a label nested thousands deep (parentheses or ``!``) parses like
    any other.

    Grammar (HOA v1): ``or := and ('|' and)*``, ``and := not ('&' not)*``,
    ``not := '!' not | 't' | 'f' | INT | ALIAS | '(' or ')'``.
    """

    def __init__(
        self,
        alphabet: Alphabet,
        ap_guards: Sequence[Guard] | None = None,
        aliases: dict[str, Guard] | None = None,
    ) -> None:
        self.alphabet = alphabet
        self.ap_guards = (
            tuple(ap_guards) if ap_guards is not None else tuple(map(alphabet.ap, alphabet.aps))
        )
        self.aliases = aliases if aliases is not None else {}

    def parse(self, tokens: Sequence[Token], pos: int = 0) -> tuple[Guard, int]:
        """Parse one expression starting at ``tokens[pos]``; return its guard and the next index."""
        # per open level: the disjunction so far, the conjunction so far, and whether the
        # level (a parenthesis) is negated when it closes; the outermost level is the label
        levels: list[list] = [[None, None, False]]
        while True:
            negated = False
            tok = tokens[pos]
            while _punct(tok, "!"):
                negated, pos = not negated, pos + 1
                tok = tokens[pos]
            pos += 1
            if _punct(tok, "("):
                levels.append([None, None, negated])
                continue
            value = self._operand(tok)
            if negated:
                value = self.alphabet.negate(value)
            while True:  # the operand joins its conjunction; a ')' closes its level
                level = levels[-1]
                level[1] = value if level[1] is None else level[1] & value
                tok = tokens[pos]
                if _punct(tok, "&"):
                    pos += 1
                    break
                if _punct(tok, "|"):
                    level[0] = level[1] if level[0] is None else level[0] | level[1]
                    level[1] = None
                    pos += 1
                    break
                value = level[1] if level[0] is None else level[0] | level[1]
                if len(levels) == 1:
                    return value, pos
                if not _punct(tok, ")"):
                    raise LabelError(tok, f"expected ')' in label, got {_describe(tok)}")
                pos += 1
                if levels.pop()[2]:
                    value = self.alphabet.negate(value)

    def _operand(self, tok: Token) -> Guard:
        """The guard of a constant, a proposition number or an alias."""
        if tok.kind == "IDENT" and tok.text in ("t", "f"):
            return self.alphabet.true if tok.text == "t" else self.alphabet.false
        if tok.kind == "INT":
            i = int(tok.text)
            if i >= len(self.ap_guards):
                raise LabelError(
                    tok, f"proposition {i} out of range (AP declares {len(self.ap_guards)})"
                )
            return self.ap_guards[i]
        if tok.kind == "ALIAS":
            if tok.text not in self.aliases:
                raise LabelError(tok, f"undefined alias {tok.text}")
            return self.aliases[tok.text]
        raise LabelError(tok, f"expected a label expression, got {_describe(tok)}")


def _punct(tok: Token, text: str) -> bool:
    return tok.kind == "PUNCT" and tok.text == text


def _describe(tok: Token) -> str:
    if tok.kind == "EOF" or (tok.kind == "STOP" and not tok.text):
        return "end of input"
    return f"{tok.text!r}"
