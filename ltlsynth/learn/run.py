"""A training run end to end: run folder, budget, progress bar, metrics, checkpoints, resume.

``synthesize`` is what ``ltlsynth synthesize`` and ``bench/synthesis.py`` call. SIGINT (Ctrl-C)
and SIGTERM set a flag that the loop checks between iterations, so the saved state is always
consistent; the run then saves its last checkpoint once and raises ``Interrupted`` (the CLI exits
130 for SIGINT, 143 for SIGTERM). Further signals are only noted until the caller calls
``Interrupted.restore()``, so a repeated Ctrl-C cannot cut the save or the exit.

Checkpoints are data (``ltlsynth.learn.checkpoint``): the LDBA travels as HOA, the environment
is rebuilt from the spec and the map and given back its rovers' state, and ``--resume`` first
checks the run's digests (``ltlsynth.learn.provenance``) against what it is given.
"""

from __future__ import annotations

import dataclasses
import math
import signal
import sys
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import torch

from ltlsynth.automata.io.dot import check_drawable, render, to_dot
from ltlsynth.automata.io.hoa import from_hoa, to_hoa
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap, load_map
from ltlsynth.env.product import ProductEnv
from ltlsynth.env.table_policy import TablePolicy
from ltlsynth.errors import (
    CheckpointError,
    ConfigError,
    Interrupted,
    LtlsynthError,
    PictureError,
    TrainingError,
)
from ltlsynth.learn.checkpoint import FORMAT, MetricsLog, RunDir, load_checkpoint, save_checkpoint
from ltlsynth.learn.checks import Candidate, GreedyCheck, deployed
from ltlsynth.learn.config import DDPGConfig, config_from_dict, config_to_toml
from ltlsynth.learn.modular_ddpg import RECENT, Budget, ModularDDPG, resolve_device
from ltlsynth.learn.policy import GreedyPolicy, ModuleLayout
from ltlsynth.learn.provenance import (
    changed_map_part,
    config_changes,
    digests,
    resolve_for,
    sha256,
)
from ltlsynth.learn.tensorboard import ScalarLog

__all__ = ["TIME_COLUMNS", "LoadedRun", "TableRun", "load_policy", "synthesize"]

TIME_COLUMNS = ("wall_s", "steps_per_s", "updates_per_s")
"""metrics.csv columns that depend on the machine's speed (everything else is reproducible)."""
PROGRESS_EVERY = 10.0
"""Seconds between two progress lines (``progress="lines"``)."""


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""Signals that stop training cleanly: a final checkpoint, then ``Interrupted``."""


@contextmanager
def _stop_flag() -> Iterator[dict[str, Any]]:
    """Turn SIGINT and SIGTERM into a flag checked between iterations (main thread only);
    the first signal's number is kept in ``flag["signum"]``, later ones are only noted. After a
    signal the handler stays (a repeated Ctrl-C cannot interrupt the exit) and
    ``flag["restore"]`` puts the previous handlers back."""
    flag: dict[str, Any] = {"signum": 0, "restore": lambda: None}

    def handler(signum: int, frame: Any) -> None:
        flag["signum"] = flag["signum"] or signum

    try:
        old = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    except ValueError:  # not the main thread: leave the signals alone
        yield flag
        return

    def restore() -> None:
        for s, h in old.items():
            signal.signal(s, h)

    flag["restore"] = restore
    try:
        yield flag
    finally:
        if not flag["signum"]:
            restore()


def _write_static_files(
    run: RunDir,
    spec_text: str,
    ldba: LDBA,
    cfg: DDPGConfig,
    env_config: EnvConfig,
    info: dict[str, Any],
) -> None:
    """spec, LDBA (HOA, and SVG unless Graphviz is missing: then a warning), resolved
    settings and run.json."""
    run.root.mkdir(parents=True, exist_ok=True)
    run.write_text(run.spec_for(spec_text), spec_text)
    run.write_text(run.hoa, to_hoa(ldba))
    try:
        check_drawable(ldba, run.svg)
        render(to_dot(ldba), run.svg)
    except PictureError as exc:  # a picture is for people: training goes on without it
        warnings.warn(f"{exc}; {run.svg} is not drawn", stacklevel=2)
    run.write_text(run.config, config_to_toml(cfg, env_config))
    run.write_json(run.info, info)


def _columns(learner: ModularDDPG) -> list[str]:
    row = learner.metrics()
    learner.loss_sum.zero_()
    return [*row.keys(), "eval_success", "best_check", *TIME_COLUMNS]


@dataclasses.dataclass
class _Progress:
    """What the run has achieved so far; saved in every 'last' checkpoint, restored on resume."""

    best_score: float = -1.0
    """The best greedy check (or rolling success without checks); -1 before the first."""
    eval_success: float = math.nan
    """The latest greedy check of the deployed policy."""
    rows: int = 0
    """metrics.csv rows written (a resumed run truncates the file to this)."""
    saved_at: int | None = None
    """Iteration of the last 'last' checkpoint; None before the first."""
    reached: dict[str, float] | None = None
    """When ``--until`` was reached: the check, wall time, rover and gradient steps."""


@dataclasses.dataclass(frozen=True)
class _Saver:
    """Writes the two checkpoints of one run: 'last' (everything, for --resume) and 'best'
    (the deployed weights of the best check)."""

    run: RunDir
    config: DDPGConfig
    digests: dict[str, str]
    hoa: str

    def last(self, learner: ModularDDPG, done: _Progress, check: GreedyCheck | None) -> None:
        """The full training state; never over a good one with diverged weights."""
        bad = _non_finite(learner)
        if bad:
            raise _Diverged(
                f"the weights of module {bad} are no longer finite at gradient step "
                f"{learner.grad_steps}; {_kept(self.run, done.saved_at)}"
            )
        save_checkpoint(
            self.run.last,
            {
                **self._header("last"),
                "env": learner.env.state(),
                "learner": learner.state(),
                "best_score": done.best_score,
                "check": None if check is None else check.state(),
                "eval_success": done.eval_success,
                "metrics_rows": done.rows,
            },
        )
        done.saved_at = learner.iterations

    def best(self, learner: ModularDDPG, best: Candidate) -> None:
        """The deployed weights of the best check, with where they came from."""
        save_checkpoint(
            self.run.best,
            {
                **self._header("best"),
                "actor": [p.cpu() for p in best.actor],
                "critic": [p.cpu() for p in best.critic],
                "score": best.score,
                "source": best.source,
                "episodes": learner.episodes,
                "env_steps": learner.env_steps,
            },
        )

    def _header(self, kind: str) -> dict[str, Any]:
        return {
            "kind": kind,
            "config": dataclasses.asdict(self.config),
            "digests": self.digests,
            "ldba": self.hoa,
        }


def synthesize(
    *,
    spec_text: str,
    ldba: LDBA,
    lmap: LabelledMap,
    map_path: str | Path,
    out: str | Path,
    config: DDPGConfig | None,
    budget: Budget,
    env_config: EnvConfig | None = None,
    resume: bool = False,
    progress: str = "off",
    until: float | None = None,
) -> dict[str, Any]:
    """Train into run folder ``out`` until ``budget`` is spent or, with ``until``, a greedy
    check reaches that success rate; returns a summary dict. ``progress``: "bar" (a tqdm bar,
    for a terminal), "lines" (a line every ``PROGRESS_EVERY`` seconds, for a log or a pipe) or
    "off". With ``resume``, ``config`` and ``env_config`` may be None (the run's own); given,
    they must equal the run's, as the spec and the map must (CheckpointError naming which
    differs)."""
    # 1. The run folder: a fresh one, or the last checkpoint of the one to continue.
    run = RunDir(out)
    state = None
    if resume:
        state, config, env_config = _resumable(run, spec_text, ldba, lmap, config, env_config)
    elif run.last.exists():
        raise CheckpointError(
            f"{run.root} already holds a training run; continue it with --resume or "
            "choose another --out"
        )
    config, env_config = config or DDPGConfig(), env_config or EnvConfig()
    if until is not None and not config.eval_every:
        raise ConfigError("--until stops at a greedy check: it needs eval_every > 0")
    run.remove_stale_temps()

    # 2. The learner over a batched environment; a resumed one gets its saved state back.
    env = ProductEnv(ldba, lmap, num_envs=config.num_envs, config=env_config, seed=config.seed)
    learner = ModularDDPG(env, ldba, config)
    config = learner.cfg  # with the map's automatic settings worked out
    check = GreedyCheck(ldba, lmap, env_config, config) if config.eval_every else None
    if state is None:
        info = _new_info(spec_text, ldba, lmap, map_path, config, env_config, learner)
        _write_static_files(run, spec_text, ldba, config, env_config, info)
        run.metrics.unlink(missing_ok=True)
        done = _Progress()
        log = MetricsLog(run.metrics, _columns(learner))
    else:
        done = _restore(run, state, learner, check, map_path)
        info = run.read_info()
        log = MetricsLog(run.metrics, _columns_from_file(run) or _columns(learner))
        log.truncate(done.rows)
    save = _Saver(run, config, info["digests"], to_hoa(ldba))

    # 3. The loop: iterate (act, step, store, train), check, log, checkpoint.
    started = time.monotonic()
    last_t, last_steps, last_updates = started, learner.env_steps, learner.sample_updates
    bar = _progress_bar(budget, learner, progress == "bar")
    lines = _ProgressLines(started) if progress == "lines" else None
    # Events after the checkpoint (logged before a crash) are purged, as metrics.csv is truncated.
    scalars = ScalarLog(run.root / "tensorboard", purge_step=learner.env_steps + 1 if resume else 0)
    with _stop_flag() as flag:
        try:
            while not learner.done(budget, started):
                eps0, steps0 = learner.episodes, learner.env_steps
                learner.iterate()
                if bar is not None:
                    _advance(bar, budget, learner, eps0, steps0, started, done.eval_success)
                if check is not None and learner.iterations % config.eval_every == 0:
                    scored = check(learner)
                    learner.focus_explorers(check.failures, check.cell_m / 2)
                    done.eval_success = scored[0].score
                    top = max(scored, key=lambda c: c.score)
                    if top.score > done.best_score:
                        top = check.confirm(learner.layout, top)
                    if top.score > done.best_score:
                        done.best_score = top.score
                        save.best(learner, top)
                    if until is not None and done.reached is None and done.best_score >= until:
                        done.reached = {
                            "rate": until,
                            "check": done.best_score,
                            "wall_s": time.monotonic() - started,
                            "env_steps": learner.env_steps,
                            "grad_steps": learner.grad_steps,
                        }
                if lines is not None:
                    lines(learner, done.eval_success, done.best_score)
                if learner.iterations % config.log_every == 0 or done.reached is not None:
                    now = time.monotonic()
                    row = learner.metrics()
                    row["eval_success"] = done.eval_success
                    row["best_check"] = done.best_score if done.best_score >= 0 else math.nan
                    dt = max(now - last_t, 1e-9)
                    row["wall_s"] = now - started
                    row["steps_per_s"] = (learner.env_steps - last_steps) / dt
                    row["updates_per_s"] = (learner.sample_updates - last_updates) / dt
                    last_t, last_steps = now, learner.env_steps
                    last_updates = learner.sample_updates
                    log.append(row)
                    scalars.append(row)
                    done.rows += 1
                    if (
                        check is None
                        and len(learner.recent) >= min(RECENT, 20)
                        and row["success_rate"] > done.best_score
                    ):
                        done.best_score = float(row["success_rate"])
                        save.best(learner, deployed(learner, done.best_score))
                if learner.iterations % config.checkpoint_every == 0:
                    save.last(learner, done, check)
                if done.reached is not None or flag["signum"]:
                    break
        except _Diverged:
            raise
        except TrainingError as exc:
            raise TrainingError(f"{exc}; {_kept(run, done.saved_at)}") from None
        finally:
            scalars.close()
            if bar is not None:
                bar.close()
        # 4. The end (still inside the handler: a second Ctrl-C or a SIGTERM cannot cut it).
        save.last(learner, done, check)
        if not run.best.exists():
            save.best(learner, deployed(learner, max(done.best_score, 0.0)))
        target = None
        if until is not None:
            target = done.reached or {"rate": until, "check": max(done.best_score, 0.0)}
            target["reached"] = done.reached is not None
            info = run.read_info()
            info["until"] = target
            run.write_json(run.info, info)
    if flag["signum"]:
        raise Interrupted(flag["signum"], flag["restore"])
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
        "best_score": done.best_score,
        "greedy_checks": check is not None,
        "eval_starts": config.eval_starts if check is None else len(check.starts),
        "best_source": load_checkpoint(run.best).get("source", ""),
        "until": target,
    }


def _new_info(
    spec_text: str,
    ldba: LDBA,
    lmap: LabelledMap,
    map_path: str | Path,
    config: DDPGConfig,
    env_config: EnvConfig,
    learner: ModularDDPG,
) -> dict[str, Any]:
    """run.json of a fresh run: format, map, modules, settings and the digests --resume checks."""
    return {
        "format": FORMAT,
        "map": str(Path(map_path).resolve()),
        "algo": config.algo,
        "seed": config.seed,
        "num_states": ldba.num_states,
        "modules": learner.layout.module_names(),
        "env_config": dataclasses.asdict(env_config),
        "digests": digests(spec_text, lmap, config, env_config),
    }


def _restore(
    run: RunDir,
    state: dict[str, Any],
    learner: ModularDDPG,
    check: GreedyCheck | None,
    map_path: str | Path,
) -> _Progress:
    """Give the learner, its environment and the greedy check their saved state back; the
    run's progress from the checkpoint. A map moved with the same bytes is followed."""
    try:
        learner.env.load_state(state["env"])
        learner.load(state["learner"])
        if check is not None and state.get("check") is not None:
            check.load(state["check"])
        done = _Progress(
            best_score=float(state["best_score"]),
            eval_success=float(state["eval_success"]),
            rows=int(state["metrics_rows"]),
            saved_at=learner.iterations,
        )
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise CheckpointError(f"{run.last}: incompatible checkpoint ({exc})") from None
    info = run.read_info()
    if info.get("map") != str(Path(map_path).resolve()):
        info["map"] = str(Path(map_path).resolve())
        run.write_json(run.info, info)
    return done


class _Diverged(TrainingError):
    """Diverged weights found at a checkpoint; the message already says what is kept."""


def _non_finite(learner: ModularDDPG) -> str:
    """The name of the first module whose live or averaged weights hold a NaN or an inf."""
    model = learner.model
    ok = torch.ones(model.num_modules, dtype=torch.bool, device=model.device)
    for p in model.actor + model.critic + model.swa_actor + model.swa_critic:
        ok &= torch.isfinite(p).flatten(1).all(dim=1)
    bad = (~ok).nonzero()
    return learner.layout.module_names()[int(bad[0, 0])] if bad.numel() else ""


def _kept(run: RunDir, saved_at: int | None) -> str:
    """What a diverged run leaves behind, truthfully."""
    if saved_at is None:
        return "no checkpoint was saved yet (the run diverged before its first); nothing to resume"
    return f"the last good checkpoint, {run.last} (iteration {saved_at}), is kept"


def _check_format(run: RunDir, info: dict[str, Any]) -> None:
    """CheckpointError for a run folder of an older, pickled format."""
    if info.get("format") != FORMAT:
        raise CheckpointError(
            f"{run.root}: made by an older ltlsynth (its checkpoints are pickles, which are not "
            "loaded: they could run code); retrain"
        )


def _resumable(
    run: RunDir,
    spec_text: str,
    ldba: LDBA,
    lmap: LabelledMap,
    config: DDPGConfig | None,
    env_config: EnvConfig | None,
) -> tuple[dict[str, Any], DDPGConfig, EnvConfig]:
    """The last checkpoint and the run's configs, once the spec, map and any given config are
    checked against the run's; CheckpointError with one line naming what differs."""
    info = run.read_info()
    _check_format(run, info)
    state = load_checkpoint(run.last)
    stored = info.get("digests", {})
    if stored.get("spec") != sha256(spec_text.encode("utf-8")):
        kept = run.spec_hoa if run.spec_hoa.exists() else run.spec
        raise CheckpointError(
            f"--resume: the spec differs from the one {run.root} was trained on ({kept}); "
            "resume with that spec or start a new run"
        )
    what = changed_map_part(stored, lmap)
    if what is not None:
        raise CheckpointError(
            f"--resume: the map {what} differs from the one {run.root} was trained on "
            f"({info.get('map')}); resume with that map or start a new run"
        )
    if state.get("ldba") != to_hoa(ldba):
        raise CheckpointError(
            f"--resume: the spec translates to another automaton than {run.hoa} (another "
            "ltlsynth version or --max-states?); start a new run"
        )
    try:
        own = config_from_dict(state["config"])
        own_env = EnvConfig(**info.get("env_config", {}))
    except (LtlsynthError, TypeError) as exc:
        raise CheckpointError(f"{run.last}: corrupt checkpoint ({exc})") from None
    if config is not None:
        given = dataclasses.asdict(resolve_for(config, lmap, own_env))
        changes = config_changes(dataclasses.asdict(own), given)
        if changes:
            raise CheckpointError(f"--resume: the config differs from the run's: {changes}")
    if env_config is not None:
        changes = config_changes(dataclasses.asdict(own_env), dataclasses.asdict(env_config))
        if changes:
            raise CheckpointError(
                f"--resume: the environment settings differ from the run's: {changes}"
            )
    return state, own, own_env


def _columns_from_file(run: RunDir) -> list[str] | None:
    if not run.metrics.exists():
        return None
    with run.metrics.open(encoding="utf-8") as fh:
        header = fh.readline().strip()
    return header.split(",") if header else None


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
        _check_format(run, self.info)
        path = run.last if which == "last" else run.best
        state = load_checkpoint(path)
        try:
            self.config = config_from_dict(state["config"])
            ldba = from_hoa(state["ldba"], str(path))
        except (LtlsynthError, KeyError, TypeError) as exc:
            raise CheckpointError(f"{path}: corrupt checkpoint ({exc})") from None
        if not isinstance(ldba, LDBA):
            raise CheckpointError(f"{path}: corrupt checkpoint (its automaton is not an LDBA)")
        self.ldba = ldba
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

    def load_map(self) -> LabelledMap:
        """The run's map, refused (CheckpointError) when its files changed since training."""
        return _run_map(self.run, self.info, self.map_path)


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

    def load_map(self) -> LabelledMap:
        """The run's map, refused (CheckpointError) when its files changed since the DP."""
        return _run_map(self.run, self.info, self.map_path)


def _run_map(run: RunDir, info: dict[str, Any], map_path: Path) -> LabelledMap:
    """The map a run folder was made on, checked against the digests its run.json records
    (a folder without them, written by ``ltlsynth bound``, is taken as it is)."""
    lmap = load_map(map_path)
    stored = info.get("digests")
    if not stored:
        return lmap
    what = changed_map_part(stored, lmap)
    if what is not None:
        raise CheckpointError(
            f"{map_path}: the map {what} changed since {run.root} was made; "
            "its policy does not belong to this map"
        )
    return lmap


def load_policy(
    root: str | Path, which: str = "last", device: str = "auto"
) -> LoadedRun | TableRun:
    """The deployed policy of a run folder: its 'last' or 'best' checkpoint, or the table of a
    folder written by ``ltlsynth bound`` (run.json ``"policy": "table"``; ``which`` and
    ``device`` do not apply)."""
    if RunDir(root).read_info().get("policy") == "table":
        return TableRun(root)
    return LoadedRun(root, which, device)
