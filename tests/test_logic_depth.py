"""Deep and long formulas: parse, print, NNF, simplify, semantics, repr and pickle work at
depth 10,000 without Python recursion, in time linear in the formula (issues 14 and 16)."""

from __future__ import annotations

import pickle
import time

import pytest
from low_stack import run_snippet

from ltlsynth.logic.formula import And, Atom, Finally, Formula, Next, is_propositional
from ltlsynth.logic.nnf import is_nnf, to_nnf
from ltlsynth.logic.order import ReprKey
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.semantics import Lasso, evaluate, satisfies
from ltlsynth.logic.simplify import simplify
from ltlsynth.logic.stackless import run

DEPTH = 10_000


def nested(open_: str, leaf: str, close: str, depth: int = DEPTH) -> str:
    """``open_`` ``depth`` times, then ``leaf``, then ``close`` as often."""
    return open_ * depth + leaf + close * depth


DEEP = {
    "and_or": nested("(a & (b | ", "c", "))", DEPTH // 2),
    "sequence": "".join(f"F(t{i % 7} & " for i in range(DEPTH)) + "z" + ")" * DEPTH,
    "until_chain": " U ".join(f"p{i}" for i in range(DEPTH)),
    "recurrences": " & ".join(f"G F p{i % 9}" for i in range(DEPTH // 3)),
    "next_and": nested("X(a & ", "b", ")"),
    "negations": "!" * DEPTH + "a",
    "implications": " -> ".join(f"p{i % 5}" for i in range(DEPTH)),
    "globally_next": nested("G(a & X(b | ", "F c", "))", DEPTH // 2),
}

WORDS = [
    Lasso.of([["a"], ["b", "t1"]], [["c", "p1"], ["a", "b", "z", "p0"]]),
    Lasso.of([["p3"]], [[], ["b"]]),
]


@pytest.fixture(scope="module", params=sorted(DEEP))
def deep(request: pytest.FixtureRequest) -> tuple[str, Formula]:
    text = DEEP[request.param]
    return text, parse(text)


def test_deep_formula_prints_back(deep: tuple[str, Formula]) -> None:
    _, f = deep
    printed = to_string(f)
    assert parse(printed) is f
    assert parse(to_string(f, unicode=False)) is f


def test_deep_nnf_and_simplify_keep_the_language(deep: tuple[str, Formula]) -> None:
    _, f = deep
    nnf = to_nnf(f)
    simple = simplify(nnf)
    assert is_nnf(nnf) and is_nnf(simple)
    for word in WORDS:
        assert satisfies(nnf, word) == satisfies(f, word)
        assert satisfies(simple, word) == satisfies(f, word)
        assert parse(to_string(simple)) is simple


def test_deep_repr_pickle_atoms(deep: tuple[str, Formula]) -> None:
    _, f = deep
    text = repr(f)
    assert text.startswith(type(f).__name__ + "(") and text.count("(") == text.count(")")
    assert pickle.loads(pickle.dumps(f)) is f
    assert f.atoms == {n.name for n in f.subformulas() if isinstance(n, Atom)}
    assert len(evaluate(f, WORDS[0])) == WORDS[0].positions


def test_next_chain_semantics_at_depth() -> None:
    f = parse("X " * DEPTH + "a")
    assert satisfies(f, Lasso.of([[]], [[], ["a"]]))  # a at the even positions from 2 on
    assert not satisfies(f, Lasso.of([], [[], ["a"]]))  # a at the odd positions
    assert simplify(f) is f and f.size == DEPTH + 1


def test_repr_small_formulas_unchanged() -> None:
    f = parse('F("x y" & X !b) U true')
    assert repr(f) == ("Until(Finally(And(Atom('x y'), Next(Not(Atom('b'))))), Const(True))")
    assert repr(Atom("it's")) == 'Atom("it\'s")'


def test_repr_key_orders_as_repr() -> None:
    texts = [
        "a",
        "b",
        "aa",
        "!a",
        "X a",
        "F a",
        "a & b",
        "a & c",
        "b & a",
        "a U b",
        "true",
        "false",
        "G(a | b)",
        "G(a | X b)",
        '"a b"',
        '"it\'s"',
        "a -> b",
        "a xor b",
    ]
    fs = [parse(t) for t in texts]
    assert sorted(fs, key=ReprKey) == sorted(fs, key=repr)


def test_is_propositional_is_a_flag() -> None:
    assert is_propositional(parse(nested("(a & !(b | ", "c", "))", 3000)))
    assert not is_propositional(parse(nested("(a & !(b | ", "X c", "))", 3000)))


def test_stackless_run_is_deep() -> None:
    def count(n: int):  # a recursion 100,000 deep, as generators
        return (1 + (yield count(n - 1))) if n else 0

    assert run(count(100_000)) == 100_000


def _parse_print_seconds(atoms: int) -> float:
    text = " & ".join(f"a{i}" for i in range(atoms))
    start = time.process_time()
    assert to_string(parse(text)) == text
    return time.process_time() - start


def test_megabyte_conjunction_parses_and_prints_in_linear_time() -> None:
    text = " & ".join(f"a{i}" for i in range(120_000))
    assert len(text) > 1_000_000
    start = time.process_time()
    f = parse(text)
    assert to_string(f) == text
    assert time.process_time() - start < 20
    assert isinstance(f, And) and f.size == 2 * 120_000 - 1
    small, large = _parse_print_seconds(10_000), _parse_print_seconds(40_000)
    assert large < 10 * small + 0.5  # linear: about 4x; it was 16x and more


def test_until_chain_simplifies_quickly() -> None:
    f = parse(" U ".join(f"p{i}" for i in range(3000)))
    start = time.process_time()
    assert simplify(f) is f
    assert time.process_time() - start < 5  # was 11.7 s


def test_deep_finally_chain_builds_without_recursion() -> None:
    f: Formula = Atom("z")
    for i in range(DEPTH):
        f = Finally(And(Atom(f"t{i % 3}"), Next(f)))
    assert parse(to_string(f)) is f


_LOW_STACK = """
import sys
sys.setrecursionlimit(200)
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.simplify import simplify
from ltlsynth.logic.semantics import Lasso, satisfies
import pickle
word = Lasso.of([["a"]], [["b"], ["a", "c"]])
n = {depth}
texts = [
    "(a & (b | " * (n // 2) + "c" + "))" * (n // 2),
    "".join(f"F(t{{i % 7}} & " for i in range(n)) + "z" + ")" * n,
    "X(a & " * n + "b" + ")" * n,
    "G(a & X(b | " * (n // 2) + "F c" + "))" * (n // 2),
]
for text in texts:
    f = parse(text)
    assert parse(to_string(f)) is f
    s = simplify(to_nnf(f))
    assert satisfies(s, word) == satisfies(f, word)
    assert pickle.loads(pickle.dumps(f)) is f and repr(f)
print("ok")
"""


def test_independent_of_the_recursion_limit() -> None:
    assert run_snippet(_LOW_STACK.format(depth=DEPTH), timeout=120) == "ok"
