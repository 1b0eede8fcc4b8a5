"""LDBA construction: same language as the GBA and the formula, limit-deterministic, complete."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic, sink_components
from ltlsynth.automata.gba_to_ldba.to_ldba import to_ldba
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.translate import _choose, translate
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

MELAS = "F(t1 & F t2) & G(t2 -> G t2) & G(u -> G u)"
VICTORIA = (
    "F(t1 & F(t2 & F(t3 & F(t4 & F(t5 & F(t6 & F(t7 & F(t8 & F(t9 & F(t10 & F(t11 & F t12)))))"
    ")))))) & G(t12 -> G t12) & G(u -> G u)"
)


def _exclusive(word: Lasso) -> Lasso:
    cut = lambda xs: tuple(frozenset(sorted(x)[:1]) for x in xs)  # noqa: E731
    return Lasso(cut(word.prefix), cut(word.loop))


@settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    formulas(("a", "b", "c"), 18),
    st.lists(lassos(("a", "b", "c"), 4, 4), min_size=8, max_size=8),
    st.booleans(),
)
def test_gba_ldba_and_semantics_agree(f, words, exclusive):
    t = translate(f, exclusive="all" if exclusive else ())
    aut = t.ldba.automaton
    assert aut.is_complete
    assert is_limit_deterministic(aut)
    for w in words:
        w = _exclusive(w) if exclusive else w
        want = satisfies(f, w)
        assert accepts(t.gba, w) == want
        assert accepts(aut, w) == want


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(formulas(("a", "b", "c", "d"), 14), st.lists(lassos(("a", "b", "c", "d"), 3, 3), max_size=6))
def test_four_propositions(f, words):
    t = translate(f)
    for w in words:
        assert accepts(t.ldba.automaton, w) == satisfies(f, w)


@pytest.mark.parametrize(
    ("text", "exclusive", "states"),
    [(MELAS, "all", 4), ("F(a & F(b & F c))", "all", 4), (VICTORIA, "all", 14)],
)
def test_paper_missions(text, exclusive, states):
    t = translate(parse(text), exclusive=exclusive)
    assert t.ldba.num_states == states
    assert not t.ldba.automaton.epsilon


def test_sequential_needs_no_sink_over_the_exclusive_alphabet():
    t = translate(parse("F(a & F(b & F c))"), exclusive="all")
    assert t.ldba.sinks == frozenset()  # every state has a move on each of the 4 letters
    assert translate(parse("F(a & F(b & F c))")).ldba.num_states == 4


def test_melas_sink_set_is_exactly_the_sink():
    ldba = translate(parse(MELAS), exclusive="all").ldba
    (sink,) = ldba.sinks
    assert [e.dst for e in ldba.automaton.out(sink)] == [sink]
    assert all(sink not in f for f in ldba.acceptance)


def test_f_g_a_jumps_by_epsilon():
    ldba = translate(parse("F G a")).ldba
    assert ldba.automaton.epsilon
    assert ldba.num_states == 3
    assert ldba.q_n == {ldba.initial}


def test_fewest_states_first_then_more_accepting_sets():
    one_set = translate(parse("G F a")).ldba  # 2 states, 1 set
    two_sets = translate(parse("G F a & G F b")).ldba  # the cyclic counter: 2 states, 2 sets
    three = translate(parse("G F a & G F b & G F c")).ldba  # 3 states, 3 sets
    assert (one_set.num_states, len(one_set.acceptance)) == (2, 1)
    assert (two_sets.num_states, len(two_sets.acceptance)) == (2, 2)
    assert (three.num_states, len(three.acceptance)) == (3, 3)
    f = parse("G F a")
    assert _choose([(f, None, one_set), (f, None, two_sets)])[2] is two_sets  # tie: more sets
    assert _choose([(f, None, three), (f, None, one_set)])[2] is one_set  # fewer states first


@pytest.mark.parametrize("exclusive", [(), "all"])
def test_cyclic_counter_has_one_level_per_recurrence(exclusive):
    # levels "waiting for a", "waiting for b", "waiting for c", level i+1 in F_i: no
    # "round complete" level (the one-set counter needs 4 states)
    text = "GF a & GF b & GF c"
    t = translate(parse(text), exclusive=exclusive)
    assert (t.ldba.num_states, len(t.ldba.acceptance)) == (3, 3)
    assert not t.ldba.q_n
    if not exclusive:
        _agrees(text, t)


def test_cyclic_counter_under_a_guess():
    # three G F and an eventuality that needs a guess: 1 waiting + 1 entry + 3 levels + sink
    text = "!((GFp1 & GFp2 & GFp3) -> G(q -> Fr))"
    t = translate(parse(text))
    assert t.ldba.num_states == 6  # 7 with the one-set counter
    _agrees(text, t)


def _all_lassos(aps, n):
    letters = [frozenset(s) for r in range(len(aps) + 1) for s in itertools.combinations(aps, r)]
    for p in range(n):
        for loop in range(1, n - p + 1):
            for word in itertools.product(letters, repeat=p + loop):
                yield Lasso(tuple(word[:p]), tuple(word[p:]))


def test_breakpoint_construction_on_a_non_limit_deterministic_nba():
    """0 -any-> 0|1, 1 -a-> 0|1, F = {1}: accepting state 1 is non-deterministic (= G F a)."""
    al = Alphabet.of(["a"])
    a = al.ap("a")
    nba = Automaton.build(
        al, 2, [0], [(0, 0, al.true), (0, 1, al.true), (1, 1, a), (1, 0, a)], [[1]]
    )
    assert not is_limit_deterministic(nba)
    ldba = to_ldba(nba)
    assert is_limit_deterministic(ldba.automaton) and ldba.automaton.is_complete
    # the breakpoint's jump is a little brother of the waiting state's direct moves into Q_D
    # (passes.simulation prunes it): 3 states, no ε
    assert ldba.num_states == 3 and not ldba.automaton.epsilon
    for w in _all_lassos(["a"], 5):
        assert accepts(ldba.automaton, w) == accepts(nba, w), w


def test_breakpoint_with_two_sets():
    al = Alphabet.of(["a", "b"])
    a, b = al.ap("a"), al.ap("b")
    t = al.true
    edges = [(0, 0, t), (0, 1, t), (1, 2, a), (1, 1, t), (2, 1, b), (2, 2, t)]
    nba = Automaton.build(al, 3, [0], edges, [[1], [2]])
    ldba = to_ldba(nba)
    assert is_limit_deterministic(ldba.automaton)
    for w in _all_lassos(["a", "b"], 3):
        assert accepts(ldba.automaton, w) == accepts(nba, w), w


def test_unsatisfiable_formula_is_one_sink():
    ldba = translate(parse("G a & F !a")).ldba
    assert ldba.num_states == 1 and ldba.sinks == {0}


def test_epsilon_input_is_refused():
    al = Alphabet.of(["a"])
    aut = Automaton.build(al, 2, [0], [(1, 1, al.true)], [[1]], epsilon=[(0, 1)])
    with pytest.raises(AutomatonError):
        to_ldba(aut)


def test_sink_components_of_ldba_are_trimmed_states():
    ldba = translate(parse("a U b")).ldba
    assert sink_components(ldba.automaton) == ldba.sinks


@st.composite
def _nbas(draw):
    """Random non-deterministic generalized Büchi automata: 1-4 states over {a, b}."""
    al = Alphabet.of(["a", "b"])
    n = draw(st.integers(1, 4))
    guard = st.integers(1, (1 << al.size) - 1).map(al.from_table)
    edges = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), guard)))
    sets = draw(st.lists(st.frozensets(st.integers(0, n - 1)), min_size=0, max_size=2))
    return Automaton.build(al, n, [0], edges, sets)


WORDS_AB = list(_all_lassos(["a", "b"], 3))


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(_nbas())
def test_random_nbas_keep_their_language(nba):
    ldba = to_ldba(nba)
    assert is_limit_deterministic(ldba.automaton) and ldba.automaton.is_complete
    for w in WORDS_AB:
        assert accepts(ldba.automaton, w) == accepts(nba, w), w


def test_translation_is_reproducible():
    text = "G(p0 -> F(p1 & X F p2)) | (a U (b R c))"
    one, two = translate(parse(text)), translate(parse(text))
    assert repr(one.ldba) == repr(two.ldba)
    assert repr(one.gba) == repr(two.gba)
    assert set(one.timings) >= {"normalize", "tableau", "reduce", "ldba"}


def test_translation_without_simplification_keeps_the_language():
    f = parse("F G a | G F b")
    t = translate(f, simplify=False)
    for w in _all_lassos(["a", "b"], 3):
        assert accepts(t.ldba.automaton, w) == satisfies(f, w)


def test_exclusive_propositions_are_checked():
    with pytest.raises(AutomatonError, match="--exclusive names z, not a proposition"):
        translate(parse("F a"), exclusive=["a", "z"])
    assert translate(parse("F a & F b"), exclusive="a,b").alphabet.exclusive == {"a", "b"}


def test_translation_stops_at_max_states():
    from ltlsynth.errors import TooManyStatesError

    with pytest.raises(TooManyStatesError):
        translate(parse("G F a & G F b & G F c & G(a -> F(b & X F c))"), max_states=3)


def _agrees(text: str, t, count: int = 300, seed: int = 7) -> None:
    import random

    f = parse(text)
    aps = sorted(f.atoms)
    rng = random.Random(seed)
    for _ in range(count):
        letter = lambda: frozenset(a for a in aps if rng.random() < 0.5)  # noqa: E731
        w = Lasso.of([letter() for _ in range(rng.randrange(4))], [letter() for _ in range(1, 4)])
        assert accepts(t.ldba.automaton, w) == satisfies(f, w), w


@pytest.mark.parametrize(
    ("text", "states", "jumps"),
    [
        ("FG a & GF b", 4, 1),  # the waiting state jumps straight into the G a & G F b state
        ("FG a | GF b", 5, 2),  # the two waiting states merge once both offer both jumps
        ("F(p0 | X G p1)", 4, 1),  # p0 moves straight into `true`, the jump goes to G p1
    ],
)
def test_jumps_are_redirected_to_existing_states(text, states, jumps):
    t = translate(parse(text))
    assert t.ldba.num_states == states
    assert len(t.ldba.automaton.epsilon) == jumps
    _agrees(text, t)


@pytest.mark.parametrize(
    ("text", "states"),
    [
        # powerset with "all members accepting" as acceptance, checked exactly
        ("G(p0 -> G((p1 & XFp2) -> X(!p2 U (p2 & Fp3))))", 5),
        # subset-and-breakpoint over the whole GBA, checked exactly; then two of its four
        # pairs of language-equivalent states go (drop_copies): 9 states before
        ("G(p1 -> (p1 U (p2 & (p2 U p3))))", 6),
    ],
)
def test_verified_deterministic_automata(text, states):
    t = translate(parse(text))
    assert not t.ldba.q_n and t.ldba.automaton.is_deterministic
    assert t.ldba.num_states == states
    _agrees(text, t)


def test_ldba_states_are_named_after_their_obligations():
    t = translate(parse("F G a & G F b"))
    names = t.ldba.automaton.names
    assert len(names) == t.ldba.num_states
    assert names[t.ldba.initial] == "FGa & GFb"
    assert "Ga & GFb" in names
    (sink,) = t.ldba.sinks
    assert names[sink].startswith("sink")
