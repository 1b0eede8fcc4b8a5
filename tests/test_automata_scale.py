"""What the 1,000-term U chain needs (issue 16): BDD operations deeper than Python's recursion
limit, a reduced size known without reducing, determinism remembered by the reductions, and
the shortcuts that keep 500,000 edges cheap (each checked against its definition or against
the longer way it replaces)."""

from __future__ import annotations

import dataclasses
import gc
import itertools
from fractions import Fraction
from unittest import mock

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import automata, formulas

from ltlsynth.automata import translate as translate_module
from ltlsynth.automata.analysis.limit_determinism import sink_components
from ltlsynth.automata.analysis.scc import strong_components
from ltlsynth.automata.gba_to_ldba.semideterminize import semi_determinize
from ltlsynth.automata.ltl_to_gba import reduce as reduce_module
from ltlsynth.automata.ltl_to_gba.reduce import reduce, settled_states, simulation_reduce
from ltlsynth.automata.ltl_to_gba.tableau import Expander, tableau
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.bdd import FALSE, TRUE, Manager
from ltlsynth.automata.translate import translate
from ltlsynth.errors import AutomatonError, TooManyStatesError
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
        assert m.evaluate(m.diff(u, w), values) == (a and not b)
        for v in range(4):
            fixed = {**values, v: bits[0]}
            assert m.evaluate(m.cofactor(u, v, bits[0]), values) == m.evaluate(u, fixed)
    together = [dict(enumerate(b)) for b in itertools.product((False, True), repeat=4)]
    assert m.meets(u, w) == any(m.evaluate(u, x) and m.evaluate(w, x) for x in together)
    assert m.density(u) == Fraction(sum(m.evaluate(u, x) for x in together), 16)
    if m.implies(u, w):  # the necessary condition that direct simulation tests first
        assert m.density(u) <= m.density(w)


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


@st.composite
def graphs(draw: st.DrawFn) -> list[list[int]]:
    """A random directed graph on up to 9 nodes, as adjacency lists."""
    n = draw(st.integers(1, 9))
    return [sorted(draw(st.sets(st.integers(0, n - 1), max_size=3))) for _ in range(n)]


@settings(max_examples=200, deadline=None)
@given(graphs())
def test_strong_components_are_networkx_s_in_reverse_topological_order(succ) -> None:
    g = nx.DiGraph()
    g.add_nodes_from(range(len(succ)))
    g.add_edges_from((q, d) for q, ds in enumerate(succ) for d in ds)
    found = strong_components(range(len(succ)), succ.__getitem__)
    assert {frozenset(c) for c in found} == {
        frozenset(c) for c in nx.strongly_connected_components(g)
    }
    place = {q: i for i, comp in enumerate(found) for q in comp}
    assert all(place[d] <= place[q] for q, ds in enumerate(succ) for d in ds)  # successors first


def _sinks_by_condensation(aut: Automaton) -> frozenset[int]:
    """``sink_components`` as it was defined on networkx's condensation."""
    g = nx.DiGraph()
    g.add_nodes_from(range(aut.num_states))
    g.add_edges_from((e.src, e.dst) for e in aut.edges)
    g.add_edges_from(aut.epsilon)
    cond = nx.condensation(g)
    result: set[int] = set()
    for c in cond.nodes:
        members = frozenset(cond.nodes[c]["members"])
        inside = any(e.dst in members for q in members for e in aut.out(q))
        if not cond.out_degree(c) and not (inside and all(members & f for f in aut.acceptance)):
            result |= members
    return frozenset(result)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata(), st.randoms(use_true_random=False))
def test_sink_components_as_on_the_condensation(aut, rng) -> None:
    jumps = [(rng.randrange(aut.num_states), rng.randrange(aut.num_states)) for _ in range(2)]
    with_jumps = Automaton.build(
        aut.alphabet, aut.num_states, aut.initial, aut.edges, aut.acceptance, jumps
    )
    for a in (aut, with_jumps):
        assert sink_components(a) == _sinks_by_condensation(a)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata(), st.randoms(use_true_random=False))
def test_restricted_is_the_rebuilt_automaton(aut, rng) -> None:
    keep = rng.sample(range(aut.num_states), rng.randint(1, aut.num_states))
    new = {q: i for i, q in enumerate(keep)}
    names = [f"q{q}" for q in range(aut.num_states)]
    rebuilt = (
        Automaton.build(
            aut.alphabet,
            len(keep),
            [new[q] for q in aut.initial if q in new],
            [(new[s], new[d], g) for s, d, g in aut.edges if s in new and d in new],
            [[new[q] for q in f if q in new] for f in aut.acceptance],
            names=[names[q] for q in keep],
        )
        if set(aut.initial) & set(keep)
        else None
    )
    if rebuilt is None:
        return  # no initial state left: not an automaton
    for q in range(aut.num_states):  # remembered, and carried where every state is kept
        aut.domain(q)
    restricted = aut.restricted(keep, names)
    assert restricted == rebuilt and restricted.out(0) == rebuilt.out(0)
    assert all(restricted.domain(q) == rebuilt.domain(q) for q in range(len(keep)))
    _remembered_is_right(
        dataclasses.replace(aut).remember_deterministic(aut.is_deterministic).restricted(keep)
    )


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata(), st.randoms(use_true_random=False))
def test_edges_are_held_in_one_order_and_acceptance_changes_alone(aut, rng) -> None:
    shuffled = list(aut.edges)
    rng.shuffle(shuffled)
    again = dataclasses.replace(aut, edges=tuple(shuffled))
    assert again == aut and again.edges == aut.edges
    sets = [frozenset(range(aut.num_states))]
    assert aut.with_acceptance(sets) == dataclasses.replace(aut, acceptance=tuple(sets))


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(formulas(ATOMS, 14))
def test_covers_of_one_formula_are_those_of_the_product(f) -> None:
    alphabet = Alphabet.of(ATOMS, frozenset())
    f = to_nnf(f, fold_constants=True)
    ex = Expander(alphabet)
    longer = ex.subsume(ex.product([(alphabet.true, frozenset(), frozenset())], ex.expand(f)))
    assert ex.covers_of(frozenset((f,))) == longer


@pytest.mark.parametrize("enabled", [True, False])
def test_translation_pauses_the_cyclic_collector_and_restores_it(enabled: bool) -> None:
    before = gc.isenabled()
    try:
        (gc.enable if enabled else gc.disable)()
        translate(parse("a U b"))
        assert gc.isenabled() is enabled
        with pytest.raises(TooManyStatesError):
            translate(parse(" & ".join(f"F(a{i} & X b{i})" for i in range(6))), max_states=3)
        assert gc.isenabled() is enabled
    finally:
        (gc.enable if before else gc.disable)()


def test_semi_determinize_refuses_an_automaton_with_jumps() -> None:
    alphabet = Alphabet.of(("a",))
    edges = [(0, 0, alphabet.true), (1, 1, alphabet.ap("a"))]
    ldba = Automaton.build(alphabet, 2, [0], edges, [[1]], epsilon=[(0, 1)])  # F G a
    with pytest.raises(AutomatonError, match="without ε-edges"):
        semi_determinize(ldba, 100)


def test_a_dba_accepting_by_reaching_true_gets_no_degeneralized_tableau() -> None:
    # the U chain's tableau reduces to such a DBA: its counter tableau (twice the states,
    # twice the edges) could only give another; G F a & G F b still gets both
    with mock.patch.object(
        translate_module, "_optional_tableau", wraps=translate_module._optional_tableau
    ) as tried:
        translate(parse(" U ".join(f"p{i}" for i in range(20))))
        assert tried.call_count == 0
        translate(parse("G F a & G F b"))
        assert tried.call_count == 2


def test_a_raw_ldba_is_bounded_by_the_best_one_so_far() -> None:
    # G(a xor b -> FFGc -> …): three tableau GBAs; once the smallest has its LDBA, the
    # others' raw LDBAs may have at most RAW_FACTOR times its states (plus 16)
    limits: list[int] = []  # the bound each tableau candidate's LDBA was asked under
    sizes: list[int] = []
    real = translate_module.to_ldba

    def recorded(gba: Automaton, **options: object) -> object:
        if "negation" in options and not options.get("quick"):  # a tableau candidate's
            limits.append(options["max_states"])  # type: ignore[arg-type]
            ldba = real(gba, **options)
            sizes.append(ldba.num_states)
            return ldba
        return real(gba, **options)

    text = "G(a xor b -> FFGc -> !FGc U (e U f | !FGc & !g & X(!FGc U Fj)))"
    with mock.patch.object(translate_module, "to_ldba", side_effect=recorded):
        best = translate(parse(text))
    assert best.ldba.num_states == 9
    assert len(limits) == 2 and limits[0] >= 10_000  # the second one passed its bound
    assert limits[1] == translate_module.RAW_FACTOR * sizes[0] + 16


def test_what_a_translation_leaves_is_old_and_a_callers_frozen_objects_stay_frozen() -> None:
    """After a translation its objects are in the oldest generation (young collections do
    not walk them) and nothing is left frozen; objects the caller froze stay frozen."""
    translate(parse("p0 U p1 U p2 U p3"))
    assert gc.get_freeze_count() == 0
    assert gc.get_count()[0] < 100  # the young generation was emptied, not walked
    mine = [object() for _ in range(10)]
    gc.freeze()
    frozen = gc.get_freeze_count()
    try:
        translate(parse("p4 U p5 U p6"))
        # not released by the translation (unfreezing empties it; some frozen objects may
        # be freed meanwhile)
        assert gc.get_freeze_count() > frozen // 2
    finally:
        gc.unfreeze()
    assert mine
