"""Exact product checks (analysis.language) and letter classes (gba_to_ldba.subsets) against
their definitions on small random automata."""

from __future__ import annotations

import dataclasses

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import AUTOMATON_ALPHABET as ALPHABET
from strategies import all_lassos, automata

from ltlsynth.automata.analysis.language import (
    Product,
    deterministic_inclusions,
    intersection_empty,
)
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.gba_to_ldba.passes.redirect_jumps import _with_jumps
from ltlsynth.automata.gba_to_ldba.subsets import letter_classes
from ltlsynth.automata.model.automaton import Automaton

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))


@SETTINGS
@given(automata(), automata(), st.data())
def test_a_product_answers_each_jump_set_as_a_fresh_emptiness_check(a, b, data):
    product = Product(a, b)
    pairs = st.tuples(st.integers(0, a.num_states - 1), st.integers(0, a.num_states - 1))
    for _ in range(3):  # one product, several jump sets: its remembered moves are shared
        jumps = sorted(set(data.draw(st.lists(pairs, max_size=4))))
        trial = {s: {d for s2, d in jumps if s2 == s} for s in range(a.num_states)}
        assert product.empty(jumps) == intersection_empty(_with_jumps(a, trial), b)


@st.composite
def deterministic_automata(draw: st.DrawFn) -> Automaton:
    """A random deterministic automaton: each state moves on each letter to at most one state."""
    n = draw(st.integers(1, 5))
    edges = [
        (q, d, ALPHABET.letter(a))
        for q in range(n)
        for a in range(ALPHABET.size)
        if (d := draw(st.none() | st.integers(0, n - 1))) is not None
    ]
    sets = draw(st.lists(st.frozensets(st.integers(0, n - 1)), min_size=1, max_size=2))
    return Automaton.build(ALPHABET, n, [0], edges, sets)


LASSOS = all_lassos(list(ALPHABET.aps), 3)


@SETTINGS
@given(deterministic_automata())
def test_deterministic_inclusions_agree_with_every_short_lasso(aut):
    # every short lasso accepted from t is accepted from each d the check says includes it
    det = frozenset(range(aut.num_states))
    incl = deterministic_inclusions(aut, det)
    starts = {q: dataclasses.replace(aut, initial=frozenset({q})) for q in det}
    for t in det:
        accepted = [w for w in LASSOS if accepts(starts[t], w)]
        for d in incl[t]:
            assert all(accepts(starts[d], w) for w in accepted)
        assert t in incl[t]


@SETTINGS
@given(automata(), st.data())
def test_letter_classes_split_the_letters_by_each_group_s_successors(aut, data):
    state = st.integers(0, aut.num_states - 1)
    groups = data.draw(st.lists(st.frozensets(state), min_size=1, max_size=2))
    classes = letter_classes(aut, groups)
    seen = set()
    for guard, targets in classes:
        for letter in ALPHABET.letters_in(guard):
            assert letter not in seen
            seen.add(letter)
            for group, reached in zip(groups, targets, strict=True):
                assert reached == {d for q in group for d in aut.successors(q, letter)}
    assert seen == set(range(ALPHABET.size))
    assert len({t for _, t in classes}) == len(classes)  # one class per successor tuple
    assert letter_classes(aut, groups) is classes  # remembered: the automaton never changes
