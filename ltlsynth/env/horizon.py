"""The episode limit of a map whose legend sets no ``max_steps``: twice the rover-steps that
the map's planner (``ltlsynth.env.guide``) needs to carry the whole mission out, K accepting
cycles and the dwell included, from the slowest of many starts.

A fixed default (1,000 steps) cuts a long mission on a large map short however well the policy
learns, and the legend's author would have to know how long the mission takes; the planner
knows. Its rovers move as the learner's do (random step lengths, the same rule of success),
so the count is in real rover-steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.guide import Guide, guided_paths
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductEnv

__all__ = ["PlannedLimit", "plan_max_steps", "with_planned_limit"]

RUNS = 256
"""Planner rovers, from the map's own start rule (a point start: that many runs from it)."""
CAP = 20_000
"""The longest a planner rover may take; one slower than this counts as not arriving."""
SETTLED = 0.9
"""Once this share of the rovers has arrived or failed, the rest may only arrive within twice
the slowest arrival so far: a planner rover dithering at a target's edge sets no limit."""
ROUND = 50
"""The limit is rounded up to a multiple of this."""
FALLBACK = 1000
"""The limit when the planner completes the mission from no start (the legend default)."""


@dataclass(frozen=True)
class PlannedLimit:
    """The planned episode limit and what it rests on."""

    max_steps: int
    """2 × the slowest planner path, rounded up to ``ROUND``; ``FALLBACK`` when none arrived."""
    slowest: int
    """Rover-steps of the slowest planner path that succeeded (0: none did)."""
    arrived: int
    """Planner rovers that carried the mission out."""
    runs: int
    """Planner rovers started."""

    def describe(self, legend: str) -> str:
        """One line for the user: the limit and where it came from."""
        if not self.arrived:
            return (
                f"{legend} sets no max_steps and the map's planner completes the mission from "
                f"none of {self.runs} starts: the episode limit is {self.max_steps} steps"
            )
        return (
            f"{legend} sets no max_steps: the episode limit is {self.max_steps} steps, twice "
            f"the map's planner's slowest of {self.arrived} paths ({self.slowest} steps)"
        )


def plan_max_steps(
    ldba: LDBA, lmap: LabelledMap, config: EnvConfig | None = None, seed: int = 0
) -> PlannedLimit:
    """Roll the map's planner out from ``RUNS`` starts until each succeeds (K cycles and the
    dwell), fails, or passes ``CAP`` (or, once ``SETTLED``, twice the slowest success); the
    limit is twice the slowest success. Deterministic for a given ``seed``."""
    env_config = replace(config or EnvConfig(), max_steps=CAP)
    env = ProductEnv(ldba, lmap, num_envs=RUNS, config=env_config, seed=seed)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    outcome, steps = guided_paths(env, Guide(env.tables, lmap), rng, settled=SETTLED)
    arrived = outcome == 0
    if not arrived.any():
        return PlannedLimit(FALLBACK, 0, 0, RUNS)
    slowest = int(steps[arrived].max())
    limit = ROUND * math.ceil(2 * slowest / ROUND)
    return PlannedLimit(limit, slowest, int(arrived.sum()), RUNS)


def with_planned_limit(
    ldba: LDBA, lmap: LabelledMap, config: EnvConfig
) -> tuple[EnvConfig, PlannedLimit | None]:
    """``config`` with the planned episode limit where neither it nor the legend sets one (and
    the plan); otherwise ``config`` unchanged and None."""
    if config.max_steps is not None or lmap.max_steps_given:
        return config, None
    planned = plan_max_steps(ldba, lmap, config)
    return replace(config, max_steps=planned.max_steps), planned
