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

import functools
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from ltlsynth.automata.model.alphabet import BDD, Alphabet, Guard
from ltlsynth.automata.model.bdd import FALSE, TRUE, bits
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
    operands,
    postorder,
)

__all__ = [
    "STYLES",
    "Cube",
    "cubes",
    "equivalent_over",
    "format_guard",
    "guard_of_formula",
    "isop",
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
# ISOP on BDDs: free variable j is the j-th of ``free``, the choices are a multi-valued one.


def isop(lower: int, upper: int, free: Sequence[int], choices: Sequence[int] = ()) -> list[Cube]:
    """An irredundant sum of products F with ``lower <= F <= upper`` (Minato–Morreale).

    ``lower`` and ``upper`` are BDD nodes; ``free`` the BDD variables of the free
    propositions (the last one split first); ``choices`` the constraints of the values of
    one multi-valued variable (default: none, a single value) on which both may also depend.
    A cube over free propositions alone is its own cover, read off its one path (the
    1,000-term U chain's 500,000 guards: splitting them costs a walk per literal), and its
    negation is covered by its literals negated, one cube each (each is essential). The
    splitting keeps its own stack: a guard may test more propositions than Python's
    recursion limit allows frames.
    """
    if lower != upper and not BDD.implies(lower, upper):
        raise ValueError("isop needs lower <= upper")
    picks = tuple(choices) or (TRUE,)
    all_choices = (1 << len(picks)) - 1
    index = _positions(tuple(free))
    if lower == upper:
        cube = _free_cube(lower, index, all_choices)
        if cube is not None:
            return [cube]
        cube = _free_cube(BDD.neg(lower), index, all_choices)  # ¬(a ∧ ¬b) = ¬a ∨ b
        if cube is not None:  # in the splitting's order: the last proposition first
            tested = sorted(bits(cube.pos | cube.neg), reverse=True)
            return [Cube(cube.neg & 1 << j, cube.pos & 1 << j, all_choices) for j in tested]
    last: dict[int, int] = {FALSE: -1, TRUE: -1}  # node -> its last free proposition, or -1
    memo: dict[tuple[int, int], tuple[list[Cube], int]] = {}  # (lower, upper) -> cover

    def last_free(u: int) -> int:
        hit = last.get(u)
        if hit is not None:
            return hit
        return BDD.bottom_up(
            u, last, lambda x, lo, hi: max(index.get(BDD.var[x], -1), last[lo], last[hi])
        )

    def solve(lo: int, up: int) -> Iterator[tuple[int, int]]:
        """The cover of [lo, up] (free propositions after the last split only): a generator
        that yields each sub-problem and is sent its (cubes, cover), run by ``_drive``."""
        key = (lo, up)
        x = max(last_free(lo), last_free(up))
        if x < 0:  # only the choices are left
            ch = 0
            block = FALSE
            for c, pick in enumerate(picks):
                if BDD.implies(pick, up):
                    ch |= 1 << c
                    block = BDD.disj(block, pick)
            memo[key] = ([Cube(0, 0, ch)], block)
            return memo[key]
        v, bit = free[x], 1 << x
        lo0, lo1 = BDD.cofactor(lo, v, False), BDD.cofactor(lo, v, True)
        up0, up1 = BDD.cofactor(up, v, False), BDD.cofactor(up, v, True)
        c0, cov0 = yield BDD.diff(lo0, up1), up0
        c1, cov1 = yield BDD.diff(lo1, up0), up1
        rest = BDD.disj(BDD.diff(lo0, cov0), BDD.diff(lo1, cov1))
        cd, covd = yield rest, BDD.conj(up0, up1)
        cubes = [Cube(c.pos, c.neg | bit, c.choices) for c in c0]
        cubes += [Cube(c.pos | bit, c.neg, c.choices) for c in c1]
        cubes += cd
        var = BDD.variable(v)
        cover = BDD.disj(BDD.disj(BDD.diff(cov0, var), BDD.conj(cov1, var)), covd)
        memo[key] = (cubes, cover)
        return memo[key]

    def known(lo: int, up: int) -> tuple[list[Cube], int] | None:
        if lo == FALSE:
            return [], FALSE
        if up == TRUE:
            return [Cube(0, 0, all_choices)], TRUE
        return memo.get((lo, up))

    return _drive(lower, upper, known, solve)[0]


@functools.lru_cache(maxsize=64)
def _positions(free: tuple[int, ...]) -> dict[int, int]:
    """Each free BDD variable's position j (remembered: every guard printed asks it)."""
    return {v: j for j, v in enumerate(free)}


def _drive(
    lo: int,
    up: int,
    known: Callable[[int, int], tuple[list[Cube], int] | None],
    solve: Callable[[int, int], Iterator[tuple[int, int]]],
) -> tuple[list[Cube], int]:
    """Run the recursion of ``isop`` on an explicit stack of its generators: each yields a
    sub-problem, answered at once by ``known`` or by a generator pushed on the stack."""
    answer = known(lo, up)
    if answer is not None:
        return answer
    stack = [solve(lo, up)]
    sent: tuple[list[Cube], int] | None = None
    while True:
        try:
            sub = stack[-1].send(sent)
        except StopIteration as stop:
            stack.pop()
            sent = stop.value
            if not stack:
                return sent
            continue
        sent = known(*sub)
        if sent is None:
            stack.append(solve(*sub))


def _free_cube(u: int, index: dict[int, int], all_choices: int) -> Cube | None:
    """u as one cube when it is a conjunction of free propositions' literals, else None."""
    cube = BDD.cube(u)
    if cube is None:
        return None
    masks = []
    for mask in cube:  # over the BDD's variables: the same over the free propositions
        js = [index.get(v) for v in bits(mask)]
        if None in js:
            return None
        masks.append(sum(1 << j for j in js))
    return Cube(masks[0], masks[1], all_choices)


def cubes(guard: Guard, alphabet: Alphabet) -> list[Cube]:
    """An irredundant sum of products equal to ``guard`` within the alphabet (letters it
    rules out are don't-cares), over its free propositions and exclusive choices."""
    space = alphabet.space
    return isop(guard.node, BDD.disj(guard.node, BDD.neg(space.care)), space.free, space.choices)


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


@functools.lru_cache(maxsize=64)
def _ap_texts(aps: tuple[str, ...]) -> tuple[str, ...]:
    """The propositions as guards print them (remembered: every guard asks them)."""
    return tuple(map(_ap_text, aps))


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
    if not guard:
        return syn.false
    free, excl = alphabet.free, alphabet.excl
    nchoice = len(excl) + 1
    all_choices = (1 << nchoice) - 1
    names = _ap_texts(alphabet.aps)
    terms: list[tuple[tuple[tuple[int, int], ...], str]] = []
    for cube in cubes(guard, alphabet):
        parts: list[tuple[int, int, str]] = []  # (AP index, negated, text): the print order
        for j in bits(cube.pos | cube.neg):  # the propositions it tests: few of 1,000, say
            i = free[j]
            parts.append((i, 0, names[i]) if cube.pos >> j & 1 else (i, 1, syn.neg + names[i]))
        if cube.choices != all_choices:
            chosen = [excl[c - 1] for c in range(1, nchoice) if cube.choices >> c & 1]
            if cube.choices & 1:  # "none" allowed: forbid the others
                parts += [(i, 1, syn.neg + names[i]) for i in excl if i not in chosen]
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
                g = alphabet.true if v else alphabet.false
            case Atom(name=n):
                g = alphabet.ap(n) if n in alphabet.aps else _unknown(n)
            case Not(arg=a):
                g = alphabet.negate(memo[a])
            case And():
                g = alphabet.intersection(memo[x] for x in operands(And, f))
            case Or():
                g = alphabet.union(memo[x] for x in operands(Or, f))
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


def _connective_operands(f: Formula) -> Sequence[Formula]:
    """What ``guard_of_formula`` combines: a nest of & or of | at once, or the operands."""
    if isinstance(f, And | Or):
        return operands(type(f), f)
    return f.children if isinstance(f, Not | Xor | Implies | Equiv) else ()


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
