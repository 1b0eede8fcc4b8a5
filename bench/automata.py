"""Benchmark of the LTL → GBA → LDBA translation against Spot and Seminator.

For every formula of ``../shared/ref/index.tsv`` (the formulas.txt set, with sizes.csv's ids):
our reduced GBA and LDBA state counts and translation time beside Spot's ``ba_states``
(``ltl2tgba -B``) and Seminator's ``sdba_states``; language agreement with Spot's automaton
(``../shared/ref/hoa/ID.hoa``, read with ``ltlsynth.automata.io.hoa.from_hoa``) on random
lassos; then the sequential family F(t1 & F(t2 & … F tn)) with exclusive propositions; then
the scale rows of issue 16 (``SCALE``: deep, long and wide missions), each in a subprocess with
a time limit, with its LDBA size, seconds and how far the raw tableau of its normal form grows
beyond the final automaton, and the seconds of ``ltlsynth compile -e FORMULA`` with its
summary printed (once: start-up, parsing, translation and output), beside the same rows for
another checkout (``--baseline DIR``, e.g. the previous version) in the same run.

Then the held-out report of ``bench/heldout.py`` (formulas absent from ``../shared/ref``, our
LDBA against a fooling-set lower bound and the plain breakpoint construction), unless
``--no-heldout``.

Run: ``.venv/bin/python bench/automata.py [--lassos N] [--limit K] [--baseline DIR]
[--repeat R] [--no-heldout]``. Writes ``bench/results/automata.json`` (and
``bench/results/heldout.json``). Timings are wall-clock on a shared machine: noisy, so each
scale row runs R times (3), this checkout and the baseline in turns, and the best run counts;
the ratio column is ours over the baseline's.
"""

from __future__ import annotations

import argparse
import compileall
import csv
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

from heldout import main as heldout_main  # noqa: E402

from ltlsynth.automata.analysis.lasso import accepts  # noqa: E402
from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.errors import LtlsynthError  # noqa: E402
from ltlsynth.logic.parser import parse  # noqa: E402
from ltlsynth.logic.semantics import Lasso  # noqa: E402

REF = ROOT.parent / "shared" / "ref"
OUT = ROOT / "bench" / "results" / "automata.json"


def _lassos(aps: list[str], count: int, seed: int) -> list[Lasso]:
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        letter = lambda: frozenset(a for a in aps if rng.random() < 0.5)  # noqa: E731
        prefix = [letter() for _ in range(rng.randrange(5))]
        loop = [letter() for _ in range(rng.randrange(1, 5))]
        out.append(Lasso.of(prefix, loop))
    return out


def _from_hoa():
    try:
        from ltlsynth.automata.io.hoa import from_hoa
    except ImportError:
        return None
    return from_hoa


def _sequential(n: int) -> str:
    text = f"t{n}"
    for i in range(n - 1, 0, -1):
        text = f"t{i} & F({text})"
    return f"F({text})"


def _victoria(n: int) -> str:
    """The exclusive Victoria sequence with n checkpoints (the paper's mission at n = 12)."""
    return f"{_sequential(n)} & G(t{n} -> G t{n}) & G(u -> G u)"


def _arbiter(n: int) -> str:
    """n clients' requests each answered, grants mutually exclusive: a deterministic
    automaton of 2^n states (which requests are pending) plus a sink, dense in edges."""
    responses = [f"G(r{i} -> F g{i})" for i in range(n)]
    exclusion = [f"G !(g{i} & g{j})" for i in range(n) for j in range(i + 1, n)]
    return " & ".join(responses + exclusion)


SCALE = [(f"victoria n={n}, exclusive", _victoria(n), "all") for n in (12, 30, 60, 100)] + [
    ("X chain, depth 10,000", "X " * 10_000 + "p", ""),
    ("U chain, 100 terms over 5 propositions", " U ".join(f"p{i % 5}" for i in range(100)), ""),
    ("U chain, 200 distinct terms", " U ".join(f"p{i}" for i in range(200)), ""),
    ("U chain, 1,000 distinct terms", " U ".join(f"p{i}" for i in range(1000)), ""),
    ("GF p0 & ... & GF p9", " & ".join(f"G F p{i}" for i in range(10)), ""),
    ("GF p0 & ... & GF p19", " & ".join(f"G F p{i}" for i in range(20)), ""),
    ("victoria n=16, not exclusive", _victoria(16), ""),
    ("victoria n=40, not exclusive", _victoria(40), ""),
    ("30 propositions: F(p0 & ... & p29)", "F(" + " & ".join(f"p{i}" for i in range(30)) + ")", ""),
    ("arbiter, 5 clients", _arbiter(5), ""),
    ("arbiter, 6 clients", _arbiter(6), ""),
]
"""The scale rows: (what, formula, exclusive propositions), with the default limits (issue
16's targets; docs/automata.md has the table)."""

TABLEAU_FACTOR = 50
"""The raw tableau is built up to this many times the LDBA's states, within the row's time
limit (beyond either: "> 50×")."""

_RUN_ONE = """
import sys, time
from ltlsynth.automata.ltl_to_gba.tableau import tableau
from ltlsynth.automata.translate import translate
from ltlsynth.errors import LtlsynthError
from ltlsynth.logic.parser import parse
f = parse(sys.argv[1])
t0 = time.perf_counter()
tr = translate(f, exclusive=sys.argv[2] or ())
print(tr.ldba.num_states, time.perf_counter() - t0, flush=True)
raw = -2  # not asked
if sys.argv[3]:
    try:
        raw = tableau(tr.normalized, tr.alphabet, max_states={factor} * tr.ldba.num_states)
        raw = raw.num_states
    except LtlsynthError:
        raw = -1
print(raw)
"""


def _scale_row(root: Path, formula: str, exclusive: str, limit: float, raw: bool = True) -> dict:
    """Translate ``formula`` with the code of checkout ``root`` in a fresh subprocess: states,
    seconds and (with ``raw``) the raw tableau size, or the reason it gave none (over
    ``limit`` seconds or an error)."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    script = _RUN_ONE.format(factor=TABLEAU_FACTOR)
    try:
        done = subprocess.run(
            [sys.executable, "-c", script, formula, exclusive, "raw" if raw else ""],
            capture_output=True,
            text=True,
            timeout=limit,
            env=env,
            cwd=root,
        )
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else exc.stdout or ""
        if not out.strip():
            return {"error": f"over {limit:.0f} s"}
        states, seconds = out.split()[:2]  # translated; only the raw tableau ran out of time
        return {"ldba_states": int(states), "seconds": float(seconds)}
    if done.returncode != 0:
        return {"error": (done.stderr.strip().splitlines() or ["failed"])[-1][:80]}
    states, seconds, tableau_states = done.stdout.split()
    row = {"ldba_states": int(states), "seconds": float(seconds)}
    if int(tableau_states) >= 0:
        row["tableau_states"] = int(tableau_states)
    return row


def _compile_row(root: Path, formula: str, exclusive: str, limit: float) -> dict:
    """``ltlsynth compile -e formula`` with the code of checkout ``root``, its summary table
    printed (to nowhere): what a user waits for, output included, or why it gave none."""
    argv = [sys.executable, "-m", "ltlsynth", "compile", "-e", formula]
    argv += ["--exclusive", exclusive] if exclusive else []
    env = {**os.environ, "PYTHONPATH": str(root)}
    t0 = time.perf_counter()
    try:
        done = subprocess.run(
            argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=limit,
            env=env, cwd=root,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        return {"compile_error": f"over {limit:.0f} s"}
    if done.returncode != 0:
        return {"compile_error": (done.stderr.strip().splitlines() or ["failed"])[-1][:60]}
    return {"compile_seconds": time.perf_counter() - t0}


def _timed_rows(roots: dict[str, Path], formula: str, exclusive: str, args) -> dict:
    """``_scale_row`` of each checkout, run ``args.repeat`` times in turns (ours, baseline,
    ours, …: both meet the same load on a shared machine): the first run's row, with the
    best of the runs' seconds (``seconds``) and all of them (``runs``)."""
    rows: dict[str, dict] = {}
    for turn in range(args.repeat):
        for name, root in roots.items():
            if "error" in rows.get(name, {}):
                continue  # over the limit or failed: once is enough
            row = _scale_row(root, formula, exclusive, args.scale_limit, raw=turn == 0)
            if turn == 0:
                row |= _compile_row(root, formula, exclusive, args.scale_limit)
            first = rows.setdefault(name, {**row, "runs": []})
            if "seconds" in row and "seconds" in first:
                first["runs"].append(row["seconds"])
                first["seconds"] = min(first["runs"])
    return rows


def _show(row: dict) -> str:
    if "error" in row:
        return row["error"]
    ratio = row["tableau_states"] / row["ldba_states"] if "tableau_states" in row else None
    grows = f"{ratio:5.2f}x" if ratio is not None else f">{TABLEAU_FACTOR}x"
    cli = (
        f"{row['compile_seconds']:6.2f} s"
        if "compile_seconds" in row
        else row.get("compile_error", "-")
    )
    return f"{row['ldba_states']:>5} states {row['seconds']:7.3f} s, tableau {grows}, compile {cli}"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table and the summary, write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lassos", type=int, default=100, help="random lassos per formula")
    ap.add_argument("--limit", type=int, default=0, help="only the first K formulas")
    ap.add_argument("--no-heldout", action="store_true", help="skip bench/heldout.py")
    ap.add_argument("--baseline", type=Path, help="a checkout to time the scale rows with too")
    ap.add_argument("--scale-limit", type=float, default=60.0, help="seconds per scale row")
    ap.add_argument(
        "--repeat", type=int, default=3, help="runs of each scale row (in turns); the best counts"
    )
    args = ap.parse_args(argv)

    sizes = {}
    with (REF / "sizes.csv").open(newline="") as fh:
        for row in csv.DictReader(fh):
            sizes[row["id"]] = row
    formulas = []
    for line in (REF / "index.tsv").read_text().splitlines():
        ident, _, _, text = line.split("\t", 3)
        formulas.append((ident, text))
    if args.limit:
        formulas = formulas[: args.limit]
    from_hoa = _from_hoa()
    if from_hoa is None:
        print("ltlsynth.automata.io.hoa.from_hoa is not available: language column skipped")

    rows = []
    print(
        f"{'id':>4} {'gba':>5} {'ldba':>5} {'spot':>5} {'sdba':>5} {'sec':>7} {'lang':>5}  formula"
    )
    for i, (ident, text) in enumerate(formulas, start=1):
        ref = sizes.get(ident, {})
        row = {"id": ident, "formula": text, "family": ref.get("family", "")}
        try:
            f = parse(text)
            t0 = time.perf_counter()
            tr = translate(f)
            row["seconds"] = time.perf_counter() - t0
            row["gba_states"] = tr.gba.num_states
            row["ldba_states"] = tr.ldba.num_states
            row["epsilon"] = len(tr.ldba.automaton.epsilon)
            row["acc_sets"] = len(tr.ldba.acceptance)
        except LtlsynthError as exc:
            row["error"] = str(exc)
            rows.append(row)
            print(f"{ident:>4} error: {exc}")
            continue
        row["spot_ba_states"] = int(ref["ba_states"]) if ref else None
        row["sdba_states"] = int(ref["sdba_states"]) if ref else None
        row["spot_seconds"] = float(ref["ba_seconds"]) if ref else None
        hoa = REF / "hoa" / f"{ident}.hoa"
        if from_hoa is not None and hoa.is_file():
            spot = from_hoa(hoa.read_text(), str(hoa))
            spot = getattr(spot, "automaton", spot)
            words = _lassos(sorted(f.atoms), args.lassos, seed=i)
            bad = [w for w in words if accepts(spot, w) != accepts(tr.ldba.automaton, w)]
            row["language_agrees"] = not bad
            if bad:
                row["counterexample"] = repr(bad[0])
        lang = {True: "ok", False: "DIFF", None: "-"}[row.get("language_agrees")]
        print(
            f"{ident:>4} {row['gba_states']:>5} {row['ldba_states']:>5} "
            f"{row['spot_ba_states']!s:>5} {row['sdba_states']!s:>5} {row['seconds']:>7.3f} "
            f"{lang:>5}  {text[:60]}"
        )
        rows.append(row)

    done = [r for r in rows if "ldba_states" in r and r.get("sdba_states") is not None]
    target = [r["sdba_states"] + 1 for r in done]
    smaller = sum(r["ldba_states"] < t for r, t in zip(done, target, strict=True))
    equal = sum(r["ldba_states"] == t for r, t in zip(done, target, strict=True))
    larger = sum(r["ldba_states"] > t for r, t in zip(done, target, strict=True))
    twice = sum(r["ldba_states"] > 2 * t for r, t in zip(done, target, strict=True))
    ratios = [(r["ldba_states"] / t, r["id"]) for r, t in zip(done, target, strict=True)]
    worst_ratio, worst_id = max(ratios, default=(0.0, None))
    times = [r["seconds"] for r in rows if "seconds" in r]
    checked = [r for r in rows if "language_agrees" in r]
    summary = {
        "formulas": len(rows),
        "translated": len(times),
        "errors": len(rows) - len(times),
        "vs_sdba_plus_sink": {"smaller": smaller, "equal": equal, "larger": larger},
        "within_target_percent": 100.0 * (smaller + equal) / max(1, len(done)),
        "more_than_twice": twice,
        "worst_ratio": worst_ratio,
        "worst_ratio_id": worst_id,
        "median_seconds": statistics.median(times) if times else None,
        "worst_seconds": max(times) if times else None,
        "language_checked": len(checked),
        "language_agrees": sum(r["language_agrees"] for r in checked),
    }
    print()
    print(
        f"LDBA vs Seminator sdba_states+1 on {len(done)} formulas: smaller {smaller}, "
        f"equal {equal}, larger {larger} ({summary['within_target_percent']:.1f}% within; "
        f"{twice} more than twice; worst ratio {worst_ratio:.2f} at {worst_id}); "
        f"time median {summary['median_seconds']:.4f} s, "
        f"worst {summary['worst_seconds']:.3f} s; language agrees with Spot on "
        f"{summary['language_agrees']}/{len(checked)}"
    )

    over = [(r, t) for r, t in zip(done, target, strict=True) if r["ldba_states"] > t]
    if over:
        print(f"\nabove the target ({len(over)}): id, ours, Seminator + 1, formula")
        for r, t in over:
            print(f"  {r['id']} {r['ldba_states']:>4} {t:>4}  {r['formula'][:70]}")

    family = []
    print("\nsequential family F(t1 & F(t2 & ... F tn)), exclusive propositions")
    for n in (4, 8, 12, 20, 30, 40):
        f = parse(_sequential(n))
        t0 = time.perf_counter()
        tr = translate(f, exclusive="all")
        sec = time.perf_counter() - t0
        family.append({"n": n, "ldba_states": tr.ldba.num_states, "seconds": sec})
        print(f"  n={n:>2}: {tr.ldba.num_states:>3} states, {sec:.3f} s")
    victoria = parse(
        "F(t1 & F(t2 & F(t3 & F(t4 & F(t5 & F(t6 & F(t7 & F(t8 & F(t9 & F(t10 & F(t11 & F t12)"
        ")))))))))) & G(t12 -> G t12) & G(u -> G u)"
    )
    t0 = time.perf_counter()
    vic = translate(victoria, exclusive="all")
    vic_sec = time.perf_counter() - t0
    t0 = time.perf_counter()
    vic_free = translate(victoria)
    vic_free_sec = time.perf_counter() - t0
    print(
        f"  victoria: {vic.ldba.num_states} states in {vic_sec:.3f} s exclusive; "
        f"{vic_free.ldba.num_states} states in {vic_free_sec:.3f} s without exclusivity"
    )
    scale = []
    print("\nscale rows (default limits), this checkout" + (" | baseline" if args.baseline else ""))
    roots = {"ours": ROOT} | ({"baseline": args.baseline} if args.baseline else {})
    for root in roots.values():  # both start from bytecode, also where writing it is off
        compileall.compile_dir(root / "ltlsynth", quiet=1)
    for what, text, exclusive in SCALE:
        row = {"what": what, **_timed_rows(roots, text, exclusive, args)}
        line = f"  {what:<40} {_show(row['ours'])}"
        if args.baseline:
            line += f" | {_show(row['baseline'])}"
            if "seconds" in row["ours"] and "seconds" in row["baseline"]:
                row["ratio"] = row["ours"]["seconds"] / row["baseline"]["seconds"]
                line += f" | {row['ratio']:.2f}x"
        scale.append(row)
        print(line)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "summary": summary,
                "formulas": rows,
                "sequential": family,
                "victoria": {
                    "exclusive": {"states": vic.ldba.num_states, "seconds": vic_sec},
                    "free": {"states": vic_free.ldba.num_states, "seconds": vic_free_sec},
                },
                "scale": scale,
                "note": "wall-clock times on a shared 2-core machine; noisy",
            },
            indent=1,
        )
    )
    print(f"\nwrote {OUT.relative_to(ROOT)}")
    if not args.no_heldout:
        print("\nheld-out formulas (bench/heldout.py)")
        heldout_main(["--quiet"] + (["--limit", str(args.limit)] if args.limit else []))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
