"""Long missions and deep formulas through the whole translation and the CLI: no
RecursionError, a clean ``--max-states`` error, exit codes 0 or 1 (issues 14 and 16)."""

from __future__ import annotations

import time

import pytest
from low_stack import run_snippet

from ltlsynth.automata.ltl_to_gba.tableau import Expander, Implication
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.guards import guard_of_formula
from ltlsynth.automata.translate import translate
from ltlsynth.cli.main import main
from ltlsynth.errors import TooManyStatesError
from ltlsynth.logic.formula import Formula
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.order import ReprKey
from ltlsynth.logic.parser import parse


def sequence(n: int) -> str:
    """``F(t1 & F(t2 & … F tn))``: visit n checkpoints in order (Victoria-style)."""
    return "".join(f"F(t{i} & " for i in range(1, n)) + f"F t{n}" + ")" * (n - 1)


DEEP_AND_OR = "(a & (b | " * 5000 + "c" + "))" * 5000
DEEP_EXCLUSIVE_CHAIN = "".join(f"F(t{i % 50} & " for i in range(10_000)) + "z" + ")" * 10_000


@pytest.mark.parametrize("tail", ["G !u", "G (t100 -> G t100) & G (u -> G u)"])
def test_hundred_checkpoints_compile_at_the_default_bound(tail: str) -> None:
    start = time.process_time()
    tr = translate(parse(f"{sequence(100)} & {tail}"), exclusive="all")
    assert tr.ldba.num_states == 102 and tr.gba.num_states == 101  # about 1.5 s
    assert time.process_time() - start < 15


def test_sixty_checkpoints_need_no_raised_bound() -> None:
    text = f"{sequence(60)} & G (t60 -> G t60) & G (u -> G u)"
    assert translate(parse(text), exclusive="all").ldba.num_states == 62


def test_a_chain_as_long_as_its_formula_is_no_blow_up() -> None:
    start = time.process_time()
    tr = translate(parse("X " * 10_000 + "p"))  # 10,003 states: within 10,000 + its size
    assert tr.ldba.num_states == 10_003
    assert time.process_time() - start < 30  # about 4 s


def test_a_blow_up_is_refused_at_the_default_bound() -> None:
    start = time.process_time()
    with pytest.raises(TooManyStatesError, match=r"25 nodes.*more than 10,0\d\d states"):
        translate(parse("G(p -> " + "X " * 20 + "q)"))  # 2^20 sets of pending obligations
    assert time.process_time() - start < 20  # about 2 s


def test_deep_propositional_nesting_compiles() -> None:
    tr = translate(parse(DEEP_AND_OR))
    assert tr.ldba.num_states <= 3
    assert translate(parse(DEEP_AND_OR), simplify=False).ldba.num_states <= 3


def test_too_many_states_is_a_clean_error() -> None:
    with pytest.raises(TooManyStatesError, match="more than 500 states"):
        translate(parse(DEEP_EXCLUSIVE_CHAIN), exclusive="all", max_states=500)


def test_deep_implication_guard_and_covers() -> None:
    f = to_nnf(parse("G(a & X(b | " * 3000 + "F c" + "))" * 3000), fold_constants=True)
    alphabet = Alphabet.of(f.atoms)
    imp = Implication(alphabet)
    assert imp(f, f.arg) and not imp(f.arg, f)
    assert Expander(alphabet).expand(f)
    deep = parse(DEEP_AND_OR)
    assert guard_of_formula(deep, Alphabet.of(deep.atoms)) == imp.guard(
        to_nnf(deep, fold_constants=True)
    )


def test_expander_order_is_size_then_repr() -> None:
    fs: list[Formula] = [parse(t) for t in ("b", "a", "F a", "X b", "a & b", "a U b", "G a")]
    ex = Expander(Alphabet.of(["a", "b"]))
    assert sorted(fs, key=ex.order) == sorted(fs, key=lambda f: (f.size, repr(f)))
    assert sorted(fs, key=ReprKey) == sorted(fs, key=repr)


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    "argv",
    [
        ["compile", "-e", "X " * 200 + "a"],
        ["compile", "-e", "X(a & " * 150 + "b" + ")" * 150],
        ["compile", "-e", " U ".join(f"p{i % 5}" for i in range(300)), "--max-states", "100"],
        ["compile", "-e", DEEP_EXCLUSIVE_CHAIN, "--exclusive", "all", "--max-states", "500"],
        ["compile", "-e", DEEP_AND_OR],
        ["compile", "-e", f"{sequence(100)} & G !u", "--exclusive", "all"],
        ["parse", "-e", DEEP_EXCLUSIVE_CHAIN, "--simplify"],
        ["parse", "-e", DEEP_EXCLUSIVE_CHAIN, "--json"],
    ],
    ids=["X200", "Xand150", "U300", "chain10000", "andor10000", "seq100", "simplify", "json"],
)
def test_cli_exits_0_or_1_on_deep_input(capsys, argv: list[str]) -> None:
    code, out, err = cli(capsys, *argv)
    assert code in (0, 1), err
    if code == 1:
        assert out == "" and err.count("\n") == 1 and err.startswith("ltlsynth: error: ")
    else:
        assert out and err == ""


_LOW_STACK = """
import sys
sys.setrecursionlimit(200)
from ltlsynth.logic.parser import parse
from ltlsynth.automata.translate import translate
from ltlsynth.automata.io.dot import to_dot
from ltlsynth.automata.io.hoa import to_hoa
n = 100
sequence = "".join(f"F(t{{i}} & " for i in range(1, n)) + f"F t{{n}}" + ")" * (n - 1)
tr = translate(parse(sequence + " & G !u"), exclusive="all")
assert tr.ldba.num_states == 102
assert to_hoa(tr.ldba) and to_dot(tr.ldba)
deep = "(a & (b | " * 5000 + "c" + "))" * 5000
assert translate(parse(deep)).ldba.num_states <= 3
# a guard over more propositions than frames: !p0 | … | !p299, split one proposition a level
from ltlsynth.automata.io.summary import summarize
wide = translate(parse("F(" + " & ".join(f"p{{i}}" for i in range(300)) + ")"))
text = summarize(wide).to_text()
assert " | ".join(f"!p{{i}}" for i in range(300)) in text, text[-2000:]
assert to_hoa(wide.ldba) and to_dot(wide.ldba)
print("ok")
"""


def test_translation_independent_of_the_recursion_limit() -> None:
    assert run_snippet(_LOW_STACK.replace("{{", "{").replace("}}", "}"), timeout=180) == "ok"


@pytest.mark.parametrize("n", [12, 30])
def test_exclusive_sequence_tableau_is_the_final_size(n: int) -> None:
    from ltlsynth.automata.ltl_to_gba.tableau import tableau

    tr = translate(parse(f"{sequence(n)} & G (t{n} -> G t{n}) & G (u -> G u)"), exclusive="all")
    raw = tableau(tr.normalized, tr.alphabet)
    assert tr.ldba.num_states == n + 2 and raw.num_states == n + 2  # was about 3n + 1


def test_contradictory_obligations_build_no_state() -> None:
    alphabet = Alphabet.of(["t1", "t2"], ["t1", "t2"])
    ex = Expander(alphabet)
    assert ex.simplify(frozenset((parse("G t2"), parse("F t1")))) == frozenset((parse("false"),))
    assert ex.simplify(frozenset((parse("G t2"), parse("F t2")))) != frozenset((parse("false"),))


def test_long_chain_minimises_in_one_sweep() -> None:
    start = time.process_time()
    tr = translate(parse("X " * 3000 + "a"), max_states=4000)
    assert tr.ldba.num_states == 3003 and not tr.ldba.automaton.epsilon
    assert time.process_time() - start < 30  # was 120 s: 3,000 rounds of the quotient


@pytest.mark.parametrize(
    "template", ["G({or})", "G F({and})", "F({and})"], ids=["G-or", "GF-and", "F-and"]
)
def test_a_wide_nest_of_propositions_makes_few_bdd_nodes(template: str) -> None:
    """``p0 | … | pn`` parses nested to the left: unions taken pairwise would build every
    prefix, n²/2 nodes; one union of all the operands, deepest first, makes about n."""
    from ltlsynth.automata.model.alphabet import BDD

    names = [f"wide{len(template)}_{i}" for i in range(1500)]  # fresh BDD variables
    before = len(BDD.var)
    tr = translate(parse(template.format(**{"or": " | ".join(names), "and": " & ".join(names)})))
    assert tr.ldba.num_states <= 3
    assert len(BDD.var) - before < 30 * len(names)
