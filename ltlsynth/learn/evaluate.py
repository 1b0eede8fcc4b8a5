"""Greedy evaluation rollouts (no noise), batched: success / fail (sink) / time-out rates.

Start protocols: ``grid`` — every safe start position of the map's start rule on a grid of
pixel centres (the paper's "all safe landing positions"); ``random:N`` — N starts drawn by the
map's start rule; ``X,Y`` — a fixed start (in the map's unit) repeated ``runs`` times (the
paper's 200 runs from t1). Outcomes, as in training: a success at the env's success flag
(K full accepting cycles made by the path's own moves, then ``success_dwell`` steps out of
the sink: docs/environment.md); a fail at
the sink; a time-out at the step limit without success. Rovers run in chunks; finished rovers
cost no network passes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import UNITS, LabelledMap
from ltlsynth.env.product import ProductEnv, class_letters
from ltlsynth.env.table_policy import TablePolicy
from ltlsynth.errors import ConfigError, MapError
from ltlsynth.learn.policy import GreedyPolicy

__all__ = [
    "MAX_TRIALS",
    "Rollout",
    "cycle_counts",
    "evaluate",
    "parse_point",
    "rollout",
    "start_positions",
]

CHUNK = 4096
"""Rovers stepped at once during evaluation."""
MAX_TRIALS = 1_000_000
"""Most trials one evaluation runs (``--runs``, ``random:N``, ``--grid-size``)."""


@dataclass(frozen=True)
class Rollout:
    """Outcomes per start (0 success, 1 fail, 2 time-out), lengths, the full accepting cycles
    each path made (``ProductEnv.cycles``), and optionally the paths."""

    outcome: np.ndarray
    steps: np.ndarray
    cycles: np.ndarray
    positions: np.ndarray | None = None  # float64 [T+1, N, 2] metres
    states: np.ndarray | None = None  # int64 [T+1, N]


def safe_classes(ldba: LDBA, lmap: LabelledMap) -> np.ndarray:
    """bool per label class: starting on it does not send q0 into a sink."""
    letters = class_letters(ldba.alphabet, lmap.classes)
    return np.array([ldba.delta(ldba.initial, k) not in ldba.sinks for k in letters])


def parse_point(text: str, lmap: LabelledMap) -> np.ndarray:
    """'X,Y' in the map's unit → metres; ConfigError when malformed, MapError outside the map."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"start {text!r}: expected X,Y (two numbers in {lmap.unit})") from None
    s = UNITS[lmap.unit]
    p = np.array([x * s, y * s])
    if not (0 <= p[0] <= lmap.width_m and 0 <= p[1] <= lmap.height_m):
        raise MapError(
            f"start {text} {lmap.unit} is outside the map "
            f"({lmap.width_m / s:g} × {lmap.height_m / s:g} {lmap.unit})"
        )
    return p


def _grid_is_point(kind: str, lmap: LabelledMap) -> bool:
    """Whether protocol ``kind`` is 'grid' on a map whose start is a point: runs from it."""
    return kind == "grid" and lmap.start.kind == "point" and lmap.start.point is not None


def start_positions(
    kind: str,
    ldba: LDBA,
    lmap: LabelledMap,
    *,
    runs: int = 200,
    seed: int = 0,
    max_grid: int = 20_000,
    shifted: bool = False,
) -> np.ndarray:
    """Start positions [N, 2] (metres) for a protocol 'grid', 'random:N' or 'X,Y'. 'X,Y' and the
    grid of a map whose start is a point (the rover has landed) give ``runs`` runs from it.
    ``shifted``: the grid's pixels half a stride along both axes (disjoint from the unshifted
    grid whenever the stride is above 1; the same grid at stride 1)."""
    spec = lmap.start
    if _grid_is_point(kind, lmap):
        return np.tile(np.array(spec.point, np.float64), (runs, 1))
    if kind == "grid":
        rows, cols = lmap.shape
        ok = safe_classes(ldba, lmap)[lmap.labels]
        stride = max(1, int(np.ceil(np.sqrt(ok.sum() / max_grid))))
        o = stride // 2 if shifted else 0
        rr, cc = np.mgrid[o:rows:stride, o:cols:stride]
        x = (cc + 0.5) * lmap.width_m / cols
        y = (rr + 0.5) * lmap.height_m / rows
        keep = ok[rr, cc]
        if spec.kind == "region" and spec.region is not None:
            x0, y0, x1, y1 = spec.region
            keep &= (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        pts = np.stack([x[keep], y[keep]], axis=1)
        if len(pts) == 0:
            raise MapError(f"{lmap.legend_path}: no safe start position on the grid")
        return pts
    if kind.startswith("random:"):
        try:
            n = int(kind.split(":", 1)[1])
        except ValueError:
            n = 0
        if not 1 <= n <= MAX_TRIALS:
            raise ConfigError(f"--starts {kind!r}: expected random:N with 1 ≤ N ≤ {MAX_TRIALS:,}")
        env = ProductEnv(ldba, lmap, num_envs=n, seed=seed)
        env.reset(seed=seed)
        return env.positions.copy()
    p = parse_point(kind, lmap)
    if not safe_classes(ldba, lmap)[int(lmap.label_at(p))]:
        raise MapError(f"start {kind} lies on a label that sends the automaton to a sink")
    return np.tile(p, (runs, 1))


@torch.inference_mode()
def rollout(
    policy: GreedyPolicy | TablePolicy,
    ldba: LDBA,
    lmap: LabelledMap,
    starts: np.ndarray,
    *,
    env_config: EnvConfig | None = None,
    seed: int = 0,
    record: bool = False,
) -> Rollout:
    """Run the greedy policy from every start until success, sink or the step limit."""
    outcomes, lengths, made, paths, states = [], [], [], [], []
    for c0 in range(0, len(starts), CHUNK):
        chunk = starts[c0 : c0 + CHUNK]
        env = ProductEnv(ldba, lmap, num_envs=len(chunk), config=env_config, seed=seed + c0)
        obs, q = env.reset(seed=seed + c0, starts=chunk)
        n = len(chunk)
        outcome = np.full(n, -1, np.int64)
        steps = np.zeros(n, np.int64)
        cycles = np.zeros(n, np.int64)
        pos_hist, q_hist = [env.positions.copy()], [q.copy()]
        # a start inside the accepting region with a full cycle is already a success
        for _ in range(env.max_steps):
            live = np.flatnonzero(outcome < 0)
            if live.size == 0:
                break
            action = np.tile(np.array([[0.0, 1.0]], np.float32), (n, 1))
            action[live] = policy.actions(obs[live], q[live])
            eps = policy.epsilon_choices(obs[live], q[live])
            eps_all = None
            if eps is not None:
                eps_all = np.zeros(n, np.int64)
                eps_all[live] = eps
            st = env.step(action, eps_all)
            steps[live] += 1
            undecided = outcome < 0
            cycles[undecided] = st.info["cycles"][undecided]
            outcome[undecided & st.terminated] = 1
            outcome[undecided & st.success] = 0
            outcome[undecided & st.truncated & ~st.success] = 2
            obs, q = st.obs, st.q
            if record:  # rovers already finished keep their last position and state
                frozen = np.ones(n, bool)
                frozen[live] = False
                pos_hist.append(np.where(frozen[:, None], pos_hist[-1], env.positions))
                q_hist.append(np.where(frozen, q_hist[-1], q))
        outcome[outcome < 0] = 2
        outcomes.append(outcome)
        lengths.append(steps)
        made.append(cycles)
        if record:
            paths.append(np.stack(pos_hist))
            states.append(np.stack(q_hist))
    out = Rollout(np.concatenate(outcomes), np.concatenate(lengths), np.concatenate(made))
    if record:
        t = max(p.shape[0] for p in paths)
        pad = [np.concatenate([p, np.repeat(p[-1:], t - p.shape[0], 0)]) for p in paths]
        padq = [np.concatenate([s, np.repeat(s[-1:], t - s.shape[0], 0)]) for s in states]
        out = Rollout(
            out.outcome, out.steps, out.cycles, np.concatenate(pad, 1), np.concatenate(padq, 1)
        )
    return out


def cycle_counts(cycles: np.ndarray) -> dict[str, int]:
    """How many paths made each number of full accepting cycles, {"0": n0, "3": n3, ...}."""
    values, counts = np.unique(cycles, return_counts=True)
    return {str(int(v)): int(c) for v, c in zip(values, counts, strict=True)}


def evaluate(
    policy: GreedyPolicy | TablePolicy,
    ldba: LDBA,
    lmap: LabelledMap,
    *,
    starts: str = "grid",
    runs: int = 200,
    env_config: EnvConfig | None = None,
    seed: int = 0,
    max_grid: int = 20_000,
) -> dict[str, Any]:
    """Success / fail / time-out rates of the greedy policy under a start protocol."""
    t0 = time.monotonic()
    pts = start_positions(starts, ldba, lmap, runs=runs, seed=seed, max_grid=max_grid)
    res = rollout(policy, ldba, lmap, pts, env_config=env_config, seed=seed)
    n = len(res.outcome)
    return {
        "starts": "start point" if _grid_is_point(starts, lmap) else starts,
        "trials": n,
        "success_rate": float((res.outcome == 0).mean()),
        "fail_rate": float((res.outcome == 1).mean()),
        "timeout_rate": float((res.outcome == 2).mean()),
        "mean_steps": float(res.steps.mean()),
        "cycles": cycle_counts(res.cycles),
        "wall_s": time.monotonic() - t0,
    }
