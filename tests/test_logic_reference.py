"""Every formula of the shared reference set (written for Spot) parses and round-trips."""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest

from ltlsynth.logic.nnf import is_nnf
from ltlsynth.logic.parser import parse, parse_file
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.semantics import Lasso, satisfies
from ltlsynth.logic.simplify import normalize

SHARED = Path(__file__).resolve().parents[2] / "shared"
FORMULAS = SHARED / "ref" / "formulas.txt"

pytestmark = pytest.mark.skipif(not FORMULAS.exists(), reason=f"{FORMULAS} not present")


def _lines() -> list[tuple[int, str]]:
    text = FORMULAS.read_text(encoding="utf-8")
    return [(i, line.strip()) for i, line in enumerate(text.splitlines(), 1) if line.strip()]


def test_every_reference_formula_parses_and_round_trips() -> None:
    lines = _lines()
    assert len(lines) > 300
    for number, line in lines:
        f = parse(line, source=f"formulas.txt:{number}")
        printed = to_string(f)
        assert parse(printed) is f, (number, line, printed)
        assert to_string(parse(printed)) == printed


def test_reference_formulas_normalize_to_nnf() -> None:
    for number, line in _lines():
        f = parse(line)
        n = normalize(f)
        assert is_nnf(n), number
        assert n.atoms <= f.atoms, number


def test_paper_missions_print_as_written_up_to_spaces() -> None:
    lines = dict(_lines())
    for number in (1, 2, 3):
        assert to_string(parse(lines[number])).replace(" ", "") == lines[number].replace(" ", "")


def test_shipped_specs_match_the_reference() -> None:
    specs = Path(__file__).resolve().parents[1] / "specs"
    lines = dict(_lines())
    assert parse_file(specs / "melas.ltl") is parse(lines[1])
    assert parse_file(specs / "victoria.ltl") is parse(lines[2])
    assert parse_file(specs / "sequential.ltl") is parse(lines[3])


def _spot_simplified() -> list[tuple[str, str, str]]:
    """(id, formula, Spot's simplified form from the HOA ``name:`` header) per reference id."""
    out = []
    index = SHARED / "ref" / "index.tsv"
    for line in index.read_text(encoding="utf-8").splitlines():
        ident, _, _, text = line.split("\t", 3)
        hoa = SHARED / "ref" / "hoa" / f"{ident}.hoa"
        if not hoa.exists():
            continue
        found = re.search(r'^name: "((?:[^"\\]|\\.)*)"', hoa.read_text(encoding="utf-8"), re.M)
        if found:
            name = re.sub(r"\\(.)", r"\1", found.group(1))
            out.append((ident, text, name))
    return out


def test_spot_simplified_forms_parse_and_mean_the_same() -> None:
    """Spot's own printing of each formula (simplified) parses, and on random words it agrees
    with our reading of the original: an external check of precedence and tokenisation."""
    cases = _spot_simplified()
    if not cases:
        pytest.skip("no reference HOA files")
    rng = random.Random(2026)
    not_larger = 0
    for ident, text, name in cases:
        ours, spots = parse(text), parse(name, source=f"hoa/{ident}.hoa")
        not_larger += normalize(ours).size <= normalize(spots).size
        aps = sorted(ours.atoms)
        for _ in range(20):
            prefix = [[a for a in aps if rng.random() < 0.5] for _ in range(rng.randrange(4))]
            loop = [[a for a in aps if rng.random() < 0.5] for _ in range(1 + rng.randrange(4))]
            w = Lasso.of(prefix, loop)
            assert satisfies(ours, w) == satisfies(spots, w), (ident, text, name, w)
    # our simplifier is weaker than Spot's, but mostly as good (320 of 398 when written)
    assert not_larger >= 0.7 * len(cases)
