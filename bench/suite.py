"""Benchmark suite: every cell of bench/suite.toml (a mission on a map) trained for each seed
until a greedy check reaches a success rate (or the time cap), then its deployed (best) policy
evaluated from the map's safe starts.

    .venv/bin/python bench/suite.py                                # every cell, seeds 0,1,2
    .venv/bin/python bench/suite.py --cells reach-avoid,seq4 --seeds 0-4 --time 5m --until 0.95
    .venv/bin/python bench/suite.py --dry-run                      # print the commands only

Each run is a subprocess, ``ltlsynth synthesize SPEC --map MAP --out bench/results/suite/CELL-sSEED
--seed SEED --until RATE --time CAP [--config CONFIG] --threads 1 --no-progress``, then
``ltlsynth evaluate RUN --checkpoint best --json``, and per mission and map ``ltlsynth bound``
for the ceiling (the best success any policy can reach from the same grid starts, docs/bound.md;
``--no-ceiling`` skips it); at most ``--jobs`` of them at once (one torch
thread each: the shared machine has 2 cores). Prints one markdown table (per cell: success of
the best checkpoint, median and worst over seeds; the ceiling and the median's share of it;
time, gradient steps and rover-steps until a
greedy check first reached ``--target`` (from metrics.csv's ``best_check``), medians — a seed
that never reached it counts as infinite,
shown as "—"; fail and time-out shares) and writes ``bench/results/suite.json`` with every run's
numbers. Re-running skips runs whose folder already holds an evaluation of the best checkpoint
(a finished training without one is only evaluated; ``--fresh`` trains everything again); a run
that fails (nonzero exit) is a note in its cell's row, not a crash.
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import os
import platform
import queue
import shutil
import statistics
import subprocess
import sys
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
LTLSYNTH = ROOT / ".venv" / "bin" / "ltlsynth"

_RUNNING: set[subprocess.Popen[bytes]] = set()
_CORES: queue.SimpleQueue[int] | None = None
"""Free CPU cores when there are no more jobs than cores: each subprocess gets one to itself
(the kernel otherwise may let a low-priority process take a core and crowd two runs on one)."""
_LOCK = threading.Lock()


@dataclass(frozen=True)
class Cell:
    """One suite cell: a mission on a map, with the DDPG settings to train it with."""

    name: str
    spec: str
    map: str
    config: str | None


def parse_budget(text: str) -> float:
    """'90s', '15m', '1h' or plain seconds."""
    text = text.strip()
    unit = {"s": 1, "m": 60, "h": 3600}.get(text[-1])
    return float(text[:-1]) * unit if unit else float(text)


def parse_seeds(text: str) -> list[int]:
    """'0,1,2', '0-2' or a mix like '0-2,5' → sorted distinct seeds."""
    seeds: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        lo, sep, hi = part.partition("-")
        try:
            seeds.update(range(int(lo), int(hi) + 1) if sep else [int(lo)])
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad seeds {text!r}: expected 0,1,2 or 0-2") from None
    if not seeds:
        raise argparse.ArgumentTypeError(f"bad seeds {text!r}: no seed")
    return sorted(seeds)


def load_suite(path: Path, config: str | None) -> list[Cell]:
    """The cells of a suite file; ``config`` (if given) overrides every cell's settings."""
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    default = raw.get("config")
    cells = []
    for entry in raw.get("cells", []):
        missing = {"name", "spec", "map"} - entry.keys()
        if missing:
            raise SystemExit(f"{path}: a cell lacks {', '.join(sorted(missing))}: {entry}")
        cells.append(
            Cell(entry["name"], entry["spec"], entry["map"], config or entry.get("config", default))
        )
    names = [c.name for c in cells]
    if len(set(names)) != len(names):
        raise SystemExit(f"{path}: duplicate cell names in {names}")
    return cells


# ----- one run -----------------------------------------------------------------------------------
def synthesize_command(cell: Cell, seed: int, run_dir: Path, args: argparse.Namespace) -> list[str]:
    """The ``ltlsynth synthesize`` command line of one run."""
    cmd = [str(args.ltlsynth), "synthesize", cell.spec, "--map", cell.map]
    cmd += ["--out", rel(run_dir), "--seed", str(seed)]
    cmd += ["--until", str(args.until), "--time", args.time]
    if cell.config:
        cmd += ["--config", cell.config]
    return [*cmd, "--threads", "1", "--no-progress"]


def evaluate_command(run_dir: Path, args: argparse.Namespace) -> list[str]:
    """The ``ltlsynth evaluate`` command line of one run."""
    return [str(args.ltlsynth), "evaluate", rel(run_dir), "--checkpoint", "best", "--json"] + (
        ["--grid-size", str(args.grid_size)] if args.grid_size else []
    )


def bound_command(cell: Cell, args: argparse.Namespace) -> list[str]:
    """The ``ltlsynth bound`` command line of a cell's ceiling (one per mission and map)."""
    cmd = [str(args.ltlsynth), "bound", cell.spec, "--map", cell.map]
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
        rc, out, _ = call(bound_command(cell, args), log, args.timeout)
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
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def call(cmd: list[str], log: Path, timeout: float) -> tuple[int, str, float]:
    """Run ``cmd`` from the repository root, appending its stderr to ``log``; returns the exit
    code (124: killed at ``timeout``, 127: not found), its stdout and the wall time."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    t0 = time.monotonic()
    core = _CORES.get() if _CORES is not None else None
    pin = None if core is None else functools.partial(os.sched_setaffinity, 0, {core})
    with log.open("ab") as err:
        err.write(f"$ {' '.join(cmd)}\n".encode())
        err.flush()
        try:
            proc = subprocess.Popen(
                cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=err, preexec_fn=pin
            )
        except OSError as exc:
            err.write(f"{exc}\n".encode())
            if core is not None and _CORES is not None:
                _CORES.put(core)
            return 127, "", 0.0
        with _LOCK:
            _RUNNING.add(proc)
        try:
            out, _ = proc.communicate(timeout=timeout)
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
            rc = 124
        finally:
            with _LOCK:
                _RUNNING.discard(proc)
            if core is not None and _CORES is not None:
                _CORES.put(core)
        text = out.decode(errors="replace")
        err.write(text.encode())
    return rc, text, time.monotonic() - t0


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


def cached_eval(run_dir: Path) -> dict[str, Any] | None:
    """The run's evaluation of its best checkpoint, if ``ltlsynth evaluate`` already wrote one."""
    result = read_json(run_dir / "eval.json")
    return result if result and result.get("checkpoint") == "best" else None


def first_check(metrics: Path, rate: float) -> dict[str, Any]:
    """When a greedy check first reached ``rate``: the metrics.csv row's wall time, gradient
    steps and rover-steps (``best_check`` is the best check so far)."""
    try:
        with metrics.open(encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                best = float(row.get("best_check") or "nan")
                if best >= rate:
                    return {
                        "reached": True,
                        "rate": rate,
                        "wall_s": float(row["wall_s"]),
                        "grad_steps": int(float(row["grad_steps"])),
                        "env_steps": int(float(row["env_steps"])),
                    }
    except (OSError, KeyError, ValueError):
        pass
    return {"reached": False, "rate": rate}


def run_one(cell: Cell, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    """Train (unless done) and evaluate one (cell, seed); never raises for a failed subprocess."""
    run_dir = args.out / f"{cell.name}-s{seed}"
    log = args.out / f"{cell.name}-s{seed}.log"
    rec: dict[str, Any] = {"cell": cell.name, "seed": seed, "run_dir": rel(run_dir)}
    result = None if args.fresh else cached_eval(run_dir)
    if result is not None:
        rec["status"] = "cached"
    else:
        trained = not args.fresh and "until" in (read_json(run_dir / "run.json") or {})
        if not trained:  # --fresh, or a run that never finished: train it again
            if run_dir.exists():
                shutil.rmtree(run_dir)
            args.out.mkdir(parents=True, exist_ok=True)
            log.write_bytes(b"")
            cmd = synthesize_command(cell, seed, run_dir, args)
            rec["command"] = cmd
            rc, _, wall = call(cmd, log, args.timeout)
            rec["train_wall_s"] = wall
            if rc != 0:
                return {
                    **rec,
                    "status": "failed",
                    "stage": "synthesize",
                    "rc": rc,
                    "error": last_error(log),
                }
        rc, out, wall = call(evaluate_command(run_dir, args), log, args.timeout)
        rec["eval_wall_s"] = wall
        try:
            result = json.loads(out) if rc == 0 else None
        except ValueError:
            result = None
        if result is None:
            return {
                **rec,
                "status": "failed",
                "stage": "evaluate",
                "rc": rc,
                "error": last_error(log),
            }
        rec["status"] = "ok"
    info = read_json(run_dir / "run.json") or {}
    rec["until"] = info.get("until") or {"reached": False}
    rec["target"] = first_check(run_dir / "metrics.csv", args.target)
    for key in ("success_rate", "fail_rate", "timeout_rate", "trials", "mean_steps", "cycles"):
        rec[key] = result.get(key)
    return rec


# ----- table -------------------------------------------------------------------------------------
def median(values: list[float]) -> float:
    """Median, NaN for no values (infinite values stand for 'never reached')."""
    return statistics.median(values) if values else math.nan


def summarize(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-cell medians and worsts over the seeds that trained and evaluated."""
    done = [r for r in runs if r["status"] != "failed"]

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


def fmt(value: float, kind: str) -> str:
    """A table cell: '—' for infinite (never reached) or missing values."""
    if value is None or math.isnan(value) or math.isinf(value):
        return "—"
    if kind == "%":
        return f"{value:.1%}"
    if kind == "s":
        return f"{value:.0f} s"
    return f"{value:,.0f}"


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
            f"s{r['seed']}: {r['stage']} failed (exit {r['rc']}): {r['error']}".replace("|", "/")
            for r in runs
            if r["status"] == "failed"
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
        done = [r for r in results[cell.name] if r["status"] != "failed"]
        if not done:
            continue
        run_dir = ROOT / done[0]["run_dir"]
        log = args.out / f"{cell.name}-pictures.log"
        for verb, extra, name in (
            ("render", ["--checkpoint", "best"], "paths"),
            ("plot", [], "curves"),
        ):
            dest = args.pictures / f"suite-{cell.name}-{name}.png"
            cmd = [str(args.ltlsynth), verb, rel(run_dir), *extra, "-o", rel(dest)]
            rc, _, _ = call(cmd, log, args.timeout)
            print(f"{cell.name}: {'wrote ' + rel(dest) if rc == 0 else verb + ' failed'}")


def finite(obj: Any) -> Any:
    """``obj`` with NaN and infinite floats as None, so the JSON is strict."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [finite(v) for v in obj]
    return obj


def main(argv: list[str] | None = None) -> int:
    """Run the suite's cells × seeds, print the table and write bench/results/suite.json."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", type=Path, default=ROOT / "bench" / "suite.toml")
    p.add_argument("--cells", help="comma-separated cell names (default: every cell)")
    p.add_argument("--seeds", type=parse_seeds, default=[0, 1, 2], help="e.g. 0,1,2 or 0-4")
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
    cells = load_suite(args.suite, args.config)
    if args.cells:
        wanted = [c.strip() for c in args.cells.split(",") if c.strip()]
        unknown = sorted(set(wanted) - {c.name for c in cells})
        if unknown:
            p.error(f"unknown cells {unknown}; the suite has {[c.name for c in cells]}")
        cells = [c for c in cells if c.name in wanted]
    jobs = [(c, s) for c in cells for s in args.seeds]
    if args.dry_run:
        for c, s in jobs:
            run_dir = args.out / f"{c.name}-s{s}"
            print(" ".join(synthesize_command(c, s, run_dir, args)))
            print(" ".join(evaluate_command(run_dir, args)))
        if not args.no_ceiling:
            for c in cells:
                print(" ".join(bound_command(c, args)))
        return 0

    results: dict[str, list[dict[str, Any]]] = {c.name: [] for c in cells}
    interrupted = False
    global _CORES
    cores = sorted(os.sched_getaffinity(0))
    if args.jobs <= len(cores):
        _CORES = queue.SimpleQueue()
        for c in cores[: args.jobs]:
            _CORES.put(c)
    pool = ThreadPoolExecutor(max_workers=args.jobs)
    futures = {pool.submit(run_one, c, s, args): (c, s) for c, s in jobs}
    t0 = time.monotonic()
    try:
        for n, fut in enumerate(as_completed(futures), start=1):
            c, s = futures[fut]
            try:
                rec = fut.result()
            except Exception as exc:  # a bug here must not lose the other runs
                rec = {
                    "cell": c.name,
                    "seed": s,
                    "status": "failed",
                    "stage": "bench",
                    "rc": None,
                    "error": repr(exc),
                }
            results[c.name].append(rec)
            if rec["status"] == "failed":
                what = f"{rec['stage']} failed (exit {rec['rc']}): {rec['error']}"
            else:
                u = rec["target"]
                reached = (
                    f"{args.target:.0%} after {u['wall_s']:.0f} s"
                    if u.get("reached")
                    else f"{args.target:.0%} not reached"
                )
                what = f"{rec['status']}, {reached}, success {rec['success_rate']:.1%}"
            print(
                f"[{n}/{len(jobs)} {time.monotonic() - t0:6.0f} s] {c.name} s{s}: {what}",
                file=sys.stderr,
                flush=True,
            )
    except KeyboardInterrupt:
        interrupted = True
        pool.shutdown(wait=False, cancel_futures=True)
        with _LOCK:
            for proc in list(_RUNNING):
                proc.terminate()
    pool.shutdown(wait=True)
    for runs in results.values():
        runs.sort(key=lambda r: r["seed"])

    rate = f"{args.target:.0%}"
    print(
        f"\nSuite ({len(cells)} cells, seeds {','.join(map(str, args.seeds))}, cap {args.time} "
        f"per training, until {args.until}, target {rate}, {args.jobs} at once, 1 torch thread "
        "each)\n"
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
        },
        "note": "shared 2-core machine: times are noisy; a seed that never reached the rate "
        "counts as infinite time/steps (null here) in the medians",
        "cells": [
            {
                "name": c.name,
                "spec": c.spec,
                "map": c.map,
                "config": c.config,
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
