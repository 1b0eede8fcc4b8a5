"""The automaton model (``model.automaton``): what its constructor refuses, and its fast paths
(merging in ``build``, renumbering in ``restricted``, ``letters_into``, ``bfs_order``) against
plain definitions on small random automata."""

from __future__ import annotations

import functools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import AUTOMATON_ALPHABET as ALPHABET
from strategies import automata

from ltlsynth.automata.analysis.graph import bfs_order
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton, Edge
from ltlsynth.errors import AutomatonError

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
A, B = ALPHABET.ap("a"), ALPHABET.ap("b")


def _make(**changes) -> Automaton:
    """A valid two-state automaton with some of its parts replaced."""
    parts = {
        "alphabet": ALPHABET,
        "num_states": 2,
        "initial": frozenset({0}),
        "edges": (Edge(0, 1, A), Edge(1, 1, ALPHABET.true)),
        "acceptance": (frozenset({1}),),
    }
    return Automaton(**{**parts, **changes})


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"initial": frozenset()}, "at least one initial state"),
        ({"initial": frozenset({2})}, "state 2 out of range 0..1"),
        ({"edges": ((0, 3, A),)}, "state 3 out of range 0..1"),
        ({"edges": ((-1, 0, A),)}, "state -1 out of range 0..1"),
        ({"acceptance": (frozenset({5}),)}, "state 5 out of range 0..1"),
        ({"epsilon": ((0, 4),)}, "state 4 out of range 0..1"),
        ({"names": ("only one",)}, "1 state names for 2 states"),
        ({"edges": ((0, 1, A), (0, 1, B))}, "share a (source, target) pair"),
        ({"edges": ((0, 1, A - A),)}, "an edge with an unsatisfiable guard"),
        ({"edges": ((0, 1, Alphabet.of(("c",)).true),)}, "an edge guard over another alphabet"),
    ],
)
def test_the_constructor_refuses_a_broken_automaton(changes, message):
    with pytest.raises(AutomatonError, match=message.replace("(", r"\(").replace(")", r"\)")):
        _make(**changes)


def test_build_merges_parallel_edges_drops_empty_ones_and_still_checks_the_rest():
    aut = Automaton.build(ALPHABET, 2, [0], [(0, 1, A), (0, 1, B), (1, 0, A - A)], [[1]])
    assert aut.edges == ((0, 1, A | B),)
    with pytest.raises(AutomatonError, match="state 2 out of range"):
        Automaton.build(ALPHABET, 2, [0], [(0, 2, A)], [[1]])
    with pytest.raises(AutomatonError, match="another alphabet"):
        Automaton.build(ALPHABET, 2, [0], [(0, 1, Alphabet.of(("c",)).true)], [[1]])


@SETTINGS
@given(st.data())
def test_build_is_the_union_of_the_guards_of_each_pair(data):
    n = data.draw(st.integers(1, 5))
    state = st.integers(0, n - 1)
    triples = data.draw(st.lists(st.tuples(state, state, st.integers(0, 15)), max_size=12))
    aut = Automaton.build(
        ALPHABET, n, [0], [(s, d, ALPHABET.from_table(t)) for s, d, t in triples], []
    )
    union: dict[tuple[int, int], int] = {}
    for s, d, t in triples:
        union[s, d] = union.get((s, d), 0) | t
    want = sorted((s, d, ALPHABET.from_table(t)) for (s, d), t in union.items() if t)
    assert list(aut.edges) == want
    for q in range(n):
        assert aut.out(q) == tuple(e for e in want if e[0] == q)


@SETTINGS
@given(automata(), st.data())
def test_restricted_renumbers_the_kept_states_edges_and_sets(aut, data):
    n = aut.num_states
    keep = data.draw(st.permutations(range(n)))[: data.draw(st.integers(1, n))]
    new = {q: i for i, q in enumerate(keep)}
    if not any(q in new for q in aut.initial):
        return
    sub = aut.restricted(keep)
    assert sub.num_states == len(keep)
    assert sub.initial == frozenset(new[q] for q in aut.initial if q in new)
    want = sorted((new[s], new[d], g) for s, d, g in aut.edges if s in new and d in new)
    assert list(sub.edges) == want
    assert sub.acceptance == tuple(frozenset(new[q] for q in f if q in new) for f in aut.acceptance)
    edges = tuple(Edge(*e) for e in want)
    assert sub == Automaton(ALPHABET, len(keep), sub.initial, edges, sub.acceptance)


def test_restricted_to_every_state_in_order_only_renames():
    aut = _make(names=("start", "done"))
    aut.domain(0)
    same = aut.restricted([0, 1], names=())
    assert same.names == () and same.edges == aut.edges and same.out(1) == aut.out(1)
    assert same._domains() == aut._domains() and same._domains() is not aut._domains()


THREE = Alphabet.of(("a", "b", "c"))


@st.composite
def _deterministic(draw: st.DrawFn) -> Automaton:
    """A random deterministic automaton over three propositions: each state sends each of
    the eight letters to a random state, or nowhere."""
    n = draw(st.integers(1, 6))
    edges = [
        (q, d, THREE.letter(k))
        for q in range(n)
        for k, d in enumerate(draw(st.lists(st.integers(-1, n - 1), min_size=8, max_size=8)))
        if d >= 0
    ]
    return Automaton.build(THREE, n, [0], edges, [[0]])


@SETTINGS
@given(st.one_of(automata(), _deterministic()))
def test_deterministic_means_at_most_one_move_per_letter(aut: Automaton) -> None:
    """``is_deterministic`` (densities against the domain) against its definition, letter
    by letter."""
    letters = range(aut.alphabet.size)
    one_move = all(len(aut.successors(q, k)) <= 1 for q in range(aut.num_states) for k in letters)
    assert aut.is_deterministic == (len(aut.initial) == 1 and not aut.epsilon and one_move)


@SETTINGS
@given(st.one_of(automata(), _deterministic()), st.data())
def test_letters_into_a_class_are_the_union_of_the_moves_into_it(aut, data):
    # once determinism is known, the class with the most moves is taken from the domain
    assert aut.is_deterministic in (True, False)
    classes = st.integers(0, data.draw(st.integers(0, 2)))
    block = data.draw(st.lists(classes, min_size=aut.num_states, max_size=aut.num_states))
    for q in range(aut.num_states):
        into: dict[int, list] = {}
        for e in aut.out(q):
            into.setdefault(block[e.dst], []).append(e.guard)
        want = {b: functools.reduce(lambda x, y: x | y, gs).node for b, gs in into.items()}
        assert aut.letters_into(q, block) == want


@SETTINGS
@given(automata())
def test_bfs_order_takes_each_state_s_edges_by_lowest_letter_then_target(aut):
    order, seen, todo = [], set(aut.initial), sorted(aut.initial)
    while todo:
        q = todo.pop(0)
        order.append(q)
        for e in sorted(aut.out(q), key=lambda e: (e.guard.lowest(), e.dst)):
            if e.dst not in seen:
                seen.add(e.dst)
                todo.append(e.dst)
    assert bfs_order(aut) == order


def test_a_renumbering_without_the_initial_state_is_refused():
    with pytest.raises(AutomatonError, match="at least one initial state"):
        _make().restricted([1])
