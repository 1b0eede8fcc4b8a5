"""Golden HOA and DOT files for the shipped missions (refresh: see tests/automata_specs.py)."""

from __future__ import annotations

import os
import subprocess
import sys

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


_PRINT_BOTH = """
import sys
from ltlsynth.automata.io.hoa import to_hoa
from ltlsynth.automata.translate import translate
from ltlsynth.logic.parser import parse
t = translate(parse(sys.argv[1]))
print(to_hoa(t.gba) + to_hoa(t.ldba))
"""


@pytest.mark.parametrize(
    "text",
    [
        # won by the progression DBA, whose residuals are sets of formulas
        "G(p1 -> (p1 U (p2 & (p2 U (p3 & (p3 U p4))))))",
        # won by the Master Theorem LDBA, whose state names came from set order
        "G(Ga & !(c -> d) -> (Fe -> !(c -> d) U (!(c -> d) & g U h)) W (c -> d))",
    ],
)
def test_the_same_automata_in_every_process(text: str) -> None:
    # formula hashes are salted by nothing (no class ids, no string hash seed), so set order,
    # and with it every construction that walks sets of formulas, is the same in every run
    outputs = set()
    for seed in ("1", "2"):
        done = subprocess.run(
            [sys.executable, "-c", _PRINT_BOTH, text],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": seed},
        )
        outputs.add(done.stdout)
    assert len(outputs) == 1
