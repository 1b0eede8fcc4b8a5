"""Translation time on large random formulas, this checkout beside another in the same run.

The formulas are Spot-``randltl``-style random formulas (``heldout_formulas.randltl``) of tree
size 25-60 over 4-8 propositions, beyond the 15-25 of the held-out size benchmark: the
formulas a formal-methods user throws at a translator to see whether it holds up. Each is
translated in a fresh subprocess under a time limit, with the default limits; with
``--baseline DIR`` the same formula is translated by that checkout at the same moment, one
process on each core, so both meet the same machine (it is shared and its speed drifts).

Run: ``.venv/bin/python bench/large_random.py [--count N] [--timeout S] [--baseline DIR]``.
Prints one row per checkout (translated, refused by ``--max-states``, timed out, total,
median and worst seconds), the ratio of the totals over the formulas both translated, and
any formula whose LDBA size differs; writes ``bench/results/large_random.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from heldout_formulas import randltl  # noqa: E402

from ltlsynth.logic.printer import to_string  # noqa: E402

OUT = ROOT / "bench" / "results" / "large_random.json"
SEED = 2512
"""The formulas' seed: formula i is the i-th drawn from it, whatever ``--count``."""

_TRANSLATE = """
import json, sys, time
from ltlsynth.automata.translate import translate
from ltlsynth.errors import TooManyStatesError
from ltlsynth.logic.parser import parse
f = parse(sys.argv[1])
t = time.perf_counter()
try:
    out = {"states": translate(f).ldba.num_states}
except TooManyStatesError:
    out = {"states": None}
out["seconds"] = time.perf_counter() - t
print(json.dumps(out))
"""


def formulas(count: int) -> list[str]:
    """The first ``count`` formulas of the fixed sequence, in Spot's syntax."""
    rng = random.Random(SEED)
    out = []
    for _ in range(count):
        aps = [f"p{i}" for i in range(rng.randint(4, 8))]
        out.append(to_string(randltl(rng, aps, rng.randint(25, 60))))
    return out


def _start(root: Path, formula: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(root), "OMP_NUM_THREADS": "1"}
    return subprocess.Popen(
        [sys.executable, "-c", _TRANSLATE, formula],
        env=env,
        cwd=root,  # ``-c`` puts the working folder first on the path: this checkout's code
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )


def _finish(proc: subprocess.Popen, deadline: float) -> dict:
    """The worker's answer: states (None: refused) and seconds, or ``timeout``."""
    try:
        out, _ = proc.communicate(timeout=max(0.0, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return {"timeout": True}
    if proc.returncode != 0:
        return {"error": proc.returncode}
    return json.loads(out)


def _summary(rows: list[dict]) -> dict:
    done = [r for r in rows if "seconds" in r]
    seconds = [r["seconds"] for r in done]
    return {
        "translated": sum(r.get("states") is not None for r in done),
        "refused": sum(r.get("states") is None for r in done),
        "timed_out": sum("timeout" in r for r in rows),
        "errors": sum("error" in r for r in rows),
        "total_s": sum(seconds),
        "median_s": statistics.median(seconds) if seconds else None,
        "worst_s": max(seconds, default=None),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=150, help="how many formulas (default 150)")
    ap.add_argument("--timeout", type=float, default=40.0, help="seconds per formula")
    ap.add_argument("--baseline", type=Path, help="another checkout, timed beside this one")
    args = ap.parse_args()
    roots = {"this": ROOT}
    if args.baseline:
        roots["baseline"] = args.baseline.resolve()
    rows = []
    for i, formula in enumerate(formulas(args.count)):
        deadline = time.monotonic() + args.timeout
        procs = {name: _start(root, formula) for name, root in roots.items()}
        row = {"formula": formula, **{n: _finish(p, deadline) for n, p in procs.items()}}
        rows.append(row)
        cells = "  ".join(f"{n}: {json.dumps(row[n])}" for n in roots)
        print(f"{i + 1:4d}  {cells}", flush=True)
    summary = {n: _summary([r[n] for r in rows]) for n in roots}
    print(f"\n{args.count} formulas (seed {SEED}), {args.timeout:g} s each")
    print("checkout   translated  refused  timed out  crashed  total s  median s  worst s")
    for n, s in summary.items():
        print(
            f"{n:9}  {s['translated']:10d}  {s['refused']:7d}  {s['timed_out']:9d}  "
            f"{s['errors']:7d}  "
            f"{s['total_s']:7.1f}  {s['median_s']:8.3f}  {s['worst_s']:7.2f}"
        )
    if args.baseline:
        both = [r for r in rows if "seconds" in r["this"] and "seconds" in r["baseline"]]
        ratio = sum(r["this"]["seconds"] for r in both) / sum(
            r["baseline"]["seconds"] for r in both
        )
        print(f"this / baseline, total seconds over the {len(both)} both finished: {ratio:.3f}")
        summary["ratio_over_both"] = ratio
        differ = [r for r in both if r["this"].get("states") != r["baseline"].get("states")]
        for r in differ:
            print(
                f"  sizes differ: {r['this']['states']} vs {r['baseline']['states']}: "
                f"{r['formula']}"
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"seed": SEED, "summary": summary, "rows": rows}, indent=1))
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
