"""The LTL parser: Spot's syntax, precedence and associativity, propositions, comments, files."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark import Lark
from lark.common import ParserConf
from lark.parsers.lalr_analysis import LALR_Analyzer
from strategies import lassos

from ltlsynth.errors import SpecError
from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Equiv,
    Finally,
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
from ltlsynth.logic.parser import parse, parse_file
from ltlsynth.logic.semantics import satisfies

a, b, c, d = Atom("a"), Atom("b"), Atom("c"), Atom("d")


def test_grammar_has_no_lalr_conflicts() -> None:
    grammar = Lark.open_from_package("ltlsynth.grammars", "ltl.lark", parser="lalr", lexer="basic")
    analyzer = LALR_Analyzer(ParserConf(grammar.rules, {}, ["start"]), strict=True)
    analyzer.compute_lalr()  # raises GrammarError on any shift/reduce or reduce/reduce conflict


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # Spot's precedence: unary > U R W M > & > xor > | > -> <->
        ("a U b & c", And(Until(a, b), c)),
        ("c & a U b", And(c, Until(a, b))),
        ("!a U b", Until(Not(a), b)),
        ("X a U b", Until(Next(a), b)),
        ("F a -> G b", Implies(Finally(a), Globally(b))),
        ("a -> b -> c", Implies(a, Implies(b, c))),
        ("a <-> b <-> c", Equiv(a, Equiv(b, c))),
        ("a <-> b -> c", Equiv(a, Implies(b, c))),
        ("a -> b <-> c", Implies(a, Equiv(b, c))),
        ("a U b U c", Until(a, Until(b, c))),
        ("a U b R c", Until(a, Release(b, c))),
        ("a W b M c", WeakUntil(a, StrongRelease(b, c))),
        ("a & b & c", And(And(a, b), c)),
        ("a | b | c", Or(Or(a, b), c)),
        ("a xor b xor c", Xor(Xor(a, b), c)),
        ("a | b & c", Or(a, And(b, c))),
        ("a & b | c", Or(And(a, b), c)),
        ("a | b xor c", Or(a, Xor(b, c))),
        ("a xor b & c", Xor(a, And(b, c))),
        ("a & b -> c | d", Implies(And(a, b), Or(c, d))),
        ("a | b -> c", Implies(Or(a, b), c)),
        ("!a & b", And(Not(a), b)),
        ("!(a & b)", Not(And(a, b))),
        ("(a -> b) -> c", Implies(Implies(a, b), c)),
        ("(a U b) U c", Until(Until(a, b), c)),
    ],
)
def test_precedence_and_associativity(text: str, expected: object) -> None:
    assert parse(text) is expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("GFa", Globally(Finally(a))),
        ("XXa", Next(Next(a))),
        ("F!a", Finally(Not(a))),
        ("Ga", Globally(a)),
        ("G!a", Globally(Not(a))),
        ("FGa", Finally(Globally(a))),
        ("XFp1", Next(Finally(Atom("p1")))),
        ("Ftrue", Finally(TRUE)),
        ("X[!]a", Next(a)),
        ("X [ ! ] a", Next(a)),
        ("<>[]a", Finally(Globally(a))),
        ("[]<>a", Globally(Finally(a))),
        ("~a", Not(a)),
        ("aUb", Atom("aUb")),
        ("a U b", Until(a, b)),
    ],
)
def test_unary_operators_without_spaces(text: str, expected: object) -> None:
    assert parse(text) is expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a & b", And(a, b)),
        ("a && b", And(a, b)),
        ("a /\\ b", And(a, b)),
        ("a | b", Or(a, b)),
        ("a || b", Or(a, b)),
        ("a \\/ b", Or(a, b)),
        ("a xor b", Xor(a, b)),
        ("a ^ b", Xor(a, b)),
        ("a -> b", Implies(a, b)),
        ("a => b", Implies(a, b)),
        ("a --> b", Implies(a, b)),
        ("a <-> b", Equiv(a, b)),
        ("a <=> b", Equiv(a, b)),
        ("a <--> b", Equiv(a, b)),
        ("a R b", Release(a, b)),
        ("a V b", Release(a, b)),
        ("a W b", WeakUntil(a, b)),
        ("a M b", StrongRelease(a, b)),
    ],
)
def test_operator_spellings(text: str, expected: object) -> None:
    assert parse(text) is expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("true", TRUE),
        ("false", FALSE),
        ("1", TRUE),
        ("0", FALSE),
        ("p_1.x", Atom("p_1.x")),
        ("_tmp", Atom("_tmp")),
        ("aB9", Atom("aB9")),
        ("truex", Atom("truex")),
        ("xorb", Atom("xorb")),
        ('"true"', Atom("true")),
        ('"Room A"', Atom("Room A")),
        ('"say \\"hi\\""', Atom('say "hi"')),
        ('"back\\\\slash"', Atom("back\\slash")),
        ('"# not a comment"', Atom("# not a comment")),
        ('"G"', Atom("G")),
    ],
)
def test_constants_and_propositions(text: str, expected: object) -> None:
    assert parse(text) is expected


def test_comments_blank_lines_and_many_lines() -> None:
    text = "# mission\n\nF (t1   # first target\n   & F t2)\n\n# done\n"
    assert parse(text) is Finally(And(Atom("t1"), Finally(Atom("t2"))))


def test_byte_order_mark_is_ignored() -> None:
    assert parse("\ufeffa") is a


def test_equal_formulas_are_one_object() -> None:
    assert parse("F(a & b)") is parse("F (a&&b)  # same")


def test_parse_file_reads_utf8(tmp_path) -> None:
    path = tmp_path / "m.ltl"
    path.write_text('# ünïcode comment\nG "zone é" -> F b\n', encoding="utf-8")
    assert parse_file(path) is Implies(Globally(Atom("zone é")), Finally(b))


def test_parse_file_errors_name_the_file(tmp_path) -> None:
    with pytest.raises(SpecError, match="no such file"):
        parse_file(tmp_path / "missing.ltl")
    with pytest.raises(SpecError, match="is a directory"):
        parse_file(tmp_path)
    bad = tmp_path / "bad.ltl"
    bad.write_bytes(b"F a &\n b \xff\n")
    with pytest.raises(SpecError, match=r"bad\.ltl:2:4: the file is not valid UTF-8"):
        parse_file(bad)
    empty = tmp_path / "empty.ltl"
    empty.write_text("# nothing\n\n")
    with pytest.raises(SpecError, match="no formula"):
        parse_file(empty)


def test_deep_nesting_parses_without_recursion() -> None:
    depth = 5000
    f = parse("(" * depth + "a" + ")" * depth)
    assert f is a
    chain = parse("X" * depth + "a")
    assert chain.size == depth + 1
    conj = parse(" & ".join(f"p{i}" for i in range(3000)))
    assert conj.size == 2 * 3000 - 1


def test_error_message_has_position_caret_and_expectation() -> None:
    with pytest.raises(SpecError) as info:
        parse("F (a &\n  & b)", source="m.ltl")
    lines = str(info.value).splitlines()
    assert lines[0] == "m.ltl:2:3: missing operand before '&'"
    assert lines[1] == "    & b)"
    assert lines[2] == "    ^"
    assert lines[3].startswith("expected an operand")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("X[3] a", Next(Next(Next(a)))),
        ("X[0] a", a),
        ("X [ 2 ] a", Next(Next(a))),
        ("F[1..2] a", Next(Or(a, Next(a)))),
        ("F[0:1] a", Or(a, Next(a))),
        ("G[0..2] a", And(a, Next(And(a, Next(a))))),
        ("F[2..] a", Next(Next(Finally(a)))),
        ("G[1:] a", Next(Globally(a))),
        ("G[1..1] a U b", Until(Next(a), b)),
    ],
)
def test_spot_bounded_operators_expand(text: str, expected: object) -> None:
    assert parse(text) is expected


@settings(max_examples=100, deadline=None)
@given(
    w=lassos(atoms=("a",), max_prefix=5, max_loop=3), low=st.integers(0, 4), span=st.integers(0, 4)
)
def test_bounded_operators_mean_what_spot_says(w, low: int, span: int) -> None:
    high = low + span
    at = [("a" in w.letter(i)) for i in range(high + 1)]
    assert satisfies(parse(f"F[{low}..{high}] a"), w) is any(at[low:])
    assert satisfies(parse(f"G[{low}..{high}] a"), w) is all(at[low:])
    assert satisfies(parse(f"X[{low}] a"), w) is at[low]


def test_bounded_operator_errors() -> None:
    with pytest.raises(SpecError, match="empty range"):
        parse("F[3..1] a")
    with pytest.raises(SpecError, match="bound too large"):
        parse("G[0..100000] a")
