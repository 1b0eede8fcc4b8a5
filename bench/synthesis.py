"""Synthesis benchmark: the paper's Table 1 (Melas, modular vs standard DDPG at the same budget),
Victoria from t1, and a throughput table beside a bare torch loop over the same layer shapes.

    .venv/bin/python bench/synthesis.py                       # paper-sized budgets: 15m / 60m
    .venv/bin/python bench/synthesis.py --budget 90s --victoria-budget 90s --grid 3000

Prints tables and writes ``bench/results/synthesis.json``. References: the paper (Melas 98.8 %
modular vs 21.4 % standard after 10,000 episodes; Victoria 100 % over 200 runs from t1 after
about 5 hours) and LCRL 0.0.9.2 on this machine (150 gradient steps/s, batch 128, 256 units).
Timings on a shared 2-core machine are noisy; short budgets are not the paper's protocol.
"""

from __future__ import annotations

import argparse
import itertools
import json
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ltlsynth.automata.model.alphabet import Alphabet  # noqa: E402
from ltlsynth.automata.model.automaton import Automaton  # noqa: E402
from ltlsynth.automata.model.ldba import LDBA  # noqa: E402
from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.env.bound import start_values  # noqa: E402
from ltlsynth.env.config import EnvConfig  # noqa: E402
from ltlsynth.env.maps import UNITS, load_map  # noqa: E402
from ltlsynth.env.product import ProductEnv  # noqa: E402
from ltlsynth.learn.ceiling import compute  # noqa: E402
from ltlsynth.learn.config import DDPGConfig, load_settings, preset  # noqa: E402
from ltlsynth.learn.evaluate import evaluate, start_positions  # noqa: E402
from ltlsynth.learn.modular_ddpg import Budget, ModularDDPG  # noqa: E402
from ltlsynth.learn.replay import FAILURE, SUCCESS  # noqa: E402
from ltlsynth.learn.run import load_policy, synthesize  # noqa: E402
from ltlsynth.logic.parser import parse_file  # noqa: E402

REFERENCE = {
    "paper_melas_modular_success": 0.988,
    "paper_melas_standard_success": 0.214,
    "paper_victoria_success": 1.0,
    "lcrl_grad_steps_per_s": 150,
}


def parse_budget(text: str) -> float:
    """'90s', '15m', '1h' or plain seconds."""
    text = text.strip()
    unit = {"s": 1, "m": 60, "h": 3600}.get(text[-1])
    return float(text[:-1]) * unit if unit else float(text)


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


# ----- throughput --------------------------------------------------------------------------------
def chain_ldba(n: int) -> LDBA:
    """Visit t0, ..., t(n-1) in order avoiding u: n live states + sink (n modules)."""
    names = [f"t{i}" for i in range(n)] + ["u"]
    al = Alphabet.of(names, exclusive=names)
    u = al.ap("u")
    sink = n
    edges = [(sink, sink, al.true)]
    for q in range(n):
        nxt = min(q + 1, n - 1)
        go = al.ap(f"t{q}") if q < n - 1 else al.negate(u)
        stay = al.negate(go | u)
        edges += [(q, nxt, go), (q, sink, u)]
        if stay:
            edges.append((q, q, stay))
    aut = Automaton.build(al, n + 1, [0], edges, [[n - 1]])
    return LDBA(aut, q_n=frozenset(), q_d=frozenset(range(n + 1)), sinks=frozenset({sink}))


class _StubEnv:
    """Just enough env for timing gradient steps alone (no stepping)."""

    action_dim = 2
    reward_range = (EnvConfig().r_neg, EnvConfig().r_pos)

    def __init__(self, num_envs: int, obs_dim: int = 2) -> None:
        self.num_envs, self.obs_dim = num_envs, obs_dim

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((self.num_envs, self.obs_dim), np.float32), np.zeros(self.num_envs, int)


def filled_learner(modules: int, cfg: DDPGConfig) -> ModularDDPG:
    """A learner over a chain of ``modules`` states with every buffer full of random data."""
    ldba = chain_ldba(modules)
    learner = ModularDDPG(_StubEnv(cfg.num_envs), ldba, cfg)
    rng = np.random.default_rng(0)
    n = learner.learning_starts
    for m in range(modules):
        for split in (SUCCESS, FAILURE):
            learner.replay.add(
                split,
                m,
                obs=rng.uniform(-1, 1, (n, 2)).astype(np.float32),
                q=np.full(n, m),
                action=rng.normal(size=(n, 2)).astype(np.float32),
                reward=rng.normal(size=n).astype(np.float32),
                next_obs=rng.uniform(-1, 1, (n, 2)).astype(np.float32),
                next_q=rng.choice([m, min(m + 1, modules - 1), modules], n),
                terminal=(rng.random(n) < 0.05).astype(np.float32),
                steps=np.ones(n, np.float32),  # one-step transitions (n_step = 1, the paper)
            )
    return learner


def time_train_steps(learner: ModularDDPG, seconds: float) -> float:
    """Gradient steps per second of ``train_step`` (sampling + target + updates)."""
    for _ in range(3):
        learner.train_step()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        learner.train_step()
        n += 1
    return n / (time.perf_counter() - t0)


def bare_loop(modules: int, cfg: DDPGConfig, seconds: float) -> float:
    """The machine's limit for the same math: stacked bmm MLPs, one target pass, critic and actor
    forward/backward, torch Adam, soft update — no env, no replay, no bookkeeping."""
    b, hid = cfg.batch_size, list(cfg.hidden)

    def mlp(sizes: list[int]) -> list[torch.Tensor]:
        out = []
        for i, o in itertools.pairwise(sizes):
            out += [torch.randn(modules, i, o) * 0.05, torch.zeros(modules, 1, o)]
        return [p.requires_grad_() for p in out]

    def fwd(ps: list[torch.Tensor], x: torch.Tensor) -> torch.Tensor:
        for i in range(0, len(ps), 2):
            x = torch.baddbmm(ps[i + 1], x, ps[i])
            if i < len(ps) - 2:
                x = torch.relu(x)
        return x

    actor, critic = mlp([2, *hid, 2]), mlp([4, *hid, 1])
    actor_t = [p.detach().clone() for p in actor]
    critic_t = [p.detach().clone() for p in critic]
    a_opt, c_opt = torch.optim.Adam(actor, 3e-4), torch.optim.Adam(critic, 1e-3)
    s, a, s2 = torch.randn(modules, b, 2), torch.randn(modules, b, 2), torch.randn(modules, b, 2)
    r = torch.randn(modules, b)

    def step() -> None:
        with torch.no_grad():
            a2 = torch.nn.functional.normalize(fwd(actor_t, s2), dim=-1)
            y = r + 0.99 * fwd(critic_t, torch.cat([s2, a2], -1)).squeeze(-1)
        c_opt.zero_grad()
        ((fwd(critic, torch.cat([s, a], -1)).squeeze(-1) - y) ** 2).mean(1).sum().backward()
        c_opt.step()
        a_opt.zero_grad()
        mu = torch.nn.functional.normalize(fwd(actor, s), dim=-1)
        (-fwd(critic, torch.cat([s, mu], -1))).mean(1).sum().backward()
        a_opt.step()
        with torch.no_grad():
            torch._foreach_lerp_(actor_t, [p.detach() for p in actor], 0.005)
            torch._foreach_lerp_(critic_t, [p.detach() for p in critic], 0.005)

    for _ in range(3):
        step()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        n += 1
    return n / (time.perf_counter() - t0)


def env_rate(seconds: float, num_envs: int) -> dict[str, float]:
    """Rover-steps/s of the Melas env alone (random headings) and of full training iterations."""
    f = parse_file(ROOT / "specs" / "melas.ltl")
    lmap = load_map(ROOT / "specs" / "maps" / "melas.toml")
    ldba = translate(f, exclusive=tuple(sorted(f.atoms))).ldba
    env = ProductEnv(ldba, lmap, num_envs=num_envs, seed=0)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        st = env.step(rng.normal(size=(num_envs, 2)).astype(np.float32))
        env.reset_done(st.terminated | st.truncated | st.success)
        n += 1
    bare = n * num_envs / (time.perf_counter() - t0)
    cfg = DDPGConfig(num_envs=num_envs, learning_starts=512)
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=num_envs, seed=0), ldba, cfg)
    while not learner.ready().any():
        learner.iterate()
    steps0, t0 = learner.env_steps, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        learner.iterate()
    full = (learner.env_steps - steps0) / (time.perf_counter() - t0)
    return {"env_only_rover_steps_per_s": bare, "training_rover_steps_per_s": full}


def timing_config(**changes: object) -> DDPGConfig:
    """The default networks and batch, with no explorers and Melas's γ (the stub env has no
    map)."""
    return DDPGConfig(
        learning_starts=1024,
        exploring_starts=0.0,
        guide_share=0.0,
        explore_failures=0.0,
        fourier_features=0,
        gamma=0.998,
        reward_scale=0.002,
        **changes,
    )


def throughput(seconds: float) -> dict[str, object]:
    """The throughput table: 1, 4 and 14 active modules, ours vs the bare loop, and threads."""
    rows = []
    for m in (1, 4, 14):
        cfg = timing_config()
        torch.set_num_threads(1)
        ours = time_train_steps(filled_learner(m, cfg), seconds)
        bare = bare_loop(m, cfg, seconds)
        rows.append(
            {
                "modules": m,
                "grad_steps_per_s": ours,
                "sample_updates_per_s": ours * m * cfg.batch_size,
                "bare_grad_steps_per_s": bare,
                "fraction_of_bare": ours / bare,
                "peak_rss_mb": peak_rss_mb(),
            }
        )
    threads = {}
    for t in (1, 2):
        cfg = timing_config(threads=t)
        learner = filled_learner(4, cfg)
        torch.set_num_threads(t)
        threads[f"threads_{t}_grad_steps_per_s_4_modules"] = time_train_steps(learner, seconds)
    torch.set_num_threads(1)
    return {"rows": rows, "threads": threads, **env_rate(seconds, 32)}


# ----- Table 1 and Victoria ---------------------------------------------------------------
def train_and_eval(
    name: str,
    algo: str,
    seconds: float,
    starts: str,
    grid: int,
    seed: int,
    out: Path,
    config: Path | None = None,
    preset_name: str | None = None,
    ceilings: dict[str, float] | None = None,
) -> dict[str, object]:
    """Train with a wall-time budget, then evaluate the deployed policy; with ``ceilings`` (a
    cache per mission) also the ceiling over the same starts (``ltlsynth bound``'s DP)."""
    spec = ROOT / "specs" / f"{name}.ltl"
    legend = ROOT / "specs" / "maps" / f"{name}.toml"
    f = parse_file(spec)
    lmap = load_map(legend)
    ldba = translate(f, exclusive=tuple(n for n in lmap.exclusive if n in f.atoms)).ldba
    base = preset(preset_name) if preset_name else DDPGConfig()
    cfg = base.replace(algo=algo, seed=seed, threads=1)
    env_config = None
    if config is not None:
        cfg, env_config = load_settings(config, cfg)
    run = out / f"{name}-{algo}"
    t0 = time.monotonic()
    summary = synthesize(
        spec_text=spec.read_text(),
        ldba=ldba,
        lmap=lmap,
        map_path=legend,
        out=run,
        config=cfg,
        env_config=env_config,
        budget=Budget(seconds=seconds),
    )
    wall = time.monotonic() - t0
    res = {}
    for which in ("best", "last"):  # best = the run's best greedy check (eval_every), if on
        loaded = load_policy(run, which, "cpu")
        res[which] = evaluate(loaded.policy, ldba, lmap, starts=starts, runs=200, max_grid=grid)
    last, res = res["last"], res["best"]
    ceiling = None
    if ceilings is not None:
        if name not in ceilings:
            c = compute(ldba, lmap)
            pts = start_positions(starts, ldba, lmap, runs=200, max_grid=grid)
            ceilings[name] = float(
                start_values(c.bound.value, c.grid.factor, ldba, lmap, pts).mean()
            )
        ceiling = ceilings[name]
    return {
        "mission": name,
        "algo": algo,
        "budget_s": seconds,
        "train_wall_s": wall,
        "episodes": summary["episodes"],
        "env_steps": summary["env_steps"],
        "grad_steps": summary["grad_steps"],
        "env_steps_per_s": summary["env_steps"] / wall,
        "grad_steps_per_s": summary["grad_steps"] / wall,
        "success_rate": res["success_rate"],
        "fail_rate": res["fail_rate"],
        "timeout_rate": res["timeout_rate"],
        "last_checkpoint_success_rate": last["success_rate"],
        "ceiling": ceiling,
        "success_per_ceiling": res["success_rate"] / ceiling if ceiling else None,
        "eval_trials": res["trials"],
        "eval_wall_s": res["wall_s"],
        "run_dir": str(run),
    }


def _share(value: object) -> str:
    """A rate as a percentage, "—" where it was not computed."""
    return "—" if value is None else f"{float(value):.1%}"  # type: ignore[arg-type]


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark parts asked for and write bench/results/synthesis.json."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", default="15m", help="training wall time per Melas algorithm")
    p.add_argument("--victoria-budget", default="60m", help="training wall time for Victoria")
    p.add_argument("--throughput-seconds", type=float, default=5.0, help="per measurement")
    p.add_argument("--grid", type=int, default=20_000, help="max grid starts for Melas")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--config",
        type=Path,
        help="DDPGConfig TOML over the defaults (or --preset) for the Melas runs",
    )
    p.add_argument(
        "--preset", help="named settings under --config (e.g. paper); default: the defaults"
    )
    p.add_argument(
        "--victoria-config",
        type=Path,
        help="DDPGConfig TOML for the Victoria run (default: --config)",
    )
    p.add_argument(
        "--json",
        type=Path,
        default=ROOT / "bench" / "results" / "synthesis.json",
        help="where to write the results (default bench/results/synthesis.json)",
    )
    p.add_argument(
        "--skip",
        action="append",
        default=[],
        choices=("throughput", "melas", "victoria"),
        help="skip a part",
    )
    p.add_argument("--out", type=Path, help="run folders (default: a temp folder)")
    p.add_argument(
        "--no-ceiling",
        action="store_true",
        help="skip the ceiling beside each success (ltlsynth bound's DP, about 1-2 min a map)",
    )
    args = p.parse_args(argv)
    ceilings: dict[str, float] | None = None if args.no_ceiling else {}
    torch.set_num_threads(1)
    out = args.out or Path(tempfile.mkdtemp(prefix="ltlsynth-bench-"))
    result: dict[str, object] = {
        "machine": {
            "python": platform.python_version(),
            "torch": torch.__version__,
            "cpus": __import__("os").cpu_count(),
        },
        "reference": REFERENCE,
        "note": "shared 2-core machine: timings noisy; "
        "budgets below the paper's are not its protocol",
    }
    if "throughput" not in args.skip:
        tp = throughput(args.throughput_seconds)
        result["throughput"] = tp
        shape = timing_config()
        print(
            f"\nThroughput ({'x'.join(map(str, shape.hidden))} actor+critic per module, batch "
            f"{shape.batch_size}, 1 torch thread)"
        )
        print(
            f"{'modules':>8} {'grad st/s':>10} {'sample-upd/s':>13} {'bare st/s':>10} "
            f"{'% bare':>7} {'peak MB':>8}"
        )
        for r in tp["rows"]:  # type: ignore[index]
            print(
                f"{r['modules']:>8} {r['grad_steps_per_s']:>10.1f} "
                f"{r['sample_updates_per_s']:>13,.0f} {r['bare_grad_steps_per_s']:>10.1f} "
                f"{100 * r['fraction_of_bare']:>6.0f}% {r['peak_rss_mb']:>8.0f}"
            )
        for k, v in tp["threads"].items():  # type: ignore[union-attr]
            print(f"  {k}: {v:.1f}")
        print(
            f"  Melas env only: {tp['env_only_rover_steps_per_s']:,.0f} rover-steps/s; "
            f"training (32 rovers, 2 grad steps/iter): {tp['training_rover_steps_per_s']:,.0f}"
        )
    if "melas" not in args.skip:
        sec = parse_budget(args.budget)
        rows = [
            train_and_eval(
                "melas",
                algo,
                sec,
                "grid",
                args.grid,
                args.seed,
                out,
                args.config,
                args.preset,
                ceilings,
            )
            for algo in ("modular", "standard")
        ]
        result["melas"] = rows
        print(f"\nMelas (budget {args.budget} each; paper: modular 98.8 %, standard 21.4 %)")
        print(
            f"{'algo':>9} {'success':>8} {'(last)':>7} {'fail':>6} {'timeout':>8} {'episodes':>9} "
            f"{'wall s':>7} {'steps/s':>8} {'grad/s':>7} {'starts':>7} {'ceiling':>8} {'/ceil':>6}"
        )
        for r in rows:
            print(
                f"{r['algo']:>9} {r['success_rate']:>8.1%} "
                f"{r['last_checkpoint_success_rate']:>7.1%} {r['fail_rate']:>6.1%} "
                f"{r['timeout_rate']:>8.1%} {r['episodes']:>9} {r['train_wall_s']:>7.0f} "
                f"{r['env_steps_per_s']:>8.0f} {r['grad_steps_per_s']:>7.1f} "
                f"{r['eval_trials']:>7} {_share(r['ceiling']):>8} "
                f"{_share(r['success_per_ceiling']):>6}"
            )
    if "victoria" not in args.skip:
        sec = parse_budget(args.victoria_budget)
        lmap = load_map(ROOT / "specs" / "maps" / "victoria.toml")
        assert lmap.start.point is not None
        s = UNITS[lmap.unit]
        start = f"{lmap.start.point[0] / s:g},{lmap.start.point[1] / s:g}"
        r = train_and_eval(
            "victoria",
            "modular",
            sec,
            start,
            args.grid,
            args.seed,
            out,
            args.victoria_config or args.config,
            args.preset,
            ceilings,
        )
        result["victoria"] = r
        print(f"\nVictoria (budget {args.victoria_budget}; paper: 100 % over 200 runs from t1)")
        print(
            f"  success {r['success_rate']:.1%} (last checkpoint "
            f"{r['last_checkpoint_success_rate']:.1%}), fail {r['fail_rate']:.1%}, time-out "
            f"{r['timeout_rate']:.1%}; {r['episodes']} episodes, {r['env_steps']:,} steps, "
            f"{r['grad_steps_per_s']:.1f} grad steps/s; ceiling {_share(r['ceiling'])}, "
            f"success / ceiling {_share(r['success_per_ceiling'])}"
        )
    dest = args.json
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(result, indent=2, default=float) + "\n")
    print(f"\nwrote {dest} (run folders in {out})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
