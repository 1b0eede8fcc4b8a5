"""The printer: Spot syntax, minimal parentheses, quoting, and the parse/print round trip."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Binary,
    Const,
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
    Unary,
    Until,
    WeakUntil,
    Xor,
)
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import Abbreviator, printed_length, quote_atom, to_string

a, b, c = Atom("a"), Atom("b"), Atom("c")


@pytest.mark.parametrize(
    ("formula", "text"),
    [
        (And(a, And(b, c)), "a & (b & c)"),
        (And(And(a, b), c), "a & b & c"),
        (Implies(a, Implies(b, c)), "a -> b -> c"),
        (Implies(Implies(a, b), c), "(a -> b) -> c"),
        (Until(a, Until(b, c)), "a U b U c"),
        (Until(Until(a, b), c), "(a U b) U c"),
        (And(Until(a, b), c), "a U b & c"),
        (Until(a, And(b, c)), "a U (b & c)"),
        (Until(Not(a), b), "!a U b"),
        (Not(Until(a, b)), "!(a U b)"),
        (Or(a, And(b, c)), "a | b & c"),
        (And(Or(a, b), c), "(a | b) & c"),
        (Or(a, Xor(b, c)), "a | b xor c"),
        (Xor(Or(a, b), c), "(a | b) xor c"),
        (Equiv(a, Implies(b, c)), "a <-> b -> c"),
        (Globally(Finally(a)), "GFa"),
        (Next(Not(a)), "X!a"),
        (Finally(And(a, Finally(b))), "F(a & Fb)"),
        (Implies(Finally(a), Globally(b)), "Fa -> Gb"),
        (And(TRUE, FALSE), "true & false"),
    ],
)
def test_minimal_parentheses(formula: object, text: str) -> None:
    assert to_string(formula) == text
    assert parse(text) is formula


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("a", "a"),
        ("p_1.x", "p_1.x"),
        ("true", '"true"'),
        ("xor", '"xor"'),
        ("G", '"G"'),
        ("Room A", '"Room A"'),
        ('say "hi"', '"say \\"hi\\""'),
        ("a\\b", '"a\\\\b"'),
        ("1x", '"1x"'),
    ],
)
def test_quoting(name: str, text: str) -> None:
    assert quote_atom(name) == text
    assert parse(text) is Atom(name)


def test_unicode_form() -> None:
    f = parse("G(a -> F b) & !c U X d")
    assert to_string(f, unicode=True) == "□(a → ◇ b) ∧ ¬c U ◯ d"


def test_deep_formula_prints_without_recursion() -> None:
    f = a
    for _ in range(5000):
        f = Next(f)
    assert to_string(f) == "X" * 5000 + "a"


@settings(max_examples=300, deadline=None)
@given(formulas(atoms=("a", "b", "true", "Room 1", 'q"x'), max_nodes=30))
def test_round_trip_print_then_parse(f: object) -> None:
    assert parse(to_string(f)) is f


@settings(max_examples=300, deadline=None)
@given(formulas(atoms=("a", "b", "true", "Room 1", 'q"x'), max_nodes=30))
def test_round_trip_of_the_unicode_form(f: object) -> None:
    assert parse(to_string(f, unicode=True)) is f


@pytest.mark.parametrize(
    ("text", "ascii"),
    [("○ a 𝖴 b 𝖱 c", "Xa U b R c"), ("a ⇒ b ⇔ c", "a -> b <-> c"), ("a 𝖶 b 𝖬 c", "a W b M c")],
)
def test_spots_unicode_spellings_parse(text: str, ascii: str) -> None:
    assert parse(text) is parse(ascii)


@settings(max_examples=200, deadline=None)
@given(formulas(max_nodes=30))
def test_printed_form_is_stable(f: object) -> None:
    once = to_string(f)
    assert to_string(parse(once)) == once


_SPELLINGS: dict[type, list[str]] = {
    Not: ["!", "~"],
    Next: ["X", "X[!]"],
    Finally: ["F", "<>"],
    Globally: ["G", "[]"],
    And: ["&", "&&", "/\\"],
    Or: ["|", "||", "\\/"],
    Xor: ["xor", "^"],
    Implies: ["->", "=>", "-->"],
    Equiv: ["<->", "<=>", "<-->"],
    Until: ["U"],
    Release: ["R", "V"],
    WeakUntil: ["W"],
    StrongRelease: ["M"],
}


@st.composite
def spelled(draw: st.DrawFn, max_nodes: int = 20) -> tuple[object, str]:
    """A random formula and a fully parenthesised text of it with random spellings, spacing,
    comments and quoting."""
    f = draw(formulas(atoms=("a", "b", "p_1"), max_nodes=max_nodes))
    space = st.sampled_from(["", " ", "  ", "\n", "\t", " # note\n"])

    def render(node: object) -> str:
        match node:
            case Const(value):
                return draw(st.sampled_from(["true", "1"] if value else ["false", "0"]))
            case Atom(name):
                return draw(st.sampled_from([name, f'"{name}"']))
            case Unary(arg):
                op = draw(st.sampled_from(_SPELLINGS[type(node)]))
                return f"{op}{draw(space)}({render(arg)})"
            case Binary(left, right):
                op = draw(st.sampled_from(_SPELLINGS[type(node)]))
                return f"({draw(space)}{render(left)} {op}{draw(space)} {render(right)})"
        raise AssertionError(node)

    return f, render(f)


@settings(max_examples=200, deadline=None)
@given(spelled())
def test_every_spelling_and_redundant_parentheses_parse_the_same(case) -> None:
    f, text = case
    assert parse(text) is f


@settings(max_examples=200, deadline=None)
@given(formulas(atoms=("a", "b", "p_1"), max_nodes=20), st.integers(1, 40))
def test_abbreviation_is_a_prefix_of_the_text(f, limit: int) -> None:
    text, short = to_string(f), Abbreviator(limit)
    assert short(f) == (text if len(text) <= limit else text[:limit] + "…")
    for g in f.subformulas():  # the shared prefixes give the same answers
        full = to_string(g)
        assert short(g) == (full if len(full) <= limit else full[:limit] + "…")


def test_abbreviating_a_deep_chain_is_linear() -> None:
    short = Abbreviator(50, unicode=True)
    f = parse("X " * 10_000 + "a")
    assert short(f) == "◯ " * 25 + "…"
    assert short(f.arg) == short(f)


@settings(max_examples=200, deadline=None)
@given(formulas(atoms=("a", "b", "p_1"), max_nodes=20), st.integers(0, 40), st.booleans())
def test_a_cut_text_is_its_prefix_and_the_length_is_the_text_length(
    f, limit: int, unicode: bool
) -> None:
    text = to_string(f, unicode=unicode)
    assert printed_length(f, unicode=unicode) == len(text)
    cut = to_string(f, unicode=unicode, limit=limit)
    assert cut == (text if len(text) <= limit else text[:limit] + "…")


def _equivalence_chain(levels: int) -> Formula:
    """``p0 <-> (p1 <-> … q)`` in negation normal form: each level holds its operands
    twice, so the text doubles per level while the formula grows by four nodes."""
    text = "q"
    for i in range(levels):
        text = f"(p{i % 5} <-> {text})"
    return to_nnf(parse(text))


def test_a_shared_formula_is_measured_and_cut_without_printing_it() -> None:
    f = _equivalence_chain(60)  # 2^60 copies of q: its whole text could never be built
    length = printed_length(f)
    assert length > 2**60
    assert printed_length(f, unicode=True) > 2**60
    cut = to_string(f, limit=1000)
    assert len(cut) == 1001 and cut.endswith("…")
    assert cut.startswith("p4 & (p3 & (p2 & (p1 & (p0 & (p4 & (")
    assert Abbreviator()(f) == cut  # a state name: NAME_LIMIT characters
