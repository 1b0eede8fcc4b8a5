"""Greedy checks during training: the scores that pick the 'best' checkpoint.

A check rolls the deployed policy (SWA averages where active) out without noise from a fixed set
of starts drawn by the map's start rule (SB3's EvalCallback idea): the training success rate is
measured under exploration noise and says little about the policy.

A policy that scores above the best so far is confirmed before it counts: rolled out again from
a second set of as many starts (the grid shifted by half its stride, so disjoint from the first;
fresh draws for random starts; fresh rover noise always), and its score becomes the lower of the
two. The best of many checks on one set of starts is a lucky estimate (about 1,024 starts have a
standard error of 0.3 % at 99 %); the second set has not picked it, so 'best' and ``--until``
rest on a score that holds beyond the starts that chose it.

With ``eval_modules`` (opt-in) a check also scores every module on its own. It rolls out the
live weights as well as the deployed ones, and counts, per module, the segments (from entering
its automaton state to leaving it) that end in a non-sink automaton state or at the success
flag: the progress the SWA streak counts. Each module keeps the weights (live or averaged, from
any check) with the best Laplace estimate (s + 1) / (n + 2) of that share, so that three lucky
segments do not beat 240 good ones. Whenever a module's best weights change, the check also
rolls out the assembly of every module's best. A module acts only in its own automaton state,
so an assembly is a policy like any other; it is scored before it can become 'best', because a
module's record holds only for the entry points its predecessor delivered at the time.

With ``explore_failures`` a check also lists, per automaton state whose module progressed in
at least ``explore_failures_after`` of the live rollout's segments there, where the live
policy's failed segments began (``failures``); the learner then sends that share of the state's
exploring starts there (``ModularDDPG.focus_explorers``), within half the side of the area a
check start stands for (``cell_m``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap
from ltlsynth.errors import MapError
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.ensemble import Params
from ltlsynth.learn.evaluate import Rollout, rollout, safe_classes, start_positions
from ltlsynth.learn.modular_ddpg import ModularDDPG
from ltlsynth.learn.policy import GreedyPolicy, ModuleLayout

__all__ = ["Candidate", "GreedyCheck", "Segments", "deployed", "module_segments"]


@dataclass(frozen=True)
class Candidate:
    """A policy a check scored: where its weights come from, its success rate, the weights."""

    source: str
    score: float
    actor: Params
    critic: Params


@dataclass(frozen=True)
class _Record:
    """A module's best weights so far (its slices of the stacked tensors) and their record."""

    estimate: float
    source: str
    actor: Params
    critic: Params


def deployed(learner: ModularDDPG, score: float = math.nan) -> Candidate:
    """The learner's deployed policy (SWA averages where a module averages) as a candidate."""
    model = learner.model
    source = f"deployed weights at iteration {learner.iterations}"
    return Candidate(source, score, model.policy_params(), model.deployed_critic())


@dataclass(frozen=True)
class Segments:
    """The segments of a recorded rollout: a rover's stay in one live automaton state, from
    entering it to leaving it. A segment progressed when the next state is not a sink, or when
    the run ends there at the success flag (the progress the SWA streak counts)."""

    state: np.ndarray  # int64 [K]
    start: np.ndarray  # float64 [K, 2]: metres, where the rover entered the state
    progressed: np.ndarray  # bool [K]

    @classmethod
    def of(cls, res: Rollout, sinks: np.ndarray) -> Segments:
        """Cut every recorded path where its automaton state changes."""
        if res.states is None or res.positions is None:
            raise ValueError("segments need a rollout with record=True")
        states, n = res.states, res.states.shape[1]
        taken = np.arange(len(states) - 1)[:, None] < res.steps[None, :]
        rover, t = np.nonzero((taken & (states[:-1] != states[1:])).T)  # by rover, then time
        rover = np.concatenate([np.arange(n), rover])
        t = np.concatenate([np.zeros(n, np.int64), t + 1])  # where each segment begins
        order = np.lexsort((t, rover))
        rover, t = rover[order], t[order]
        last = np.append(rover[1:] != rover[:-1], True)  # a rover's final segment
        nxt = np.append(t[1:], 0)  # the next segment's first time step (same rover unless last)
        state = states[t, rover]
        progressed = np.where(last, res.outcome[rover] == 0, ~sinks[states[nxt, rover]])
        live = ~sinks[state]
        return cls(state[live], res.positions[t, rover][live], progressed[live])


def module_segments(res: Rollout, layout: ModuleLayout) -> tuple[np.ndarray, np.ndarray]:
    """Per module, from a recorded rollout: (segments that progressed, segments), float [M]."""
    return _per_module(Segments.of(res, layout.sinks), layout)


def _per_module(seg: Segments, layout: ModuleLayout) -> tuple[np.ndarray, np.ndarray]:
    """(segments that progressed, segments) per module, float [M]."""
    mods, m = layout.module_of[seg.state], layout.num_modules
    progressed = np.bincount(mods, weights=seg.progressed, minlength=m).astype(np.float64)
    return progressed, np.bincount(mods, minlength=m).astype(np.float64)


class GreedyCheck:
    """Scores a learner's greedy policies from fixed starts; ``__call__`` returns the candidates
    it scored, the deployed policy first (its score is metrics.csv's ``eval_success``)."""

    def __init__(self, ldba: LDBA, lmap: LabelledMap, env_config: EnvConfig, cfg: DDPGConfig):
        self.ldba, self.lmap, self.env_config = ldba, lmap, env_config
        rule = "grid" if cfg.eval_grid else f"random:{cfg.eval_starts}"  # a point: repeated runs
        self.starts = start_positions(
            rule, ldba, lmap, runs=cfg.eval_starts, seed=cfg.seed + 1, max_grid=cfg.eval_starts
        )
        self.seed = cfg.seed + 1
        self.confirm_starts = _second_starts(rule, ldba, lmap, cfg, self.starts)
        self.by_module = cfg.eval_modules
        self.focusing = cfg.explore_failures > 0
        self.recorded = cfg.eval_modules or self.focusing
        self.focus_after = cfg.explore_failures_after
        self.margin = cfg.epsilon_margin
        self.records: list[_Record | None] = []
        self.failures: dict[int, np.ndarray] = {}

    @functools.cached_property
    def cell_m(self) -> float:
        """The side (metres) of the safe area one check start stands for."""
        rows, cols = self.lmap.shape
        safe = int(safe_classes(self.ldba, self.lmap)[self.lmap.labels.astype(np.int64)].sum())
        area = safe * self.lmap.width_m * self.lmap.height_m / (rows * cols)
        return float(np.sqrt(area / len(self.starts)))

    def __call__(self, learner: ModularDDPG) -> list[Candidate]:
        """Score the deployed policy; with ``eval_modules`` also the live one and the assembly."""
        model, layout = learner.model, learner.layout
        variants = [deployed(learner)]
        if self.recorded and bool((model.swa_count > 0).any()):
            at = f"weights at iteration {learner.iterations}"
            variants.append(Candidate(f"live {at}", math.nan, model.actor, model.critic))
        if not self.records:
            self.records = [None] * layout.num_modules
        scored, improved, seg = [], False, None
        for variant in variants:
            actor, critic = _detached(variant.actor), _detached(variant.critic)
            res = self._rollout(layout, actor, critic)
            score = float((res.outcome == 0).mean())
            scored.append(Candidate(variant.source, score, actor, critic))
            if self.recorded:
                seg = Segments.of(res, layout.sinks)
            if self.by_module and seg is not None:
                improved |= self._keep_records(layout, seg, variant.source, actor, critic)
        if self.focusing and seg is not None:  # the last variant's: the live policy
            self.failures = self._failures(layout, seg)
        if improved and not self._assembled_from(scored[0].source, scored[-1].source):
            actor, critic = self._assembly(scored[0].actor, scored[0].critic)
            res = self._rollout(layout, actor, critic)
            source = "assembly of " + ", ".join(
                f"{name}: {'deployed weights now' if r is None else r.source}"
                for name, r in zip(layout.module_names(), self.records, strict=True)
            )
            scored.append(Candidate(source, float((res.outcome == 0).mean()), actor, critic))
        return scored

    def confirm(self, layout: ModuleLayout, candidate: Candidate) -> Candidate:
        """``candidate`` scored again from the second set of starts, with fresh rover noise; its
        score becomes the lower of the two."""
        res = self._rollout(layout, candidate.actor, candidate.critic, confirming=True)
        score = min(candidate.score, float((res.outcome == 0).mean()))
        return replace(candidate, score=score)

    def _rollout(
        self, layout: ModuleLayout, actor: Params, critic: Params, confirming: bool = False
    ) -> Rollout:
        return rollout(
            GreedyPolicy(layout, actor, critic, self.margin),
            self.ldba,
            self.lmap,
            self.confirm_starts if confirming else self.starts,
            env_config=self.env_config,
            seed=self.seed + 1 if confirming else self.seed,
            record=self.recorded and not confirming,
        )

    def _failures(self, layout: ModuleLayout, seg: Segments) -> dict[int, np.ndarray]:
        """Where the failed segments began, per automaton state whose module progressed in at
        least ``focus_after`` of its segments (the rest keep their uniform exploring starts)."""
        progressed, total = _per_module(seg, layout)
        learnt = progressed >= self.focus_after * total
        failed = ~seg.progressed
        return {
            int(q): seg.start[failed & (seg.state == q)]
            for q in np.unique(seg.state)
            if learnt[layout.module_of[q]]
        }

    def _keep_records(
        self, layout: ModuleLayout, seg: Segments, source: str, actor: Params, critic: Params
    ) -> bool:
        """Replace each module's record that this rollout's segments beat; whether any did."""
        progressed, total = _per_module(seg, layout)
        estimate = (progressed + 1.0) / (total + 2.0)
        improved = False
        for m, est in enumerate(estimate):
            rec = self.records[m]
            if total[m] > 0 and (rec is None or est > rec.estimate):
                self.records[m] = _Record(
                    float(est), source, [p[m] for p in actor], [p[m] for p in critic]
                )
                improved = True
        return improved

    def _assembled_from(self, *sources: str) -> bool:
        """Whether every module's record comes from one of these: the assembly is then one of
        them, already scored."""
        origin = {r.source if r is not None else None for r in self.records}
        return len(origin) == 1 and origin <= set(sources)

    def _assembly(self, actor: Params, critic: Params) -> tuple[Params, Params]:
        """Every module's record weights stacked into one policy; a module without a record
        (no segment yet) takes its weights from ``actor`` and ``critic``."""

        def stack(params: Params, part: str) -> Params:
            return [
                torch.stack(
                    [p[m] if r is None else getattr(r, part)[i] for m, r in enumerate(self.records)]
                )
                for i, p in enumerate(params)
            ]

        return stack(actor, "actor"), stack(critic, "critic")

    def state(self) -> dict[str, Any]:
        """The module records, for a bit-for-bit ``--resume``."""
        return {"records": [None if r is None else vars(r).copy() for r in self.records]}

    def load(self, state: dict[str, Any]) -> None:
        """Restore from ``state()``."""
        self.records = [None if r is None else _Record(**r) for r in state["records"]]


def _second_starts(
    rule: str, ldba: LDBA, lmap: LabelledMap, cfg: DDPGConfig, first: np.ndarray
) -> np.ndarray:
    """The confirmation starts: the check's grid shifted by half its stride, or fresh random
    draws; the check's own starts where the shifted grid holds no safe start (a small region)."""
    try:
        return start_positions(
            rule,
            ldba,
            lmap,
            runs=cfg.eval_starts,
            seed=cfg.seed + 2,
            max_grid=cfg.eval_starts,
            shifted=True,
        )
    except MapError:
        return first


def _detached(params: Params) -> Params:
    """A copy of the weights that later training steps cannot change."""
    return [p.detach().clone() for p in params]
