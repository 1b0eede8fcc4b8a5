"""Direct simulation (analysis.simulation) and the GBA's simulation reduction (ltl_to_gba.reduce)
against their definitions, computed letter by letter on small random automata."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import AUTOMATON_ALPHABET as ALPHABET
from strategies import automata

from ltlsynth.automata.analysis.simulation import (
    _covering,
    bisimulation_classes,
    direct_simulation,
    mutual_classes,
    strictly_above,
)
from ltlsynth.automata.ltl_to_gba.reduce import simulation_reduce
from ltlsynth.automata.model.automaton import Automaton

LETTERS = range(ALPHABET.size)


def _letterwise_simulation(aut: Automaton) -> set[tuple[int, int]]:
    """The pairs (q, p) with p directly simulating q: the greatest fixpoint, letter by letter."""
    n = aut.num_states
    marks = [{j for j, f in enumerate(aut.acceptance) if q in f} for q in range(n)]
    rel = {(q, p) for q in range(n) for p in range(n) if marks[q] <= marks[p]}
    changed = True
    while changed:
        changed = False
        for q, p in sorted(rel):
            for a in LETTERS:
                if any(
                    not any((q2, p2) in rel for p2 in aut.successors(p, a))
                    for q2 in aut.successors(q, a)
                ):
                    rel.discard((q, p))
                    changed = True
                    break
    return rel


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_direct_simulation_is_the_greatest_letterwise_simulation(aut):
    sim = direct_simulation(aut)
    found = {
        (q, p) for q in range(aut.num_states) for p in range(aut.num_states) if sim[q] >> p & 1
    }
    assert found == _letterwise_simulation(aut)


@st.composite
def preorders(draw: st.DrawFn) -> list[int]:
    """A random preorder on up to 9 states as bitsets (``sim[q]``: the p with q ≤ p), as
    direct simulation is: a random relation closed reflexively and transitively."""
    n = draw(st.integers(1, 9))
    rows = [draw(st.integers(0, (1 << n) - 1)) | 1 << q for q in range(n)]
    for k in range(n):  # Warshall
        for q in range(n):
            if rows[q] >> k & 1:
                rows[q] |= rows[k]
    return rows


@settings(max_examples=300, deadline=None)
@given(preorders())
def test_classes_and_strict_order_are_those_of_the_preorder(sim):
    n = len(sim)
    cls, reps = mutual_classes(sim)
    mutual = [[sim[q] >> p & 1 and sim[p] >> q & 1 for p in range(n)] for q in range(n)]
    assert all(cls[q] == cls[p] for q in range(n) for p in range(n) if mutual[q][p])
    assert all(cls[q] != cls[p] for q in range(n) for p in range(n) if not mutual[q][p])
    assert reps == sorted(reps) and [cls[q] for q in reps] == list(range(len(reps)))
    assert all(min(p for p in range(n) if cls[p] == c) == q for c, q in enumerate(reps))
    better = strictly_above(sim, reps)
    for c, q in enumerate(reps):
        expected = {d for d, p in enumerate(reps) if d != c and sim[q] >> p & 1}
        assert {d for d in range(len(reps)) if better[c] >> d & 1} == expected


def _reduced_by_definition(aut: Automaton) -> dict[tuple[int, int], set[int]]:
    """The edges (class → class: letters) of the simulation quotient without little brothers."""
    sim = direct_simulation(aut)
    cls, reps = mutual_classes(sim)
    better = strictly_above(sim, reps)
    moves: dict[tuple[int, int], set[int]] = {}
    for e in aut.edges:
        moves.setdefault((cls[e.src], cls[e.dst]), set()).update(ALPHABET.letters_in(e.guard))
    expected = {}
    for (s, d), letters in moves.items():
        for (s2, d2), others in moves.items():
            if s2 == s and better[d] >> d2 & 1:
                letters = letters - others
        if letters:
            expected[s, d] = letters
    return expected


def _edges(aut: Automaton) -> dict[tuple[int, int], set[int]]:
    return {(e.src, e.dst): set(ALPHABET.letters_in(e.guard)) for e in aut.edges}


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_simulation_reduce_drops_exactly_the_letters_of_strictly_better_siblings(aut):
    reduced = simulation_reduce(aut)
    assert reduced.num_states == len(mutual_classes(direct_simulation(aut))[1])
    assert _edges(reduced) == _reduced_by_definition(aut)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_simulation_reduce_of_a_deterministic_automaton_is_its_simulation_quotient(data):
    n = data.draw(st.integers(1, 7))
    targets = st.lists(st.none() | st.integers(0, n - 1), min_size=len(LETTERS), max_size=4)
    moves = [data.draw(targets) for _ in range(n)]
    edges = [
        (q, d, ALPHABET.letter(a))
        for q in range(n)
        for a, d in enumerate(moves[q])
        if d is not None
    ]
    sets = data.draw(st.lists(st.frozensets(st.integers(0, n - 1)), min_size=1, max_size=2))
    aut = Automaton.build(ALPHABET, n, [0], edges, sets)
    assert aut.is_deterministic
    reduced = simulation_reduce(aut)
    assert reduced.num_states == len(mutual_classes(direct_simulation(aut))[1])
    assert _edges(reduced) == _reduced_by_definition(aut)


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_direct_simulation_through_the_bisimulation_quotient(aut):
    # each state gets a twin with its marks and moves: the simulation runs on the classes
    n = aut.num_states
    edges = [(e.src + k, e.dst, e.guard) for e in aut.edges for k in (0, n)]
    sets = [set(f) | {q + n for q in f} for f in aut.acceptance]
    twins = Automaton.build(ALPHABET, 2 * n, [0], edges, sets)
    block = bisimulation_classes(twins)
    assert block is not None and all(block[q] == block[q + n] for q in range(n))
    sim = direct_simulation(twins)
    found = {(q, p) for q in range(2 * n) for p in range(2 * n) if sim[q] >> p & 1}
    assert found == _letterwise_simulation(twins)


@st.composite
def covering_automata(draw: st.DrawFn) -> Automaton:
    """A random automaton (as ``automata``) in which some states also get every move of
    another state (and marks of their own): pairs that ``_covering`` proves without checks."""
    aut = draw(automata())
    n = aut.num_states
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    for _ in range(draw(st.integers(1, 3))):
        below, above = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        edges += [(above, e.dst, e.guard) for e in aut.out(below)]
    return Automaton.build(ALPHABET, n, [0], edges, aut.acceptance)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(covering_automata())
def test_covering_pairs_are_simulation_pairs(aut):
    n = aut.num_states
    moves = [{e.dst: e.guard.node for e in aut.out(q)} for q in range(n)]
    pred = [{e.src for e in aut.edges if e.dst == q} for q in range(n)]
    marks = [{j for j, f in enumerate(aut.acceptance) if q in f} for q in range(n)]
    candidates = [sum(1 << p for p in range(n) if marks[q] <= marks[p]) for q in range(n)]
    sure = _covering(moves, pred, candidates)
    found = {(q, p) for q in range(n) for p in range(n) if sure[q] >> p & 1}
    assert found <= _letterwise_simulation(aut)
    sim = direct_simulation(aut)
    assert {(q, p) for q in range(n) for p in range(n) if sim[q] >> p & 1} == (
        _letterwise_simulation(aut)
    )


def test_bisimulation_classes_of_a_chain_longer_than_a_few_rounds():
    # two copies of a 20-state chain into an accepting loop: one more state is told apart per
    # round (20 rounds), and the quotient (20 classes and the loop) pairs up the copies
    a, b = ALPHABET.ap("a"), ALPHABET.ap("b")
    length, loop = 20, 40
    edges = [(i + k, i + k + 1, a) for k in (0, length) for i in range(length - 1)]
    edges += [(q, loop, a) for q in (length - 1, 2 * length - 1)]
    edges += [(q, q, b) for q in (length - 1, 2 * length - 1)]
    edges += [(loop, loop, ALPHABET.true)]
    aut = Automaton.build(ALPHABET, loop + 1, [0], edges, [[loop]])
    block = bisimulation_classes(aut)
    assert all(block[i] == block[i + length] for i in range(length))
    assert len(set(block)) == length + 1
    n = aut.num_states
    sim = direct_simulation(aut)
    assert {(q, p) for q in range(n) for p in range(n) if sim[q] >> p & 1} == (
        _letterwise_simulation(aut)
    )


def _letterwise_bisimulation(aut: Automaton) -> set[tuple[int, int]]:
    """The pairs of bisimilar states: same marks, and on every letter the same classes."""
    n = aut.num_states
    marks = [tuple(q in f for f in aut.acceptance) for q in range(n)]
    block = marks
    while True:
        keys = [
            (block[q], tuple(frozenset(block[d] for d in aut.successors(q, a)) for a in LETTERS))
            for q in range(n)
        ]
        if len(set(keys)) == len(set(block)):
            return {(q, p) for q in range(n) for p in range(n) if block[q] == block[p]}
        block = keys


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_bisimulation_classes_are_the_letterwise_bisimulation(aut):
    block = bisimulation_classes(aut)
    n = aut.num_states
    found = {(q, p) for q in range(n) for p in range(n) if block[q] == block[p]}
    assert found == _letterwise_bisimulation(aut)
    assert block[0] == 0 and max(block) + 1 == len(set(block))  # numbered by first member


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata())
def test_simulation_reduce_remembers_the_letters_each_state_moves_on(aut):
    # the quotient remembers each class's domain (its representative's) instead of taking the
    # union of its pruned moves again: both must agree
    reduced = simulation_reduce(aut)
    rebuilt = Automaton.build(
        ALPHABET,
        reduced.num_states,
        reduced.initial,
        [(e.src, e.dst, e.guard) for e in reduced.edges],
        reduced.acceptance,
    )
    for q in range(reduced.num_states):
        assert reduced.domain(q) == rebuilt.domain(q)


def test_a_chain_of_self_loops_checks_each_pair_once(monkeypatch):
    """``F(p0 & F(p1 & …))`` over five propositions repeated: every state moves to every
    later one, and its only cycles are self-loops. Pairs are checked successors first, so
    each is checked once against settled pairs (checking all, then again around each
    failure, went down the chain in waves: at 200 levels 10.1 million move checks, now
    6.1 million)."""
    import ltlsynth.automata.analysis.simulation as simulation
    from ltlsynth.automata.ltl_to_gba.reduce import clean_acceptance, trim
    from ltlsynth.automata.ltl_to_gba.tableau import tableau
    from ltlsynth.automata.model.alphabet import Alphabet
    from ltlsynth.logic.parser import parse

    text = "q"
    for i in range(60):
        text = f"F(p{i % 5} & {text})"
    f = parse(text)
    aut = clean_acceptance(trim(tableau(f, Alphabet.of(f.atoms, frozenset()))))
    calls = 0
    matcher = simulation._matcher

    def counting(moves, sim):
        matched = matcher(moves, sim)

        def count(*args):
            nonlocal calls
            calls += 1
            return matched(*args)

        return count

    monkeypatch.setattr(simulation, "_matcher", counting)
    simulation._simulation.cache_clear()
    sim = direct_simulation(aut)
    moves = sum(len(aut.out(q)) for q in range(aut.num_states))
    assert calls <= aut.num_states * moves  # each pair (q, p) asks at most q's moves once
    assert 1000 < sum(map(int.bit_count, sim)) < aut.num_states**2  # about half the pairs
