"""Benchmark of the product environment on the Melas map: rover-steps per second and memory.

Each timed step is the whole product step — move, map label, automaton move, eq. 6 reward,
frontier update, termination/truncation/success — plus ``reset_done`` of the rovers that
finished, with random headings. Targets (issue 4): ≥ 1,000,000 rover-steps/s at N = 4096 and
a single-rover step under 20 µs. Timings on a shared 2-core machine are noisy: the best of a
few repeats is reported.

    .venv/bin/python bench/env.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlsynth.automata.model.ldba import LDBA  # noqa: E402
from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.env.maps import load_map  # noqa: E402
from ltlsynth.env.product import ProductEnv  # noqa: E402
from ltlsynth.logic.parser import parse_file  # noqa: E402

SIZES = (1, 64, 1024, 4096)
TARGET_RATE_4096 = 1_000_000
TARGET_SINGLE_US = 20.0


def melas_ldba() -> LDBA:
    """The Melas mission's LDBA, translated from specs/melas.ltl (labels exclusive)."""
    return translate(parse_file(ROOT / "specs" / "melas.ltl"), exclusive="all").ldba


def time_steps(env: ProductEnv, steps: int, repeats: int, with_resets: bool = True) -> float:
    """Best seconds per step over ``repeats`` runs of ``steps`` steps (optionally resetting)."""
    rng = np.random.default_rng(0)
    actions = rng.standard_normal((64, env.num_envs, 2)).astype(np.float32)
    env.reset(seed=0)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        if with_resets:
            for i in range(steps):
                s = env.step(actions[i & 63])
                done = s.terminated | s.truncated
                if done.any():
                    env.reset_done(done)
        else:
            for i in range(steps):
                env.step(actions[i & 63])
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def peak_memory(ldba: LDBA, lmap: object, n: int) -> float:
    """Peak numpy/Python memory (MiB, tracemalloc) of building the env and stepping it 50 times."""
    tracemalloc.start()
    env = ProductEnv(ldba, lmap, num_envs=n, seed=0)  # type: ignore[arg-type]
    time_steps(env, 50, repeats=1)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table, write bench/results/env.json."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    args = ap.parse_args(argv)
    lmap = load_map(ROOT / "specs" / "maps" / "melas.toml")
    ldba = melas_ldba()
    source = f"translated specs/melas.ltl ({ldba.num_states}-state LDBA)"
    budget = 200_000 if args.quick else 2_000_000  # rover-steps per repeat
    rows = []
    for n in SIZES:
        env = ProductEnv(ldba, lmap, num_envs=n, seed=0)
        steps = max(200, min(budget // n, 20_000))
        sec = time_steps(env, steps, repeats=3)
        rows.append(
            {
                "num_envs": n,
                "us_per_step": sec * 1e6,
                "rover_steps_per_s": n / sec,
                "peak_traced_mib": peak_memory(ldba, lmap, n),
            }
        )
    single_env = ProductEnv(ldba, lmap, num_envs=1, seed=0)
    single_us = 1e6 * time_steps(single_env, 20_000, repeats=3, with_resets=False)
    rate = rows[-1]["rover_steps_per_s"]
    print(f"product env on the Melas map ({lmap.shape[1]}x{lmap.shape[0]} px), {source}")
    print("(each step incl. reset_done of finished rovers; peak MiB = tracemalloc peak)")
    print(f"{'N':>6} {'µs/step':>10} {'rover-steps/s':>15} {'peak MiB':>9}")
    for r in rows:
        print(
            f"{r['num_envs']:>6} {r['us_per_step']:>10.1f} {r['rover_steps_per_s']:>15,.0f} "
            f"{r['peak_traced_mib']:>9.2f}"
        )
    max_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    ok_rate, ok_single = rate >= TARGET_RATE_4096, single_us < TARGET_SINGLE_US
    print(
        f"reference (issue 4 targets): N=4096 ≥ {TARGET_RATE_4096:,}/s -> "
        f"{'met' if ok_rate else 'MISSED'} ({rate / TARGET_RATE_4096:.1f}x); single rover "
        f"< {TARGET_SINGLE_US:g} µs -> {'met' if ok_single else 'MISSED'} ({single_us:.1f} µs)"
    )
    print(f"single-rover env.step alone: {single_us:.1f} µs")
    print(f"process peak RSS {max_rss:.0f} MiB (includes the interpreter and numpy)")
    out = ROOT / "bench" / "results" / "env.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps(
            {
                "map": "specs/maps/melas.toml",
                "automaton": source,
                "rows": rows,
                "single_rover_us": single_us,
                "rate_at_4096": rate,
                "targets": {"rate_at_4096": TARGET_RATE_4096, "single_rover_us": TARGET_SINGLE_US},
                "met": {"rate_at_4096": ok_rate, "single_rover_us": ok_single},
                "peak_rss_mib": max_rss,
                "quick": args.quick,
            },
            indent=2,
        )
        + "\n"
    )
    print(f"wrote {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
