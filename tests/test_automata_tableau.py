"""Tableau GBA and its reductions: language equals the lasso semantics; paper sizes; limits."""

from __future__ import annotations

from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.ltl_to_gba.reduce import reduce
from ltlsynth.automata.ltl_to_gba.tableau import Expander, tableau
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.errors import TooManyStatesError
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, evaluate, satisfies

MELAS = "F(t1 & F t2) & G(t2 -> G t2) & G(u -> G u)"
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))


def _exclusive(word: Lasso) -> Lasso:
    """The word with at most one proposition per letter (the alphabetically first one)."""
    cut = lambda xs: tuple(frozenset(sorted(x)[:1]) for x in xs)  # noqa: E731
    return Lasso(cut(word.prefix), cut(word.loop))


@SETTINGS
@given(
    formulas(("a", "b", "c"), 18),
    st.lists(lassos(("a", "b", "c"), 4, 4), min_size=8, max_size=8),
    st.booleans(),
)
def test_tableau_and_reduced_gba_accept_exactly_the_models(f, words, exclusive):
    alphabet = Alphabet.of(("a", "b", "c"), ("a", "b", "c") if exclusive else ())
    raw = tableau(f, alphabet)
    small = reduce(raw)
    assert small.num_states <= raw.num_states
    for w in words:
        w = _exclusive(w) if exclusive else w
        want = satisfies(f, w)
        assert accepts(raw, w) == want
        assert accepts(small, w) == want


@SETTINGS
@given(formulas(("a", "b", "c"), 24), st.booleans())
def test_settled_operand_covers_need_no_second_comparison(f, exclusive):
    """``subsume`` skips pairs of an operand's covers it subsumed already: the tableau is the
    one that compares every pair."""
    alphabet = Alphabet.of(("a", "b", "c"), ("a", "b", "c") if exclusive else ())
    fast = tableau(f, alphabet)
    every_pair = Expander.subsume
    with mock.patch.object(
        Expander, "subsume", lambda self, covers, settled=(): every_pair(self, covers)
    ):
        slow = tableau(f, alphabet)
    assert (fast.edges, fast.acceptance, fast.names) == (slow.edges, slow.acceptance, slow.names)


@given(formulas(("a", "b"), 14), lassos(("a", "b"), 3, 3))
@settings(max_examples=100, deadline=None)
def test_nnf_is_equivalent(f, w):
    assert evaluate(to_nnf(f, fold_constants=True), w) == evaluate(f, w)


@pytest.mark.parametrize(
    ("text", "exclusive", "states"),
    [
        (MELAS, "t1,t2,u", 3),  # wait t1, wait t2, accepting t2 loop (sink added by the LDBA)
        (MELAS, "", 8),  # Spot's ltl2tgba -B also needs 8
        ("F(a & F(b & F c))", "a,b,c", 4),
        ("F(a & F(b & F c))", "", 4),
        ("G F a & G F b", "", 4),
        ("F G a", "", 2),
    ],
)
def test_reduced_sizes(text, exclusive, states):
    f = parse(text)
    alphabet = Alphabet.of(f.atoms, [x for x in exclusive.split(",") if x])
    assert reduce(tableau(f, alphabet)).num_states == states


def test_two_eventualities_give_two_accepting_sets():
    f = parse("G F a & G F b")
    assert len(reduce(tableau(f, Alphabet.of(f.atoms))).acceptance) == 2


def test_no_eventuality_gives_one_all_accepting_set():
    f = parse("G(a -> X b)")
    gba = reduce(tableau(f, Alphabet.of(f.atoms)))
    assert gba.acceptance == (frozenset(range(gba.num_states)),)


def test_output_is_deterministic():
    f = parse("G(a -> F b) & F G c | (a U (b R c))")
    alphabet = Alphabet.of(f.atoms)
    assert reduce(tableau(f, alphabet)) == reduce(tableau(f, alphabet))
    assert repr(reduce(tableau(f, alphabet))) == repr(reduce(tableau(f, alphabet)))


def test_too_many_states_names_the_formula_size():
    f = parse("F(a & F(b & F(c & F d)))")
    with pytest.raises(TooManyStatesError, match=r"\d+ nodes, 4 propositions.*more than 2 states"):
        tableau(f, Alphabet.of(f.atoms), max_states=2)


def test_sequential_family_scales_with_exclusive_labels():
    n = 40
    names = [f"t{i}" for i in range(1, n + 1)]
    text = names[-1]
    for name in reversed(names[:-1]):
        text = f"{name} & F({text})"
    f = parse(f"F({text})")
    gba = reduce(tableau(f, Alphabet.of(f.atoms, names)))
    assert gba.num_states == n + 1


def test_fulfilling_now_subsumes_postponing():
    # F(p1 & X F p2): on p1, fulfilling (next: F p2) is at least as good as postponing (next:
    # F(p1 & X F p2), which implies X F p2), so the tableau is deterministic
    f = parse("G(p0 -> F(p1 & X F p2))")
    gba = reduce(tableau(f, Alphabet.of(sorted(f.atoms))))
    assert gba.is_deterministic
    assert gba.num_states == 5


def test_state_names_are_formulas_that_parse_back():
    f = parse("G(a | X b) & F(b | c)")
    gba = tableau(f, Alphabet.of(sorted(f.atoms)))
    for name in gba.names:
        parse(name.split("  [", 1)[0])  # conjunctions of disjunctions keep their parentheses
