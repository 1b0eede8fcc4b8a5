"""Guards as Boolean expressions: from propositional formulas, and printed for people.

A guard (see ``alphabet``) is a set of letters. ``guard_of_formula`` gives the letters that
satisfy a propositional formula. Printing a guard uses an irredundant sum-of-products
(Minato–Morreale ISOP, *Finding all simple disjunctive decompositions using irredundant
sum-of-products forms*, 1993) over the non-exclusive propositions, with the exclusive group
treated as one multi-valued variable (which one of them holds, or none): a set of choices
prints as ``t3``, ``(t1 | t2)`` or ``!t1 & !u``. Such a text is exact *within* the alphabet;
the HOA labels of ``io.hoa_labels``, exact over all of 2^AP, use the same ``isop`` cubes.
"""

from __future__ import annotations

import re
from collections.abc import Callable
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
    "Shape",
    "cubes",
    "equivalent_over",
    "format_guard",
    "guard_of_formula",
    "isop",
    "shape",
]

STYLES = ("spot", "unicode")
"""Display styles of ``format_guard``."""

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


class Shape(NamedTuple):
    """Where each proposition of an alphabet sits in its letter numbering."""

    free: tuple[int, ...]  # AP index of free variable j
    excl: tuple[int, ...]  # AP index of exclusive choice c (choice c+1)


@lru_cache(maxsize=256)
def shape(alphabet: Alphabet) -> Shape:
    """The AP indices of the alphabet's free variables and of its exclusive choices."""
    free = tuple(i for i, a in enumerate(alphabet.aps) if a not in alphabet.exclusive)
    excl = tuple(i for i, a in enumerate(alphabet.aps) if a in alphabet.exclusive)
    return Shape(free, excl)


def cubes(guard: Guard, alphabet: Alphabet) -> list[Cube]:
    """An irredundant sum of products equal to ``guard`` over the alphabet's letter numbering."""
    where = shape(alphabet)
    return isop(guard, guard, len(where.free), len(where.excl) + 1)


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
    where = shape(alphabet)
    nchoice = len(where.excl) + 1
    all_choices = (1 << nchoice) - 1
    names = [_ap_text(a) for a in alphabet.aps]
    terms: list[tuple[tuple[tuple[int, int], ...], str]] = []
    for cube in cubes(guard, alphabet):
        parts: list[tuple[int, int, str]] = []  # (AP index, negated, text): the print order
        for j, i in enumerate(where.free):
            if cube.pos >> j & 1:
                parts.append((i, 0, names[i]))
            elif cube.neg >> j & 1:
                parts.append((i, 1, syn.neg + names[i]))
        if cube.choices != all_choices:
            chosen = [where.excl[c - 1] for c in range(1, nchoice) if cube.choices >> c & 1]
            if cube.choices & 1:  # "none" allowed: forbid the others
                parts += [(i, 1, syn.neg + names[i]) for i in where.excl if i not in chosen]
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


def equivalent_over(alphabet: Alphabet) -> Callable[[Formula, Formula], bool]:
    """Propositional equivalence within ``alphabet``: two formulas over its propositions that
    hold on the same letters (so its exclusive propositions are taken into account)."""
    aps = set(alphabet.aps)

    def equivalent(a: Formula, b: Formula) -> bool:
        if not a.atoms | b.atoms <= aps:
            return False
        return guard_of_formula(a, alphabet) == guard_of_formula(b, alphabet)

    return equivalent
