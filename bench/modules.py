"""Each module of a trained run on its own: where a mission fails, which automaton state's module
is the cause.

``.venv/bin/python bench/modules.py RUN_DIR [--checkpoint best] [--runs 300]`` starts ``--runs``
rovers in every live automaton state q at exploring starts (anywhere on the map that q can be,
the rule training uses), rolls the deployed greedy policy out until the rover leaves q for a
live state or meets the success flag (progress), falls into the sink, or spends ``--steps``
steps in q (time-out), and prints one row per state; ``--json`` writes them. A greedy check
from the mission's starts only ever sees the first module that fails; this sees every one.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from ltlsynth.env.product import ProductEnv
from ltlsynth.learn.run import load_policy


@torch.inference_mode()
def module_rows(run_dir: Path, which: str, runs: int, steps: int, seed: int) -> list[dict]:
    """Per live automaton state: progress, sink and time-out shares and mean steps to progress."""
    run = load_policy(run_dir, which, "cpu")
    env = ProductEnv(run.ldba, run.load_map(), num_envs=runs, seed=seed)
    env.reset(seed=seed)
    rows = []
    for q in env.exploring_states.tolist():
        obs, state = env.reset_done(np.ones(runs, bool), np.full(runs, q))
        start = state.copy()
        outcome = np.zeros(runs, np.int64)  # 0 running, 1 progress, 2 sink, 3 time-out
        taken = np.zeros(runs, np.int64)
        for _ in range(steps):
            live = outcome == 0
            if not live.any():
                break
            st = env.step(run.policy.actions(obs, state), run.policy.epsilon_choices(obs, state))
            taken[live] += 1
            sink = env.sinks[st.q]
            outcome[live & ((st.q != start) & ~sink | st.success)] = 1
            outcome[live & sink] = 2
            obs, state = st.obs, st.q
        outcome[outcome == 0] = 3
        progressed = outcome == 1
        rows.append(
            {
                "state": f"q{q}",
                "progress": float(progressed.mean()),
                "sink": float((outcome == 2).mean()),
                "timeout": float((outcome == 3).mean()),
                "mean_steps": float(taken[progressed].mean()) if progressed.any() else None,
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder (ltlsynth synthesize --out)")
    parser.add_argument("--checkpoint", choices=("last", "best"), default="last")
    parser.add_argument("--runs", type=int, default=300, help="rovers per automaton state")
    parser.add_argument("--steps", type=int, default=600, help="steps in a state before time-out")
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--json", type=Path, help="also write the rows here")
    args = parser.parse_args(argv)
    rows = module_rows(args.run, args.checkpoint, args.runs, args.steps, args.seed)
    print(f"{'state':>6} {'progress':>9} {'sink':>6} {'time-out':>9} {'steps':>6}")
    for r in rows:
        mean = "—" if r["mean_steps"] is None else f"{r['mean_steps']:.0f}"
        print(
            f"{r['state']:>6} {r['progress']:>9.0%} {r['sink']:>6.0%} {r['timeout']:>9.0%} "
            f"{mean:>6}"
        )
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"run": str(args.run), "modules": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
