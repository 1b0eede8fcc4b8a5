"""``ltlsynth evaluate``: success / fail / time-out rates of a trained policy (greedy, no noise)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``evaluate`` with its options."""
    p = subparsers.add_parser(
        "evaluate",
        help="success/fail/time-out rates of a run's policy over start positions",
        description="Roll out the run's deployed policy (greedy, SWA weights where active) from "
        "every safe start on a grid (the paper's protocol; a map whose start is a point: --runs "
        "runs from it), N random starts, or a fixed X,Y repeated --runs times, in one batched "
        "rollout; writes RUN_DIR/eval.json.",
    )
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument(
        "--starts",
        default="grid",
        metavar="grid|random:N|X,Y",
        help="start protocol (default grid; X,Y in the map's unit)",
    )
    p.add_argument(
        "--runs",
        type=int,
        default=200,
        metavar="N",
        help="runs from a fixed X,Y or the map's start point (default 200)",
    )
    p.add_argument(
        "--grid-size",
        type=int,
        default=4000,
        metavar="N",
        help="at most about N grid starts (default 4000: seconds; 20000 ≈ every pixel of "
        "Melas, the paper's 18,202-landing-point protocol)",
    )
    p.add_argument(
        "--ceiling",
        action="store_true",
        help="also compute the ceiling (ltlsynth bound's DP: seconds to minutes) and print "
        "success / ceiling; cached in RUN_DIR/bound.npz, which is used without this flag too",
    )
    p.add_argument("--checkpoint", choices=("last", "best"), default="last")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", choices=("auto", "cpu", "cuda"), default="auto")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Evaluate and write eval.json."""
    from ltlsynth.cli.numbers import check_count, check_seed
    from ltlsynth.learn.evaluate import MAX_TRIALS
    from ltlsynth.learn.run_eval import evaluate_run

    check_count(args.grid_size, "--grid-size", MAX_TRIALS)
    check_count(args.runs, "--runs", MAX_TRIALS)
    check_seed(args.seed)
    loaded, lmap, result = evaluate_run(
        args.run_dir,
        args.checkpoint,
        starts=args.starts,
        runs=args.runs,
        grid_size=args.grid_size,
        seed=args.seed,
        device=args.device,
    )
    ceiling = _ceiling(args, loaded, lmap)
    if ceiling is not None:
        result["ceiling"] = ceiling
        result["ratio"] = result["success_rate"] / ceiling if ceiling > 0 else None
    loaded.run.write_json(loaded.run.eval, result)
    if args.json:
        print(json.dumps(result, indent=2, sort_keys=True))
    else:
        print(
            f"{result['trials']} trials ({result['starts']}): "
            f"success {result['success_rate']:.1%}, "
            f"fail {result['fail_rate']:.1%}, time-out {result['timeout_rate']:.1%} "
            f"in {result['wall_s']:.1f} s; wrote {loaded.run.eval}"
        )
        if ceiling is not None:
            ratio = "—" if result["ratio"] is None else f"{result['ratio']:.1%}"
            print(f"ceiling {ceiling:.2%} (ltlsynth bound): success / ceiling = {ratio}")
        made = ", ".join(f"{c} by {n} paths" for c, n in result["cycles"].items())
        print(f"full accepting cycles made: {made}")
    return 0


def _ceiling(args: argparse.Namespace, loaded: Any, lmap: Any) -> float | None:
    """The mean ceiling over this evaluation's starts: from RUN_DIR/bound.npz when it matches the
    run's map and settings, else computed (and cached) with --ceiling, else None."""
    from ltlsynth.env.bound import start_values
    from ltlsynth.learn.ceiling import cached_values, compute, protocol_ceilings, save_values
    from ltlsynth.learn.evaluate import start_positions

    table = cached_values(loaded.run, loaded.map_path, loaded.env_config)
    if table is None and not args.ceiling:
        return None
    if table is None:
        print("computing the ceiling (ltlsynth bound's DP) ...", file=sys.stderr, flush=True)
        c = compute(loaded.ldba, lmap, loaded.env_config)
        table = (c.bound.value, c.grid.factor)
        info = c.settings(loaded.map_path, loaded.env_config)
        info["ceilings"] = protocol_ceilings(*table, loaded.ldba, lmap, grid_size=args.grid_size)
        save_values(loaded.run, *table, info)
    pts = start_positions(
        args.starts, loaded.ldba, lmap, runs=args.runs, seed=args.seed, max_grid=args.grid_size
    )
    return float(start_values(*table, loaded.ldba, lmap, pts).mean())
