"""``ltlsynth parse``: printing, --nnf, --simplify, --unicode, --json, stdin, help, exit codes."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from ltlsynth.cli.main import main

SPECS = Path(__file__).resolve().parents[1] / "specs"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["parse", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_prints_the_default_mission(capsys) -> None:
    code, out, err = run(capsys, str(SPECS / "melas.ltl"))
    assert (code, err) == (0, "")
    assert out == "F(t1 & Ft2) & G(t2 -> Gt2) & G(u -> Gu)\n"


def test_formula_option_nnf_simplify_unicode(capsys) -> None:
    assert run(capsys, "-e", "!(a U b)", "--nnf")[1] == "!a R !b\n"
    assert run(capsys, "-e", "F F a | F b", "--simplify")[1] == "F(a | b)\n"
    assert run(capsys, "-e", "!(a -> X b)", "--nnf", "--simplify")[1] == "a & X!b\n"
    assert run(capsys, "-e", "G (a -> F b)", "--unicode")[1] == "□(a → ◇ b)\n"


def test_json_output(capsys) -> None:
    code, out, _ = run(capsys, "-e", 'F ("zone 1" & b)', "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc == {
        "formula": 'F("zone 1" & b)',
        "ast": {
            "op": "Finally",
            "args": [
                {
                    "op": "And",
                    "args": [{"op": "Atom", "name": "zone 1"}, {"op": "Atom", "name": "b"}],
                }
            ],
        },
        "atoms": ["b", "zone 1"],
        "size": 4,
    }


def test_json_constants(capsys) -> None:
    doc = json.loads(run(capsys, "-e", "true U false", "--json")[1])
    assert doc["ast"]["args"] == [{"op": "Const", "value": True}, {"op": "Const", "value": False}]


def test_reads_standard_input(capsys, monkeypatch) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO("# from stdin\nG F a\n"))
    assert run(capsys, "-")[:2] == (0, "GFa\n")


@pytest.mark.parametrize("spec", sorted(p.name for p in SPECS.glob("*.ltl")))
def test_every_shipped_spec_parses(capsys, spec: str) -> None:
    code, out, err = run(capsys, str(SPECS / spec))
    assert code == 0 and err == "" and out.strip()


def test_help_and_usage_errors(capsys) -> None:
    assert main(["parse", "--help"]) == 0
    assert "--simplify" in capsys.readouterr().out
    assert main(["parse", "--bogus", "x.ltl"]) == 2
    assert "usage:" in capsys.readouterr().err


def test_a_text_too_long_to_print_is_one_error(capsys) -> None:
    """The negation normal form of a 40-level <-> chain holds 2^40 copies of its last
    operand: refused in one line, where the formula as written prints."""
    text = "q"
    for i in range(40):
        text = f"(p{i % 5} <-> {text})"
    code, out, err = run(capsys, "-e", text, "--nnf")
    assert (code, out) == (1, "")
    assert err.startswith("ltlsynth: error: <-e>: its negation normal form prints as ")
    assert err.count("\n") == 1 and "Traceback" not in err
    code, out, err = run(capsys, "-e", text, "--simplify")
    assert (code, err) == (0, "") and out.startswith("p4 <-> p3 <-> ")


def test_a_syntax_tree_too_large_for_json_is_one_error(capsys) -> None:
    text = "".join(f"(p{i % 5} xor " for i in range(18)) + "q" + ")" * 18
    code, out, err = run(capsys, "-e", text, "--nnf", "--json")  # 2^18 copies of q
    assert (code, out) == (1, "")
    assert "the syntax tree of its negation normal form has " in err and err.count("\n") == 1
