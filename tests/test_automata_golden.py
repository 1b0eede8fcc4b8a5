"""Golden HOA and DOT files for the shipped missions (refresh: see tests/automata_specs.py)."""

from __future__ import annotations

import pytest
from automata_specs import SPEC_NAMES, VARIANTS, check_golden, compiled, golden_name

from ltlsynth.automata.io.dot import to_dot
from ltlsynth.automata.io.hoa import from_hoa, to_hoa
from ltlsynth.logic.printer import to_string


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", SPEC_NAMES)
def test_golden_hoa_and_dot(name: str, variant: str) -> None:
    t = compiled(name, variant)
    title = to_string(t.formula)
    hoa = to_hoa(t.ldba, name=title)
    assert from_hoa(hoa, name) == t.ldba
    check_golden(golden_name(name, variant, "hoa"), hoa)
    check_golden(golden_name(name, variant, "dot"), to_dot(t.ldba, name=title))
