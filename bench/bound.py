"""The ceiling's cost on the shipped maps: ``ltlsynth bound`` for every (mission, map) pair of
bench/suite.toml, each in its own process, timed (wall and CPU seconds) with its peak memory.

    .venv/bin/python bench/bound.py                         # every pair
    .venv/bin/python bench/bound.py --cells melas,victoria  # some (suite cell names)
    .venv/bin/python bench/bound.py --evaluate              # also roll the DP policy out

Each pair writes its run folder under bench/results/bound/CELL (the DP's table policy, bound.json,
bound.png); ``--evaluate`` then runs ``ltlsynth evaluate`` on it (grid starts) and reports the
table policy's success beside its own ceiling. Prints one markdown table (the ceiling of each
start protocol ``ltlsynth bound`` reports, the success rule's layers the DP ran over) and writes
``bench/results/bound.json``. Peak memory is the process's maximum resident set (it includes
the interpreter, numpy and torch, about 290 MiB); ``peak traced`` is numpy's own allocations in
the DP.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def pairs(cells: list[str] | None) -> list[dict[str, str]]:
    """The suite's cells, one per distinct (spec, map) pair, optionally only those named."""
    suite = tomllib.loads((ROOT / "bench" / "suite.toml").read_text(encoding="utf-8"))
    seen, out = set(), []
    for cell in suite["cells"]:
        key = (cell["spec"], cell["map"])
        if key in seen or (cells and cell["name"] not in cells):
            continue
        seen.add(key)
        out.append({"name": cell["name"], "spec": cell["spec"], "map": cell["map"]})
    return out


def ltlsynth(*args: str) -> tuple[int, str, float, float, float]:
    """Run ``ltlsynth ARGS`` in a child process: (exit code, stdout, wall s, CPU s, peak MiB)."""
    cmd = [sys.executable, "-m", "ltlsynth.cli.main", *args]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.monotonic() - t0
    return proc.returncode, out, wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def measure(pair: dict[str, str], evaluate: bool) -> dict[str, Any]:
    """One pair's bound (and optionally the evaluation of its table policy); the cells are the
    suite's names, so the run folders are too."""
    out = ROOT / "bench" / "results" / "bound" / pair["name"]
    rc, text, wall, cpu, rss = ltlsynth(
        "bound", pair["spec"], "--map", pair["map"], "--out", str(out), "--json"
    )
    rec: dict[str, Any] = {**pair, "exit": rc, "wall_s": wall, "cpu_s": cpu, "peak_rss_mib": rss}
    if rc != 0:
        return rec
    info = json.loads(text)
    keys = ("cells", "factor", "layers", "iterations", "converged", "peak_mib")
    rec.update({k: info[k] for k in keys})
    rec["dp_s"] = info["wall_s"]
    rec["ceilings"] = info["ceilings"]
    if evaluate:
        rc, text, wall, _, _ = ltlsynth("evaluate", str(out), "--json")
        if rc == 0:
            ev = json.loads(text)
            rec["policy_success"] = ev["success_rate"]
            rec["policy_ceiling"] = ev["ceiling"]
            rec["evaluate_s"] = wall
    return rec


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table of the measurements."""
    columns = (
        "cell",
        "cells",
        "layers",
        "iterations",
        "DP s",
        "wall s",
        "CPU s",
        "peak RSS MiB",
        "peak traced MiB",
        "ceiling (grid)",
        "ceiling (random)",
        "ceiling (point)",
        "DP policy (grid)",
    )
    lines = ["| " + " | ".join(columns) + " |", "|" + " --- |" * len(columns)]
    for r in rows:
        if r["exit"] != 0:
            lines.append(f"| {r['name']} | failed (exit {r['exit']}) |" + " |" * 11)
            continue
        cells = "×".join(str(v) for v in r["cells"]) + (
            f" ({r['factor']} px)" if r["factor"] > 1 else ""
        )
        conv = "" if r["converged"] else " (horizon)"
        policy = f"{r['policy_success']:.1%}" if "policy_success" in r else "—"
        ceilings = {k.split(":")[0]: v["ceiling"] for k, v in r["ceilings"].items()}
        shares = " | ".join(
            f"{ceilings[k]:.2%}" if k in ceilings else "—" for k in ("grid", "random", "point")
        )
        lines.append(
            f"| {r['name']} | {cells} | {r['layers']} | {r['iterations']}{conv} "
            f"| {r['dp_s']:.1f} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} "
            f"| {r['peak_rss_mib']:.0f} | {r['peak_mib']:.0f} | {shares} | {policy} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Measure, print the table, write bench/results/bound.json."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cells", help="comma-separated suite cell names (default: every pair)")
    p.add_argument("--evaluate", action="store_true", help="also evaluate each DP policy")
    args = p.parse_args(argv)
    rows = []
    path = ROOT / "bench" / "results" / "bound.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    for pair in pairs(args.cells.split(",") if args.cells else None):
        rows.append(measure(pair, args.evaluate))
        print(f"{pair['name']}: {rows[-1]['wall_s']:.1f} s", file=sys.stderr, flush=True)
        result = {"machine": platform.platform(), "cpus": os.cpu_count(), "runs": rows}
        path.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")  # after each
    print(table(rows))
    print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
