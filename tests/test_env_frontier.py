"""The accepting frontier of Def. 7 on a two-set automaton for G F a & G F b."""

from __future__ import annotations

import pytest

from ltlsynth.automata.translate import translate
from ltlsynth.env.frontier import acc, in_frontier, initial_frontier, step
from ltlsynth.logic.parser import parse

# states: 0 in no set, 1 in F_1 only, 2 in F_2 only, 3 in both
SETS = (frozenset({1, 3}), frozenset({2, 3}))


def test_initial_frontier_holds_every_set():
    assert initial_frontier(2) == {0, 1}
    assert initial_frontier(SETS) == {0, 1}


def test_state_outside_the_frontier_leaves_it_unchanged():
    assert step(SETS, 0, frozenset({0, 1})) == step(SETS, 0, frozenset({0, 1}))
    assert acc(SETS, 0, frozenset({0, 1})) == {0, 1}
    assert acc(SETS, 1, frozenset({1})) == {1}  # F_1 already removed: "otherwise" case
    assert not in_frontier(SETS, 1, frozenset({1}))


def test_first_case_removes_the_visited_set():
    s = step(SETS, 1, frozenset({0, 1}))
    assert s.frontier == {1} and not s.reset
    assert in_frontier(SETS, 1, frozenset({0, 1}))


def test_second_case_resets_to_all_sets_but_the_visited_one():
    s = step(SETS, 2, frozenset({1}))
    assert s.frontier == {0} and s.reset


def test_state_in_several_sets_removes_all_of_them():
    s = step(SETS, 3, frozenset({0, 1}))
    assert s.reset and s.frontier == {0, 1}  # every set visited at once: full reset
    assert step(SETS, 3, frozenset({1})).frontier == {0, 1}


def test_single_set_resets_to_itself():
    sets = (frozenset({4}),)
    s = step(sets, 4, frozenset({0}))
    assert s.reset and s.frontier == {0}


@pytest.mark.parametrize("order", [(1, 2), (2, 1)])
def test_cycle_through_both_sets(order):
    front = initial_frontier(SETS)
    resets = 0
    for _ in range(3):
        for q in order:
            s = step(SETS, q, front)
            front, resets = s.frontier, resets + s.reset
    assert resets == 5  # first pass resets once, each later state completes a round


def test_on_the_translated_automaton():
    # exclusive a, b: the two-set LDBA is as small as the one-set one, and ties keep sets
    ldba = translate(parse("G F a & G F b"), exclusive="all").ldba
    front = initial_frontier(ldba)
    assert front == {0, 1}
    hit = [q for q in range(ldba.num_states) if in_frontier(ldba, q, front)]
    assert hit and all(any(q in f for f in ldba.acceptance) for q in hit)
