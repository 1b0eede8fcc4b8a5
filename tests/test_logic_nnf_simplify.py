"""NNF and the simplifier preserve the language: every rule, and random formulas, on lassos."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from ltlsynth.logic.nnf import NnfMemo, is_nnf, to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.semantics import evaluate
from ltlsynth.logic.simplify import RULES, implies, normalize, simplify

F, G, X, U, R, W, M = Finally, Globally, Next, Until, Release, WeakUntil, StrongRelease
Template = Callable[[Formula, Formula], Formula]

# For each rule, formulas (over two random subformulas a, b) on which the rule must fire.
RULE_CASES: dict[str, list[Template]] = {
    "not_constant": [lambda a, b: Not(TRUE), lambda a, b: Not(FALSE)],
    "double_negation": [lambda a, b: Not(Not(a))],
    "next_constant": [lambda a, b: X(TRUE), lambda a, b: X(FALSE)],
    "next_suffix_invariant": [lambda a, b: X(F(G(a))), lambda a, b: X(G(F(a)))],
    "finally_constant": [lambda a, b: F(TRUE), lambda a, b: F(FALSE)],
    "finally_idempotent": [lambda a, b: F(F(a)), lambda a, b: F(G(F(a)))],
    "finally_globally_finally": [lambda a, b: F(G(F(a)))],
    "finally_until": [lambda a, b: F(U(a, b))],
    "finally_strong_release": [lambda a, b: F(M(a, b))],
    "finally_next": [lambda a, b: F(X(a))],
    "finally_absorbs_inner": [lambda a, b: F(Or(F(a), b)), lambda a, b: F(Or(b, Or(a, F(b))))],
    "globally_constant": [lambda a, b: G(TRUE), lambda a, b: G(FALSE)],
    "globally_idempotent": [lambda a, b: G(G(a)), lambda a, b: G(F(G(a)))],
    "globally_finally_globally": [lambda a, b: G(F(G(a)))],
    "globally_release": [lambda a, b: G(R(a, b))],
    "globally_weak_until": [lambda a, b: G(W(a, b))],
    "globally_next": [lambda a, b: G(X(a))],
    "globally_absorbs_inner": [lambda a, b: G(And(G(a), b)), lambda a, b: G(And(b, And(a, G(b))))],
    "globally_recurring": [
        lambda a, b: G(And(a, X(F(b)))),
        lambda a, b: G(And(F(a), b)),
        lambda a, b: G(And(a, X(And(b, X(F(a)))))),
    ],
    "finally_persistent": [
        lambda a, b: F(Or(a, X(G(b)))),
        lambda a, b: F(Or(G(a), b)),
        lambda a, b: F(Or(a, X(Or(b, X(G(a)))))),
    ],
    "globally_finally_recurring": [
        lambda a, b: G(F(And(a, X(F(b))))),
        lambda a, b: G(F(And(F(a), b))),
        lambda a, b: G(F(And(a, X(And(b, X(X(F(a)))))))),
    ],
    "finally_globally_persistent": [
        lambda a, b: F(G(Or(a, X(G(b))))),
        lambda a, b: F(G(Or(G(a), b))),
        lambda a, b: F(G(Or(a, X(Or(b, X(X(G(a)))))))),
    ],
    "finally_suffix_invariant": [
        lambda a, b: F(And(a, G(F(b)))),
        lambda a, b: F(And(F(G(a)), b)),
    ],
    "globally_suffix_invariant": [
        lambda a, b: G(Or(a, F(G(b)))),
        lambda a, b: G(Or(G(F(a)), b)),
    ],
    "conjunction": [
        lambda a, b: And(a, TRUE),
        lambda a, b: And(FALSE, a),
        lambda a, b: And(a, a),
        lambda a, b: And(And(a, b), a),
        lambda a, b: And(a, Not(a)),
        lambda a, b: And(a, Or(b, a)),
        lambda a, b: And(a, F(a)),
        lambda a, b: And(G(a), a),
        lambda a, b: And(G(Or(a, b)), G(And(a, b))),
        lambda a, b: And(X(a), And(b, X(b))),
        lambda a, b: And(F(G(a)), F(G(b))),
        lambda a, b: And(a, And(b, a)),
        lambda a, b: And(G(a), F(a)),
        lambda a, b: And(U(a, b), Or(a, b)),
    ],
    "disjunction": [
        lambda a, b: Or(a, FALSE),
        lambda a, b: Or(TRUE, a),
        lambda a, b: Or(a, a),
        lambda a, b: Or(Not(a), a),
        lambda a, b: Or(a, And(a, b)),
        lambda a, b: Or(a, G(a)),
        lambda a, b: Or(F(a), a),
        lambda a, b: Or(F(And(a, b)), F(Or(a, b))),
        lambda a, b: Or(X(a), X(b)),
        lambda a, b: Or(G(F(a)), G(F(b))),
        lambda a, b: Or(a, Or(b, a)),
        lambda a, b: Or(G(a), F(a)),
        lambda a, b: Or(R(a, b), F(b)),
    ],
    "implies_constant": [
        lambda a, b: Implies(TRUE, a),
        lambda a, b: Implies(FALSE, a),
        lambda a, b: Implies(a, TRUE),
        lambda a, b: Implies(a, FALSE),
        lambda a, b: Implies(a, a),
    ],
    "equiv_constant": [
        lambda a, b: Equiv(a, a),
        lambda a, b: Equiv(a, TRUE),
        lambda a, b: Equiv(FALSE, a),
    ],
    "xor_constant": [lambda a, b: Xor(a, a), lambda a, b: Xor(a, FALSE), lambda a, b: Xor(TRUE, a)],
    "until_constant": [
        lambda a, b: U(a, TRUE),
        lambda a, b: U(a, FALSE),
        lambda a, b: U(FALSE, a),
        lambda a, b: U(TRUE, a),
    ],
    "until_idempotent": [lambda a, b: U(a, a)],
    "until_implied": [lambda a, b: U(And(a, b), a), lambda a, b: U(G(a), F(a))],
    "release_implied": [lambda a, b: R(a, And(a, b)), lambda a, b: R(F(a), G(a))],
    "weak_until_implied": [lambda a, b: W(And(b, a), Or(a, b))],
    "strong_release_implied": [lambda a, b: M(Or(a, b), And(b, a))],
    "until_nested": [lambda a, b: U(a, U(a, b)), lambda a, b: U(U(a, b), b)],
    "until_eventual": [lambda a, b: U(a, F(b)), lambda a, b: U(a, G(F(b)))],
    "release_constant": [
        lambda a, b: R(a, TRUE),
        lambda a, b: R(a, FALSE),
        lambda a, b: R(TRUE, a),
        lambda a, b: R(FALSE, a),
    ],
    "release_idempotent": [lambda a, b: R(a, a)],
    "release_nested": [lambda a, b: R(a, R(a, b)), lambda a, b: R(R(a, b), b)],
    "release_universal": [lambda a, b: R(a, G(b)), lambda a, b: R(a, F(G(b)))],
    "weak_until_constant": [
        lambda a, b: W(a, TRUE),
        lambda a, b: W(a, FALSE),
        lambda a, b: W(FALSE, a),
        lambda a, b: W(TRUE, a),
    ],
    "weak_until_idempotent": [lambda a, b: W(a, a)],
    "weak_until_nested": [lambda a, b: W(a, W(a, b)), lambda a, b: W(W(a, b), b)],
    "weak_until_universal": [lambda a, b: W(a, G(a))],
    "strong_release_constant": [
        lambda a, b: M(a, TRUE),
        lambda a, b: M(a, FALSE),
        lambda a, b: M(FALSE, a),
        lambda a, b: M(TRUE, a),
    ],
    "strong_release_idempotent": [lambda a, b: M(a, a)],
    "strong_release_nested": [lambda a, b: M(a, M(a, b)), lambda a, b: M(M(a, b), b)],
}

ALL_RULES = {rule.__name__: rule for rules in RULES.values() for rule in rules}
CASES = [(name, i) for name, templates in RULE_CASES.items() for i in range(len(templates))]
small = formulas(atoms=("a", "b"), max_nodes=6)
words = st.lists(lassos(atoms=("a", "b"), max_prefix=3, max_loop=3), min_size=6, max_size=6)


def test_every_rule_has_cases() -> None:
    assert set(ALL_RULES) == set(RULE_CASES)


def test_every_rule_states_its_equivalence() -> None:
    for rule in ALL_RULES.values():
        assert rule.__doc__ and "=" in rule.__doc__, rule.__name__


@pytest.mark.parametrize(("name", "case"), CASES, ids=[f"{n}-{i}" for n, i in CASES])
@settings(max_examples=25, deadline=None)
@given(a=small, b=small, ws=words)
def test_rule_preserves_language(name: str, case: int, a: Formula, b: Formula, ws) -> None:
    before = RULE_CASES[name][case](a, b)
    after = ALL_RULES[name](before)
    assert after is not None, f"{name} did not fire on {to_string(before)}"
    for w in ws:
        assert evaluate(after, w) == evaluate(before, w), (to_string(before), to_string(after), w)


def test_rule_on_atoms_examples() -> None:
    a, b = Atom("a"), Atom("b")
    examples = {
        "F F a": "Fa",
        "G G a": "Ga",
        "X true": "true",
        "X false": "false",
        "F(a | b)": "F(a | b)",
        "F a | F b": "F(a | b)",
        "G a & G b": "G(a & b)",
        "a U (a U b)": "a U b",
        "(a U b) U b": "a U b",
        "G F G a": "FGa",
        "F G F a": "GFa",
        "X F G a": "FGa",
        "a U true": "true",
        "false U a": "a",
        "GFa | GFb": "GF(a | b)",
        "FGa & FGb": "FG(a & b)",
        "F X a": "XFa",
        "a & !a": "false",
        "true -> a": "a",
        "G(a & X F b)": "Ga & GFb",
        "G F(a & X F b)": "GFa & GFb",
        "F(a | X G b)": "Fa | FGb",
        "F G(a | X G b)": "FGa | FGb",
        "F(a & G F b)": "Fa & GFb",
        "G(a | F G b)": "Ga | FGb",
        "G a & G F b": "Ga & GFb",
    }
    assert a is not b
    for text, expected in examples.items():
        assert to_string(simplify(parse(text))) == expected, text


@settings(max_examples=400, deadline=None)
@given(
    x=formulas(atoms=("a", "b"), max_nodes=8),
    y=formulas(atoms=("a", "b"), max_nodes=8),
    ws=words,
)
def test_implies_is_sound(x: Formula, y: Formula, ws) -> None:
    for left, right in ((x, y), (x, Or(x, y)), (And(x, y), y), (G(x), F(x)), (U(x, y), Or(x, y))):
        if implies(left, right):
            for w in ws:
                assert all(
                    not p or q for p, q in zip(evaluate(left, w), evaluate(right, w), strict=True)
                )


def test_implies_examples() -> None:
    yes = [
        "G a => F a",
        "a & b => a",
        "a => a | b",
        "a U b => a | b",
        "G b => a R b",
        "a & b => a M b",
        "X (a & b) => X a",
        "a U b => (a | c) W b",
        "F G a => F a",
    ]
    no = ["F a => G a", "a => a & b", "a | b => a", "a => X a", "F a => a U b"]
    for text in yes + no:
        left, right = (parse(t) for t in text.split(" => "))
        assert implies(left, right) is (text in yes), text


@settings(max_examples=300, deadline=None)
@given(f=formulas(atoms=("a", "b", "c"), max_nodes=20), ws=words)
def test_nnf_preserves_language(f: Formula, ws) -> None:
    n = to_nnf(f)
    assert is_nnf(n)
    for w in ws:
        assert evaluate(n, w) == evaluate(f, w)


@settings(max_examples=300, deadline=None)
@given(f=formulas(atoms=("a", "b"), max_nodes=20), ws=words)
def test_simplify_and_normalize_preserve_language(f: Formula, ws) -> None:
    s, m = simplify(f), normalize(f)
    assert is_nnf(m)
    assert simplify(s) is s, "simplify is idempotent"
    # smaller, but for the suffix-invariance rules' one G or F per goal: G (a & F b) = G a & G F b
    temporal = sum(isinstance(g, (Finally, Globally)) for g in f.subformulas())
    assert s.size <= f.size + temporal
    for w in ws:
        expected = evaluate(f, w)
        assert evaluate(s, w) == expected
        assert evaluate(m, w) == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("!(a U b)", "!a R !b"),
        ("!(a R b)", "!a U !b"),
        ("!(a W b)", "!a M !b"),
        ("!(a M b)", "!a W !b"),
        ("!X a", "X!a"),
        ("!F a", "G!a"),
        ("!G a", "F!a"),
        ("a -> b", "!a | b"),
        ("!(a & b)", "!a | !b"),
        ("a xor b", "a & !b | !a & b"),
        ("a <-> b", "a & b | !a & !b"),
        ("!!a", "a"),
        ("!true", "false"),
    ],
)
def test_nnf_dualities(text: str, expected: str) -> None:
    assert to_string(to_nnf(parse(text))) == expected


def test_normalize_is_nnf_on_reference_missions() -> None:
    melas = parse("F (t1 & F t2) & G (t2 -> G t2) & G (u -> G u)")
    m = normalize(melas)
    assert is_nnf(m)
    assert m.atoms == melas.atoms


def test_deep_formulas_do_not_recurse() -> None:
    f = Atom("a")
    for i in range(3000):
        f = Not(f) if i % 2 else Next(f)
    assert is_nnf(normalize(f))
    chain = parse(" & ".join(f"p{i}" for i in range(1500)))
    assert simplify(chain) is chain


@pytest.mark.parametrize(
    "text",
    [
        "G" + "X" * 2000 + "a",
        "F" + "X" * 2000 + "a",
        "F (" + " U (".join(f"p{i}" for i in range(1500)) + ")" * 1500,
        "G (" + " R (".join(f"p{i}" for i in range(1500)) + ")" * 1500,
        "true U (" * 1500 + "a" + ")" * 1500,
        "!(" * 1500 + "a -> b" + ")" * 1500,
        "G[0..1000] a & F[0..1000] b",
    ],
)
def test_deep_rewrites_do_not_recurse(text: str) -> None:
    assert is_nnf(normalize(parse(text)))


def test_normalize_can_skip_alternative_rules() -> None:
    from ltlsynth.logic.simplify import ALTERNATIVE

    f = parse("F(a | X G b)")
    assert to_string(normalize(f)) == "Fa | FGb"
    assert to_string(normalize(f, skip=ALTERNATIVE)) == "F(a | XGb)"
    assert to_string(normalize(f)) == "Fa | FGb"  # the skip list does not stick


@settings(max_examples=100, deadline=None)
@given(st.lists(formulas(), min_size=1, max_size=5), st.booleans())
def test_a_shared_memo_gives_what_fresh_conversions_give(fs: list, fold: bool) -> None:
    memo = NnfMemo()
    for f in fs + [Not(f) for f in fs]:  # later calls meet what earlier ones converted
        assert to_nnf(f, fold_constants=fold, memo=memo) is to_nnf(f, fold_constants=fold)


def test_a_shared_memo_converts_each_subformula_once(monkeypatch) -> None:
    import ltlsynth.logic.nnf as nnf_module

    calls = []
    real = nnf_module._both
    monkeypatch.setattr(nnf_module, "_both", lambda *a: calls.append(1) or real(*a))
    chain = parse("X(a & " * 400 + "b" + ")" * 400)
    memo = NnfMemo()
    obligations = [chain]
    while isinstance(obligations[-1], Next):  # each obligation holds the next one
        obligations.append(obligations[-1].arg.right)
    for f in obligations:  # as the tableau negates one obligation per state
        to_nnf(Not(f), fold_constants=True, memo=memo)
    assert len(calls) <= 3 * chain.size  # not one walk over the rest per obligation
