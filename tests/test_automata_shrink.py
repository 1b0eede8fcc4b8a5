"""The size reductions: extra rewrites, the G F / F G construction, merging of Q_D states."""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from strategies import automata, formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic
from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.gba_to_ldba.gf_fg import (
    gf_fg_ldba,
    gf_fg_terms,
    recurrence_counter,
    recurrences,
)
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.passes.merge_equivalent import merge_equivalent
from ltlsynth.automata.ltl_to_gba.product import product
from ltlsynth.automata.ltl_to_gba.reduce import reduce
from ltlsynth.automata.ltl_to_gba.tableau import tableau
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.guards import equivalent_over
from ltlsynth.automata.translate import translate
from ltlsynth.logic.deterministic_form import deterministic_form
from ltlsynth.logic.formula import And, Atom, Finally, Formula, Globally, Not, Or
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.semantics import Lasso, satisfies

ATOMS = ("a", "b", "c")


# ---------------------------------------------------------------- logic.deterministic_form
@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    formulas(ATOMS, 16),
    st.lists(lassos(ATOMS, 4, 4), min_size=10, max_size=10),
    st.booleans(),
)
def test_rewritten_form_keeps_the_semantics(f, words, exclusive):
    alphabet = Alphabet.of(ATOMS, frozenset(ATOMS) if exclusive else frozenset())
    f = to_nnf(f, fold_constants=True)
    g = deterministic_form(f, equivalent_over(alphabet))
    for w in words:
        if exclusive and any(len(x) > 1 for x in w.prefix + w.loop):
            continue
        assert satisfies(g, w) == satisfies(f, w), to_string(g)


def _small_lassos():
    letters = [frozenset(a for i, a in enumerate(ATOMS) if k >> i & 1) for k in range(8)]
    for prefix in [[]] + [[x] for x in letters]:
        for loop in [[x] for x in letters] + [[x, y] for x in letters for y in letters]:
            yield Lasso.of(prefix, loop)


@pytest.mark.parametrize(
    "text",
    [
        "F(a & F b)",
        "F(a & !b & GF c)",
        "F((a | b) & (F c | GF a))",
        "G !a | F(a & F b)",
        "G a | (a U b)",
        "a U (b | G a)",
        "(a | b) U (c | G(a | b))",
        "G(!a | X(G !b | F(b & F c)))",
    ],
)
def test_rewrite_patterns_on_all_small_lassos(text):
    f = to_nnf(parse(text), fold_constants=True)
    g = deterministic_form(f, equivalent_over(Alphabet.of(ATOMS, frozenset())))
    assert g is not f
    for w in _small_lassos():
        assert satisfies(g, w) == satisfies(f, w), (to_string(g), w)


def test_rewrites_of_the_response_pattern():
    alphabet = Alphabet.of(("p0", "p1", "p2"), frozenset())
    f = to_nnf(parse("G(!p0 | X(G !p1 | F(p1 & F p2)))"), fold_constants=True)
    assert to_string(deterministic_form(f, equivalent_over(alphabet))) == (
        "G(!p0 | X(!p1 W (p1 & Fp2)))"
    )
    g = to_nnf(parse("a U (b | G a)"), fold_constants=True)
    ab = equivalent_over(Alphabet.of(("a", "b"), frozenset()))
    assert to_string(deterministic_form(g, ab)) == "a W b"
    h = to_nnf(parse("F(a & X b)"), fold_constants=True)  # X b is not F-closed: no rewrite
    assert deterministic_form(h, ab) is h


def test_rewrite_makes_the_worst_formula_small():
    t = translate(parse("G((p0 & XFp1) -> XF(p1 & Fp2))"))
    assert t.ldba.num_states == 4  # was 25; Spot's deterministic BA has 4 as well
    assert not t.ldba.q_n


# ---------------------------------------------------------------- gf_fg (G F / F G)
@st.composite
def _gf_fg(draw: st.DrawFn, depth: int = 3) -> Formula:
    if depth == 0 or draw(st.booleans()):
        p = draw(st.sampled_from([Atom(a) for a in ATOMS] + [Not(Atom(a)) for a in ATOMS]))
        if draw(st.booleans()):
            p = Or(p, draw(st.sampled_from([Atom(a) for a in ATOMS])))
        return Globally(Finally(p)) if draw(st.booleans()) else Finally(Globally(p))
    op = draw(st.sampled_from([And, Or]))
    return op(draw(_gf_fg(depth - 1)), draw(_gf_fg(depth - 1)))


@st.composite
def _safe_gf_fg(draw: st.DrawFn) -> Formula:
    """A formula of the fragment, often under a safety conjunct ``G s`` (s propositional)."""
    f = draw(_gf_fg())
    if draw(st.booleans()):
        s = draw(st.sampled_from([Not(Atom(a)) for a in ATOMS] + [Or(Atom("a"), Not(Atom("b")))]))
        f = And(f, Globally(s)) if draw(st.booleans()) else And(Globally(s), f)
    return f


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck))
@given(_safe_gf_fg(), st.lists(lassos(ATOMS, 3, 4), min_size=12, max_size=12), st.booleans())
def test_gf_fg_ldba_is_exact(f, words, exclusive):
    alphabet = Alphabet.of(ATOMS, frozenset(ATOMS) if exclusive else frozenset())
    fragment = gf_fg_terms(f, alphabet)
    if fragment is None:  # unsatisfiable
        assert not translate(f, exclusive="all" if exclusive else ()).ldba.acceptance[0]
        return
    negation = reduce(tableau(to_nnf(Not(f), fold_constants=True), alphabet))
    ldba = gf_fg_ldba(f, fragment, alphabet, negation)
    aut = ldba.automaton
    assert aut.is_complete and is_limit_deterministic(aut)
    for w in words:
        if exclusive and any(len(x) > 1 for x in w.prefix + w.loop):
            continue
        assert accepts(aut, w) == satisfies(f, w)


def test_gf_fg_terms_drop_implied_ones():
    alphabet = Alphabet.of(("a", "b"), frozenset())
    # = GF a | FG(a & b), and FG(a & b) implies GF a: one term
    f = parse("(GF a | FG b) & (GF a | FG (a & b))")
    true, a = alphabet.true, alphabet.ap("a")
    assert gf_fg_terms(f, alphabet) == (true, {(true, frozenset({a}))})
    assert len(gf_fg_terms(parse("(GF a | FG b) & (GF b | FG a)"), alphabet).terms) == 3
    assert gf_fg_terms(parse("F(a & G b)"), alphabet) is None  # outside the fragment
    assert gf_fg_terms(parse("G(a -> X b) & GF a"), alphabet) is None  # not propositional
    # G F a implies G F (a | b); G F (a & b) implies G F a (and under G b they are one)
    assert gf_fg_terms(parse("GF a & GF (a | b)"), alphabet) == (true, {(true, frozenset({a}))})
    b = alphabet.ap("b")
    terms = gf_fg_terms(parse("G b & GF a & GF (a & b)"), alphabet).terms
    assert terms == {(b, frozenset({a & b}))}


def test_a_safety_conjunct_restricts_the_terms():
    alphabet = Alphabet.of(("a", "b", "u"), frozenset())
    a, b, u = (alphabet.ap(x) for x in "abu")
    safe = ~u
    f = parse("GF a & G !u & (GF b | FG a)")
    assert gf_fg_terms(f, alphabet) == (safe, {(safe, frozenset({a, b})), (a & safe, frozenset())})
    # G F u under G !u can never hold, and G !u & G u is empty
    assert gf_fg_terms(parse("G !u & GF u"), alphabet) is None
    assert gf_fg_terms(parse("G !u & G u"), alphabet) is None


def test_a_patrol_that_avoids_is_one_counter_and_the_sink():
    """Without exclusive labels the tableau's first state has 2^10 covers; the fragment
    builds the cyclic counter restricted to the safe letters, 10 levels."""
    text = " & ".join(f"G F t{i}" for i in range(10)) + " & G !u"
    ldba = translate(parse(text)).ldba
    assert not ldba.q_n and ldba.num_states == 11 and len(ldba.sinks) == 1


def test_a_conjunction_of_g_f_is_one_deterministic_counter():
    f = parse("GF a & GF b & GF c")
    alphabet = Alphabet.of(ATOMS, frozenset())
    ldba = gf_fg_ldba(f, gf_fg_terms(f, alphabet), alphabet, None)
    assert not ldba.q_n and ldba.num_states == 3  # a level per conjunct, a set per level
    assert len(ldba.acceptance) == 3
    assert translate(parse("GFp0 & GFp1 & GFp2 & GFp3 & GFp4")).ldba.num_states == 5
    # one G F: one level cannot tell a letter of p from the others, so "round complete" too
    assert translate(parse("GF a")).ldba.num_states == 2


def test_gf_fg_chain_matches_seminator():
    text = " & ".join(f"(GFp{i} | FGp{i + 1})" for i in range(1, 6))
    t = translate(parse(text))
    assert t.ldba.num_states <= 45  # Seminator: 44 + our sink; was 102
    assert t.total_seconds < 30


# ---------------------------------------------------------------- merge_equivalent
def _dba(n: int, edges, accepting) -> PartialLDBA:
    """A DBA over {a}, its guards given as truth tables (bit 1: a, bit 0: not a)."""
    al = Alphabet.of(("a",), frozenset())
    edges = [(s, d, al.from_table(g)) for s, d, g in edges]
    aut = Automaton.build(al, n, [0], edges, [accepting])
    return PartialLDBA(aut, frozenset(), tuple(str(q) for q in range(n)))


def test_merge_refuses_gfa_two_states():
    # 0 = "saw !a", 1 = "saw a" (accepting): same language G F a, but one state cannot say both
    a, na = 0b10, 0b01
    dba = _dba(2, [(0, 1, a), (0, 0, na), (1, 1, a), (1, 0, na)], [1])
    assert merge_equivalent(dba) is dba


def test_merge_joins_copies():
    # two accepting copies of G a (0 and 1, swapping on a): one state suffices
    a = 0b10
    dba = _dba(2, [(0, 1, a), (1, 0, a)], [0, 1])
    merged = merge_equivalent(dba)
    assert merged.num_states == 1 and not merged.q_n and merged.names == ("0",)


def test_merge_picks_marks_that_keep_every_cycle():
    # G F a with a redundant non-accepting copy 2 of state 0: 0 and 2 merge, 1 stays apart
    a, na = 0b10, 0b01
    edges = [(0, 1, a), (0, 2, na), (2, 1, a), (2, 0, na), (1, 1, a), (1, 0, na)]
    merged = merge_equivalent(_dba(3, edges, [1])).automaton
    assert merged.num_states == 2
    for w in ("a", "!a", "a;!a", "!a;!a;a"):
        word = parse_lasso(w)
        assert accepts(merged, word) == satisfies(parse("G F a"), word)


def parse_lasso(loop: str):
    """A lasso (empty prefix) from ``;``-separated letters ``a`` / ``!a``."""
    letters = [frozenset() if x.startswith("!") else frozenset({"a"}) for x in loop.split(";")]
    return Lasso.of([], letters)


def test_conjunction_of_response_chains_got_smaller():
    t = translate(parse("(GFa1 | FGb1) & (GFa2 | FGb2)"))
    assert t.ldba.num_states <= 10  # Seminator 9 + sink; was 11


# ---------------------------------------------------------------- scc.cyclic_sccs
@settings(max_examples=150, deadline=None)
@given(st.integers(1, 12), st.data())
def test_cyclic_sccs_agree_with_networkx(n, data):
    succ = {
        q: sorted(set(data.draw(st.lists(st.integers(0, n - 1), max_size=3)))) for q in range(n)
    }
    nodes = set(data.draw(st.lists(st.integers(0, n - 1), max_size=n)))
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from((q, d) for q in nodes for d in succ[q] if d in nodes)
    want = sorted(
        sorted(c)
        for c in nx.strongly_connected_components(g)
        if len(c) > 1 or g.has_edge(min(c), min(c))
    )
    assert sorted(sorted(c) for c in cyclic_sccs(nodes, succ.__getitem__)) == want
    roots = [q for q in nodes if q % 2 == 0]
    seen = set()
    for r in roots:
        seen |= nx.descendants(g, r) | {r}
    from_roots = [c for c in want if set(c) <= seen]
    assert sorted(sorted(c) for c in cyclic_sccs(nodes, succ.__getitem__, roots)) == from_roots


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(automata(), automata(), st.lists(lassos(("a", "b"), 3, 4), min_size=12, max_size=12))
def test_the_product_accepts_what_both_accept(a: Automaton, b: Automaton, words) -> None:
    both = product(a, b, 1_000)
    for w in words:
        assert accepts(both, w) == (accepts(a, w) and accepts(b, w))


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    formulas(ATOMS, 8),
    st.lists(st.sampled_from(ATOMS), min_size=2, max_size=3, unique=True),
    st.booleans(),
    st.lists(lassos(ATOMS, 3, 4), min_size=12, max_size=12),
)
def test_recurrences_beside_other_conjuncts_keep_the_language(rest, recurring, safe, words):
    """``G F p ∧ G F q ∧ (G !c) ∧ χ``: the recurrence product is a candidate, the LDBA
    chosen among all of them reads the formula's language."""
    f = rest
    for p in recurring:
        f = And(f, Globally(Finally(Atom(p))))
    if safe:
        f = And(Globally(Not(Atom("c"))), f)
    alphabet = Alphabet.of(ATOMS)
    split = recurrences(f, alphabet)
    assume(split is not None)  # χ may itself be one of the G F conjuncts
    counter = recurrence_counter(split.always, split.levels, alphabet)
    rest = reduce(tableau(to_nnf(split.rest, fold_constants=True), alphabet))
    candidate = product(rest, counter, 10_000)
    chosen = translate(f).ldba.automaton
    for w in words:
        assert accepts(candidate, w) == accepts(chosen, w) == satisfies(f, w)


def test_a_patrol_with_a_response_is_the_product_of_two_small_automata():
    """Eight patrol targets, recharging when low, never u, without exclusive labels: the
    tableau of the whole formula took 45 s for 769 states."""
    targets = " & ".join(f"G F t{i}" for i in range(8))
    f = parse(f"{targets} & G(low -> (!move U charge)) & G F charge & G !u")
    split = recurrences(f, Alphabet.of(f.atoms))
    assert split is not None and len(split.levels) == 9
    ldba = translate(f).ldba
    assert not ldba.q_n and ldba.num_states == 19  # 9 levels x (charge owed or not), the sink
