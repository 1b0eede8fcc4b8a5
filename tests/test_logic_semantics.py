"""The lasso semantics (the oracle of every test) on hand-made words with known answers."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from strategies import formulas, lassos

from ltlsynth.logic.formula import Not, Or
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import Lasso, evaluate, satisfies


def word(prefix: str, loop: str) -> Lasso:
    """``"a,b.c"``-style letters: letters separated by spaces, propositions by commas, '-' = {}."""

    def letters(text: str) -> list[set[str]]:
        return [set() if x == "-" else set(x.split(",")) for x in text.split()]

    return Lasso.of(letters(prefix), letters(loop))


@pytest.mark.parametrize(
    ("formula", "prefix", "loop", "expected"),
    [
        ("a", "a", "-", True),
        ("a", "-", "a", False),
        ("X a", "- a", "-", True),
        ("X X a", "-", "- a", True),  # {} {} a {} a ...
        ("X X a", "-", "a -", False),  # {} a {} a ...
        ("X X X a", "-", "- a", False),
        ("X X X X a", "-", "- a", True),  # wraps around the loop
        ("F a", "- - -", "- a", True),
        ("F a", "- - a", "-", True),
        ("F a", "a", "-", True),
        ("F a", "- -", "-", False),
        ("G a", "a a", "a", True),
        ("G a", "a", "a a -", False),
        ("G F a", "-", "- - a", True),
        ("G F a", "a a a", "-", False),
        ("F G a", "- -", "a", True),
        ("F G a", "a a", "a -", False),
        ("a U b", "a a", "b", True),
        ("a U b", "a - b", "-", False),
        ("a U b", "b", "-", True),
        ("a U b", "a", "a", False),  # b never comes: the least fixpoint on the loop
        ("a W b", "a", "a", True),  # ... but weak until holds (greatest fixpoint)
        ("a W b", "a -", "b", False),
        ("a R b", "b", "b", True),  # b forever
        ("a R b", "b b a,b", "-", True),
        ("a R b", "b b a", "-", False),  # a released nothing: b must hold when a does
        ("a R b", "b -", "a,b", False),
        ("a M b", "b", "b", False),  # strong: a must come
        ("a M b", "b a,b", "-", True),
        ("a M b", "b", "- a,b", False),
        ("G (a -> F b)", "a", "- b", True),
        ("G (a -> F b)", "-", "- b a", True),
        ("G (a -> F b)", "b", "a -", False),
        ("F (t1 & F t2) & G (t2 -> G t2) & G (u -> G u)", "- t1 -", "t2", True),
        ("F (t1 & F t2) & G (t2 -> G t2) & G (u -> G u)", "- t2 t1", "t2", False),
        ("F (t1 & F t2) & G (t2 -> G t2) & G (u -> G u)", "t1 u", "t2", False),
        ("F (t1 & F t2) & G (t2 -> G t2) & G (u -> G u)", "t1 t2", "t2,u", True),
        ("!b U a", "- -", "a b", True),
        ("!b U a", "- b", "a", False),
        ("a xor b", "a,b", "-", False),
        ("a <-> b", "-", "-", True),
        ("true", "", "-", True),
        ("false", "", "-", False),
    ],
)
def test_known_cases(formula: str, prefix: str, loop: str, expected: bool) -> None:
    assert satisfies(parse(formula), word(prefix, loop)) is expected


def test_evaluate_gives_every_suffix() -> None:
    w = word("a -", "b a")
    # positions 0..3: letters a, {}, b, a; then loops back to position 2
    assert evaluate(parse("a"), w) == [True, False, False, True]
    assert evaluate(parse("X a"), w) == [False, False, True, False]
    assert evaluate(parse("G F a"), w) == [True, True, True, True]
    assert evaluate(parse("a U b"), w) == [False, False, True, True]


def test_the_same_word_written_differently_gives_the_same_answers() -> None:
    f = parse("G (a -> X F b) & F G !c")
    for w1, w2 in [
        (word("", "a b"), word("a b", "a b")),
        (word("a", "b a"), word("", "a b")),
        (word("-", "a b a b"), word("-", "a b")),
    ]:
        assert satisfies(f, w1) == satisfies(f, w2)


@settings(max_examples=200, deadline=None)
@given(f=formulas(max_nodes=15), w=lassos())
def test_negation_flips_and_excluded_middle(f, w) -> None:
    assert evaluate(Not(f), w) == [not v for v in evaluate(f, w)]
    assert all(evaluate(Or(f, Not(f)), w))


@settings(max_examples=200, deadline=None)
@given(f=formulas(max_nodes=15), w=lassos())
def test_unrolling_the_loop_once_changes_nothing(f, w) -> None:
    unrolled = Lasso(w.prefix + w.loop, w.loop)
    assert satisfies(f, unrolled) == satisfies(f, w)
    doubled = Lasso(w.prefix, w.loop + w.loop)
    assert satisfies(f, doubled) == satisfies(f, w)
