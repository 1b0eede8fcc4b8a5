"""Greedy checks (ltlsynth.learn.checks): per-module segment counts, and the module-wise
assembly of the best weights any check has seen (``eval_modules``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from env_automata import melas_ldba

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import load_map
from ltlsynth.env.product import ProductEnv
from ltlsynth.errors import ConfigError
from ltlsynth.learn.checks import GreedyCheck, Segments, module_segments
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.evaluate import Rollout
from ltlsynth.learn.modular_ddpg import ModularDDPG
from ltlsynth.learn.policy import ModuleLayout

MELAS = Path(__file__).parents[1] / "specs" / "maps" / "melas.toml"


def recorded(paths: list[list[int]], outcome: list[int]) -> Rollout:
    """A recorded rollout from automaton-state paths (finished rovers keep their last state)."""
    t = max(len(p) for p in paths)
    states = np.array([p + [p[-1]] * (t - len(p)) for p in paths]).T
    steps = np.array([len(p) - 1 for p in paths])
    where = np.stack(np.meshgrid(np.arange(len(paths)), np.arange(t)), axis=-1)  # (rover, t)
    return Rollout(np.array(outcome), steps, np.zeros_like(steps), where.astype(np.float64), states)


def test_segments_end_at_a_new_state_a_sink_the_success_flag_or_the_time_out():
    layout = ModuleLayout.from_ldba(melas_ldba(), "modular")
    assert layout.module_names() == ["q0", "q1", "q2"] and layout.sinks[3]
    res = recorded(
        [
            [0, 0, 1, 1, 2, 2],  # t1, t2, then the success flag: progress in every module
            [0, 0, 3],  # into the sink from q0
            [0, 1, 1, 1, 1, 1],  # t1, then a time-out in q1
            [0, 0, 0],  # a time-out in q0
        ],
        outcome=[0, 1, 2, 2],
    )
    progressed, total = module_segments(res, layout)
    assert progressed.tolist() == [2, 1, 1] and total.tolist() == [4, 2, 1]
    seg = Segments.of(res, layout.sinks)
    got = sorted(zip(seg.state, map(tuple, seg.start), seg.progressed, strict=True))
    assert got == [  # (state, (rover, time step it entered), progressed)
        (0, (0.0, 0.0), True),
        (0, (1.0, 0.0), False),
        (0, (2.0, 0.0), True),
        (0, (3.0, 0.0), False),
        (1, (0.0, 2.0), True),
        (1, (2.0, 1.0), False),
        (2, (0.0, 4.0), True),
    ]


def learner_with_an_average() -> ModularDDPG:
    """A Melas learner whose q0 and q1 modules average, with live weights away from it."""
    env = ProductEnv(melas_ldba(), load_map(MELAS), num_envs=4, seed=0)
    learner = ModularDDPG(env, melas_ldba(), DDPGConfig(hidden=(8, 8)))
    learner.model.swa_start(torch.tensor([0, 1]))
    with torch.no_grad():
        for p in learner.model.actor + learner.model.critic:
            p.add_(1.0)
    return learner


def test_the_check_assembles_every_modules_best_weights_and_scores_the_assembly(monkeypatch):
    learner = learner_with_an_average()
    cfg = DDPGConfig(eval_modules=True, eval_starts=4)
    check = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    deployed = recorded([[0, 1, 1], [0, 1, 3], [0, 1, 3], [0, 1, 2]], [2, 1, 1, 2])  # q0 good
    live = recorded([[0, 0, 0], [0, 0, 0], [0, 1, 2], [0, 1, 2]], [2, 2, 0, 0])  # q1 good
    assembly = recorded([[0, 1, 2]] * 4, [0, 0, 0, 0])
    rollouts = iter([deployed, live, assembly, deployed, live])
    monkeypatch.setattr(check, "_rollout", lambda *args: next(rollouts))

    scored = check(learner)
    assert [c.source.split(" weights")[0] for c in scored[:2]] == ["deployed", "live"]
    assert [c.score for c in scored] == [0.0, 0.5, 1.0]
    assert scored[2].source.startswith("assembly of q0: deployed weights at iteration 0, q1: live")
    model = learner.model
    for got, avg, now in zip(scored[2].actor, model.policy_params(), model.actor, strict=True):
        assert torch.equal(got[0], avg[0]) and torch.equal(got[1], now[1])
        assert not torch.equal(avg[1], now[1])  # the two sources differ where it matters
    for got, avg in zip(scored[2].critic, model.deployed_critic(), strict=True):
        assert torch.equal(got[0], avg[0])

    again = check(learner)  # nothing beats the records: the assembly is not scored twice
    assert len(again) == 2

    restored = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    restored.load(check.state())
    assert [r.source for r in restored.records] == [r.source for r in check.records]


@pytest.mark.parametrize(
    ("after", "focused"),
    [(0.5, {0: [[0.0, 0.0], [1.0, 0.0]], 1: [], 2: []}), (0.9, {1: [], 2: []})],
)
def test_failures_are_listed_for_states_whose_module_has_learnt(monkeypatch, after, focused):
    learner = learner_with_an_average()
    cfg = DDPGConfig(
        eval_starts=4,
        eval_every=10,
        exploring_starts=0.5,
        explore_failures=0.5,
        explore_failures_after=after,
        eval_modules=False,
    )
    check = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    deployed = recorded([[0, 1, 1]] * 4, [2] * 4)
    # the live policy (the one training explores with) reached q1 from rovers 2 and 3 only: half
    # its q0 segments failed, those of rovers 0 and 1; every q1 and q2 segment progressed
    live = recorded([[0, 0, 0], [0, 0, 0], [0, 1, 2], [0, 1, 2]], [2, 2, 0, 0])
    rollouts = iter([deployed, live])
    monkeypatch.setattr(check, "_rollout", lambda *args: next(rollouts))
    check(learner)
    assert {q: f.tolist() for q, f in check.failures.items()} == focused


def test_without_eval_modules_a_check_scores_the_deployed_policy_alone():
    learner = learner_with_an_average()
    cfg = DDPGConfig(eval_starts=4, eval_modules=False, explore_failures=0.0)
    check = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    scored = check(learner)
    assert len(scored) == 1 and scored[0].source == "deployed weights at iteration 0"
    for got, avg in zip(scored[0].actor, learner.model.policy_params(), strict=True):
        assert torch.equal(got, avg)


def test_failure_driven_exploring_starts_settings_are_shares():
    with pytest.raises(ConfigError, match=r"explore_failures must be in \[0, 1\]"):
        DDPGConfig(explore_failures=1.5, exploring_starts=0.5, eval_every=500)
    with pytest.raises(ConfigError, match=r"explore_failures_after must be in \[0, 1\]"):
        DDPGConfig(explore_failures_after=-0.1)


def test_the_confirmation_starts_are_the_grid_shifted_half_a_stride_and_disjoint():
    cfg = DDPGConfig(eval_starts=256)
    check = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    first = {tuple(p) for p in check.starts.round(6)}
    second = {tuple(p) for p in check.confirm_starts.round(6)}
    assert not first & second
    assert 0.8 < len(second) / len(first) < 1.25


def test_a_whole_grid_check_confirms_on_the_same_starts_with_fresh_noise():
    lmap = load_map(MELAS)
    cfg = DDPGConfig(eval_starts=10**7)  # stride 1: the check already holds every safe start
    check = GreedyCheck(melas_ldba(), lmap, EnvConfig(), cfg)
    assert np.array_equal(check.starts, check.confirm_starts)


@pytest.mark.parametrize(("second", "kept"), [([0, 0, 2, 1], 0.5), ([0, 0, 0, 0], 0.75)])
def test_a_confirmed_score_is_the_lower_of_the_two_sets(monkeypatch, second, kept):
    learner = learner_with_an_average()
    cfg = DDPGConfig(eval_starts=4, eval_modules=False, explore_failures=0.0)
    check = GreedyCheck(melas_ldba(), load_map(MELAS), EnvConfig(), cfg)
    first = recorded([[0, 1, 2]] * 4, [0, 0, 0, 2])
    calls = []

    def fake(layout, actor, critic, confirming=False):
        calls.append(confirming)
        return recorded([[0, 1, 2]] * 4, second) if confirming else first

    monkeypatch.setattr(check, "_rollout", fake)
    (top,) = check(learner)
    assert top.score == 0.75 and calls == [False]
    confirmed = check.confirm(learner.layout, top)
    assert confirmed.score == kept and calls == [False, True]
    assert confirmed.source == top.source and confirmed.actor is top.actor
