"""Passes of the LDBA pipeline: dropping redundant language copies in Q_D (drop_copies),
joining ε-jumps (join_jumps) and splitting union successors of the initial state
(split_unions)."""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlsynth.automata.analysis.graph import productive, reachable
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.passes.drop_copies import (
    _bad_sccs,
    _flips,
    _pair_graph,
    _self_loop,
    drop_copies,
)
from ltlsynth.automata.gba_to_ldba.passes.join_jumps import join_jumps
from ltlsynth.automata.gba_to_ldba.passes.split_unions import split_unions
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.translate import translate
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

AB = Alphabet.of(("a", "b"), frozenset())


def _part(aut: Automaton, q_n: frozenset[int] = frozenset()) -> PartialLDBA:
    """``aut`` as the LDBA under construction, each state named by its number."""
    return PartialLDBA(aut, q_n, tuple(range(aut.num_states)))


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
                edges.append((q, d, alphabet.letter(k)))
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
    start = _part(dba)
    dropped = drop_copies(start)
    if dropped is start:
        return
    smaller, q_n, keys = dropped.automaton, dropped.q_n, dropped.names
    assert not q_n and smaller.num_states < dba.num_states
    assert smaller.is_deterministic
    assert len(keys) == smaller.num_states
    _same_language(dba, smaller, 6 if dba.alphabet.size == 2 else 4)


def test_two_copies_of_gfa_are_both_needed():
    al = Alphabet.of(("a",), frozenset())
    a, na = al.ap("a"), al.negate(al.ap("a"))
    dba = Automaton.build(al, 2, [0], [(0, 1, a), (0, 0, na), (1, 1, a), (1, 0, na)], [[1]])
    start = _part(dba)
    assert drop_copies(start) is start


def test_a_third_copy_of_gfa_goes():
    # 1 and 2 are both "just saw a" (accepting); 0 moves to 1, 1 to 2, 2 to 1 on a
    al = Alphabet.of(("a",), frozenset())
    a, na = al.ap("a"), al.negate(al.ap("a"))
    edges = [(0, 1, a), (0, 0, na), (1, 2, a), (1, 0, na), (2, 1, a), (2, 0, na)]
    dba = Automaton.build(al, 3, [0], edges, [[1, 2]])
    smaller = drop_copies(_part(dba)).automaton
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


# ---------------------------------------------------------------- join_jumps
@st.composite
def _ldbas(draw):
    """Q_N = {0} (a loop on some letters) jumping into a random deterministic part."""
    n = draw(st.integers(3, 6))
    edges = [(0, 0, AB.from_table(draw(st.integers(0, (1 << AB.size) - 1))))]
    for q in range(1, n):
        for k in range(AB.size):
            d = draw(st.integers(0, n - 1))
            if d >= 1 and draw(st.booleans()):
                edges.append((q, d, AB.letter(k)))
    targets = draw(st.lists(st.integers(1, n - 1), min_size=2, max_size=n - 1, unique=True))
    accepting = draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=n - 1))
    return Automaton.build(AB, n, [0], edges, [accepting], [(0, t) for t in targets])


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(_ldbas())
def test_joining_jumps_keeps_the_language(ldba):
    start = _part(ldba, frozenset((0,)))
    joined = join_jumps(start)
    if joined is start:
        return
    aut, q_n, keys = joined.automaton, joined.q_n, joined.names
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


# ---------------------------------------------------------------- split_unions
@st.composite
def _fresh_start_dbas(draw):
    """A complete DBA over {a} or {a, b} whose initial state 0 has no incoming edge."""
    alphabet = draw(st.sampled_from([Alphabet.of(("a",), frozenset()), AB]))
    n = draw(st.integers(3, 6))
    edges = []
    for q in range(n):
        for k in range(alphabet.size):
            edges.append((q, draw(st.integers(1, n - 1)), alphabet.letter(k)))
    sets = [draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=n - 1))]
    return Automaton.build(alphabet, n, [0], edges, sets)


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(_fresh_start_dbas())
def test_splitting_union_successors_keeps_the_language(dba):
    start = _part(dba)
    split = split_unions(start)
    if split is start:
        return
    aut, q_n = split.automaton, split.q_n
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


@st.composite
def _move_tables(draw):
    """Two deterministic move tables over {a, b} on the same states (an old Q_D and a new one),
    marks for each over 1 or 2 sets, and a state h with a self-loop in the table it is
    drawn from: what ``_flips`` and the exact check of ``drop_copies`` read."""
    n = draw(st.integers(1, 5))
    f = draw(st.integers(1, 2))

    def table():
        moves = {}
        for q in range(n):
            moves[q] = []
            for k in range(AB.size):
                d = draw(st.integers(-1, n - 1))
                if d >= 0:
                    moves[q].append((AB.letter(k), d))
        return moves

    def marks():
        return {q: frozenset(draw(st.sets(st.integers(0, f - 1)))) for q in range(n)}

    old, new = table(), table()
    old_marks, new_marks = marks(), marks()
    start = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1)))
    h = draw(st.integers(0, n - 1))
    return f, old, new, old_marks, new_marks, start, h


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(_move_tables())
def test_a_flipping_self_loop_is_a_bad_set_of_the_exact_check(drawn):
    # the pre-test of drop_copies refuses only what the product check refuses, on either side
    f, old, new, old_marks, new_marks, start, h = drawn
    stay = _self_loop(new[h], h)
    if stay is not None and _flips(stay, start, old, old_marks, new_marks[h], f):
        product = _pair_graph([(h, o) for o in start], new, old)
        assert _bad_sccs(product, f, new_marks, old_marks)
    stay = _self_loop(old[h], h)
    if stay is not None and _flips(stay, start, new, new_marks, old_marks[h], f):
        product = _pair_graph([(c, h) for c in start], new, old)
        assert _bad_sccs(product, f, new_marks, old_marks)


def test_no_level_of_the_recurrence_counter_goes():
    # G F p0 & … & G F p7: the cyclic counter, a level per conjunct and a set per level,
    # all needed (one level fewer, or one set, accepts a word missing some p_i)
    t = translate(parse(" & ".join(f"G F p{i}" for i in range(8))))
    assert t.ldba.num_states == 8 and len(t.ldba.acceptance) == 8
