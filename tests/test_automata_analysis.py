"""Exact lasso acceptance, limit-determinism with reasons, sink components."""

from __future__ import annotations

from ltlsynth.automata.analysis.graph import accepting_sccs, productive
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic, sink_components
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.logic.semantics import Lasso

AL = Alphabet.of(["a", "b"])
A, B, T = AL.ap("a"), AL.ap("b"), AL.true


def test_gf_a_by_hand():
    # 0 -a-> 1, 0 -!a-> 0, 1 -a-> 1, 1 -!a-> 0; F = {1}
    aut = Automaton.build(
        AL, 2, [0], [(0, 1, A), (0, 0, AL.negate(A)), (1, 1, A), (1, 0, AL.negate(A))], [[1]]
    )
    assert accepts(aut, Lasso.of([], [["a"], []]))
    assert accepts(aut, Lasso.of([[], [], []], [["a", "b"]]))
    assert not accepts(aut, Lasso.of([["a"], ["a"]], [["b"]]))


def test_generalized_needs_every_set():
    # one state per letter class; F1 = states after a, F2 = states after b
    edges = [(q, 1, A & AL.negate(B)) for q in range(3)] + [(q, 2, B) for q in range(3)]
    edges += [(q, 0, AL.negate(A | B)) for q in range(3)]
    aut = Automaton.build(AL, 3, [0], edges, [[1], [2]])
    assert accepts(aut, Lasso.of([], [["a"], ["b"]]))
    assert not accepts(aut, Lasso.of([["b"]], [["a"]]))


def test_epsilon_edges_read_no_letter():
    # 0 loops on anything and may jump to 1, which loops on a (F G a)
    aut = Automaton.build(AL, 2, [0], [(0, 0, T), (1, 1, A)], [[1]], epsilon=[(0, 1)])
    assert accepts(aut, Lasso.of([[], ["b"]], [["a"]]))
    assert not accepts(aut, Lasso.of([], [["a"], []]))


def test_epsilon_cycles_do_not_count_as_runs():
    aut = Automaton.build(AL, 2, [0], [], [[0, 1]], epsilon=[(0, 1), (1, 0)])
    assert not accepts(aut, Lasso.of([], [[]]))


def test_no_accepting_sets_accepts_every_infinite_run():
    aut = Automaton.build(AL, 1, [0], [(0, 0, A)], [])
    assert accepts(aut, Lasso.of([], [["a"]]))
    assert not accepts(aut, Lasso.of([], [["b"]]))


def test_limit_determinism_partition_and_reason():
    fga = Automaton.build(AL, 2, [0], [(0, 0, T), (0, 1, A), (1, 1, A)], [[1]])
    ld = is_limit_deterministic(fga)
    assert ld and ld.q_n == {0} and ld.q_d == {1} and not ld.complete
    bad = Automaton.build(AL, 2, [0], [(0, 0, T), (0, 1, A), (1, 1, A), (1, 0, A)], [[1]])
    ld = is_limit_deterministic(bad)
    assert not ld
    assert (
        ld.reason
        == "accepting state 1 (in F1) has two successors on the letters of a (state 0 and state 1)"
    )


def test_sinks_are_bottom_components_without_acceptance():
    # 0 waits for a (-> 1 accepting loop); b leads to 2, a rejecting trap
    aut = Automaton.build(
        AL,
        3,
        [0],
        [(0, 0, AL.negate(A | B)), (0, 1, A), (0, 2, B & AL.negate(A)), (1, 1, T), (2, 2, T)],
        [[1]],
    )
    assert sink_components(aut) == {2}  # 0 is a non-accepting SCC, but it can be left
    assert accepting_sccs(aut) == [frozenset({1})]
    assert productive(aut) == {0, 1}


def test_deterministic_inclusions_and_intersection_emptiness():
    from ltlsynth.automata.analysis.language import deterministic_inclusions, intersection_empty

    # 0: G F a (with 1), 2: true, 3: G a; all deterministic
    na = AL.negate(A)
    aut = Automaton.build(
        AL,
        4,
        [0],
        [(0, 1, A), (0, 0, na), (1, 1, A), (1, 0, na), (2, 2, T), (3, 3, A)],
        [[1, 2, 3]],
    )
    incl = deterministic_inclusions(aut, frozenset(range(4)))
    assert incl[3] == {0, 1, 2, 3}  # G a is included in G F a and in true
    assert incl[0] == {0, 1, 2}  # G F a is in true, not in G a
    assert incl[2] == {2}
    # F G !a (nondeterministic) never meets G F a, but meets true
    fg = Automaton.build(AL, 2, [0], [(0, 0, T), (0, 1, na), (1, 1, na)], [[1]])
    assert intersection_empty(fg, aut)
    true = Automaton.build(AL, 1, [0], [(0, 0, T)], [[0]])
    assert not intersection_empty(fg, true)
    # ε-edges move the first automaton alone
    jump = Automaton.build(AL, 2, [0], [(1, 1, na)], [[1]], epsilon=[(0, 1)])
    assert not intersection_empty(jump, true)
    assert intersection_empty(jump, aut)
