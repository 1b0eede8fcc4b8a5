"""Exact LTL satisfaction (paper, Def. 2) on ultimately periodic words u·v^ω.

A lasso word has finitely many distinct suffixes — one per position of u·v — so every
subformula is a Boolean vector over those positions. Until is the least and Release
the greatest fixpoint of its one-step unfolding; iterating the unfolding over the
positions in reverse order, twice around the loop, reaches the fixpoint exactly.
This is the oracle every automaton in the project is tested against.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ltlsynth.logic.formula import (
    And,
    Atom,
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
    Until,
    WeakUntil,
    Xor,
)

__all__ = ["Lasso", "evaluate", "satisfies"]

Letter = frozenset[str]


@dataclass(frozen=True, slots=True)
class Lasso:
    """The infinite word ``prefix · loop · loop · …``; a letter is the set of true propositions."""

    prefix: tuple[Letter, ...]
    loop: tuple[Letter, ...]

    def __post_init__(self) -> None:
        if not self.loop:
            raise ValueError("the loop of a lasso word must not be empty")

    @classmethod
    def of(cls, prefix: Iterable[Iterable[str]], loop: Iterable[Iterable[str]]) -> Lasso:
        """Build a lasso from any iterables of proposition names."""
        return cls(tuple(frozenset(x) for x in prefix), tuple(frozenset(x) for x in loop))

    @property
    def positions(self) -> int:
        """Number of distinct suffixes (|u| + |v|)."""
        return len(self.prefix) + len(self.loop)

    def letter(self, i: int) -> Letter:
        """The i-th letter of the infinite word (any i >= 0)."""
        if i < len(self.prefix):
            return self.prefix[i]
        return self.loop[(i - len(self.prefix)) % len(self.loop)]

    def successor(self, i: int) -> int:
        """Position of the suffix that follows suffix i (wraps from the loop's end to its start)."""
        return i + 1 if i + 1 < self.positions else len(self.prefix)


def evaluate(formula: Formula, word: Lasso) -> list[bool]:
    """Truth of ``formula`` at each of the ``word.positions`` distinct suffixes."""
    n = word.positions
    succ = [word.successor(i) for i in range(n)]
    letters = [word.letter(i) for i in range(n)]
    memo: dict[Formula, list[bool]] = {}
    for sub in formula.subformulas():
        memo[sub] = _eval_node(sub, memo, letters, succ)
    return memo[formula]


def satisfies(formula: Formula, word: Lasso) -> bool:
    """``word ⊨ formula`` (Def. 2), exactly."""
    return evaluate(formula, word)[0]


def _fixpoint(
    hold: Sequence[bool], goal: Sequence[bool], succ: Sequence[int], least: bool, strong_goal: bool
) -> list[bool]:
    """Solve x_i = goal_i ∨ (hold_i ∧ x_succ(i)) if strong_goal, else goal_i ∧ (hold_i ∨ x_succ(i)).

    ``least`` picks the least fixpoint (start from false) or the greatest (start from true).
    """
    n = len(hold)
    x = [not least] * n
    for _ in range(2):
        for i in reversed(range(n)):
            if strong_goal:
                x[i] = goal[i] or (hold[i] and x[succ[i]])
            else:
                x[i] = goal[i] and (hold[i] or x[succ[i]])
    return x


def _eval_node(
    node: Formula,
    memo: dict[Formula, list[bool]],
    letters: Sequence[Letter],
    succ: Sequence[int],
) -> list[bool]:
    n = len(letters)
    match node:
        case Const(value):
            return [value] * n
        case Atom(name):
            return [name in letter for letter in letters]
        case Not(a):
            return [not v for v in memo[a]]
        case Next(a):
            va = memo[a]
            return [va[succ[i]] for i in range(n)]
        case Finally(a):
            return _fixpoint([True] * n, memo[a], succ, least=True, strong_goal=True)
        case Globally(a):
            return _fixpoint([False] * n, memo[a], succ, least=False, strong_goal=False)
        case And(a, b):
            return [x and y for x, y in zip(memo[a], memo[b], strict=True)]
        case Or(a, b):
            return [x or y for x, y in zip(memo[a], memo[b], strict=True)]
        case Xor(a, b):
            return [x != y for x, y in zip(memo[a], memo[b], strict=True)]
        case Implies(a, b):
            return [(not x) or y for x, y in zip(memo[a], memo[b], strict=True)]
        case Equiv(a, b):
            return [x == y for x, y in zip(memo[a], memo[b], strict=True)]
        case Until(a, b):
            return _fixpoint(memo[a], memo[b], succ, least=True, strong_goal=True)
        case Release(a, b):
            return _fixpoint(memo[a], memo[b], succ, least=False, strong_goal=False)
        case WeakUntil(a, b):
            return _fixpoint(memo[a], memo[b], succ, least=False, strong_goal=True)
        case StrongRelease(a, b):
            return _fixpoint(memo[a], memo[b], succ, least=True, strong_goal=False)
    raise TypeError(f"unknown formula node {node!r}")
