"""Hypothesis strategies shared by the test suite: random LTL formulas and random lasso words
(and all short lassos, for exhaustive checks).

``automata()`` draws small ε-free automata over two propositions (``AUTOMATON_ALPHABET``);
``formulas(atoms, max_nodes)`` draws syntax trees of at most ``max_nodes`` nodes over every
operator of the AST (or the subsets given); ``lassos(atoms, max_prefix, max_loop)`` draws
ultimately periodic words u·v^ω with |u| <= max_prefix and 1 <= |v| <= max_loop.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from hypothesis import strategies as st

from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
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
from ltlsynth.logic.semantics import Lasso

__all__ = ["BINARY", "NNF_BINARY", "NNF_UNARY", "UNARY", "all_lassos", "formulas", "lassos"]

UNARY: tuple[type[Formula], ...] = (Not, Next, Finally, Globally)
BINARY: tuple[type[Formula], ...] = (
    And,
    Or,
    Xor,
    Implies,
    Equiv,
    Until,
    Release,
    WeakUntil,
    StrongRelease,
)
NNF_UNARY: tuple[type[Formula], ...] = (Next, Finally, Globally)
"""Unary operators of negation normal form (Not only on atoms, drawn as a leaf)."""
NNF_BINARY: tuple[type[Formula], ...] = (And, Or, Until, Release, WeakUntil, StrongRelease)


def formulas(
    atoms: Sequence[str] = ("a", "b", "c"),
    max_nodes: int = 20,
    *,
    unary: Sequence[type[Formula]] = UNARY,
    binary: Sequence[type[Formula]] = BINARY,
    constants: bool = True,
    negated_atoms: bool = False,
) -> st.SearchStrategy[Formula]:
    """Random formulas of 1..max_nodes nodes over ``atoms`` (shrinks towards single atoms).

    ``unary``/``binary`` restrict the operators (e.g. ``NNF_UNARY, NNF_BINARY`` with
    ``negated_atoms=True`` for formulas in negation normal form).
    """
    atom_nodes = [Atom(a) for a in atoms]
    leaves: list[Formula] = list(atom_nodes)
    if negated_atoms:
        leaves += [Not(a) for a in atom_nodes]
    if constants:
        leaves += [TRUE, FALSE]
    leaf = st.sampled_from(leaves)
    unary_ops = st.sampled_from(list(unary)) if unary else None
    binary_ops = st.sampled_from(list(binary)) if binary else None

    @st.composite
    def tree(draw: st.DrawFn) -> Formula:
        def build(budget: int) -> Formula:
            kinds = ["leaf"]
            if unary_ops is not None and budget >= 2:
                kinds.append("unary")
            if binary_ops is not None and budget >= 3:
                kinds.append("binary")
            kind = draw(st.sampled_from(kinds))
            if kind == "leaf":
                return draw(leaf)
            if kind == "unary":
                return draw(unary_ops)(build(budget - 1))
            left = build(draw(st.integers(1, budget - 2)))
            right = build(draw(st.integers(1, max(1, budget - 1 - left.size))))
            return draw(binary_ops)(left, right)

        return build(draw(st.integers(1, max(1, max_nodes))))

    return tree()


def lassos(
    atoms: Sequence[str] = ("a", "b", "c"), max_prefix: int = 4, max_loop: int = 4
) -> st.SearchStrategy[Lasso]:
    """Random lasso words prefix·loop^ω whose letters are subsets of ``atoms``."""
    letter = st.frozensets(st.sampled_from(list(atoms))) if atoms else st.just(frozenset())
    return st.builds(
        Lasso,
        st.lists(letter, max_size=max_prefix).map(tuple),
        st.lists(letter, min_size=1, max_size=max(1, max_loop)).map(tuple),
    )


def all_lassos(atoms: Sequence[str], n: int) -> list[Lasso]:
    """Every lasso u·v^ω over subsets of ``atoms`` with |u| + |v| <= n (exhaustive checks)."""
    letters = [
        frozenset(c) for k in range(len(atoms) + 1) for c in itertools.combinations(atoms, k)
    ]
    return [
        Lasso(word[:cut], word[cut:])
        for total in range(1, n + 1)
        for word in itertools.product(letters, repeat=total)
        for cut in range(total)
    ]


AUTOMATON_ALPHABET = Alphabet.of(("a", "b"))
"""The alphabet of ``automata``: two propositions, four letters."""


@st.composite
def automata(draw: st.DrawFn) -> Automaton:
    """A random ε-free automaton over two propositions: up to 7 states, 1 or 2 accepting sets."""
    n = draw(st.integers(1, 7))
    state = st.integers(0, n - 1)
    edges = draw(st.lists(st.tuples(state, state, st.integers(1, 15)), max_size=3 * n))
    sets = draw(st.lists(st.frozensets(state), min_size=1, max_size=2))
    triples = [(s, d, AUTOMATON_ALPHABET.from_table(table)) for s, d, table in edges]
    return Automaton.build(AUTOMATON_ALPHABET, n, [0], triples, sets)
