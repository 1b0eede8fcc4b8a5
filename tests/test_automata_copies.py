"""Dropping redundant language copies in Q_D (dcopies), joining ε-jumps (unions) and
splitting union successors of the initial state (splits)."""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlsynth.automata.analysis.graph import productive, reachable
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.dcopies import drop_copies
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.splits import split_unions
from ltlsynth.automata.translate import translate
from ltlsynth.automata.unions import join_jumps
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

AB = Alphabet.of(("a", "b"), frozenset())


def _lassos(aps: tuple[str, ...], n: int):
    letters = [frozenset(s) for r in range(len(aps) + 1) for s in itertools.combinations(aps, r)]
    for p in range(n):
        for loop in range(1, n - p + 1):
            for word in itertools.product(letters, repeat=p + loop):
                yield Lasso(tuple(word[:p]), tuple(word[p:]))


def _same_language(a: Automaton, b: Automaton, n: int = 5) -> None:
    for w in _lassos(a.alphabet.aps, n):
        assert accepts(a, w) == accepts(b, w), w


@st.composite
def _dbas(draw):
    """A deterministic automaton with 1 or 2 accepting sets: complete over {a} (where copies
    of one language are common), or partial over {a, b}."""
    alphabet = draw(st.sampled_from([Alphabet.of(("a",), frozenset()), AB]))
    n = draw(st.integers(2, 6))
    edges = []
    for q in range(n):
        for k in range(alphabet.size):
            low = 0 if alphabet.size == 2 else -1  # -1: no move (the implicit sink)
            d = draw(st.integers(low, n - 1))
            if d >= 0:
                edges.append((q, d, 1 << k))
    sets = [
        draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n))
        for _ in range(draw(st.integers(1, 2)))
    ]
    return Automaton.build(alphabet, n, [0], edges, sets)


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(_dbas())
def test_dropping_copies_keeps_the_language(dba):
    if productive(dba) != frozenset(range(dba.num_states)) or reachable(dba) != productive(dba):
        return
    dropped = drop_copies(dba, frozenset(), list(range(dba.num_states)))
    if dropped is None:
        return
    smaller, q_n, keys = dropped
    assert not q_n and smaller.num_states < dba.num_states
    assert smaller.is_deterministic
    assert len(keys) == smaller.num_states
    _same_language(dba, smaller, 6 if dba.alphabet.size == 2 else 4)


def test_two_copies_of_gfa_are_both_needed():
    a, na = 0b10, 0b01
    al = Alphabet.of(("a",), frozenset())
    dba = Automaton.build(al, 2, [0], [(0, 1, a), (0, 0, na), (1, 1, a), (1, 0, na)], [[1]])
    assert drop_copies(dba, frozenset(), [0, 1]) is None


def test_a_third_copy_of_gfa_goes():
    # 1 and 2 are both "just saw a" (accepting); 0 moves to 1, 1 to 2, 2 to 1 on a
    a, na = 0b10, 0b01
    al = Alphabet.of(("a",), frozenset())
    edges = [(0, 1, a), (0, 0, na), (1, 2, a), (1, 0, na), (2, 1, a), (2, 0, na)]
    dba = Automaton.build(al, 3, [0], edges, [[1, 2]])
    smaller, _, _ = drop_copies(dba, frozenset(), [0, 1, 2])
    assert smaller.num_states == 2
    _same_language(dba, smaller)


def test_the_response_chain_keeps_one_spare_copy():
    # four languages and the sink; the breakpoint DBA has two copies of each (9 states)
    text = "G(p1 -> (p1 U (p2 & (p2 U p3))))"
    t = translate(parse(text))
    assert t.ldba.num_states == 6 and t.ldba.automaton.is_deterministic
    f = parse(text)
    for w in _lassos(("p1", "p2", "p3"), 3):
        assert accepts(t.ldba.automaton, w) == satisfies(f, w), w


# ---------------------------------------------------------------- unions.join_jumps
@st.composite
def _ldbas(draw):
    """Q_N = {0} (a loop on some letters) jumping into a random deterministic part."""
    n = draw(st.integers(3, 6))
    edges = [(0, 0, draw(st.integers(0, AB.true)))]
    for q in range(1, n):
        for k in range(AB.size):
            d = draw(st.integers(0, n - 1))
            if d >= 1 and draw(st.booleans()):
                edges.append((q, d, 1 << k))
    targets = draw(st.lists(st.integers(1, n - 1), min_size=2, max_size=n - 1, unique=True))
    accepting = draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=n - 1))
    return Automaton.build(AB, n, [0], edges, [accepting], [(0, t) for t in targets])


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(_ldbas())
def test_joining_jumps_keeps_the_language(ldba):
    joined = join_jumps(ldba, frozenset((0,)), list(range(ldba.num_states)))
    if joined is None:
        return
    aut, q_n, keys = joined
    assert q_n == frozenset((0,)) and len(keys) == aut.num_states
    assert len(aut.epsilon) < len(ldba.epsilon)
    for q in range(1, aut.num_states):  # the new part stays deterministic
        guards = [e.guard for e in aut.out(q)]
        assert all(not g & h for g, h in itertools.combinations(guards, 2))
    _same_language(ldba, aut, 4)


def test_one_jump_serves_branches_told_apart_by_the_next_letter():
    # after c the learner used to guess "a next" or "b next"; now one jump serves both
    text = (
        "(!d U (d & X((a | b) & XGc))) & F(c & ((Xa & G(d -> Xa)) | (Xb & G(d -> Xb))) & XXc)"
        " & G(!(a & b) & !(a & c) & !(a & d) & !(b & c) & !(b & d) & !(c & d))"
    )
    t = translate(parse(text))
    assert t.ldba.num_states == 11 and len(t.ldba.automaton.epsilon) == 1  # was 12, 2 jumps
    f = parse(text)
    letters = [frozenset(), *(frozenset({x}) for x in "abcd")]
    for n in range(1, 5):
        for word in itertools.product(letters, repeat=n):
            for p in range(n):
                w = Lasso(word[:p], word[p:])
                assert accepts(t.ldba.automaton, w) == satisfies(f, w), w


# ---------------------------------------------------------------- splits.split_unions
@st.composite
def _fresh_start_dbas(draw):
    """A complete DBA over {a} or {a, b} whose initial state 0 has no incoming edge."""
    alphabet = draw(st.sampled_from([Alphabet.of(("a",), frozenset()), AB]))
    n = draw(st.integers(3, 6))
    edges = []
    for q in range(n):
        for k in range(alphabet.size):
            edges.append((q, draw(st.integers(1, n - 1)), 1 << k))
    sets = [draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=n - 1))]
    return Automaton.build(alphabet, n, [0], edges, sets)


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(_fresh_start_dbas())
def test_splitting_union_successors_keeps_the_language(dba):
    split = split_unions(dba, frozenset(), list(range(dba.num_states)))
    if split is None:
        return
    aut, q_n, _ = split
    assert q_n == frozenset((0,)) and aut.epsilon and all(s == 0 for s, _ in aut.epsilon)
    assert all(0 not in f for f in aut.acceptance)
    _same_language(dba, aut, 6 if dba.alphabet.size == 2 else 4)


def _agrees_exhaustively(text: str, t, n: int = 4) -> None:
    f = parse(text)
    for w in _lassos(tuple(sorted(f.atoms)), n):
        assert accepts(t.ldba.automaton, w) == satisfies(f, w), w


def test_initial_union_successors_become_jumps():
    # a & !b leads to G !a | G(a & !b): move to one part, jump to a state holding the other
    text = "G(!a <-> Fb) W !FXa"
    t = translate(parse(text))
    assert t.ldba.num_states == 6 and len(t.ldba.automaton.epsilon) == 1  # the DBA has 7
    _agrees_exhaustively(text, t, 5)
    text = "(!b W Gc) xor (c xor Gc)"
    t = translate(parse(text))
    assert t.ldba.num_states == 7  # the DBA has 8
    _agrees_exhaustively(text, t, 5)
