"""External oracle: our LDBA accepts exactly the lassos Spot's automaton accepts.

For each formula of ``../shared/ref/index.tsv`` (Spot 2.12.1, ``ltl2tgba -B``), the LDBA of
``translate`` and ``../shared/ref/hoa/ID.hoa`` must agree, by exact lasso acceptance, on
200 words: up to 100 read along runs of Spot's automaton (so that accepted words occur
too), the rest uniformly random. State counts are recorded beside Spot's and Seminator's
(``sizes.csv``) in ``bench/results/automata_reference.json``, not asserted.

The default run checks the paper's missions and a fixed-seed sample of the other
formulas; ``pytest -m slow tests/test_automata_reference.py`` checks all of them.
"""

from __future__ import annotations

import csv
import json
import random
import time
from pathlib import Path

import pytest
from automata_handmade import random_lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.io.hoa import from_hoa
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.logic.semantics import Lasso, satisfies

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(__file__).resolve().parents[2] / "shared"
REF = SHARED / "ref"
RESULTS = ROOT / "bench" / "results" / "automata_reference.json"
SAMPLE = 100
SEED = 20261212
ALWAYS = ("0001", "0002", "0003")  # the paper's missions: Melas, Victoria, sequential


def _index() -> dict[str, str]:
    if not (REF / "index.tsv").is_file():
        return {}
    rows = {}
    for line in (REF / "index.tsv").read_text().splitlines():
        ident, _, _, formula = line.split("\t", 3)
        rows[ident] = formula
    return rows


def _sizes() -> dict[str, dict[str, str]]:
    path = REF / "sizes.csv"
    if not path.is_file():
        return {}
    with path.open(newline="") as fh:
        return {row["id"]: row for row in csv.DictReader(fh)}


INDEX = _index()


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """All formulas under ``-m slow``; otherwise the paper's and a fixed-seed sample."""
    if "ref_id" not in metafunc.fixturenames:
        return
    ids = sorted(INDEX)
    markexpr = metafunc.config.getoption("markexpr") or ""
    if not ("slow" in markexpr and "not slow" not in markexpr):
        rest = [i for i in ids if i not in ALWAYS]
        rng = random.Random(SEED)
        ids = sorted({*ALWAYS, *rng.sample(rest, min(SAMPLE, len(rest)))} & set(ids))
    metafunc.parametrize("ref_id", ids)


@pytest.fixture(scope="module")
def records():
    """Collects one size row per formula; written to bench/results/ at the end."""
    rows: list[dict[str, object]] = []
    yield rows
    if rows:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(sorted(rows, key=lambda r: r["id"]), indent=1) + "\n")


def guided_lassos(aut: Automaton, count: int, seed: int) -> list[Lasso]:
    """Words read along random runs of ``aut``, cut into a lasso where a state repeats."""
    rng = random.Random(seed)
    alph = aut.alphabet
    out: list[Lasso] = []
    for _ in range(count * 3):
        if len(out) == count:
            break
        q = rng.choice(sorted(aut.initial))
        states, letters = [q], []
        for _ in range(rng.randrange(2, 14)):
            edges = aut.out(q)
            if not edges:
                break
            e = rng.choice(edges)
            k = rng.choice(list(alph.letters_in(e.guard)))
            letters.append(alph.letter_aps(k))
            q = e.dst
            states.append(q)
        pairs = [(i, j) for j in range(len(states)) for i in range(j) if states[i] == states[j]]
        if not pairs:
            continue
        accepting = [
            p for p in pairs if any(states[s] in f for f in aut.acceptance for s in range(*p))
        ]
        i, j = rng.choice(accepting or pairs)
        out.append(Lasso.of(letters[:i], letters[i:j]))
    return out


@pytest.mark.slow
@pytest.mark.skipif(not INDEX, reason="../shared/ref is not available")
def test_language_agrees_with_spot(ref_id: str, records: list) -> None:
    from ltlsynth.automata.translate import translate
    from ltlsynth.logic.parser import parse

    formula = parse(INDEX[ref_id], f"index.tsv:{ref_id}")
    start = time.perf_counter()
    t = translate(formula)
    seconds = time.perf_counter() - start
    spot = from_hoa((REF / "hoa" / f"{ref_id}.hoa").read_text(), f"hoa/{ref_id}.hoa")
    ours = t.ldba.automaton
    aps = sorted(formula.atoms | set(spot.alphabet.aps))
    words = guided_lassos(spot, 100, seed=int(ref_id))
    words += random_lassos(aps, 200 - len(words), seed=int(ref_id))
    for word in words:
        mine, theirs = accepts(ours, word), accepts(spot, word)
        if mine != theirs:
            truth = satisfies(formula, word)
            pytest.fail(
                f"{INDEX[ref_id]!r} on {word}: ours {mine}, Spot {theirs}, semantics {truth}"
            )
    size = _sizes().get(ref_id, {})
    records.append(
        {
            "id": ref_id,
            "formula": INDEX[ref_id],
            "gba_states": t.gba.num_states,
            "ldba_states": t.ldba.num_states,
            "spot_ba_states": int(size.get("ba_states", spot.num_states)),
            "seminator_sdba_states": int(size["sdba_states"]) if size else None,
            "seconds": round(seconds, 4),
            "words": len(words),
        }
    )
