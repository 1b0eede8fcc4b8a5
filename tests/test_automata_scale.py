"""What the 1,000-term U chain needs (issue 16): BDD operations deeper than Python's recursion
limit, a reduced size known without reducing, and determinism remembered by the reductions
(each checked against its definition)."""

from __future__ import annotations

import dataclasses
import itertools
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import formulas
from test_automata_direct_simulation import automata

from ltlsynth.automata.ltl_to_gba import reduce as reduce_module
from ltlsynth.automata.ltl_to_gba.reduce import reduce, settled_states, simulation_reduce
from ltlsynth.automata.ltl_to_gba.tableau import tableau
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.bdd import FALSE, TRUE, Manager
from ltlsynth.automata.translate import translate
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse

ATOMS = ("a", "b", "c")


def test_bdd_operations_deeper_than_the_recursion_limit() -> None:
    m, n = Manager(), 3000
    any_of = others = FALSE
    for v in reversed(range(n)):  # x0 | x1 | ... | x2999: a chain 3,000 nodes deep
        any_of = m.disj(m.variable(v), any_of)
        others = FALSE if v == n - 1 else m.disj(m.variable(v), others)
    none_of = m.neg(any_of)
    assert m.conj(any_of, none_of) == FALSE and m.disj(any_of, none_of) == TRUE
    last = m.variable(n - 1)
    only_last = m.conj(last, m.neg(others))  # x2999 and no other variable
    assert m.meets(any_of, last) and not m.meets(none_of, last)
    assert m.xor(any_of, none_of) == TRUE and m.cofactor(any_of, n - 1, False) == others
    assert m.evaluate(only_last, {v: v == n - 1 for v in range(n)})
    assert not m.evaluate(only_last, {v: v in (0, n - 1) for v in range(n)})


def _cases(draw: st.DrawFn, m: Manager, depth: int) -> int:
    """A random function of variables 0..3, built by the operations under test."""
    if depth == 0 or draw(st.booleans()):
        v = m.variable(draw(st.integers(0, 3)))
        return m.neg(v) if draw(st.booleans()) else v
    op = draw(st.sampled_from(["and", "or", "not"]))
    u = _cases(draw, m, depth - 1)
    if op == "not":
        return m.neg(u)
    w = _cases(draw, m, depth - 1)
    return m.conj(u, w) if op == "and" else m.disj(u, w)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_bdd_operations_agree_with_the_truth_tables(data: st.DataObject) -> None:
    m = Manager()
    u = _cases(data.draw, m, 4)
    w = _cases(data.draw, m, 4)
    for bits in itertools.product((False, True), repeat=4):
        values = dict(enumerate(bits))
        a, b = m.evaluate(u, values), m.evaluate(w, values)
        assert m.evaluate(m.conj(u, w), values) == (a and b)
        assert m.evaluate(m.disj(u, w), values) == (a or b)
        assert m.evaluate(m.neg(u), values) == (not a)
        assert m.evaluate(m.xor(u, w), values) == (a != b)
        for v in range(4):
            fixed = {**values, v: bits[0]}
            assert m.evaluate(m.cofactor(u, v, bits[0]), values) == m.evaluate(u, fixed)
    together = [dict(enumerate(b)) for b in itertools.product((False, True), repeat=4)]
    assert m.meets(u, w) == any(m.evaluate(u, x) and m.evaluate(w, x) for x in together)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata(), st.booleans(), st.integers(0, 4))
def test_settled_states_is_the_reduced_size_when_known(aut, simulation, limit) -> None:
    with mock.patch.object(reduce_module, "SIMULATION_LIMIT", limit):
        known = settled_states(aut, simulation=simulation)
        reduced = reduce(aut, simulation=simulation)
    assert known is None or known == reduced.num_states
    if not simulation:
        assert known is not None


def _remembered_is_right(aut: Automaton) -> None:
    known = aut.known_deterministic()
    assert known is None or known == dataclasses.replace(aut).is_deterministic


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_remembered_determinism_of_random_reductions(aut) -> None:
    _remembered_is_right(simulation_reduce(aut))
    _remembered_is_right(reduce(aut))


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(formulas(ATOMS, 12))
def test_remembered_determinism_of_reduced_tableaux(f) -> None:
    alphabet = Alphabet.of(ATOMS, frozenset())
    raw = tableau(to_nnf(f, fold_constants=True), alphabet)
    _remembered_is_right(simulation_reduce(raw))
    _remembered_is_right(reduce(raw))


def test_a_chain_of_simulated_targets_is_known_deterministic() -> None:
    tr = translate(parse(" U ".join(f"p{i}" for i in range(30))))
    assert tr.gba.known_deterministic() is True and dataclasses.replace(tr.gba).is_deterministic
    assert tr.ldba.num_states == 31


@pytest.mark.slow
def test_thousand_term_u_chain_compiles() -> None:
    tr = translate(parse(" U ".join(f"p{i}" for i in range(1000))))
    assert tr.ldba.num_states == 1001
