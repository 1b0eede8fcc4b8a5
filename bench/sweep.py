"""The sweep engine's cost on this machine: the same 4-run sweep (one mission, seeds 0-3) run
one after another in this process and on a local 2-worker Ray, in one go; reports the wall-time
ratio (Ray / sequential) and each run's gradient steps per second in both, so that thread
oversubscription shows up (two trainings of 2 torch threads each on 2 cores run many times
slower than of 1: the sweep gives every task one CPU and one torch thread).

    .venv/bin/python bench/sweep.py                  # reach-avoid on the corridor, 60 s a run
    .venv/bin/python bench/sweep.py --time 5s        # a quick check that it runs
    .venv/bin/python bench/sweep.py --steps 200000   # the same work per run in both modes

Both modes run the sweep's own code (``ltlsynth.cli.sweep_cmd.execute``): sequentially through
``run_sequentially``, on Ray through ``RayEngine`` (its wall time includes starting and stopping
the local Ray). Training runs its whole budget (no ``--until``), so with a time budget both modes
train equally long per run and the ideal ratio is 1 / workers; the rest is the engine's
overhead. A run's gradient steps/s are its gradient steps over its training seconds, the first
seconds before ``learning_starts`` included: budgets of a minute or more make them comparable.
Prints a table and writes ``bench/results/sweep.json``; the run folders go to
``bench/results/sweep/{sequential,ray}`` (replaced on every run).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))

from ltlsynth.cli.sweep_cmd import execute, machine  # noqa: E402
from ltlsynth.cli.sweep_ray import RayEngine, import_ray  # noqa: E402
from ltlsynth.cli.sweep_task import run_sequentially  # noqa: E402
from ltlsynth.cli.synthesize_cmd import parse_duration  # noqa: E402
from ltlsynth.errors import LtlsynthError  # noqa: E402
from ltlsynth.learn.sweep_plan import Cell, RunOptions, parse_seeds, plan  # noqa: E402
from ltlsynth.learn.sweep_table import EVALUATED, finite  # noqa: E402


def rates(records: list[dict[str, Any]]) -> list[float]:
    """Gradient steps per second of each evaluated run."""
    return [float(r["grad_steps_per_s"]) for r in records if r["status"] in EVALUATED]


def mode_summary(records: list[dict[str, Any]], wall: float) -> dict[str, Any]:
    """Wall time, runs that finished, and the runs' gradient steps/s (median, lowest, highest)."""
    r = rates(records)
    return {
        "wall_s": wall,
        "finished": len(r),
        "runs": len(records),
        "grad_steps_per_s_median": statistics.median(r) if r else None,
        "grad_steps_per_s_min": min(r, default=None),
        "grad_steps_per_s_max": max(r, default=None),
        "train_s": [r.get("train_s") for r in records],
        "records": records,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the sweep sequentially and on Ray, print the comparison, write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spec", type=Path, default=ROOT / "specs" / "reach_avoid.ltl")
    p.add_argument("--map", type=Path, default=ROOT / "specs" / "maps" / "corridor.toml")
    p.add_argument("--config", type=Path, help="DDPGConfig TOML (default: the defaults)")
    p.add_argument("--seeds", default="0-3", help="the sweep's seeds (default 0-3: 4 runs)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--time", default="60s", help="training time per run (default 60s)")
    budget.add_argument("--steps", type=int, help="rover-steps per run instead of a time")
    p.add_argument("--workers", type=int, default=2, help="the local Ray's CPUs (default 2)")
    p.add_argument("--grid-size", type=int, default=1000, help="evaluation starts per run")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "sweep")
    p.add_argument("--json", type=Path, default=ROOT / "bench" / "results" / "sweep.json")
    args = p.parse_args(argv)
    try:
        import_ray()  # the comparison needs Ray: say how to install it first
        cell = Cell(args.spec.stem, args.spec.resolve(), args.map.resolve(), args.config)
        jobs = plan([cell], [], parse_seeds(args.seeds))
        seconds = None if args.steps else parse_duration(args.time)
    except LtlsynthError as exc:
        p.error(str(exc))
    options = RunOptions(
        episodes=None,
        steps=args.steps,
        seconds=seconds,
        until=None,
        target=None,
        grid_size=args.grid_size,
        max_states=1000,
    )
    budget = f"{args.steps:,} rover-steps" if args.steps else f"{args.time}"
    settings = {"source": str(args.spec), "map": str(args.map), "budget": budget}
    summary: dict[str, Any] = {}
    modes = (
        ("sequential", run_sequentially),
        (f"ray ({args.workers} workers)", RayEngine(None, args.workers, retries=0).run),
    )
    for (name, engine), folder in zip(modes, ("sequential", "ray"), strict=True):
        out = args.out / folder
        shutil.rmtree(out, ignore_errors=True)
        print(f"== {name}: {len(jobs)} runs of {budget}", file=sys.stderr, flush=True)
        t0 = time.monotonic()
        try:
            records, _ = execute(jobs, options, out, engine, settings, bar=False)
        except LtlsynthError as exc:  # Ray that does not start
            print(f"bench/sweep.py: error: {exc}", file=sys.stderr)
            return 1
        summary[folder] = mode_summary(records, time.monotonic() - t0)
    seq, ray = summary["sequential"], summary["ray"]
    ratio = ray["wall_s"] / seq["wall_s"]
    per_run = (
        ray["grad_steps_per_s_median"] / seq["grad_steps_per_s_median"]
        if ray["grad_steps_per_s_median"] and seq["grad_steps_per_s_median"]
        else None
    )
    print(f"\nSweep of {len(jobs)} runs ({cell.name}, {budget} each, 1 torch thread a run)\n")
    print("| mode | wall | finished | grad steps/s a run (median) | (lowest) | (highest) |")
    print("|---|---:|---:|---:|---:|---:|")
    for label, m in (("sequential", seq), (modes[1][0], ray)):
        cells = [m["grad_steps_per_s_median"], m["grad_steps_per_s_min"], m["grad_steps_per_s_max"]]
        shown = " | ".join("—" if v is None else f"{v:,.0f}" for v in cells)
        print(f"| {label} | {m['wall_s']:.0f} s | {m['finished']}/{m['runs']} | {shown} |")
    ideal = 1 / args.workers
    print(
        f"\nwall-time ratio Ray / sequential: {ratio:.2f} (ideal {ideal:.2f} with a time budget: "
        f"the rest is the engine's start, scheduling, evaluation and stop)"
    )
    if per_run is not None:
        print(f"per-run gradient steps/s, Ray / sequential: {per_run:.2f} (1 = no slowdown)")
    doc = {
        "machine": machine(),
        "settings": {**settings, "seeds": args.seeds, "workers": args.workers},
        "wall_ratio": ratio,
        "grad_steps_per_s_ratio": per_run,
        "note": "shared 2-core machine: times are noisy; the Ray wall time includes starting "
        "and stopping the local Ray",
        **summary,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(finite(doc), indent=2) + "\n")
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
