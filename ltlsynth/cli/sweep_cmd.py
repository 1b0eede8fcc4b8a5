"""``ltlsynth sweep``: one training per combination of cell, ``--set`` values and seed, on Ray,
each an ordinary run folder under ``--out``, each evaluated; one table of them all.

The plan and the table are engine-free (``ltlsynth.learn.sweep_plan``, ``sweep_table``), one
run is ``ltlsynth.cli.sweep_task``, the engine ``ltlsynth.cli.sweep_ray``. Every argument is
checked before Ray starts: a bad one is one line and exit 1. docs/sweep.md says how to run a
sweep on one machine and on a cluster.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ltlsynth.learn.sweep_plan import Cell, Job, RunOptions

__all__ = ["Engine", "add_parser", "execute", "run", "write_results"]

Engine = Callable[..., None]
"""``engine(jobs, options, out, on_done, on_tick)``: ``RayEngine.run`` or ``run_sequentially``."""


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``sweep`` with its options."""
    p = subparsers.add_parser(
        "sweep",
        help="train every combination of seeds and settings on Ray, evaluate each, one table",
        description="Train SPEC on --map (or every cell of a SUITE file) once per seed and per "
        "combination of --set values, each as a Ray task with as many CPUs as torch threads "
        "(threads, default 1) writing an ordinary run folder OUT/NAME, evaluate each run's "
        "deployed policy, and print and write one table (OUT/sweep.md, OUT/sweep.json): per "
        "run its success, fail and time-out shares and time / gradient steps to the target; "
        "per group of seeds the median, worst and best, the best run marked. Without "
        "--address it starts a local Ray with one worker per core and shuts it down. Rerun "
        "the same command to resume: finished runs are skipped, stopped ones resume from "
        "their checkpoints. Needs Ray: pip install 'ltlsynth[ray]'.",
    )
    p.add_argument(
        "source",
        metavar="SPEC|SUITE",
        help="a mission (.ltl, or an HOA automaton) or a suite (.toml)",
    )
    p.add_argument("--map", metavar="MAP.toml", help="the map legend (with a SPEC)")
    p.add_argument("--cells", metavar="A,B", help="only these cells of a SUITE")
    p.add_argument(
        "--seeds", default="0", metavar="0-9|0,3,5", help="seeds, ranges and lists (default 0)"
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        dest="settings",
        metavar="KEY=V1,V2",
        help="a DDPGConfig field and its values (repeatable: every combination runs; widths "
        "of hidden as 64x64)",
    )
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        help="DDPGConfig settings under --set (with a SUITE: instead of each cell's)",
    )
    p.add_argument("--preset", metavar="NAME", help="named settings under --config ('paper')")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument(
        "--time", metavar="DURATION", help="training time per run, e.g. 10m (default 15m)"
    )
    budget.add_argument("--steps", type=int, metavar="N", help="rover-steps per run")
    budget.add_argument("--episodes", type=int, metavar="N", help="episodes per run")
    p.add_argument(
        "--until",
        metavar="RATE|off",
        help="stop a run at the first greedy check that reaches RATE (default 0.99 where the "
        "config has greedy checks; off: train the whole budget)",
    )
    p.add_argument(
        "--target",
        metavar="RATE",
        help="report time and gradient steps until a greedy check first reached RATE "
        "(default: --until's)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the run folders")
    p.add_argument(
        "--address",
        metavar="ADDR",
        help="an existing Ray cluster: auto, HOST:PORT or ray://HOST:PORT (default: a local "
        "Ray started for this sweep)",
    )
    p.add_argument(
        "--workers", type=int, metavar="N", help="CPUs of the local Ray (default: the cores)"
    )
    p.add_argument(
        "--retries",
        type=int,
        default=3,
        metavar="N",
        help="times a run whose worker died is retried from its checkpoint (default 3)",
    )
    p.add_argument(
        "--grid-size",
        type=int,
        default=4000,
        metavar="N",
        help="evaluation grid starts per run, as evaluate's (default 4000)",
    )
    p.add_argument(
        "--max-states",
        type=int,
        default=1000,
        metavar="N",
        help="stop when an automaton would exceed N states",
    )
    p.add_argument("--watch", action="store_true", help="a live table of every run")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(handler=run)
    return p


def _rate(text: str | None, option: str) -> float | None:
    from ltlsynth.cli.synthesize_cmd import parse_rate
    from ltlsynth.errors import ConfigError

    if text is None or text.strip().lower() == "off":
        return None
    try:
        return parse_rate(text)
    except ConfigError as exc:
        raise ConfigError(str(exc).replace("--until", option, 1)) from None


def _cells(args: argparse.Namespace) -> list[Cell]:
    """The cells: every (or each --cells) cell of a SUITE, or the SPEC on --map."""
    from ltlsynth.errors import ConfigError
    from ltlsynth.learn.sweep_plan import check_name, load_suite

    source = Path(args.source)
    config = Path(args.config).absolute() if args.config else None
    if source.suffix.lower() == ".toml":
        if args.map:
            raise ConfigError(f"--map: the suite {source} names each cell's map")
        cells = load_suite(source)
        if args.cells is not None:
            wanted = [c.strip() for c in args.cells.split(",") if c.strip()]
            unknown = [w for w in wanted if w not in {c.name for c in cells}]
            if unknown or not wanted:
                names = ", ".join(c.name for c in cells)
                raise ConfigError(
                    f"--cells: no cell {(unknown or [''])[0][:40]!r} in {source}; cells: {names}"
                )
            cells = [c for c in cells if c.name in wanted]
        if config is not None:
            cells = [Cell(c.name, c.spec, c.map, config) for c in cells]
        return [Cell(c.name, c.spec.absolute(), c.map.absolute(), c.config) for c in cells]
    if args.cells is not None:
        raise ConfigError(f"--cells: {source} is a mission, not a suite (.toml)")
    if not args.map:
        raise ConfigError(f"--map: a mission ({source}) needs its map: --map MAP.toml")
    name = "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in source.stem) or "run"
    name = check_name(name.lstrip("._-") or "run", "SPEC")
    return [Cell(name, source.absolute(), Path(args.map).absolute(), config)]


def _options(args: argparse.Namespace, jobs: Sequence[Job]) -> RunOptions:
    """The shared run options, checked: budget, --until (and that every job has greedy checks
    for it), --target, grid size and state cap."""
    from ltlsynth.cli.numbers import check_count
    from ltlsynth.cli.synthesize_cmd import DEFAULT_TIME, DEFAULT_UNTIL, parse_duration
    from ltlsynth.errors import ConfigError
    from ltlsynth.learn.evaluate import MAX_TRIALS

    for name in ("steps", "episodes"):
        value = getattr(args, name)
        if value is not None:
            check_count(value, f"--{name}", 2**40)
    check_count(args.grid_size, "--grid-size", MAX_TRIALS)
    check_count(args.max_states, "--max-states", 10**7)
    seconds = parse_duration(args.time) if args.time else None
    if seconds is not None and seconds <= 0:
        raise ConfigError(f"--time {args.time!r}: a run needs more than 0 seconds")
    if args.steps is None and args.episodes is None and seconds is None:
        seconds = DEFAULT_TIME
    until = _rate(args.until, "--until")
    no_checks = [j.name for j in jobs if not j.config.eval_every]
    if until is not None and no_checks:
        raise ConfigError(
            f"--until stops at a greedy check, and {no_checks[0]} has none (eval_every = 0); "
            "drop --until"
        )
    if args.until is None and len(no_checks) < len(jobs):
        until = DEFAULT_UNTIL
    target = _rate(args.target, "--target") if args.target is not None else until
    return RunOptions(
        episodes=args.episodes,
        steps=args.steps,
        seconds=seconds,
        until=until,
        target=target,
        grid_size=args.grid_size,
        max_states=args.max_states,
    )


def _check_jobs(jobs: Sequence[Job], max_states: int, concurrent: int) -> None:
    """Every cell's mission readable and translatable, and every group's config fitting in
    memory with ``concurrent`` runs at once (ConfigError naming the setting)."""
    from ltlsynth.cli.missions import load_mission
    from ltlsynth.learn.memory import check_memory
    from ltlsynth.sysmem import available_bytes

    missions: dict[str, Any] = {}
    checked: set[str] = set()
    share = available_bytes() // max(concurrent, 1)
    for job in jobs:
        if job.cell.name not in missions:
            missions[job.cell.name] = load_mission(job.cell.spec, job.cell.map, max_states)
        if job.group not in checked:
            m = missions[job.cell.name]
            check_memory(job.config, m.ldba, m.lmap, available=share)
            checked.add(job.group)


def write_results(
    out: Path, jobs: Sequence[Job], records: dict[str, dict[str, Any]], settings: dict[str, Any]
) -> str:
    """Write OUT/sweep.json and OUT/sweep.md (a job without a record: "not started"); the
    markdown."""
    import json

    from ltlsynth.automata.io.files import write_atomic
    from ltlsynth.cli.sweep_task import job_record
    from ltlsynth.learn.sweep_table import document, markdown

    rows = [records.get(j.name) or job_record(j, out, "not started") for j in jobs]
    text = markdown(rows, settings.get("target"))
    doc = document(rows, settings)
    write_atomic(out / "sweep.json", (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode())
    write_atomic(out / "sweep.md", (text + "\n").encode("utf-8"))
    return text


def execute(
    jobs: Sequence[Job],
    options: RunOptions,
    out: Path,
    engine: Engine,
    settings: dict[str, Any],
    *,
    bar: bool = True,
    watch: bool = False,
) -> tuple[list[dict[str, Any]], str]:
    """Run ``jobs`` on ``engine`` with progress on stderr and write the results; (the records
    in job order, the markdown). On KeyboardInterrupt the results so far are written first."""
    from ltlsynth.cli.sweep_progress import Progress
    from ltlsynth.cli.sweep_task import job_record

    out.mkdir(parents=True, exist_ok=True)
    progress = Progress(jobs, out, bar=bar, watch=watch)
    settings = {**settings, "target": options.target, "interrupted": False}
    started = time.monotonic()
    try:
        engine(jobs, options, out, progress.done, progress.tick)
    except KeyboardInterrupt:
        progress.close()
        settings |= {"interrupted": True, "wall_s": time.monotonic() - started}
        records = dict(progress.records)
        for job in jobs:  # a run stopped before it reported: its checkpoint (if any) is kept
            if job.name not in records and (out / job.name).exists():
                records[job.name] = job_record(job, out, "interrupted", "stopped")
        write_results(out, jobs, records, settings)
        print(
            f"sweep stopped: every checkpoint is kept; rerun the same command to resume "
            f"({out / 'sweep.md'} has the runs that finished)",
            file=sys.stderr,
            flush=True,
        )
        raise
    progress.close()
    settings["wall_s"] = time.monotonic() - started
    text = write_results(out, jobs, progress.records, settings)
    return [progress.records.get(j.name) or job_record(j, out, "not started") for j in jobs], text


def machine() -> dict[str, Any]:
    """The machine the sweep's driver ran on, for the JSON."""
    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
    }


def run(args: argparse.Namespace) -> int:
    """Plan and check the sweep, run it on Ray, print the table; exit 1 when a run failed."""
    from ltlsynth.cli.numbers import check_count
    from ltlsynth.cli.outputs import output_dir, writing
    from ltlsynth.cli.sweep_ray import RayEngine, import_ray, local_cores
    from ltlsynth.errors import ConfigError, TrainingError
    from ltlsynth.learn.config import DDPGConfig, preset
    from ltlsynth.learn.sweep_plan import parse_seeds, parse_setting, plan

    seeds = parse_seeds(args.seeds)
    settings = [parse_setting(s) for s in args.settings]
    check_count(args.retries, "--retries", 100, least=0)
    if args.workers is not None:
        if args.address is not None:
            raise ConfigError("--workers sizes the local Ray; a cluster (--address) has its own")
        check_count(args.workers, "--workers", 4096)
    if args.address is not None and not args.address.strip():
        raise ConfigError("--address: empty; give auto, HOST:PORT or ray://HOST:PORT")
    out = output_dir(args.out, "--out")
    base = preset(args.preset) if args.preset else DDPGConfig()
    jobs = plan(_cells(args), settings, seeds, base)
    options = _options(args, jobs)
    workers = args.workers or local_cores()
    _check_jobs(jobs, args.max_states, 1 if args.address else workers)
    import_ray()  # says how to install it, before anything is written
    engine = RayEngine(args.address, workers if args.address is None else None, args.retries)
    info = {
        "source": str(args.source),
        "seeds": list(seeds),
        "set": {s.key: list(s.values) for s in settings},
        "budget": {
            "seconds": options.seconds,
            "steps": options.steps,
            "episodes": options.episodes,
        },
        "until": options.until,
        "address": args.address,
        "workers": workers if args.address is None else None,
        "retries": args.retries,
        "grid_size": args.grid_size,
        "machine": machine(),
    }
    with writing(out):
        records, text = execute(
            jobs,
            options,
            out,
            engine.run,
            info,
            bar=not args.no_progress,
            watch=args.watch,
        )
    print(text)
    print(f"\nwrote {out / 'sweep.md'} and {out / 'sweep.json'} ({len(jobs)} runs)")
    failed = [r for r in records if r["status"] == "failed"]
    if failed:
        raise TrainingError(
            f"{len(failed)} of {len(jobs)} runs failed, first {failed[0]['name']}: "
            f"{failed[0].get('error', '')}; see {out / 'sweep.md'}"
        )
    return 0
