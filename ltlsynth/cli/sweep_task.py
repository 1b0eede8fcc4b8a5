"""One run of a sweep, end to end, as a worker runs it: decide from the run folder what is left
(``ltlsynth.learn.sweep_state``), train or resume, evaluate the deployed policy, mark the folder
done, and return the run's record (``ltlsynth.learn.sweep_table``).

The same function is a Ray task (``ltlsynth.cli.sweep_ray``) and a step of a sequential run
(``run_sequentially``, for the benchmark's baseline). It never raises for a run that fails: the
record says why, so one bad combination does not end the sweep. Its output (training progress
lines, warnings) goes to ``OUT/NAME.log`` beside the run folder.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable, Sequence
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

import torch

from ltlsynth.cli.messages import one_line
from ltlsynth.cli.missions import Mission, load_mission, planned_env_config
from ltlsynth.errors import CheckpointError, Interrupted, LtlsynthError
from ltlsynth.learn.modular_ddpg import Budget
from ltlsynth.learn.provenance import map_digests, sha256
from ltlsynth.learn.run import synthesize
from ltlsynth.learn.run_eval import evaluate_run
from ltlsynth.learn.sweep_plan import Job, RunOptions
from ltlsynth.learn.sweep_state import (
    decide,
    first_reach,
    identity_changes,
    trained_seconds,
    write_marker,
)

__all__ = ["job_record", "run_job", "run_sequentially"]

OnDone = Callable[[dict[str, Any]], None]


def job_record(job: Job, out: Path, status: str, error: str = "") -> dict[str, Any]:
    """The record of a run that has no results (failed, interrupted, not started)."""
    rec: dict[str, Any] = {
        "name": job.name,
        "group": job.group,
        "cell": job.cell.name,
        "settings": dict(job.settings),
        "seed": job.seed,
        "run_dir": str(Path(out) / job.name),
        "status": status,
    }
    if error:
        rec["error"] = error
    return rec


def _identity(job: Job, mission: Mission) -> dict[str, Any]:
    """What makes a finished run folder this job's: spec, map files, the full config."""
    ident = {
        "cell": job.cell.name,
        "spec": sha256(mission.spec_text.encode("utf-8")),
        **map_digests(mission.lmap),
        "config": dataclasses.asdict(job.config),
    }
    return json.loads(json.dumps(ident))  # tuples as lists, as the marker reads back


def _train(
    job: Job, options: RunOptions, run_dir: Path, mission: Mission, resume: bool
) -> dict[str, Any]:
    """Train (or resume) the run; a time budget counts the seconds trained before a resume."""
    before = trained_seconds(run_dir) if resume else 0.0
    seconds = None if options.seconds is None else max(options.seconds - before, 0.0)
    print(
        f"== {time.strftime('%Y-%m-%d %H:%M:%S')} pid {os.getpid()}: "
        + (f"resuming after {before:.0f} s of training" if resume else "training"),
        flush=True,
    )
    summary = synthesize(
        spec_text=mission.spec_text,
        ldba=mission.ldba,
        lmap=mission.lmap,
        map_path=job.cell.map,
        out=run_dir,
        config=job.config,
        env_config=planned_env_config(mission, job.env_config, job.cell.map),
        budget=Budget(episodes=options.episodes, steps=options.steps, seconds=seconds),
        resume=resume,
        progress="lines",
        until=options.until if job.config.eval_every else None,
    )
    keys = ("episodes", "env_steps", "grad_steps", "best_score", "best_source", "until")
    return {**{k: summary[k] for k in keys}, "train_s": before + summary["wall_s"]}


def _run(job: Job, options: RunOptions, out: Path) -> dict[str, Any]:
    run_dir = out / job.name
    mission = load_mission(job.cell.spec, job.cell.map, options.max_states)
    ident = _identity(job, mission)
    decision = decide(run_dir)
    marker = decision.marker
    if marker is not None:
        changes = identity_changes(marker["job"], ident)
        if changes:
            raise CheckpointError(
                f"{run_dir} holds a finished run of other settings ({changes}); remove it or "
                "choose another --out"
            )
    if marker is None:
        train = _train(job, options, run_dir, mission, decision.kind == "resume")
        marker = {"job": ident, "train": train}
        write_marker(run_dir, marker)
    if decision.kind != "done":
        checkpoint = "best" if job.config.eval_every else "last"
        loaded, _, result = evaluate_run(
            run_dir, checkpoint, grid_size=options.grid_size, device=job.config.device
        )
        loaded.run.write_json(loaded.run.eval, result)
        marker["eval"] = result
        write_marker(run_dir, marker)
    train, result = marker["train"], marker["eval"]
    rec = job_record(job, out, "skipped" if decision.kind == "done" else "ok")
    rec["resumed"] = decision.kind == "resume"
    for key in ("checkpoint", "success_rate", "fail_rate", "timeout_rate", "trials", "cycles"):
        rec[key] = result.get(key)
    for key in ("episodes", "env_steps", "grad_steps", "train_s", "until"):
        rec[key] = train.get(key)
    rec["grad_steps_per_s"] = train["grad_steps"] / max(train["train_s"], 1e-9)
    rec["target"] = first_reach(run_dir, options.target)
    return rec


def run_job(job: Job, options: RunOptions, out: str) -> dict[str, Any]:
    """Train, evaluate and mark one job's run folder under ``out``; its record. A stop (Ctrl-C
    through Ray's cancel, SIGTERM) keeps the checkpoint and gives status "interrupted"."""
    torch.set_num_threads(job.config.threads)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    with (
        (folder / f"{job.name}.log").open("a", encoding="utf-8") as log,
        redirect_stdout(log),
        redirect_stderr(log),
    ):
        try:
            return _run(job, options, folder)
        except KeyboardInterrupt as exc:
            if isinstance(exc, Interrupted):
                exc.restore()
            return job_record(job, folder, "interrupted", "stopped; its checkpoint is kept")
        except LtlsynthError as exc:
            print(f"ltlsynth: error: {exc}", flush=True)
            return job_record(job, folder, "failed", one_line(str(exc)))
        except MemoryError:
            return job_record(job, folder, "failed", "out of memory; lower num_envs or hidden")


def run_sequentially(
    jobs: Sequence[Job],
    options: RunOptions,
    out: Path,
    on_done: OnDone,
    on_tick: Callable[[], None] | None = None,
) -> None:
    """Run the jobs one after another in this process (the benchmark's baseline, and
    bench/suite.py where Ray is missing); KeyboardInterrupt once a run was stopped."""
    for job in jobs:
        rec = run_job(job, options, str(out))
        on_done(rec)
        if rec["status"] == "interrupted":
            raise KeyboardInterrupt
        if on_tick is not None:
            on_tick()
