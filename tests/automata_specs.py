"""The shipped missions (specs/*.ltl), translated once per test session, and golden-file helpers.

Refresh every golden file of the automata area with one command:

    UPDATE_GOLDEN=1 .venv/bin/pytest tests/test_automata_golden.py tests/test_cli_compile.py
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "specs"
GOLDEN = ROOT / "tests" / "golden" / "automata"
SPEC_NAMES = sorted(p.stem for p in SPECS.glob("*.ltl"))
VARIANTS = ("plain", "exclusive")
"""``plain``: no assumption; ``exclusive``: ``--exclusive all`` (the map-label reading)."""


def translate_module():
    """The ``ltlsynth.automata.translate`` module."""
    from ltlsynth.automata import translate

    return translate


@cache
def compiled(name: str, variant: str):
    """The ``Translation`` of ``specs/NAME.ltl`` (exclusive: every proposition exclusive)."""
    from ltlsynth.logic.parser import parse_file

    formula = parse_file(SPECS / f"{name}.ltl")
    exclusive = tuple(sorted(formula.atoms)) if variant == "exclusive" else ()
    return translate_module().translate(formula, exclusive=exclusive)


def golden_name(name: str, variant: str, ext: str) -> Path:
    """Path of one golden file, e.g. ``melas-exclusive.hoa``."""
    suffix = "" if variant == "plain" else f"-{variant}"
    return GOLDEN / f"{name}{suffix}.{ext}"


def check_golden(path: Path, text: str) -> None:
    """Compare ``text`` with the golden file, or rewrite it when ``UPDATE_GOLDEN=1``."""
    if os.environ.get("UPDATE_GOLDEN") == "1":
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return
    if not path.exists():
        pytest.fail(f"missing golden file {path}; create it with UPDATE_GOLDEN=1")
    assert text == path.read_text(encoding="utf-8"), f"{path.name} differs (UPDATE_GOLDEN=1)"
