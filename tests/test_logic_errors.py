"""Malformed formulas: exact error text (golden files), exit code 1, never a traceback.

Refresh the golden files after an intended change of wording with
``UPDATE_GOLDEN=1 .venv/bin/pytest tests/test_logic_errors.py`` and review the diff.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlsynth.cli.main import main
from ltlsynth.errors import SpecError
from ltlsynth.logic.parser import parse, parse_file

GOLDEN = Path(__file__).parent / "golden" / "errors"

# name -> content of the .ltl file handed to ``ltlsynth parse`` (None: the file is missing)
CASES: dict[str, bytes | None] = {
    "unclosed_paren": b"# Melas, with a typo\nF (t1 & F t2\n  & G (u -> G u)\n",
    "unmatched_close_paren": b"F t1) & G u\n",
    "missing_operand_at_end": b"F t1 &\n",
    "missing_operand_between": b"a & | b\n",
    "missing_operand_after_unary": b"G (t2 -> G)\n",
    "empty_parentheses": b"F ()\n",
    "unknown_operator": b"a = b\n",
    "unknown_arrow": b"a <- b\n",
    "unknown_character": b"a & $b\n",
    "uppercase_proposition": b"F Target\n",
    "trailing_garbage": b"F a G b\n",
    "two_propositions": b"F (t1 t2)\n",
    "lowercase_until": b"a u b\n",
    "lowercase_next": b"x a\n",
    "word_and": b"a and b\n",
    "unterminated_string": b'F "room a\n',
    "empty_quoted_name": b'G ""\n',
    "empty_file": b"",
    "only_comments": b"# a mission file\n\n# with no formula\n",
    "not_utf8": b"F (t1 &\n  t\xe9)\n",
    "tab_indented_error": b"G (a ->\n\t\tF & b)\n",
    "long_line_cut_to_a_window": (" & ".join(f"p{i}" for i in range(60)) + " & ) & q\n").encode(),
    "empty_bounded_range": b"G (req -> F[5..2] grant)\n",
    "missing_file": None,
}


def _run_parse(tmp_path: Path, monkeypatch, capsys, name: str, content: bytes | None) -> str:
    monkeypatch.chdir(tmp_path)
    filename = f"{name}.ltl"
    if content is not None:
        Path(filename).write_bytes(content)
    code = main(["parse", filename])
    captured = capsys.readouterr()
    assert captured.out == ""
    return f"exit {code}\n{captured.err}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_error_golden(name: str, tmp_path: Path, monkeypatch, capsys) -> None:
    actual = _run_parse(tmp_path, monkeypatch, capsys, name, CASES[name])
    assert actual.startswith("exit 1\nltlsynth: error: ")
    assert "Traceback" not in actual
    golden = GOLDEN / f"{name}.txt"
    if os.environ.get("UPDATE_GOLDEN"):
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(actual, encoding="utf-8")
    assert golden.exists(), f"no golden file {golden}; run with UPDATE_GOLDEN=1"
    assert actual == golden.read_text(encoding="utf-8")


def test_formula_option_errors_too(capsys) -> None:
    assert main(["parse", "-e", "F (a"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ltlsynth: error: <-e>:1:5: missing ')' to close the '(' at 1:3\n")


def test_usage_error_is_exit_2(capsys) -> None:
    assert main(["parse"]) == 2
    assert main(["parse", "x.ltl", "-e", "a"]) == 2
    capsys.readouterr()


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list('ab XFGURWM!&|()-<>"\\#\n\t01^~[]')), max_size=40))
def test_fuzz_operator_soup_only_spec_errors(text: str) -> None:
    try:
        parse(text)
    except SpecError as exc:
        assert str(exc).count("\n") >= 3


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_fuzz_any_text_only_spec_errors(text: str) -> None:
    with contextlib.suppress(SpecError):
        parse(text)


def test_fuzz_random_bytes_only_spec_errors(tmp_path: Path) -> None:
    path = tmp_path / "fuzz.ltl"

    @settings(max_examples=200, deadline=None)
    @given(st.binary(max_size=60))
    def check(data: bytes) -> None:
        path.write_bytes(data)
        with contextlib.suppress(SpecError):
            parse_file(path)

    check()
