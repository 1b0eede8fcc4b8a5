"""The progression DBA (``ltl_to_gba/progression.py``): exact on its fragment, None outside.

Formulas are drawn inside the fragment (safety, co-safety, G of co-safety, and ∧ / ∨ of
those) and checked against the lasso semantics, the oracle of every automaton test.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import all_lassos, formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.ltl_to_gba import progression
from ltlsynth.automata.ltl_to_gba.progression import Progression, progression_dba
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.translate import translate
from ltlsynth.logic.formula import (
    TRUE,
    And,
    Atom,
    Finally,
    Formula,
    Globally,
    Next,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    chain,
)
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

APS = ("a", "b", "c")
_cosafety = formulas(
    APS, 9, unary=(Next, Finally), binary=(And, Or, Until, StrongRelease), negated_atoms=True
)
_safety = formulas(
    APS, 7, unary=(Next, Globally), binary=(And, Or, Release, WeakUntil), negated_atoms=True
)


@st.composite
def _fragment(draw: st.DrawFn) -> Formula:
    """A Boolean combination (∧ / ∨, each alternative a single acceptance set) of safety,
    co-safety and G(co-safety) formulas."""
    part = st.one_of(_cosafety, _safety, _cosafety.map(Globally))
    conj = st.lists(part, min_size=1, max_size=3).map(lambda fs: chain(And, fs, TRUE))
    single = st.one_of(part, _cosafety.map(Globally).map(lambda g: And(g, g.arg)))
    alternatives = st.lists(single, min_size=2, max_size=3).map(lambda fs: chain(Or, fs, TRUE))
    return draw(st.one_of(conj, alternatives, st.tuples(conj, alternatives).map(lambda p: And(*p))))


@settings(max_examples=250, deadline=None, suppress_health_check=list(HealthCheck))
@given(_fragment(), st.lists(lassos(APS, 4, 4), min_size=12, max_size=12))
def test_fragment_language_is_exact(f, words):
    dba = progression_dba(to_nnf(f, fold_constants=True), Alphabet.of(APS), 5_000)
    if dba is None:  # a constant after folding, or past PIECES
        return
    assert dba.is_deterministic
    for w in words:
        assert accepts(dba, w) == satisfies(f, w), w


@pytest.mark.parametrize(
    "text",
    [
        "G(p1 -> (p1 U (p2 & (p2 U p3))))",
        "G(a -> F b) & G(b -> X !a) & F c",
        "G F a & G F b",
        "G(a -> F(b & X(!b U c)))",
        "(G F a & G !c) | (F b & G(c -> F a))",
        "G(a -> X X b) | F(a & X a)",
    ],
)
def test_known_formulas_on_every_short_lasso(text):
    f = parse(text)
    aps = tuple(sorted(f.atoms))
    dba = progression_dba(to_nnf(f, fold_constants=True), Alphabet.of(aps), 1_000)
    assert dba is not None and dba.is_deterministic
    for w in all_lassos(aps, 3 if len(aps) == 3 else 4):
        assert accepts(dba, w) == satisfies(f, w), (text, w)


def test_generations_accept_only_when_the_older_one_is_fulfilled():
    """G(a -> F b): the round completes when every request before it was answered."""
    f = to_nnf(parse("G(a -> F b)"), fold_constants=True)
    dba = progression_dba(f, Alphabet.of(("a", "b")), 100)
    assert dba is not None
    a, b, none = frozenset({"a"}), frozenset({"b"}), frozenset()
    assert accepts(dba, Lasso((), (a, b)))
    assert accepts(dba, Lasso((a,), (b,)))
    assert not accepts(dba, Lasso((a,), (none,)))  # one request never answered
    assert not accepts(dba, Lasso((), (a,)))  # a request at every step, none answered


@pytest.mark.parametrize("text", ["F G a", "G(a -> F G b)", "G(F a | G b)", "a U G b"])
def test_outside_the_fragment_is_none(text):
    f = to_nnf(parse(text), fold_constants=True)
    assert progression_dba(f, Alphabet.of(sorted(f.atoms)), 1_000) is None


def test_state_limit_gives_none():
    f = to_nnf(parse("G(p1 -> p1 U (p2 & p2 U (p3 & p3 U p4)))"), fold_constants=True)
    alphabet = Alphabet.of(sorted(f.atoms))
    assert progression_dba(f, alphabet, 1_000) is not None
    assert progression_dba(f, alphabet, 5) is None


def test_work_bound_gives_none(monkeypatch):
    """Past WORK joined classes and implications the construction gives up (None)."""
    f = parse(" U ".join(f"p{i}" for i in range(30)))
    alphabet = Alphabet.of(sorted(f.atoms))
    assert progression_dba(f, alphabet, 10_000) is not None
    monkeypatch.setattr(progression, "WORK", 100)
    assert progression_dba(f, alphabet, 10_000) is None


def test_residuals_drop_implied_terms():
    p = Progression(Alphabet.of(("a", "b")))
    a, b = Atom("a"), Atom("b")
    weak, strong = p.lift(Finally(a)), p.lift(Until(b, a))
    assert p.disj(weak, strong) == weak  # b U a implies F a
    assert p.conj(weak, strong) == strong
    assert p.lift(And(Finally(a), Or(Finally(a), Finally(b)))) == weak  # absorption


_TERMS = st.lists(st.frozensets(st.sampled_from([Atom(x) for x in "abcde"]), max_size=4))


@settings(max_examples=200, deadline=None)
@given(_TERMS)
def test_syntactic_residuals_keep_the_minimal_terms(terms):
    """With implication by identity (the Master construction's), a disjunction keeps exactly
    the terms that contain no other term."""
    kept = Progression(Alphabet.of(tuple("abcde")), syntactic=True)._antichain(terms)
    assert kept == {t for t in terms if not any(u < t for u in terms)}


def test_moves_partition_the_letters():
    alphabet = Alphabet.of(("a", "b", "c"))
    p = Progression(alphabet)
    for text in ["a U (b & X c)", "G(a -> F b)", "(a R b) | X c", "F(a & b) & G !c"]:
        moves = p.moves(p.lift(to_nnf(parse(text), fold_constants=True)))
        union = alphabet.false
        for g, _ in moves:
            assert not g.meets(union)
            union = union | g
        assert union == alphabet.true


def test_deep_and_wide_formulas():
    """No recursion over the formula: an X chain deeper than Python's recursion limit, as
    deep as NODES allows; a larger formula is not tried (None, no error)."""
    f = parse("X " * 1_990 + "a")
    dba = progression_dba(f, Alphabet.of(("a",)), 5_000)
    assert dba is not None and dba.num_states == 1_992
    assert progression_dba(parse("X " * 10_000 + "a"), Alphabet.of(("a",)), 20_000) is None


def test_deep_alternation_of_and_and_or_gives_none():
    """∨ under ∧ 280 levels deep (1,991 nodes) passed the recursion limit; now None."""
    f = Globally(Finally(Atom("a")))
    while f.size < 1_990:
        f = Or(Globally(Finally(Atom("b"))), And(Finally(Atom("c")), f))
    assert progression_dba(f, Alphabet.of(APS), 100) is None


@pytest.mark.parametrize(
    ("text", "states"),
    [
        ("G(p1 -> (p1 U (p2 & (p2 U (p3 & (p3 U p4))))))", 13),  # tableau's LDBA: 31
        ("G(p0 -> F(p1 & !p2 & X(!p2 U p3)))", 6),  # 11
    ],
)
def test_translate_keeps_the_smaller_progression_ldba(text, states):
    t = translate(parse(text))
    assert t.ldba.num_states == states
    assert t.gba.is_deterministic
    for w in all_lassos(tuple(sorted(t.formula.atoms)), 2):
        assert accepts(t.ldba.automaton, w) == satisfies(t.formula, w)
