"""Disjunctive normal form of a formula's Boolean skeleton, over leaves the caller reads.

``dnf`` multiplies out the ``&`` / ``|`` nodes of a formula bottom-up (no recursion): a
disjunction has the union of its operands' terms, a conjunction their pairwise
conjunctions; every other node is a leaf, whose terms the caller gives (``leaf``: None
where the formula leaves the caller's fragment). The term type is the caller's:
``conjoin`` may find a conjunction of two terms unsatisfiable (None) and ``prune`` drops
terms implied by others at every node, which keeps the products small
(``automata.gba_to_ldba.gf_fg``: terms ``F G A ∧ G F g_1 ∧ …`` over letter sets).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import TypeVar

from ltlsynth.logic.formula import And, Formula, Or, postorder

__all__ = ["dnf"]

T = TypeVar("T")


def dnf(
    formula: Formula,
    leaf: Callable[[Formula], Iterable[T] | None],
    conjoin: Callable[[T, T], T | None],
    prune: Callable[[set[T]], set[T]],
    max_terms: int,
) -> set[T] | None:
    """The terms of ``formula``'s disjunctive normal form (see the module docstring), or None
    when a leaf is outside the fragment or a node has more than ``max_terms`` terms (a
    product, more than ``max_terms`` squared before pruning)."""
    terms: dict[Formula, set[T]] = {}
    for node in postorder(formula, lambda n: n.children if isinstance(n, And | Or) else ()):
        match node:
            case Or(left=x, right=y):
                found = prune(terms[x] | terms[y])
            case And(left=x, right=y):
                left, right = terms[x], terms[y]
                if len(left) * len(right) > max_terms * max_terms:
                    return None
                both = (conjoin(a, b) for a in left for b in right)
                found = prune({t for t in both if t is not None})
            case _:
                given = leaf(node)
                if given is None:
                    return None
                found = set(given)
        if len(found) > max_terms:
            return None
        terms[node] = found
    return terms[formula]
