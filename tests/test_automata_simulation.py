"""The simulation pass (gba_to_ldba.passes.simulation): quotient by direct simulation and
little brothers keep the language and the limit-determinism, on hand-made and random LDBAs."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.passes.simulation import saturated, simulation_reduce
from ltlsynth.automata.gba_to_ldba.passes.trim import trim
from ltlsynth.automata.gba_to_ldba.semideterminize import semi_determinize
from ltlsynth.automata.ltl_to_gba.reduce import reduce
from ltlsynth.automata.ltl_to_gba.tableau import tableau
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.translate import translate
from ltlsynth.errors import TooManyStatesError
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

ATOMS = ("a", "b", "c")
ALPHABET = Alphabet.of(("a",), frozenset())
A, NOT_A, TRUE = ALPHABET.ap("a"), ALPHABET.negate(ALPHABET.ap("a")), ALPHABET.true


def _part(n: int, q_n: set[int], edges, accepting, epsilon=()) -> PartialLDBA:
    aut = Automaton.build(ALPHABET, n, [0], edges, [accepting], epsilon)
    return PartialLDBA(aut, frozenset(q_n), tuple(str(q) for q in range(n)))


def _words():
    letters = [frozenset(), frozenset({"a"})]
    for prefix in [[]] + [[x] for x in letters] + [[x, y] for x in letters for y in letters]:
        for loop in [[x] for x in letters] + [[x, y] for x in letters for y in letters]:
            yield Lasso.of(prefix, loop)


def _same_language(one: Automaton, other: Automaton) -> bool:
    return all(accepts(one, w) == accepts(other, w) for w in _words())


def test_mutually_simulating_waiting_states_merge():
    # 0 moves into two copies (1, 2) of "wait, then jump into G a": the copies merge
    edges = [(0, 1, A), (0, 2, NOT_A), (1, 1, TRUE), (2, 2, TRUE), (3, 3, A)]
    part = _part(4, {0, 1, 2}, edges, [3], [(1, 3), (2, 3)])
    reduced = simulation_reduce(part)
    assert reduced.num_states == 3 and len(reduced.q_n) == 2
    assert _same_language(reduced.automaton, part.automaton)


def test_a_waiting_state_that_moves_like_a_deterministic_state_becomes_it():
    # Q_N state 1 loops on true and jumps to 2, which waits for a (unmarked) and then accepts
    # forever in 3: 1 and 2 simulate each other, so 1 becomes 2
    edges = [(0, 0, NOT_A), (0, 1, A), (1, 1, TRUE), (2, 2, NOT_A), (2, 3, A), (3, 3, TRUE)]
    part = _part(4, {0, 1}, edges, [3], [(1, 2)])
    reduced = trim(simulation_reduce(part))
    assert reduced.num_states == 3 and reduced.q_n == frozenset({0})
    assert _same_language(reduced.automaton, part.automaton)


def test_a_marked_state_is_never_simulated_by_a_waiting_state():
    # direct simulation matches marks step by step, so Q_N state 1 (unmarked) and the accepting
    # state 2 do not merge; 1's wait is a little brother of its jump and goes
    edges = [(0, 1, A), (0, 2, NOT_A), (1, 1, TRUE), (2, 2, TRUE)]
    part = _part(3, {0, 1}, edges, [2], [(1, 2)])
    reduced = simulation_reduce(part)
    assert reduced.num_states == 3 and len(reduced.q_n) == 2
    assert len(reduced.automaton.edges) == 3
    assert _same_language(reduced.automaton, part.automaton)


def test_a_jump_to_a_strictly_simulated_state_goes():
    # 0 jumps to G a (1) and to G true (2); 1 is simulated by 2, so that jump is pruned
    edges = [(0, 0, TRUE), (1, 1, A), (2, 2, TRUE)]
    part = _part(3, {0}, edges, [1, 2], [(0, 1), (0, 2)])
    reduced = simulation_reduce(part)
    assert reduced.automaton.epsilon_targets(0) == (2,)
    assert _same_language(reduced.automaton, part.automaton)


def test_saturation_keeps_each_states_language():
    edges = [(0, 0, NOT_A), (1, 1, A)]
    part = _part(2, {0}, edges, [1], [(0, 1)])
    sat = saturated(part.automaton, part.q_n)
    assert not sat.epsilon and {(e.src, e.dst) for e in sat.edges} == {(0, 0), (0, 1), (1, 1)}
    assert _same_language(sat, part.automaton)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    formulas(ATOMS, 12),
    st.lists(lassos(ATOMS, 3, 4), min_size=12, max_size=12),
    st.sampled_from([(True, False, False), (False, False, False), (True, True, False)]),
)
def test_simulation_reduce_keeps_the_language_and_limit_determinism(f, words, variant):
    alphabet = Alphabet.of(ATOMS, frozenset())
    gba = reduce(tableau(to_nnf(f, fold_constants=True), alphabet))
    direct, full, lazy = variant
    try:
        raw = semi_determinize(gba, 400, direct=direct, full=full, lazy=lazy)
    except TooManyStatesError:
        return
    part = trim(raw)
    reduced = simulation_reduce(part)
    if reduced is part:
        return
    aut = reduced.automaton
    check = is_limit_deterministic(aut)
    assert check, check.reason
    assert reduced.q_n >= check.q_n  # the declared Q_D is deterministic and closed
    for e in aut.edges:
        assert e.src in reduced.q_n or e.dst not in reduced.q_n
    assert all(s in reduced.q_n and d not in reduced.q_n for s, d in aut.epsilon)
    assert all(not (f_ & reduced.q_n) for f_ in aut.acceptance)
    for w in words:
        assert accepts(aut, w) == satisfies(f, w)


def test_a_waiting_state_keeps_the_jump_its_match_needs():
    # G(Fb | FX(!a <-> (b -> c))): the waiting state's only jump must stay (a relation that
    # took language inclusion between Q_D states pruned it and left the empty language)
    f = parse("G(Fb | FX(!a <-> (b -> c)))")
    aut = translate(f).ldba.automaton
    letters = [frozenset(s) for s in ([], ["a"], ["b"], ["a", "c"], ["b", "c"])]
    for x in letters:
        for y in letters:
            w = Lasso.of([x], [y, frozenset({"a"})])
            assert accepts(aut, w) == satisfies(f, w)
