"""Benchmark: parse and simplify time on the Spot reference formulas and a 2,000-node formula.

Prints a table and writes bench/results/parse.json. Reference point: parsing should be a
negligible share (under 5 %) of ``ltlsynth compile`` on the paper's missions, so the
tableau translation of those missions is timed too where the automata layer provides it.
Timings are best-of-N wall clock on a shared machine: expect noise of 10-30 %.
"""

from __future__ import annotations

import json
import platform
import random
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlsynth.automata.ltl_to_gba.tableau import tableau  # noqa: E402
from ltlsynth.automata.model.alphabet import Alphabet  # noqa: E402
from ltlsynth.logic.formula import (  # noqa: E402
    And,
    Atom,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    Until,
)
from ltlsynth.logic.parser import parse  # noqa: E402
from ltlsynth.logic.printer import to_string  # noqa: E402
from ltlsynth.logic.simplify import normalize  # noqa: E402

FORMULAS = ROOT.parent / "shared" / "ref" / "formulas.txt"
SPECS = ("melas", "victoria", "sequential")
REPEATS = 5


def best_of(fn: Callable[[], object], repeats: int = REPEATS) -> float:
    """Smallest wall-clock time of ``repeats`` runs, in seconds."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def random_formula(nodes: int, seed: int = 7) -> Formula:
    """A random formula of exactly ``nodes`` nodes over p0..p9 (deterministic for a seed)."""
    rng = random.Random(seed)
    atoms = [Atom(f"p{i}") for i in range(10)]
    unary = [Not, Next, Finally, Globally]
    binary = [And, Or, Until, Release]

    def build(budget: int) -> Formula:
        # iterative enough: depth stays logarithmic because budgets are split evenly-ish
        if budget == 1:
            return rng.choice(atoms)
        if budget == 2 or rng.random() < 0.25:
            return rng.choice(unary)(build(budget - 1))
        left = rng.randint(1, budget - 2)
        return rng.choice(binary)(build(left), build(budget - 1 - left))

    return build(nodes)


def victoria_family(n: int) -> str:
    """The paper's Victoria mission with ``n`` targets (eq. 9 is n = 12)."""
    inner = f"F t{n}"
    for i in range(n - 1, 0, -1):
        inner = f"F (t{i} & {inner})"
    return f"{inner} & G (t{n} -> G t{n}) & G (u -> G u)"


def measure_set(texts: list[str]) -> dict:
    """Parse and normalize times for a list of formula texts."""
    t_parse = best_of(lambda: [parse(t) for t in texts])
    parsed = [parse(t) for t in texts]
    t_norm = best_of(lambda: [normalize(f) for f in parsed])
    t_print = best_of(lambda: [to_string(f) for f in parsed])
    return {
        "formulas": len(texts),
        "nodes": sum(f.size for f in parsed),
        "parse_s": t_parse,
        "normalize_s": t_norm,
        "print_s": t_print,
        "parse_per_s": len(texts) / t_parse,
        "normalize_per_s": len(texts) / t_norm,
    }


def _compile_time(path: Path) -> float | None:
    """Wall time of ``ltlsynth compile PATH`` (output discarded), or None if it fails."""
    import contextlib
    import io

    from ltlsynth.cli.main import main as cli

    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        if cli(["compile", str(path)]) != 0:
            return None
        return best_of(lambda: cli(["compile", str(path)]), repeats=3)


def compile_share() -> list[dict]:
    """Parse + simplify time against ``ltlsynth compile`` (or, failing that, the tableau)."""
    rows = []
    for name in SPECS:
        path = ROOT / "specs" / f"{name}.ltl"
        text = path.read_text(encoding="utf-8")
        formula = parse(text)
        row: dict = {
            "spec": name,
            "parse_s": best_of(lambda text=text: parse(text)),
            "normalize_s": best_of(lambda formula=formula: normalize(formula)),
        }
        reference = _compile_time(path)
        row["reference"] = "ltlsynth compile"
        if reference is None:
            reference = _tableau_time(formula)
            row["reference"] = "automata.ltl_to_gba.tableau.tableau"
        row["reference_s"] = reference
        row["parse_share"] = row["parse_s"] / reference
        row["parse_simplify_share"] = (row["parse_s"] + row["normalize_s"]) / reference
        rows.append(row)
    return rows


def _tableau_time(formula: Formula) -> float:
    """Best-of-3 time of the tableau alone, over the formula's propositions made exclusive."""
    alphabet = Alphabet.of(sorted(formula.atoms), exclusive=sorted(formula.atoms))
    return best_of(lambda: tableau(formula, alphabet), repeats=3)


def main() -> int:
    results: dict = {"python": platform.python_version(), "repeats": REPEATS}
    if FORMULAS.exists():
        lines = [x.strip() for x in FORMULAS.read_text(encoding="utf-8").splitlines()]
        results["reference"] = measure_set([x for x in lines if x])
    big = random_formula(2000)
    big_text = to_string(big)
    results["random_2000_nodes"] = measure_set([big_text]) | {"chars": len(big_text)}
    vic = victoria_family(1000)
    results["victoria_1000_targets"] = measure_set([vic]) | {"chars": len(vic)}
    results["compile_share"] = compile_share()

    print(
        f"{'set':<24}{'formulas':>9}{'nodes':>8}{'parse ms':>10}{'simpl ms':>10}"
        f"{'print ms':>10}{'parse f/s':>11}"
    )
    for key in ("reference", "random_2000_nodes", "victoria_1000_targets"):
        if key not in results:
            print(f"{key:<24}  (skipped: {FORMULAS} missing)")
            continue
        r = results[key]
        print(
            f"{key:<24}{r['formulas']:>9}{r['nodes']:>8}{r['parse_s'] * 1e3:>10.2f}"
            f"{r['normalize_s'] * 1e3:>10.2f}{r['print_s'] * 1e3:>10.2f}{r['parse_per_s']:>11.0f}"
        )
    if results["compile_share"]:
        print(
            f"\n{'spec':<12}{'parse ms':>10}{'simpl ms':>10}{'ref ms':>10}{'parse':>8}"
            f"{'+simpl':>8}  reference (target: parse < 5 %)"
        )
        for r in results["compile_share"]:
            print(
                f"{r['spec']:<12}{r['parse_s'] * 1e3:>10.2f}{r['normalize_s'] * 1e3:>10.2f}"
                f"{r['reference_s'] * 1e3:>10.2f}{r['parse_share'] * 100:>7.1f}%"
                f"{r['parse_simplify_share'] * 100:>7.1f}%  {r['reference']}"
            )
    else:
        print("\n(neither ltlsynth compile nor the tableau runs yet: compile share not measured)")
    out = ROOT / "bench" / "results" / "parse.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(f"\nwrote {out.relative_to(ROOT)}  (best of {REPEATS}; shared machine, timings noisy)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
