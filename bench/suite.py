"""Benchmark suite: every cell of bench/suite.toml (a mission on a map) trained for each seed
until a greedy check reaches a success rate (or the time cap), then its deployed (best) policy
evaluated from the map's safe starts — one ``ltlsynth sweep`` over the suite.

    .venv/bin/python bench/suite.py                                # every cell, seeds 0,1,2
    .venv/bin/python bench/suite.py --cells reach-avoid,seq4 --seeds 0-4 --time 5m --until 0.95
    .venv/bin/python bench/suite.py --dry-run                      # print the commands only

The runs are the sweep's (``ltlsynth.cli.sweep_cmd``): each a Ray task with one torch thread on
a local Ray of ``--jobs`` CPUs (the shared machine has 2 cores), writing the run folder
bench/results/suite/CELL-sSEED and its log beside it, evaluated with ``--checkpoint best``; the
same as ``ltlsynth sweep bench/suite.toml --seeds … --workers JOBS --out bench/results/suite``
from the repository root, which ``--dry-run`` prints. Where Ray is not installed the runs go one
after another in this process, and the script says so. Per mission and map ``ltlsynth bound``
gives the ceiling (the best success any policy can reach from the same grid starts,
docs/bound.md; ``--no-ceiling`` skips it). Prints one markdown table (per cell: success of the
best checkpoint, median and worst over seeds; the ceiling and the median's share of it; time,
gradient steps and rover-steps until a greedy check first reached ``--target`` (from
metrics.csv's ``best_check``, over every resume), medians — a seed that never reached it counts
as infinite, shown as "—"; fail and time-out shares) and writes ``bench/results/suite.json``
with every run's numbers (the sweep's own table is in bench/results/suite/sweep.md). Re-running
skips finished runs and resumes stopped ones (``--fresh`` trains everything again); a run that
fails is a note in its cell's row, not a crash.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))

from ltlsynth.errors import LtlsynthError  # noqa: E402
from ltlsynth.learn.sweep_plan import Cell, RunOptions, load_suite, parse_seeds, plan  # noqa: E402
from ltlsynth.learn.sweep_table import EVALUATED, finite, fmt  # noqa: E402

LTLSYNTH = ROOT / ".venv" / "bin" / "ltlsynth"

__all__ = ["Cell", "cell_ceiling", "main", "summarize", "table"]


def parse_budget(text: str) -> float:
    """'90s', '15m', '1h' or plain seconds."""
    text = text.strip()
    unit = {"s": 1, "m": 60, "h": 3600}.get(text[-1])
    return float(text[:-1]) * unit if unit else float(text)


def seeds_arg(text: str) -> list[int]:
    """--seeds as the sweep reads it ('0,1,2', '0-2', '0-2,5')."""
    try:
        return list(parse_seeds(text))
    except LtlsynthError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


# ----- the ceiling (ltlsynth bound per mission and map) -----------------------------------------
def bound_command(cell: Cell, args: argparse.Namespace) -> list[str]:
    """The ``ltlsynth bound`` command line of a cell's ceiling (one per mission and map)."""
    cmd = [str(args.ltlsynth), "bound", rel(cell.spec), "--map", rel(cell.map)]
    cmd += ["--out", rel(bound_dir(cell, args)), "--json"]
    return cmd + (["--grid-size", str(args.grid_size)] if args.grid_size else [])


def bound_dir(cell: Cell, args: argparse.Namespace) -> Path:
    """The run folder of a cell's ceiling, shared by cells with the same mission and map."""
    return args.out / f"bound-{Path(cell.spec).stem}-{Path(cell.map).stem}"


def cell_ceiling(cell: Cell, args: argparse.Namespace) -> dict[str, Any]:
    """The cell's ceiling over evaluate's grid starts (``ltlsynth bound``; cached in its run
    folder unless ``--fresh`` or computed for another objective): {"ceiling", "wall_s"} or
    {"error"}; never raises."""
    from ltlsynth.env.bound import OBJECTIVE

    info = None if args.fresh else read_json(bound_dir(cell, args) / "bound.json")
    if info is not None and info.get("objective") != OBJECTIVE:
        info = None  # computed for an earlier objective (the almost-sure region)
    if info is None:
        log = args.out / f"bound-{Path(cell.spec).stem}-{Path(cell.map).stem}.log"
        args.out.mkdir(parents=True, exist_ok=True)
        rc, out = call(bound_command(cell, args), log, args.timeout)
        try:
            info = json.loads(out) if rc == 0 else None
        except ValueError:
            info = None
        if info is None:
            return {"error": f"bound failed (exit {rc}): {last_error(log)}"}
    return {"ceiling": info["ceilings"]["grid"]["ceiling"], "wall_s": info["wall_s"]}


def rel(path: Path) -> str:
    """``path`` relative to the repository root when it lies inside it."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def call(cmd: list[str], log: Path, timeout: float) -> tuple[int, str]:
    """Run ``cmd`` from the repository root with one thread, appending its stderr to ``log``;
    its exit code (124: killed at ``timeout``, 127: not found) and stdout."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    with log.open("ab") as err:
        err.write(f"$ {' '.join(cmd)}\n".encode())
        err.flush()
        try:
            done = subprocess.run(
                cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=err, timeout=timeout
            )
        except subprocess.TimeoutExpired:
            return 124, ""
        except OSError as exc:
            err.write(f"{exc}\n".encode())
            return 127, ""
        text = done.stdout.decode(errors="replace")
        err.write(text.encode())
    return done.returncode, text


def last_error(log: Path) -> str:
    """The last line of a log that looks like an error message (else its last line)."""
    lines = [ln.strip() for ln in log.read_text(errors="replace").splitlines() if ln.strip()]
    for ln in reversed(lines):
        if "rror" in ln or ln.startswith("ltlsynth"):
            return ln[:200]
    return lines[-1][:200] if lines else ""


def read_json(path: Path) -> dict[str, Any] | None:
    """A JSON file's object, or None when it is missing or unreadable."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


# ----- the sweep ---------------------------------------------------------------------------------
def sweep_command(cells: list[Cell], args: argparse.Namespace) -> list[str]:
    """The ``ltlsynth sweep`` command line that runs the same trainings (from the root)."""
    cmd = [rel(args.ltlsynth), "sweep", rel(args.suite), "--cells", ",".join(c.name for c in cells)]
    cmd += ["--seeds", ",".join(map(str, args.seeds)), "--time", args.time]
    cmd += ["--until", str(args.until), "--target", str(args.target)]
    cmd += ["--workers", str(args.jobs), "--out", rel(args.out)]
    if args.config:
        cmd += ["--config", args.config]
    return cmd + (["--grid-size", str(args.grid_size)] if args.grid_size else [])


def engine(jobs: int) -> Any:
    """The sweep's Ray engine with ``jobs`` local workers, or, where Ray is not installed, the
    runs one after another in this process (said on stderr)."""
    from ltlsynth.cli.sweep_ray import INSTALL, RayEngine
    from ltlsynth.cli.sweep_task import run_sequentially

    if importlib.util.find_spec("ray") is not None:
        return RayEngine(None, jobs, retries=3).run
    print(
        f"bench/suite.py: Ray is not installed ({INSTALL}): running the trainings one after "
        "another in this process instead of --jobs at once",
        file=sys.stderr,
        flush=True,
    )
    return run_sequentially


def run_sweep(cells: list[Cell], args: argparse.Namespace) -> tuple[dict[str, list], bool]:
    """Every cell × seed through the sweep; (records per cell, whether it was interrupted)."""
    from ltlsynth.cli.sweep_cmd import execute, machine
    from ltlsynth.cli.synthesize_cmd import parse_duration, parse_rate

    jobs = plan(cells, [], args.seeds)
    if args.fresh:
        for job in jobs:
            shutil.rmtree(args.out / job.name, ignore_errors=True)
            (args.out / f"{job.name}.log").unlink(missing_ok=True)
    options = RunOptions(
        episodes=None,
        steps=None,
        seconds=parse_duration(args.time),
        until=parse_rate(str(args.until)),
        target=args.target,
        grid_size=args.grid_size or 4000,
        max_states=1000,
    )
    settings = {"source": rel(args.suite), "seeds": args.seeds, "machine": machine()}
    results: dict[str, list[dict[str, Any]]] = {c.name: [] for c in cells}
    try:
        records, _ = execute(jobs, options, args.out, engine(args.jobs), settings)
        interrupted = False
    except KeyboardInterrupt:
        records = list((read_json(args.out / "sweep.json") or {}).get("runs", []))
        interrupted = True
    for rec in records:
        results[rec["cell"]].append(rec)
    return results, interrupted


# ----- table -------------------------------------------------------------------------------------
def median(values: list[float]) -> float:
    """Median, NaN for no values (infinite values stand for 'never reached')."""
    return statistics.median(values) if values else math.nan


def summarize(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-cell medians and worsts over the seeds that trained and evaluated."""
    done = [r for r in runs if r["status"] in EVALUATED]

    def target(key: str) -> list[float]:
        return [r["target"][key] if r["target"].get("reached") else math.inf for r in done]

    time_to = target("wall_s")
    return {
        "runs": len(runs),
        "failed": len(runs) - len(done),
        "reached": sum(bool(r["target"].get("reached")) for r in done),
        "success_median": median([r["success_rate"] for r in done]),
        "success_worst": min((r["success_rate"] for r in done), default=math.nan),
        "time_to_target_median_s": median(time_to),
        "time_to_target_worst_s": max(time_to, default=math.nan),
        "grad_steps_to_target_median": median(target("grad_steps")),
        "rover_steps_to_target_median": median(target("env_steps")),
        "fail_median": median([r["fail_rate"] for r in done]),
        "timeout_median": median([r["timeout_rate"] for r in done]),
    }


def table(
    cells: list[Cell],
    results: dict[str, list[dict[str, Any]]],
    rate: str,
    ceilings: dict[str, dict[str, Any]] | None = None,
) -> str:
    """The markdown table of the suite, one row per cell; with ``ceilings`` (per cell, from
    ``cell_ceiling``) also the ceiling and the median success as a share of it."""
    ceilings = ceilings or {}
    head = [
        "cell",
        "mission",
        "map",
        "seeds",
        "success (median)",
        "success (worst)",
        "ceiling",
        "median / ceiling",
        f"reached {rate}",
        "time to target (median)",
        "time to target (worst)",
        "grad steps to target",
        "rover-steps to target",
        "fail",
        "time-out",
        "notes",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for cell in cells:
        runs = results.get(cell.name, [])
        s = summarize(runs)
        notes = [
            f"s{r['seed']}: {r['status']}: {r.get('error', '')}".replace("|", "/")
            for r in runs
            if r["status"] not in EVALUATED
        ]
        c = ceilings.get(cell.name, {})
        if "error" in c:
            notes.append(f"ceiling: {c['error']}".replace("|", "/"))
        ceiling = c.get("ceiling", math.nan)
        share = s["success_median"] / ceiling if ceiling and ceiling > 0 else math.nan
        row = [
            cell.name,
            Path(cell.spec).stem,
            Path(cell.map).stem,
            str(s["runs"]),
            fmt(s["success_median"], "%"),
            fmt(s["success_worst"], "%"),
            fmt(ceiling, "%"),
            fmt(share, "%"),
            f"{s['reached']}/{s['runs'] - s['failed']}",
            fmt(s["time_to_target_median_s"], "s"),
            fmt(s["time_to_target_worst_s"], "s"),
            fmt(s["grad_steps_to_target_median"], "n"),
            fmt(s["rover_steps_to_target_median"], "n"),
            fmt(s["fail_median"], "%"),
            fmt(s["timeout_median"], "%"),
            "; ".join(notes),
        ]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def draw_pictures(
    cells: list[Cell], results: dict[str, list[dict[str, Any]]], args: argparse.Namespace
) -> None:
    """Paths and learning curves of each cell's first seed that trained."""
    args.pictures.mkdir(parents=True, exist_ok=True)
    for cell in cells:
        done = [r for r in results[cell.name] if r["status"] in EVALUATED]
        if not done:
            continue
        run_dir = Path(done[0]["run_dir"])
        log = args.out / f"{cell.name}-pictures.log"
        for verb, extra, name in (
            ("render", ["--checkpoint", "best"], "paths"),
            ("plot", [], "curves"),
        ):
            dest = args.pictures / f"suite-{cell.name}-{name}.png"
            cmd = [str(args.ltlsynth), verb, rel(run_dir), *extra, "-o", rel(dest)]
            rc, _ = call(cmd, log, args.timeout)
            print(f"{cell.name}: {'wrote ' + rel(dest) if rc == 0 else verb + ' failed'}")


def main(argv: list[str] | None = None) -> int:
    """Run the suite's cells × seeds, print the table and write bench/results/suite.json."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", type=Path, default=ROOT / "bench" / "suite.toml")
    p.add_argument("--cells", help="comma-separated cell names (default: every cell)")
    p.add_argument("--seeds", type=seeds_arg, default=[0, 1, 2], help="e.g. 0,1,2 or 0-4")
    p.add_argument("--time", default="10m", help="training wall-time cap per run (default 10m)")
    p.add_argument(
        "--until", default="0.98", help="stop at this greedy-check success rate (default 0.98)"
    )
    p.add_argument(
        "--target",
        type=float,
        default=0.95,
        help="report time and steps until a greedy check first reached this rate (default 0.95)",
    )
    p.add_argument("--jobs", type=int, default=2, help="trainings at once (default 2)")
    p.add_argument("--config", help="DDPGConfig TOML for every cell (default: the suite file's)")
    p.add_argument("--grid-size", type=int, help="evaluate's --grid-size (default its own)")
    p.add_argument("--fresh", action="store_true", help="train again even where evaluated")
    p.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    p.add_argument(
        "--no-ceiling",
        action="store_true",
        help="skip the ceiling column (ltlsynth bound per mission and map: up to minutes each)",
    )
    p.add_argument(
        "--pictures",
        type=Path,
        help="also draw each cell's first-seed paths (ltlsynth render, best checkpoint, four "
        "starts by the map's rule) and learning curves (ltlsynth plot) into this folder",
    )
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "suite")
    p.add_argument("--json", type=Path, default=ROOT / "bench" / "results" / "suite.json")
    p.add_argument("--ltlsynth", type=Path, default=LTLSYNTH, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.jobs < 1:
        p.error("--jobs must be at least 1")
    try:
        args.timeout = 2 * parse_budget(args.time) + 900  # a hung subprocess is killed
    except (ValueError, IndexError):
        p.error(f"--time {args.time!r}: expected e.g. 90s, 10m, 1h")
    args.out = args.out.resolve()
    try:
        cells = load_suite(args.suite, base=ROOT)
    except LtlsynthError as exc:
        p.error(str(exc))
    if args.config:
        cells = [Cell(c.name, c.spec, c.map, ROOT / args.config) for c in cells]
    if args.cells:
        wanted = [c.strip() for c in args.cells.split(",") if c.strip()]
        unknown = sorted(set(wanted) - {c.name for c in cells})
        if unknown:
            p.error(f"unknown cells {unknown}; the suite has {[c.name for c in cells]}")
        cells = [c for c in cells if c.name in wanted]
    if args.dry_run:
        print(" ".join(sweep_command(cells, args)))
        if not args.no_ceiling:
            for c in cells:
                print(" ".join(bound_command(c, args)))
        return 0

    t0 = time.monotonic()
    try:
        results, interrupted = run_sweep(cells, args)
    except LtlsynthError as exc:  # a bad config file, Ray that does not start
        print(f"bench/suite.py: error: {exc}", file=sys.stderr)
        return 1
    rate = f"{args.target:.0%}"
    print(
        f"\nSuite ({len(cells)} cells, seeds {','.join(map(str, args.seeds))}, cap {args.time} "
        f"per training, until {args.until}, target {rate}, {args.jobs} at once, 1 torch thread "
        f"each; {time.monotonic() - t0:.0f} s)\n"
    )
    ceilings = (
        {} if args.no_ceiling or interrupted else {c.name: cell_ceiling(c, args) for c in cells}
    )
    print(table(cells, results, rate, ceilings))
    out = {
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
        },
        "settings": {
            "suite": rel(args.suite),
            "seeds": args.seeds,
            "time": args.time,
            "until": args.until,
            "target": args.target,
            "jobs": args.jobs,
            "grid_size": args.grid_size,
            "interrupted": interrupted,
            "command": sweep_command(cells, args),
        },
        "note": "shared 2-core machine: times are noisy; a seed that never reached the rate "
        "counts as infinite time/steps (null here) in the medians",
        "cells": [
            {
                "name": c.name,
                "spec": rel(c.spec),
                "map": rel(c.map),
                "config": None if c.config is None else rel(c.config),
                "summary": summarize(results[c.name]),
                "ceiling": ceilings.get(c.name),
                "runs": results[c.name],
            }
            for c in cells
        ],
    }
    if args.pictures and not interrupted:
        draw_pictures(cells, results, args)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(finite(out), indent=2) + "\n")
    print(f"\nwrote {rel(args.json)} (run folders and logs in {rel(args.out)})")
    return 130 if interrupted else 0


if __name__ == "__main__":
    raise SystemExit(main())
