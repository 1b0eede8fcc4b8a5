"""Held-out size benchmark: our LDBA on formulas the project was not tuned on, against bounds.

The formulas come from ``bench/heldout_formulas.py`` (random formulas and pattern families
absent from ``../shared/ref``, fixed seeds). Spot and Seminator are not installed here, so
each LDBA is measured against two references of its own:

* ``lb``: a lower bound on the states of *any* Büchi automaton of the language (so of any
  LDBA, Seminator's included), without a sink: a fooling set. Pairs (u_i, w_i) of a finite
  prefix and a lasso with u_i·w_i ∈ L and, for i ≠ j, u_i·w_j ∉ L or u_j·w_i ∉ L: the states an
  accepting run of u_i·w_i is in after u_i are pairwise distinct. Membership comes from the
  exact lasso semantics (``ltlsynth.logic.semantics``) on sampled words, not from an automaton.
  Also ``residuals``: the distinct rows of that membership table, a lower bound for a complete
  *deterministic* automaton (so for ours when its Q_N is empty).
* ``breakpoint``: the states of the plain construction of our GBA (``semi_determinize``,
  trimmed, plus the sink), before any size pass: what the passes start from.

``core`` is our LDBA's state count less its rejecting sink (a state whose only move is a
``true`` self-loop outside every accepting set), to compare with ``lb``.

Run: ``.venv/bin/python bench/heldout.py [--every N] [--limit K] [--formula-timeout S]``
(``bench/automata.py`` runs it too). ``--every N`` samples every N-th formula, ``--limit K``
keeps the first K of those; each formula keeps the seed of its place in the full set, so a
sample's rows match. Each formula is measured in a worker process under a time limit
(``--formula-timeout``, 60 s by default; 0: none): a formula over it is reported as timed
out and the worker is killed and replaced, so no formula can hang the benchmark (an alarm
inside the process could stop the BDD manager halfway through an update).
Prints a per-family table, the outliers and the timed-out formulas, writes
``bench/results/heldout.json``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import random
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from heldout_formulas import heldout  # noqa: E402

from ltlsynth.automata.gba_to_ldba.passes.trim import trim  # noqa: E402
from ltlsynth.automata.gba_to_ldba.semideterminize import semi_determinize  # noqa: E402
from ltlsynth.automata.model.ldba import LDBA  # noqa: E402
from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.errors import LtlsynthError  # noqa: E402
from ltlsynth.logic.formula import Formula  # noqa: E402
from ltlsynth.logic.printer import to_string  # noqa: E402
from ltlsynth.logic.semantics import Lasso, evaluate  # noqa: E402

REF = ROOT.parent / "shared" / "ref"
OUT = ROOT / "bench" / "results" / "heldout.json"
WORDS, WORD_LENGTH, SUFFIXES, RESTARTS = 5, 12, 40, 20
FORMULA_TIMEOUT = 60.0
"""Seconds one held-out formula may take (translation and bounds) before it is reported as
timed out."""


def _letter(rng: random.Random, aps: list[str], bias: dict[str, float]) -> frozenset[str]:
    return frozenset(a for a in aps if rng.random() < bias[a])


def membership(formula: Formula, seed: int) -> list[int]:
    """Rows of a membership table: for each distinct sampled prefix u, the bitmask of the
    sampled lassos w with u·w ⊨ formula (prefixes: the suffixes of random words)."""
    rng = random.Random(seed)
    aps = sorted(formula.atoms)
    suffixes = []
    for _ in range(SUFFIXES):
        bias = {a: rng.choice((0.1, 0.5, 0.9)) for a in aps}
        prefix = [_letter(rng, aps, bias) for _ in range(rng.randrange(4))]
        loop = [_letter(rng, aps, bias) for _ in range(rng.randrange(1, 5))]
        suffixes.append((prefix, loop))
    rows: dict[tuple, int] = {}
    for _ in range(WORDS):
        bias = {a: rng.choice((0.1, 0.5, 0.9)) for a in aps}
        word = [_letter(rng, aps, bias) for _ in range(WORD_LENGTH)]
        bits = [0] * (WORD_LENGTH + 1)
        for j, (prefix, loop) in enumerate(suffixes):
            values = evaluate(formula, Lasso.of(word + prefix, loop))
            for i in range(WORD_LENGTH + 1):
                if values[i]:
                    bits[i] |= 1 << j
        for i in range(WORD_LENGTH + 1):
            rows.setdefault(tuple(word[i:]), bits[i])
    return list(rows.values())


def fooling_set(rows: list[int], seed: int) -> int:
    """The largest fooling set a randomised greedy search finds among ``rows``: prefixes u_i
    with witnesses w_i ∈ row(u_i) such that no two satisfy w_j ∈ row(u_i) and w_i ∈ row(u_j)."""
    rng = random.Random(seed)
    distinct = sorted({r for r in rows if r})
    best = 0
    for _ in range(RESTARTS):
        rng.shuffle(distinct)
        chosen: list[tuple[int, int]] = []
        for row in distinct:
            witnesses = [j for j in range(row.bit_length()) if row >> j & 1]
            rng.shuffle(witnesses)
            for w in witnesses:
                if all(not (row >> w2 & 1 and r2 >> w & 1) for r2, w2 in chosen):
                    chosen.append((row, w))
                    break
        best = max(best, len(chosen))
    return best


def core_states(ldba: LDBA) -> int:
    """States of ``ldba`` other than rejecting sinks (only move: a true self-loop)."""
    aut = ldba.automaton
    accepting = frozenset().union(*aut.acceptance)
    sinks = 0
    for q in range(aut.num_states):
        out = aut.out(q)
        if len(out) == 1 and out[0].dst == q and out[0].guard == aut.alphabet.true:
            sinks += q not in accepting and not aut.epsilon_targets(q)
    return aut.num_states - sinks


def measure(family: str, formula: Formula, seed: int) -> dict:
    """One held-out formula: our sizes and time, the lower bounds, the plain construction."""
    row: dict = {"family": family, "formula": to_string(formula)}
    try:
        t0 = time.perf_counter()
        tr = translate(formula)
        row["seconds"] = time.perf_counter() - t0
    except LtlsynthError as exc:
        row["error"] = str(exc)
        return row
    row["gba_states"] = tr.gba.num_states
    row["ldba_states"] = tr.ldba.num_states
    row["core"] = core_states(tr.ldba)
    row["q_n"] = len(tr.ldba.q_n)
    try:  # none when the G F / F G fragment's LDBA won without a tableau: no GBA to build on
        raw = trim(semi_determinize(tr.gba, 20_000))
        row["breakpoint"] = raw.num_states + 1
    except LtlsynthError:
        row["breakpoint"] = None
    rows = membership(formula, seed)
    row["residuals"] = len(set(rows))
    row["lb"] = fooling_set(rows, seed)
    return row


def _serve(conn) -> None:
    """The worker's loop: measure each (family, formula, seed) received, send back the row."""
    while True:
        job = conn.recv()
        if job is None:
            return
        conn.send(measure(*job))


class Worker:
    """A process that measures formulas one at a time, killed and replaced when one takes
    longer than its time limit (a forked child: it starts with this process's state)."""

    def __init__(self) -> None:
        self._context = multiprocessing.get_context("fork")
        self._start()

    def _start(self) -> None:
        self._conn, child = self._context.Pipe()
        self._process = self._context.Process(target=_serve, args=(child,), daemon=True)
        self._process.start()
        child.close()

    def measure(self, family: str, formula: Formula, seed: int, timeout: float) -> dict:
        """``measure(family, formula, seed)`` in the worker, or a row marked ``timed_out``
        when no answer comes within ``timeout`` seconds (the worker is then replaced, as it
        is when it dies)."""
        self._conn.send((family, formula, seed))
        row = {"family": family, "formula": to_string(formula)}
        if self._conn.poll(timeout):
            try:
                return self._conn.recv()
            except EOFError:  # the worker died (its traceback is on stderr)
                self._process.join()
                row["error"] = f"the worker died (exit code {self._process.exitcode})"
        else:
            self._process.kill()
            self._process.join()
            row.update(timed_out=True, error=f"timed out after {timeout:g} s")
        self._start()
        return row

    def close(self) -> None:
        """Stop the worker."""
        self._conn.send(None)
        self._process.join()


def _family_group(family: str) -> str:
    if family.startswith("randltl"):
        return family.rsplit("-s", 1)[0]
    return family.split("=")[0]


def report(rows: list[dict]) -> dict:
    """Print the per-family table and the outliers; the summary."""
    done = [r for r in rows if "core" in r]
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in done:
        groups[_family_group(r["family"])].append(r)
    print(
        f"\n{'family':<16} {'n':>4} {'=lb':>4} {'<=lb+1':>6} {'mean/lb':>7} "
        f"{'max/lb':>6} {'<=bp':>5} {'sec med':>7}"
    )
    for name in sorted(groups):
        g = groups[name]
        ratios = [r["core"] / max(1, r["lb"]) for r in g]
        print(
            f"{name:<16} {len(g):>4} {sum(r['core'] <= r['lb'] for r in g):>4} "
            f"{sum(r['core'] <= r['lb'] + 1 for r in g):>6} {statistics.mean(ratios):>7.2f} "
            f"{max(ratios):>6.2f} "
            f"{sum(r['breakpoint'] is None or r['ldba_states'] <= r['breakpoint'] for r in g):>5} "
            f"{statistics.median(r['seconds'] for r in g):>7.3f}"
        )
    tight = sum(r["core"] <= r["lb"] for r in done)
    near = sum(r["core"] <= r["lb"] + 1 for r in done)
    over_bp = [r for r in done if (r["breakpoint"] or r["ldba_states"]) < r["ldba_states"]]
    # a bound above our size would mean a wrong automaton (or a wrong bound): none expected
    broken = [
        r
        for r in done
        if r["core"] < r["lb"] or (r["q_n"] == 0 and r["ldba_states"] < r["residuals"])
    ]
    times = [r["seconds"] for r in done]
    timed_out = [r for r in rows if r.get("timed_out")]
    summary = {
        "formulas": len(rows),
        "translated": len(done),
        "errors": len(rows) - len(done) - len(timed_out),
        "timed_out": len(timed_out),
        "core_equals_lb": tight,
        "core_within_lb_plus_1": near,
        "within_lb_plus_1_percent": 100.0 * near / max(1, len(done)),
        "above_breakpoint": len(over_bp),
        "below_a_lower_bound": len(broken),
        "total_core": sum(r["core"] for r in done),
        "total_lb": sum(r["lb"] for r in done),
        "median_seconds": statistics.median(times) if times else None,
        "worst_seconds": max(times) if times else None,
        "total_seconds": sum(times),
    }
    print(
        f"\nheld-out: {len(done)}/{len(rows)} translated ({len(timed_out)} timed out); "
        f"core = fooling-set lower bound on "
        f"{tight}, within lb + 1 on {near} ({summary['within_lb_plus_1_percent']:.1f} %); "
        f"sum core {summary['total_core']} vs sum lb {summary['total_lb']}; "
        f"{len(over_bp)} above the plain breakpoint construction; "
        f"time median {summary['median_seconds']:.3f} s, worst {summary['worst_seconds']:.2f} s, "
        f"total {summary['total_seconds']:.1f} s"
    )
    outliers = sorted(
        (r for r in done if r["core"] > r["lb"] + 1),
        key=lambda r: (r["core"] - r["lb"], r["core"]),
        reverse=True,
    )
    if outliers:
        print(f"\noutliers, core > lb + 1 ({len(outliers)}; top 25): core lb residuals bp formula")
        for r in outliers[:25]:
            print(
                f"  {r['core']:>4} {r['lb']:>4} {r['residuals']:>4} {r['breakpoint']!s:>5}  "
                f"[{r['family']}] {r['formula'][:80]}"
            )
    for r in timed_out:
        print(f"  timed out: [{r['family']}] {r['formula'][:80]} ({r['error']})")
    for r in over_bp:
        print(f"  above the plain construction: {r}")
    for r in broken:
        print(f"  BELOW A LOWER BOUND (wrong automaton or bound): {r}")
    return summary


def main(argv: list[str] | None = None) -> int:
    """Translate the held-out set, print the report, write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=int, default=0, help="only the first K formulas")
    ap.add_argument("--every", type=int, default=1, help="only every N-th formula (a sample)")
    ap.add_argument("--quiet", action="store_true", help="no line per formula")
    ap.add_argument(
        "--formula-timeout",
        type=float,
        default=FORMULA_TIMEOUT,
        help="seconds per formula before it is reported as timed out (0: no limit)",
    )
    args = ap.parse_args(argv)
    numbered = list(enumerate(heldout(REF), start=1))[:: max(1, args.every)]
    if args.limit:
        numbered = numbered[: args.limit]
    rows = []
    worker = Worker() if args.formula_timeout > 0 else None
    for i, (family, formula) in numbered:
        # the seed is the formula's place in the full set
        if worker is None:
            row = measure(family, formula, seed=i)
        else:
            row = worker.measure(family, formula, i, args.formula_timeout)
        rows.append(row)
        if not args.quiet:
            if "error" in row:
                print(f"{i:>4} [{family}] error: {row['error']}")
            else:
                print(
                    f"{i:>4} {row['ldba_states']:>4} core {row['core']:>4} lb {row['lb']:>4} "
                    f"res {row['residuals']:>4} bp {row['breakpoint']!s:>5} "
                    f"{row['seconds']:>6.2f}s [{family}] {row['formula'][:60]}",
                    flush=True,
                )
    if worker is not None:
        worker.close()
    summary = report(rows)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"summary": summary, "formulas": rows}, indent=1))
    print(f"\nwrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
