"""bench/heldout.py: the held-out formulas are deterministic and new, and its bounds are sound
(a fooling set never exceeds a known automaton's size, and comes near the known minimum on
small languages)."""

from __future__ import annotations

import importlib.util
import random
import sys
from pathlib import Path

import pytest

from ltlsynth.automata.translate import translate
from ltlsynth.logic.parser import parse

BENCH = Path(__file__).parents[1] / "bench"
REF = Path(__file__).parents[2] / "shared" / "ref"


def _load(name: str):
    sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_randltl_draws_trees_of_the_asked_size_over_the_given_propositions():
    gen = _load("heldout_formulas")
    rng = random.Random(7)
    for size in (1, 2, 3, 15, 25):
        f = gen.randltl(rng, ["p0", "p1", "p2"], size)
        assert f.size == size
        assert f.atoms <= {"p0", "p1", "p2"}


def test_canonical_text_is_equal_exactly_up_to_renaming():
    gen = _load("heldout_formulas")
    assert gen.canonical(parse("G(a -> F b)")) == gen.canonical(parse("G(x -> F y)"))
    assert gen.canonical(parse("G(a -> F b)")) != gen.canonical(parse("G(a -> F a)"))


@pytest.mark.skipif(not (REF / "index.tsv").is_file(), reason="../shared/ref is not available")
def test_heldout_formulas_are_fixed_and_none_is_in_the_reference_set():
    gen = _load("heldout_formulas")
    formulas = gen.heldout(REF)
    assert len(formulas) > 300
    assert formulas[:20] == gen.heldout(REF)[:20]
    ref = {gen.canonical(parse(line.split("\t")[3])) for line in (REF / "index.tsv").open()}
    assert not any(gen.canonical(f) in ref for _, f in formulas)


def test_fooling_set_bounds_are_sound_and_near_the_minimum_on_small_languages():
    bench = _load("heldout")
    for text, minimum in (("F(a & F(b & F c))", 4), ("G a", 1), ("a U b", 2), ("G F a", 2)):
        f = parse(text)
        rows = bench.membership(f, seed=1)
        lb = bench.fooling_set(rows, seed=1)
        assert minimum - 1 <= lb <= minimum
        assert lb <= bench.core_states(translate(f).ldba)


def test_a_formula_over_the_time_limit_is_reported_and_the_next_one_still_runs():
    bench = _load("heldout")
    slow = parse(" & ".join(f"(G F p{i} | F G p{i + 1})" for i in range(1, 8)))  # gh-r=7
    worker = bench.Worker()
    try:
        row = worker.measure("gh-r=7", slow, 1, timeout=1.0)
        assert row["timed_out"] and row["error"] == "timed out after 1 s"
        quick = worker.measure("u", parse("a U b"), 2, timeout=60.0)
        assert quick["ldba_states"] == 3 and "error" not in quick
    finally:
        worker.close()
    summary = bench.report([row, quick])
    assert summary["timed_out"] == 1 and summary["errors"] == 0 and summary["translated"] == 1


def test_large_random_formulas_are_fixed_and_parse_back():
    """bench/large_random.py: formula i is the same whatever the count, over 4-8
    propositions, and its printed text parses back to the drawn formula."""
    bench = _load("large_random")
    few, more = bench.formulas(5), bench.formulas(12)
    assert more[:5] == few and len(set(more)) == 12
    names = {f"p{i}" for i in range(8)}
    for text in more:
        f = parse(text)
        assert f.atoms <= names and 25 <= f.size <= 60
