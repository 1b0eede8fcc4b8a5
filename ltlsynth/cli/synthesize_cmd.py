"""``ltlsynth synthesize``: train a modular (or standard) DDPG policy for a mission on a map."""

from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
from pathlib import Path

__all__ = ["add_parser", "parse_duration", "run"]

DEFAULT_TIME = 900.0
"""Seconds of training when no budget is given (a cap: ``--until`` usually stops it first)."""
DEFAULT_UNTIL = 0.99
"""The greedy-check success rate at which training stops when ``--until`` is not given."""

_DURATION = re.compile(r"(\d+(?:\.\d+)?)\s*(s|m|h)?\Z")


def parse_duration(text: str) -> float:
    """'90', '90s', '10m', '1.5h' → seconds; ConfigError otherwise."""
    from ltlsynth.errors import ConfigError

    m = _DURATION.match(text.strip())
    if not m:
        raise ConfigError(f"--time {text!r}: expected a duration like 90s, 10m or 1h")
    return float(m.group(1)) * {"s": 1, "m": 60, "h": 3600, None: 1}[m.group(2)]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``synthesize`` with its options."""
    p = subparsers.add_parser(
        "synthesize",
        help="train a policy that satisfies an LTL mission (or an HOA automaton) on a labelled map",
        description="Translate SPEC to an LDBA (the map's labels that share no pixel are "
        "mutually exclusive), then "
        "train modular DDPG (Algorithm 1: one actor/critic per automaton state) or the "
        "standard DDPG baseline on the product of the rover and the automaton. Writes a run "
        "folder with the spec, LDBA, resolved config, metrics.csv and checkpoints.",
    )
    p.add_argument(
        "spec", metavar="SPEC", help="the mission, a .ltl file or an HOA automaton (.hoa)"
    )
    p.add_argument("--map", required=True, metavar="MAP.toml", help="the map legend")
    p.add_argument("--out", metavar="RUN_DIR", help="run folder (default runs/<spec name>)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--episodes", type=int, metavar="N", help="total episodes")
    budget.add_argument("--steps", type=int, metavar="N", help="total rover-steps")
    budget.add_argument("--time", metavar="DURATION", help="wall time cap, e.g. 10m (default 15m)")
    p.add_argument(
        "--until",
        metavar="RATE",
        help="stop as soon as a greedy check from the safe starts reaches RATE (0.95 or 95%%; "
        "default 0.99 where the config has greedy checks); the budget stays a cap",
    )
    p.add_argument(
        "--preset",
        metavar="NAME",
        help="named settings under --config: 'paper' = the paper's Algorithm 1 settings, for "
        "reproducing its Table 1 (default: the recipe in ltlsynth.learn.config)",
    )
    p.add_argument("--algo", choices=("modular", "standard"), help="default: modular")
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        help="settings: DDPGConfig keys (flat or under [ddpg]) and EnvConfig keys under [env] "
        "(r_pos, r_neg, max_steps, disturbance, success_cycles, success_dwell)",
    )
    p.add_argument("--seed", type=int, help="seed of every random generator (default 0)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue RUN_DIR bit-for-bit from its last checkpoint (its own config; SPEC, --map "
        "and any config option given must equal the run's; the budget given here counts "
        "episodes/steps in total, time for this call)",
    )
    p.add_argument(
        "--max-steps", type=int, metavar="N", help="episode limit (default: the map's max_steps)"
    )
    p.add_argument(
        "--disturbance",
        type=float,
        metavar="X",
        help="extra displacement per step, uniform in a disc of radius X·D (default 0)",
    )
    p.add_argument("--threads", type=int, help="torch threads (default 1: fastest on 2 cores)")
    p.add_argument("--device", choices=("auto", "cpu", "cuda"), help="default auto")
    p.add_argument("--num-envs", type=int, metavar="N", help="rovers stepped at once")
    p.add_argument(
        "--hidden",
        metavar="W,W",
        help="hidden layer widths of actors and critics (default 64,64; the paper's 400,400 "
        "is --preset paper and trains about 7× fewer gradient steps per second on one CPU core)",
    )
    p.add_argument(
        "--max-states",
        type=int,
        default=1000,
        metavar="N",
        help="stop when the automaton would exceed N states",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(handler=run)
    return p


def parse_rate(text: str) -> float:
    """'0.95' or '95%' → 0.95; ConfigError unless it lies in (0, 1]."""
    from ltlsynth.errors import ConfigError

    t = text.strip()
    try:
        rate = float(t[:-1]) / 100 if t.endswith("%") else float(t)
    except ValueError:
        rate = math.nan
    if not 0 < rate <= 1:
        raise ConfigError(f"--until {text!r}: expected a success rate in (0, 1], like 0.95 or 95%")
    return rate


def run(args: argparse.Namespace) -> int:
    """Compile the spec, build the environment, train, print a summary."""
    from ltlsynth.cli.missions import load_mission, planned_env_config
    from ltlsynth.cli.outputs import output_dir, writing
    from ltlsynth.env.config import EnvConfig
    from ltlsynth.errors import ConfigError
    from ltlsynth.learn.config import DDPGConfig, load_settings, preset
    from ltlsynth.learn.memory import check_memory
    from ltlsynth.learn.modular_ddpg import Budget
    from ltlsynth.learn.run import synthesize

    for name in ("episodes", "steps", "max_states", "max_steps"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise ConfigError(f"--{name.replace('_', '-')} must be at least 1, got {v}")
    seconds = parse_duration(args.time) if args.time else None
    until = parse_rate(args.until) if args.until is not None else None
    spec = Path(args.spec)
    out = output_dir(args.out if args.out is not None else Path("runs") / spec.stem, "--out")
    mission = load_mission(spec, args.map, args.max_states)
    ldba, lmap = mission.ldba, mission.lmap
    base = preset(args.preset) if args.preset else DDPGConfig()
    cfg, env_cfg = load_settings(args.config, base) if args.config else (base, EnvConfig())
    hidden = None
    if args.hidden is not None:
        try:
            hidden = tuple(int(w) for w in args.hidden.split(","))
        except ValueError:
            raise ConfigError(f"--hidden {args.hidden!r}: expected widths like 64,64") from None
        if len(hidden) > 64 or any(len(w.strip()) > 12 for w in args.hidden.split(",")):
            raise ConfigError(f"--hidden {args.hidden[:40]!r}: expected a few widths like 64,64")
    overrides = {
        "algo": args.algo,
        "seed": args.seed,
        "threads": args.threads,
        "device": args.device,
        "num_envs": args.num_envs,
        "hidden": hidden,
    }
    given = {k: v for k, v in overrides.items() if v is not None}
    cfg = cfg.replace(**given)
    env_given = {
        k: v
        for k, v in {"max_steps": args.max_steps, "disturbance": args.disturbance}.items()
        if v is not None
    }
    env_cfg = dataclasses.replace(env_cfg, **env_given)
    own_config = args.resume and not (given or args.config or args.preset)
    own_env = args.resume and not (env_given or args.config)
    if not own_env:  # a resume without settings keeps the run's own limit, planned or not
        env_cfg = planned_env_config(mission, env_cfg, args.map)  # the same on a resume
    if args.episodes is None and args.steps is None and seconds is None:
        seconds = DEFAULT_TIME
    if until is None and args.until is None and cfg.eval_every and not args.resume:
        until = DEFAULT_UNTIL
    budget = Budget(episodes=args.episodes, steps=args.steps, seconds=seconds)
    if not args.resume:
        check_memory(cfg, ldba, lmap)  # ConfigError naming hidden, buffer_size, num_envs, map
    try:
        with writing(out):
            summary = synthesize(
                spec_text=mission.spec_text,
                ldba=ldba,
                lmap=lmap,
                map_path=args.map,
                out=out,
                config=None if own_config else cfg,  # None: the run's own, else checked
                env_config=None if own_env else env_cfg,
                budget=budget,
                resume=args.resume,
                progress="off" if args.no_progress else "bar" if sys.stderr.isatty() else "lines",
                until=until,
            )
    except MemoryError:
        raise ConfigError(
            f"out of memory while training (hidden = {','.join(map(str, cfg.hidden))}, "
            f"num_envs = {cfg.num_envs}, buffer_size = {cfg.buffer_size}); lower one of them"
        ) from None
    print(
        f"trained {summary['episodes']} episodes, {summary['env_steps']:,} rover-steps, "
        f"{summary['grad_steps']:,} gradient steps in {summary['wall_s']:.1f} s; "
        f"success over the last 100 episodes {summary['success_rate_last_100']:.1%}, "
        f"furthest automaton state q{summary['furthest_state']}"
    )
    target = summary["until"]
    if target is not None and target["reached"]:
        print(
            f"target reached: a greedy check scored {target['check']:.1%} (≥ {target['rate']:.1%}) "
            f"after {target['wall_s']:.0f} s, {target['grad_steps']:,} gradient steps, "
            f"{target['env_steps']:,} rover-steps"
        )
    elif target is not None:
        print(
            f"target NOT reached: the budget ran out before a greedy check reached "
            f"{target['rate']:.1%} (best check {target['check']:.1%}); continue with --resume "
            "and a larger budget"
        )
    if summary["greedy_checks"] and summary["best_score"] < 0:
        print("no greedy check ran within the budget: checkpoints/best.pt holds the final weights")
        print(f"run folder: {out}  (next: ltlsynth evaluate {out} --checkpoint best)")
    elif summary["greedy_checks"]:
        print(
            f"best greedy check: {summary['best_score']:.1%} success from "
            f"{summary['eval_starts']} starts, {summary['best_source']} "
            "(saved as checkpoints/best.pt)"
        )
        print(f"run folder: {out}  (next: ltlsynth evaluate {out} --checkpoint best)")
    else:
        print(f"run folder: {out}  (next: ltlsynth evaluate {out})")
    return 0
