"""A training run end to end: run folder, budget, progress bar, metrics, checkpoints, resume.

``synthesize`` is what ``ltlsynth synthesize`` and ``bench/synthesis.py`` call. Ctrl-C sets a
flag that the loop checks between iterations, so the saved state is always consistent; the run
then saves its last checkpoint and re-raises KeyboardInterrupt (the CLI exits 130).
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import torch

from ltlsynth.automata.hoa import from_hoa
from ltlsynth.automata.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductEnv
from ltlsynth.env.table_policy import TablePolicy
from ltlsynth.errors import CheckpointError, ConfigError, LtlsynthError
from ltlsynth.learn.checkpoint import MetricsLog, RunDir, load_checkpoint, save_checkpoint
from ltlsynth.learn.checks import Candidate, GreedyCheck, deployed
from ltlsynth.learn.config import DDPGConfig, config_from_dict, config_to_toml
from ltlsynth.learn.modular_ddpg import RECENT, Budget, ModularDDPG, resolve_device
from ltlsynth.learn.policy import GreedyPolicy, ModuleLayout
from ltlsynth.learn.tensorboard import ScalarLog

__all__ = ["TIME_COLUMNS", "LoadedRun", "TableRun", "load_policy", "synthesize"]

TIME_COLUMNS = ("wall_s", "steps_per_s", "updates_per_s")
"""metrics.csv columns that depend on the machine's speed (everything else is reproducible)."""
PROGRESS_EVERY = 10.0
"""Seconds between two progress lines (``progress="lines"``)."""


@contextmanager
def _sigint_flag() -> Iterator[dict[str, bool]]:
    """Turn Ctrl-C into a flag checked between iterations (main thread only)."""
    flag = {"stop": False}

    def handler(signum: int, frame: Any) -> None:
        flag["stop"] = True

    try:
        old = signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread: leave Ctrl-C alone
        yield flag
        return
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, old)


def _write_static_files(
    run: RunDir, spec_text: str, ldba: LDBA, cfg: DDPGConfig, info: dict[str, Any]
) -> None:
    """spec, LDBA (HOA + SVG where those writers exist), resolved config and run.json."""
    run.root.mkdir(parents=True, exist_ok=True)
    run.write_text(run.spec, spec_text)
    try:
        from ltlsynth.automata.hoa import to_hoa

        run.write_text(run.hoa, to_hoa(ldba))
    except ImportError:
        pass
    try:
        from ltlsynth.automata.dot import render, to_dot

        render(to_dot(ldba), run.svg)
    except ImportError:
        pass
    except Exception:
        pass
    run.write_text(run.config, config_to_toml(cfg))
    run.write_json(run.info, info)


def _columns(learner: ModularDDPG) -> list[str]:
    row = learner.metrics()
    learner.loss_sum.zero_()
    return [*row.keys(), "eval_success", "best_check", *TIME_COLUMNS]


def synthesize(
    *,
    spec_text: str,
    ldba: LDBA,
    lmap: LabelledMap,
    map_path: str | Path,
    out: str | Path,
    config: DDPGConfig,
    budget: Budget,
    env_config: EnvConfig | None = None,
    resume: bool = False,
    progress: str = "off",
    until: float | None = None,
) -> dict[str, Any]:
    """Train into run folder ``out`` until ``budget`` is spent or, with ``until``, a greedy
    check reaches that success rate; returns a summary dict. ``progress``: "bar" (a tqdm bar,
    for a terminal), "lines" (a line every ``PROGRESS_EVERY`` seconds, for a log or a pipe) or
    "off"."""
    if until is not None and not config.eval_every:
        raise ConfigError("--until stops at a greedy check: it needs eval_every > 0")
    run = RunDir(out)
    env_config = env_config or EnvConfig()
    if resume:
        state = load_checkpoint(run.last)
        config = config_from_dict(state["config"])
        torch.set_num_threads(config.threads)
        try:
            env = pickle.loads(state["env"])
        except Exception as exc:
            raise CheckpointError(f"{run.last}: cannot restore the environment ({exc})") from None
        learner = ModularDDPG(_fresh_env(ldba, lmap, config, env_config), ldba, config)
        learner.env = env
        try:
            learner.load(state["learner"])
        except (KeyError, ValueError, RuntimeError) as exc:
            raise CheckpointError(f"{run.last}: incompatible checkpoint ({exc})") from None
        best_score = float(state["best_score"])
        check_state = state.get("check")
        eval_success = float(state["eval_success"])
        log = MetricsLog(run.metrics, _columns_from_file(run) or _columns(learner))
        log.truncate(int(state["metrics_rows"]))
        rows = int(state["metrics_rows"])
    else:
        if run.last.exists():
            raise CheckpointError(
                f"{run.root} already holds a training run; continue it with --resume or "
                "choose another --out"
            )
        env = _fresh_env(ldba, lmap, config, env_config)
        learner = ModularDDPG(env, ldba, config)
        config = learner.cfg  # with the map's automatic settings worked out
        info = {
            "map": str(Path(map_path).resolve()),
            "algo": config.algo,
            "seed": config.seed,
            "num_states": ldba.num_states,
            "modules": learner.layout.module_names(),
            "env_config": dataclasses.asdict(env_config),
        }
        _write_static_files(run, spec_text, ldba, config, info)
        if run.metrics.exists():
            run.metrics.unlink()
        log = MetricsLog(run.metrics, _columns(learner))
        best_score, rows = -1.0, 0
        check_state = None
        eval_success = math.nan

    def save_last() -> None:
        save_checkpoint(
            run.last,
            {
                "kind": "last",
                "config": dataclasses.asdict(config),
                "ldba": pickle.dumps(ldba),
                "env": pickle.dumps(learner.env),
                "learner": learner.state(),
                "best_score": best_score,
                "check": None if check is None else check.state(),
                "eval_success": eval_success,
                "metrics_rows": rows,
            },
        )

    def save_best(best: Candidate) -> None:
        save_checkpoint(
            run.best,
            {
                "kind": "best",
                "config": dataclasses.asdict(config),
                "ldba": pickle.dumps(ldba),
                "actor": [p.cpu() for p in best.actor],
                "critic": [p.cpu() for p in best.critic],
                "score": best.score,
                "source": best.source,
                "episodes": learner.episodes,
                "env_steps": learner.env_steps,
            },
        )

    started = time.monotonic()
    last_t, last_steps, last_updates = started, learner.env_steps, learner.sample_updates
    bar = _progress_bar(budget, learner, progress == "bar")
    lines = _ProgressLines(started) if progress == "lines" else None
    reached: dict[str, float] | None = None
    check = GreedyCheck(ldba, lmap, env_config, config) if config.eval_every else None
    if check is not None and check_state is not None:
        check.load(check_state)
    # Events after the checkpoint (logged before a crash) are purged, as metrics.csv is truncated.
    scalars = ScalarLog(run.root / "tensorboard", purge_step=learner.env_steps + 1 if resume else 0)
    interrupted = False
    with _sigint_flag() as flag:
        try:
            while not learner.done(budget, started):
                before_eps, before_steps = learner.episodes, learner.env_steps
                learner.iterate()
                if bar is not None:
                    _advance(bar, budget, learner, before_eps, before_steps, started, eval_success)
                if check is not None and learner.iterations % config.eval_every == 0:
                    scored = check(learner)
                    if config.explore_failures:
                        learner.env.focus_exploring(
                            check.failures, config.explore_failures, check.cell_m / 2
                        )
                    eval_success = scored[0].score
                    top = max(scored, key=lambda c: c.score)
                    if top.score > best_score:
                        best_score = top.score
                        save_best(top)
                    if until is not None and reached is None and best_score >= until:
                        reached = {
                            "rate": until,
                            "check": best_score,
                            "wall_s": time.monotonic() - started,
                            "env_steps": learner.env_steps,
                            "grad_steps": learner.grad_steps,
                        }
                if lines is not None:
                    lines(learner, eval_success, best_score)
                if learner.iterations % config.log_every == 0 or reached is not None:
                    now = time.monotonic()
                    row = learner.metrics()
                    row["eval_success"] = eval_success
                    row["best_check"] = best_score if best_score >= 0 else math.nan
                    dt = max(now - last_t, 1e-9)
                    row["wall_s"] = now - started
                    row["steps_per_s"] = (learner.env_steps - last_steps) / dt
                    row["updates_per_s"] = (learner.sample_updates - last_updates) / dt
                    last_t, last_steps, last_updates = (
                        now,
                        learner.env_steps,
                        learner.sample_updates,
                    )
                    log.append(row)
                    scalars.append(row)
                    rows += 1
                    if (
                        check is None
                        and len(learner.recent) >= min(RECENT, 20)
                        and row["success_rate"] > best_score
                    ):
                        best_score = float(row["success_rate"])
                        save_best(deployed(learner, best_score))
                if learner.iterations % config.checkpoint_every == 0:
                    save_last()
                if reached is not None:
                    break
                if flag["stop"]:
                    interrupted = True
                    break
        finally:
            scalars.close()
            if bar is not None:
                bar.close()
    save_last()
    if not run.best.exists():
        save_best(deployed(learner, max(best_score, 0.0)))
    target = None
    if until is not None:
        target = reached or {"rate": until, "check": max(best_score, 0.0)}
        target["reached"] = reached is not None
        info = run.read_info()
        info["until"] = target
        run.write_json(run.info, info)
    if interrupted:
        raise KeyboardInterrupt
    rec = learner.metrics()
    return {
        "run_dir": str(run.root),
        "episodes": learner.episodes,
        "env_steps": learner.env_steps,
        "grad_steps": learner.grad_steps,
        "sample_updates": learner.sample_updates,
        "wall_s": time.monotonic() - started,
        "success_rate_last_100": rec["success_rate"],
        "furthest_state": learner.furthest_state(),
        "best_score": best_score,
        "greedy_checks": check is not None,
        "eval_starts": config.eval_starts if check is None else len(check.starts),
        "best_source": load_checkpoint(run.best).get("source", ""),
        "until": target,
    }


def _columns_from_file(run: RunDir) -> list[str] | None:
    if not run.metrics.exists():
        return None
    with run.metrics.open(encoding="utf-8") as fh:
        header = fh.readline().strip()
    return header.split(",") if header else None


def _fresh_env(
    ldba: LDBA, lmap: LabelledMap, config: DDPGConfig, env_config: EnvConfig
) -> ProductEnv:
    return ProductEnv(ldba, lmap, num_envs=config.num_envs, config=env_config, seed=config.seed)


def _progress_bar(budget: Budget, learner: ModularDDPG, enabled: bool) -> Any:
    """A tqdm bar over the budget's unit (episodes, rover-steps or seconds)."""
    if not enabled:
        return None
    from tqdm import tqdm

    if budget.episodes is not None:
        total, unit, start = budget.episodes, "ep", learner.episodes
    elif budget.steps is not None:
        total, unit, start = budget.steps, "step", learner.env_steps
    else:
        total, unit, start = int(budget.seconds or 0), "s", 0
    return tqdm(
        total=total, initial=min(start, total), unit=unit, dynamic_ncols=True, desc="synthesize"
    )


def _advance(
    bar: Any,
    budget: Budget,
    learner: ModularDDPG,
    eps: int,
    steps: int,
    started: float,
    greedy: float,
) -> None:
    if budget.episodes is not None:
        bar.update(min(learner.episodes, bar.total) - min(eps, bar.total))
    elif budget.steps is not None:
        bar.update(min(learner.env_steps, bar.total) - min(steps, bar.total))
    else:
        bar.n = min(int(time.monotonic() - started), bar.total)
    if learner.iterations % 10 == 0:
        rec = learner.recent
        rate = sum(r[0] for r in rec) / max(len(rec), 1)
        elapsed = max(time.monotonic() - started, 1e-9)
        extra = {} if math.isnan(greedy) else {"greedy": f"{greedy:.0%}"}
        bar.set_postfix(
            episodes=learner.episodes,
            succ100=f"{rate:.0%}",
            **extra,
            furthest=f"q{learner.furthest_state()}",
            steps_s=f"{learner.env_steps / elapsed:,.0f}",
            refresh=False,
        )


class _ProgressLines:
    """A progress line on stderr every ``PROGRESS_EVERY`` seconds: for logs and pipes, where a
    tqdm bar stays silent."""

    def __init__(self, started: float) -> None:
        self.started = started
        self.next = started + PROGRESS_EVERY

    def __call__(self, learner: ModularDDPG, greedy: float, best: float) -> None:
        now = time.monotonic()
        if now < self.next:
            return
        self.next = now + PROGRESS_EVERY
        check = "no greedy check yet" if math.isnan(greedy) else f"greedy check {greedy:.1%}"
        if best >= 0 and not math.isnan(greedy):
            check += f" (best {best:.1%})"
        print(
            f"synthesize {now - self.started:5.0f} s: {learner.grad_steps:,} gradient steps, "
            f"{learner.env_steps:,} rover-steps, {learner.episodes:,} episodes, {check}, "
            f"furthest q{learner.furthest_state()}",
            file=sys.stderr,
            flush=True,
        )


class LoadedRun:
    """A trained policy with what is needed to roll it out again (LDBA, map path, env config)."""

    def __init__(self, root: str | Path, which: str = "last", device: str = "auto") -> None:
        self.run = run = RunDir(root)
        self.info = run.read_info()
        path = run.last if which == "last" else run.best
        state = load_checkpoint(path)
        try:
            self.config = config_from_dict(state["config"])
            self.ldba: LDBA = pickle.loads(state["ldba"])
        except Exception as exc:
            raise CheckpointError(f"{path}: corrupt checkpoint ({exc})") from None
        self.device = resolve_device(device)
        self.layout = ModuleLayout.from_ldba(
            self.ldba, self.config.algo, self.config.fourier_features
        )
        if state["kind"] == "best":
            actor, critic = state["actor"], state["critic"]
        else:
            model = state["learner"]["model"]
            active = model["swa_count"] > 0

            def deploy(live: list[torch.Tensor], avg: list[torch.Tensor]) -> list[torch.Tensor]:
                return [
                    torch.where(active.view((-1,) + (1,) * (a.dim() - 1)), b, a)
                    for a, b in zip(live, avg, strict=True)
                ]

            actor = deploy(model["actor"], model["swa_actor"])
            critic = deploy(model["critic"], model["swa_critic"])
        self.policy = GreedyPolicy(
            self.layout,
            [p.to(self.device) for p in actor],
            [p.to(self.device) for p in critic],
            self.config.epsilon_margin,
        )
        self.env_config = EnvConfig(**self.info.get("env_config", {}))
        self.map_path = Path(self.info["map"])


class TableRun:
    """A run folder of ``ltlsynth bound``: the DP's table policy (policy.npz, plain arrays) and
    the LDBA from ldba.hoa, with the same attributes rollouts use as ``LoadedRun``."""

    def __init__(self, root: str | Path) -> None:
        self.run = run = RunDir(root)
        self.info = run.read_info()
        try:
            ldba = from_hoa(run.hoa.read_text(encoding="utf-8"), str(run.hoa))
        except (OSError, LtlsynthError) as exc:
            raise CheckpointError(f"{run.hoa}: cannot read the automaton ({exc})") from None
        if not isinstance(ldba, LDBA):
            raise CheckpointError(f"{run.hoa}: not a limit-deterministic automaton")
        self.ldba = ldba
        self.layout = ModuleLayout.from_ldba(ldba, "modular")
        self.policy = TablePolicy.load(run.table)
        self.env_config = EnvConfig(**self.info.get("env_config", {}))
        self.map_path = Path(self.info["map"])


def load_policy(
    root: str | Path, which: str = "last", device: str = "auto"
) -> LoadedRun | TableRun:
    """The deployed policy of a run folder: its 'last' or 'best' checkpoint, or the table of a
    folder written by ``ltlsynth bound`` (run.json ``"policy": "table"``; ``which`` and
    ``device`` do not apply)."""
    if RunDir(root).read_info().get("policy") == "table":
        return TableRun(root)
    return LoadedRun(root, which, device)
