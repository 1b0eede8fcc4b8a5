"""The Master Theorem's limit-deterministic GBA (``ltl_to_gba/master.py``): exact for every
formula it builds, limit-deterministic, and its substitutions as the theorem defines them."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import all_lassos, formulas, lassos

from ltlsynth.automata import translate as translate_module
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic
from ltlsynth.automata.gba_to_ldba.to_ldba import to_ldba
from ltlsynth.automata.ltl_to_gba import master
from ltlsynth.automata.ltl_to_gba.master import _assume, _guessable, master_gba
from ltlsynth.automata.ltl_to_gba.reduce import reduce
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.translate import translate
from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    Atom,
    Finally,
    Globally,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
)
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, satisfies

APS = ("a", "b", "c")


@settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))
@given(formulas(APS, 14), st.lists(lassos(APS, 4, 4), min_size=12, max_size=12))
def test_language_is_exact_and_limit_deterministic(f, words):
    gba = master_gba(to_nnf(f, fold_constants=True), Alphabet.of(APS), 2_000)
    if gba is None:
        return
    assert is_limit_deterministic(gba)
    for w in words:
        assert accepts(gba, w) == satisfies(f, w), w


@pytest.mark.parametrize(
    "text",
    [
        "F G a",
        "G F a",
        "a U G b",
        "G(a -> F G b)",
        "G(F a | G b)",
        "F G a | G F b",
        "G(a -> (b U (c | G b)))",
        "(G F a -> G F b) & F G c",
    ],
)
def test_known_formulas_on_every_short_lasso(text):
    f = parse(text)
    aps = tuple(sorted(f.atoms))
    gba = master_gba(to_nnf(f, fold_constants=True), Alphabet.of(aps), 2_000)
    assert gba is not None
    ldba = to_ldba(gba)
    for w in all_lassos(aps, 4 if len(aps) < 3 else 3):
        assert accepts(gba, w) == satisfies(f, w), (text, w)
        assert accepts(ldba.automaton, w) == satisfies(f, w), (text, w)


def test_substitutions():
    a, b = Atom("a"), Atom("b")
    u, m, fa = Until(a, b), StrongRelease(a, b), Finally(a)
    assert _assume(u, frozenset({u}), nu=True) is WeakUntil(a, b)
    assert _assume(m, frozenset({m}), nu=True) is Release(a, b)
    assert _assume(fa, frozenset({fa}), nu=True) is TRUE
    assert _assume(u, frozenset(), nu=True) is FALSE
    w, r, ga = WeakUntil(a, b), Release(a, b), Globally(a)
    assert _assume(w, frozenset({w}), nu=False) is TRUE
    assert _assume(w, frozenset(), nu=False) is Until(a, b)
    assert _assume(r, frozenset(), nu=False) is StrongRelease(a, b)
    assert _assume(ga, frozenset(), nu=False) is FALSE
    nested = Globally(Finally(u))
    assert _assume(nested, frozenset({Finally(u)}), nu=True) is Globally(TRUE)


def test_only_alternating_subformulas_are_guessed():
    """A U M F is guessed only under a W R G, and the other way round."""
    assert _guessable(parse("F G a")) == ([], [Globally(Atom("a"))])
    assert _guessable(parse("G F a")) == ([Finally(Atom("a"))], [])
    assert _guessable(parse("F a & G b")) == ([], [])
    assert master_gba(parse("F a & G b"), Alphabet.of(("a", "b")), 100) is None


def test_too_many_guesses_give_none(monkeypatch):
    f = parse("G F a & G F b & G F c")
    assert master_gba(f, Alphabet.of(APS), 1_000) is not None
    monkeypatch.setattr(master, "GUESSED", 2)
    assert master_gba(f, Alphabet.of(APS), 1_000) is None


def test_translate_keeps_the_smaller_guessing_ldba():
    """GF of a W: neither the G F / F G fragment nor the tableau's breakpoints see that
    guessing ``F G c`` or ``G F d`` is all it takes (228 states before)."""
    text = "GF!a & GF(c W d) & GFFe & GF(g | h) & GF(j -> k)"
    t = translate(parse(text))
    assert t.ldba.num_states <= 60
    for word in all_lassos(("a", "c", "d"), 2):
        full = Lasso(
            tuple(x | {"e", "g", "k"} for x in word.prefix),
            tuple(x | {"e", "g", "k"} for x in word.loop),
        )
        assert accepts(t.ldba.automaton, full) == satisfies(t.formula, full)


def test_the_master_gba_as_built_can_give_the_smaller_ldba():
    """A nested response pattern: the reduced Master GBA's LDBA has 26 states, the LDBA of
    the GBA as built 24 (both limit-deterministic; ``translate`` tries both)."""
    text = (
        "G(Ga & F(c -> d) -> !(!(c -> d) & (e | f) & X(!(c -> d) U (!(c -> d) & (g | h))))"
        " U ((c -> d) | j U k))"
    )
    t = translate(parse(text))
    assert t.ldba.num_states <= 24
    assert t.gba.num_states > reduce(t.gba).num_states  # the GBA as built, not its reduction


def test_a_small_ldba_lets_the_master_gba_grow_to_8s_plus_16():
    """0048: 40 states from the tableau; its Master GBA has 267 > 4·40 + 16 states, within
    8·40 + 16, and as built gives 33 (Seminator 27 + our sink)."""
    text = (
        "G(p0 -> (((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))) U "
        "(p2 | G((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))))))"
    )
    assert translate(parse(text)).ldba.num_states <= 33


def test_no_master_gba_beside_the_gf_fg_fragment(monkeypatch):
    calls = []
    monkeypatch.setattr(translate_module, "master_gba", lambda *a: calls.append(a))
    t = translate(parse("(GFp1 | FGp2) & (GFp2 | FGp3) & (GFp3 | FGp4)"))
    assert t.ldba.q_n and not calls
