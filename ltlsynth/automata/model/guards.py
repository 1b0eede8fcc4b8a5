"""Guards as text: compact Boolean expressions for people, exact HOA labels for tools.

A guard (see ``alphabet``) is a set of letters. Printing it uses an irredundant
sum-of-products (Minato–Morreale ISOP, *Finding all simple disjunctive
decompositions using irredundant sum-of-products forms*, 1993) over the
non-exclusive propositions, with the exclusive group treated as one multi-valued
variable (which one of them holds, or none): a set of choices prints as ``t3``,
``(t1 | t2)`` or ``!t1 & !u``. Such a text is exact *within* the alphabet; HOA
labels must be exact over all of 2^AP, so ``hoa_label`` spells out the exclusivity
constraint. ``parse_hoa_label`` and ``LabelParser`` read HOA label expressions back.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.formula import (
    And,
    Atom,
    Const,
    Equiv,
    Formula,
    Implies,
    Not,
    Or,
    Xor,
    postorder,
)

__all__ = [
    "STYLES",
    "Cube",
    "LabelError",
    "LabelParser",
    "Token",
    "excluded_label",
    "format_guard",
    "guard_of_formula",
    "hoa_label",
    "isop",
    "parse_hoa_label",
    "tokenize_label",
]

STYLES = ("spot", "unicode")
"""Display styles of ``format_guard``."""

FULL_SPACE_LIMIT = 16
"""Up to this many propositions, exact HOA labels are minimised over the whole of 2^AP."""

_PLAIN_AP = re.compile(r"[a-z_][a-zA-Z0-9_]*\Z")
_KEYWORDS = frozenset({"true", "false", "xor"})


@dataclass(frozen=True, slots=True)
class Cube:
    """A product term: literals over the free propositions and a set of exclusive choices.

    ``pos``/``neg`` are bitmasks over the alphabet's *free* (non-exclusive) variables, in
    alphabet order; ``choices`` is a bitmask over ``[none, e_1, …, e_m]`` (bit 0: no
    exclusive proposition holds), the full mask meaning "no constraint".
    """

    pos: int
    neg: int
    choices: int


# ---------------------------------------------------------------------------------------
# ISOP over an alphabet: letter k = choice * 2^nfree + bits, free variable j is bit j of k.


@lru_cache(maxsize=64)
def _space(nfree: int, nchoice: int) -> tuple[int, tuple[int, ...], tuple[int, ...]]:
    """Full mask and, per free variable j, the masks of the letters with bit j = 0 / 1."""
    n = nchoice << nfree
    full = (1 << n) - 1
    m1 = []
    for j in range(nfree):
        block = ((1 << (1 << j)) - 1) << (1 << j)  # 2^j ones after 2^j zeros
        period = 1 << (j + 1)
        mask = 0
        for start in range(0, n, period):
            mask |= block << start
        m1.append(mask)
    return full, tuple(full & ~m for m in m1), tuple(m1)


def isop(lower: Guard, upper: Guard, nfree: int, nchoice: int) -> list[Cube]:
    """An irredundant sum of products F with ``lower <= F <= upper`` (Minato–Morreale)."""
    if lower & ~upper:
        raise ValueError("isop needs lower <= upper")
    full, m0, m1 = _space(nfree, nchoice)
    all_choices = (1 << nchoice) - 1
    memo: dict[tuple[int, int, int], tuple[list[Cube], int]] = {}

    def choices_of(f: int) -> int:
        return sum(1 << c for c in range(nchoice) if f >> (c << nfree) & 1)

    def block_of(choices: int) -> int:
        ones = (1 << (1 << nfree)) - 1
        return sum(ones << (c << nfree) for c in range(nchoice) if choices >> c & 1)

    def rec(lo: int, up: int, j: int) -> tuple[list[Cube], int]:
        if lo == 0:
            return [], 0
        if up == full:
            return [Cube(0, 0, all_choices)], full
        key = (lo, up, j)
        hit = memo.get(key)
        if hit is not None:
            return hit
        while j > 0:
            x = j - 1
            s = 1 << x
            lo0, lo1 = lo & m0[x], lo & m1[x]
            up0, up1 = up & m0[x], up & m1[x]
            lo0, lo1 = lo0 | lo0 << s, lo1 | lo1 >> s
            up0, up1 = up0 | up0 << s, up1 | up1 >> s
            if lo0 != lo1 or up0 != up1:
                break
            j = x
        if j == 0:
            ch = choices_of(up)
            result = ([Cube(0, 0, ch)], block_of(ch))
            memo[key] = result
            return result
        x = j - 1
        bit = 1 << x
        c0, cov0 = rec(lo0 & ~up1, up0, x)
        c1, cov1 = rec(lo1 & ~up0, up1, x)
        rest = (lo0 & ~cov0) | (lo1 & ~cov1)
        cd, covd = rec(rest, up0 & up1, x)
        cubes = [Cube(c.pos, c.neg | bit, c.choices) for c in c0]
        cubes += [Cube(c.pos | bit, c.neg, c.choices) for c in c1]
        cubes += cd
        cover = (cov0 & m0[x]) | (cov1 & m1[x]) | covd
        memo[key] = (cubes, cover)
        return cubes, cover

    return rec(lower, upper, nfree)[0]


class _Shape(NamedTuple):
    """Where each proposition of an alphabet sits in its letter numbering."""

    free: tuple[int, ...]  # AP index of free variable j
    excl: tuple[int, ...]  # AP index of exclusive choice c (choice c+1)


@lru_cache(maxsize=256)
def _shape(alphabet: Alphabet) -> _Shape:
    free = tuple(i for i, a in enumerate(alphabet.aps) if a not in alphabet.exclusive)
    excl = tuple(i for i, a in enumerate(alphabet.aps) if a in alphabet.exclusive)
    return _Shape(free, excl)


def _cubes(guard: Guard, alphabet: Alphabet) -> list[Cube]:
    shape = _shape(alphabet)
    return isop(guard, guard, len(shape.free), len(shape.excl) + 1)


# ---------------------------------------------------------------------------------------
# Display


class _Syntax(NamedTuple):
    true: str
    false: str
    neg: str
    conj: str
    disj: str


_SYNTAX = {
    "spot": _Syntax("1", "0", "!", " & ", " | "),
    "unicode": _Syntax("⊤", "⊥", "¬", " ∧ ", " ∨ "),
}


def _ap_text(name: str) -> str:
    if _PLAIN_AP.match(name) and name not in _KEYWORDS:
        return name
    escaped = name.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def format_guard(guard: Guard, alphabet: Alphabet, style: str = "spot") -> str:
    """A short Boolean expression for the guard, exact over the alphabet's letters.

    ``style`` is ``"spot"`` (``!a & b | c``, parses as Spot LTL) or ``"unicode"`` (¬ ∧ ∨ ⊤ ⊥).
    """
    try:
        syn = _SYNTAX[style]
    except KeyError:
        raise AutomatonError(f"unknown guard style {style!r}; use one of {STYLES}") from None
    if guard == alphabet.true:
        return syn.true
    if guard == 0:
        return syn.false
    shape = _shape(alphabet)
    nchoice = len(shape.excl) + 1
    all_choices = (1 << nchoice) - 1
    names = [_ap_text(a) for a in alphabet.aps]
    terms: list[tuple[tuple[tuple[int, int], ...], str]] = []
    cubes = _cubes(guard, alphabet)
    for cube in cubes:
        parts: list[tuple[int, int, str]] = []  # (AP index, negated, text): the print order
        for j, i in enumerate(shape.free):
            if cube.pos >> j & 1:
                parts.append((i, 0, names[i]))
            elif cube.neg >> j & 1:
                parts.append((i, 1, syn.neg + names[i]))
        if cube.choices != all_choices:
            chosen = [shape.excl[c - 1] for c in range(1, nchoice) if cube.choices >> c & 1]
            if cube.choices & 1:  # "none" allowed: forbid the others
                parts += [(i, 1, syn.neg + names[i]) for i in shape.excl if i not in chosen]
            elif len(chosen) == 1:
                parts.append((chosen[0], 0, names[chosen[0]]))
            else:
                alt = syn.disj.join(names[i] for i in chosen)
                alone = cube.pos == 0 and cube.neg == 0
                parts.append((chosen[0], 0, alt if alone else f"({alt})"))
        parts.sort()
        key = tuple((i, neg) for i, neg, _ in parts)
        terms.append((key, syn.conj.join(t for _, _, t in parts)))
    terms.sort()
    return syn.disj.join(t for _, t in terms) if terms else syn.false


# ---------------------------------------------------------------------------------------
# HOA labels (exact over 2^AP)


def _hoa_cube(lits: Iterable[tuple[int, bool]]) -> tuple[tuple[int, bool], ...]:
    return tuple(sorted((i, not positive) for i, positive in lits))


def _hoa_sum(cubes: Iterable[tuple[tuple[int, bool], ...]]) -> str:
    """Join cubes (sorted literal tuples ``(index, negated)``) into a label, in sorted order."""
    items = sorted(set(cubes))
    if not items:
        return "f"
    if () in items:
        return "t"
    return " | ".join("&".join(f"!{i}" if neg else str(i) for i, neg in c) for c in items)


@lru_cache(maxsize=64)
def _two_or_more(alphabet: Alphabet) -> int:
    """Truth table over 2^AP of "at least two exclusive propositions hold"."""
    excl = 0
    for i in _shape(alphabet).excl:
        excl |= 1 << i
    table = 0
    for mask in range(1 << len(alphabet.aps)):
        bits = mask & excl
        if bits & (bits - 1):
            table |= 1 << mask
    return table


def _full_table(guard: Guard, alphabet: Alphabet) -> int:
    if not alphabet.exclusive:
        return guard  # letter k is the AP mask k
    table = 0
    letters = alphabet.letters
    for k in alphabet.letters_in(guard):
        table |= 1 << letters[k]
    return table


def _full_space_label(table: int, nap: int) -> str:
    cubes = isop(table, table, nap, 1)
    out = []
    for c in cubes:
        lits = [(i, True) for i in range(nap) if c.pos >> i & 1]
        lits += [(i, False) for i in range(nap) if c.neg >> i & 1]
        out.append(_hoa_cube(lits))
    return _hoa_sum(out)


def _structured_cubes(guard: Guard, alphabet: Alphabet) -> list[tuple[tuple[int, bool], ...]]:
    """Exact cubes over 2^AP: each ISOP cube with its choice set spelled out."""
    shape = _shape(alphabet)
    nchoice = len(shape.excl) + 1
    out = []
    for cube in _cubes(guard, alphabet):
        lits = [(i, True) for j, i in enumerate(shape.free) if cube.pos >> j & 1]
        lits += [(i, False) for j, i in enumerate(shape.free) if cube.neg >> j & 1]
        chosen = [shape.excl[c - 1] for c in range(1, nchoice) if cube.choices >> c & 1]
        banned = [(i, False) for i in shape.excl if i not in chosen]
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
    excl = _shape(alphabet).excl
    return _hoa_sum(_pairs(excl))


def _pairs(excl: Sequence[int]) -> list[tuple[tuple[int, bool], ...]]:
    return [((a, False), (b, False)) for n, a in enumerate(excl) for b in excl[n + 1 :]]


def hoa_label(guard: Guard, alphabet: Alphabet, *, with_excluded: bool = False) -> str:
    """HOA label expression over AP indices, exact over all of 2^AP.

    Letters outside an exclusive alphabet are false in the label, or — with
    ``with_excluded`` (an edge into the rejecting sink) — true.
    """
    nap = len(alphabet.aps)
    excluded = with_excluded and len(alphabet.exclusive) >= 2
    if excluded and guard == alphabet.true:
        return "t"
    if nap <= FULL_SPACE_LIMIT:
        table = _full_table(guard, alphabet)
        if excluded:
            table |= _two_or_more(alphabet)
        return _full_space_label(table, nap)
    cubes = _structured_cubes(guard, alphabet)
    if excluded:
        cubes += _pairs(_shape(alphabet).excl)
    return _hoa_sum(cubes)


# ---------------------------------------------------------------------------------------
# Reading HOA labels and propositional formulas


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
    """Recursive-descent parser of HOA label expressions into guards over an alphabet.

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
        self._tokens, self._pos = tokens, pos
        guard = self._or()
        return guard, self._pos

    def _peek(self) -> Token:
        return self._tokens[self._pos]

    def _or(self) -> Guard:
        g = self._and()
        while self._peek().text == "|" and self._peek().kind == "PUNCT":
            self._pos += 1
            g |= self._and()
        return g

    def _and(self) -> Guard:
        g = self._not()
        while self._peek().text == "&" and self._peek().kind == "PUNCT":
            self._pos += 1
            g &= self._not()
        return g

    def _not(self) -> Guard:
        tok = self._peek()
        self._pos += 1
        if tok.kind == "PUNCT" and tok.text == "!":
            return self.alphabet.negate(self._not())
        if tok.kind == "PUNCT" and tok.text == "(":
            g = self._or()
            close = self._peek()
            if close.kind != "PUNCT" or close.text != ")":
                raise LabelError(close, f"expected ')' in label, got {_describe(close)}")
            self._pos += 1
            return g
        if tok.kind == "IDENT" and tok.text in ("t", "f"):
            return self.alphabet.true if tok.text == "t" else 0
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


def _describe(tok: Token) -> str:
    if tok.kind == "EOF" or (tok.kind == "STOP" and not tok.text):
        return "end of input"
    return f"{tok.text!r}"


_LABEL_TOKEN = re.compile(r"\s*(?:(\d+)|(@[A-Za-z0-9_-]+)|([A-Za-z_][A-Za-z0-9_-]*)|([!&|()]))")


def tokenize_label(text: str) -> list[Token]:
    """Tokens of a bare label expression (one line, columns from 1), ending with EOF."""
    out: list[Token] = []
    pos = 0
    while True:
        while pos < len(text) and text[pos].isspace():
            pos += 1
        if pos == len(text):
            out.append(Token("EOF", "", 1, pos + 1))
            return out
        m = _LABEL_TOKEN.match(text, pos)
        if not m:
            raise LabelError(Token("PUNCT", text[pos], 1, pos + 1), f"unexpected {text[pos]!r}")
        kind = ("INT", "ALIAS", "IDENT", "PUNCT")[m.lastindex - 1]
        out.append(Token(kind, m.group(m.lastindex), 1, m.start(m.lastindex) + 1))
        pos = m.end()


def parse_hoa_label(
    text: str, alphabet: Alphabet, aliases: dict[str, Guard] | None = None
) -> Guard:
    """The guard of a HOA label expression (``!0&1 | 2``, ``t``, ``@a``) over ``alphabet``.

    AP index i is ``alphabet.aps[i]``; letters the alphabet excludes are dropped.
    """
    try:
        tokens = tokenize_label(text)
        guard, pos = LabelParser(alphabet, aliases=aliases).parse(tokens)
        if tokens[pos].kind != "EOF":
            raise LabelError(tokens[pos], f"unexpected {tokens[pos].text!r} after the label")
    except LabelError as exc:
        raise AutomatonError(f"<label>:1:{exc.token.col}: {exc.message}") from None
    return guard


def guard_of_formula(formula: Formula, alphabet: Alphabet) -> Guard:
    """The letters of ``alphabet`` that satisfy a propositional formula (no temporal operator)."""
    memo: dict[Formula, Guard] = {}
    # children before parents (no recursion); only Boolean connectives are looked into
    for f in postorder(formula, _connective_operands):
        match f:
            case Const(value=v):
                g = alphabet.true if v else 0
            case Atom(name=n):
                g = alphabet.ap(n) if n in alphabet.aps else _unknown(n)
            case Not(arg=a):
                g = alphabet.negate(memo[a])
            case And(left=a, right=b):
                g = memo[a] & memo[b]
            case Or(left=a, right=b):
                g = memo[a] | memo[b]
            case Xor(left=a, right=b):
                g = memo[a] ^ memo[b]
            case Implies(left=a, right=b):
                g = alphabet.negate(memo[a]) | memo[b]
            case Equiv(left=a, right=b):
                g = alphabet.negate(memo[a] ^ memo[b])
            case _:
                raise AutomatonError(f"{f!r} is not a propositional formula")
        memo[f] = g
    return memo[formula]


def _connective_operands(f: Formula) -> tuple[Formula, ...]:
    return f.children if isinstance(f, Not | And | Or | Xor | Implies | Equiv) else ()


def _unknown(name: str) -> Guard:
    raise AutomatonError(f"proposition {name!r} is not in the alphabet")
