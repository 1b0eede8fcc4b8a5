"""The map's planner alone on every suite cell: how often the guided explorers' own actions
carry out the mission, the reference beside the learnt policies' success in bench/suite.py.

    .venv/bin/python bench/guide.py                      # every cell of bench/suite.toml
    .venv/bin/python bench/guide.py --cells melas,tour

The guide (``ltlsynth.env.guide.Guide``) acts without noise from the same starts as
``ltlsynth evaluate`` (the safe start grid, at most ``--grid-size`` starts; a point start:
``--runs`` runs from it), with the same success rule. Prints a table and writes
``bench/results/guide.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.env.guide import Guide, guided_paths  # noqa: E402
from ltlsynth.env.maps import load_map  # noqa: E402
from ltlsynth.env.product import ProductEnv  # noqa: E402
from ltlsynth.learn.evaluate import start_positions  # noqa: E402
from ltlsynth.logic.parser import parse_file  # noqa: E402


def guided_outcomes(spec: Path, legend: Path, grid: int, runs: int) -> dict[str, float]:
    """Success / fail / time-out shares of the guide alone from the evaluation starts."""
    formula = parse_file(spec)
    lmap = load_map(legend)
    ldba = translate(formula, exclusive=tuple(n for n in lmap.exclusive if n in formula.atoms))
    starts = start_positions("grid", ldba.ldba, lmap, runs=runs, max_grid=grid)
    env = ProductEnv(ldba.ldba, lmap, num_envs=len(starts), seed=0)
    t0 = time.monotonic()
    guide = Guide(env.tables, lmap)
    build_s = time.monotonic() - t0
    env.reset(seed=0, starts=starts)
    outcome, _ = guided_paths(env, guide, np.random.default_rng(0))
    return {
        "trials": len(starts),
        "success_rate": float((outcome == 0).mean()),
        "fail_rate": float((outcome == 1).mean()),
        "timeout_rate": float((outcome == 2).mean()),
        "guide_build_s": build_s,
    }


def main(argv: list[str] | None = None) -> int:
    """Roll the guide out on the suite's cells, print the table, write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", type=Path, default=ROOT / "bench" / "suite.toml")
    p.add_argument("--cells", help="comma-separated cell names (default: every cell)")
    p.add_argument("--grid-size", type=int, default=4000, help="as ltlsynth evaluate's")
    p.add_argument("--runs", type=int, default=200, help="runs from a point start")
    p.add_argument("--json", type=Path, default=ROOT / "bench" / "results" / "guide.json")
    args = p.parse_args(argv)
    cells = tomllib.loads(args.suite.read_text(encoding="utf-8"))["cells"]
    if args.cells:
        wanted = {c.strip() for c in args.cells.split(",")}
        cells = [c for c in cells if c["name"] in wanted]
    rows, seen = [], set()
    print("| cell | starts | guide success | fail | time-out | guide built in |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for cell in cells:
        if (cell["spec"], cell["map"]) in seen:  # another algorithm on the same cell
            continue
        seen.add((cell["spec"], cell["map"]))
        r = guided_outcomes(ROOT / cell["spec"], ROOT / cell["map"], args.grid_size, args.runs)
        rows.append({"cell": cell["name"], **r})
        print(
            f"| {cell['name']} | {r['trials']:,} | {r['success_rate']:.1%} | "
            f"{r['fail_rate']:.1%} | {r['timeout_rate']:.1%} | {r['guide_build_s']:.2f} s |",
            flush=True,
        )
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"cells": rows}, indent=2) + "\n")
    print(f"\nwrote {args.json.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
