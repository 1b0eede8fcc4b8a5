"""Unit tests of the learner's pieces: target, sinks, truncation, soft update, SWA, buffers,
ensemble == per-module loop, (sin, cos) head, ε-choices, config and divergence errors."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from env_automata import fga_ldba, melas_ldba
from learn_fixtures import make_map, open_reach_avoid_labels, reach_avoid_labels, reach_avoid_ldba

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import StartSpec, load_map
from ltlsynth.env.product import ProductEnv
from ltlsynth.errors import ConfigError, TrainingError
from ltlsynth.learn.checks import GreedyCheck
from ltlsynth.learn.config import (
    MAX_HORIZON,
    DDPGConfig,
    config_from_dict,
    config_to_toml,
    load_settings,
)
from ltlsynth.learn.ensemble import (
    ActorCriticEnsemble,
    BatchedAdam,
    normalise_heading,
)
from ltlsynth.learn.evaluate import start_positions
from ltlsynth.learn.modular_ddpg import ModularDDPG, critic_target
from ltlsynth.learn.policy import GreedyPolicy, ModuleLayout
from ltlsynth.learn.replay import FAILURE, SUCCESS, Batch, ModuleReplay, SegmentStager, n_step

torch.set_num_threads(1)

MELAS = Path(__file__).parents[1] / "specs" / "maps" / "melas.toml"


def ensemble(m: int, feat: int = 2, hidden: tuple[int, ...] = (8, 8), seed: int = 0):
    return ActorCriticEnsemble(
        m,
        feat,
        2,
        hidden,
        actor_lr=1e-2,
        critic_lr=1e-2,
        generator=torch.Generator().manual_seed(seed),
        device=torch.device("cpu"),
    )


def constant_critic(params: list[torch.Tensor], module: int, value: float) -> None:
    """Make module's critic output ``value`` everywhere (zero last weights, bias = value)."""
    with torch.no_grad():
        params[-2][module].zero_()
        params[-1][module].fill_(value)


def batch_of(next_q, reward=None, terminal=None, obs_dim=2, q=0) -> Batch:
    n = len(next_q)
    return Batch(
        obs=torch.zeros(1, n, obs_dim),
        q=torch.full((1, n), q, dtype=torch.int64),
        action=torch.tensor([[[0.0, 1.0]] * n]),
        reward=torch.zeros(1, n) if reward is None else torch.tensor([reward], dtype=torch.float32),
        next_obs=torch.zeros(1, n, obs_dim),
        next_q=torch.tensor([next_q]),
        terminal=torch.zeros(1, n)
        if terminal is None
        else torch.tensor([terminal], dtype=torch.float32),
        steps=torch.ones(1, n),
    )


# ----- (sin, cos) head -----------------------------------------------------------------------
def test_actor_outputs_lie_on_the_unit_circle():
    raw = torch.randn(3, 50, 2) * 5
    a = normalise_heading(raw)
    assert torch.allclose(a.norm(dim=-1), torch.ones(3, 50), atol=1e-5)
    model = ensemble(3)
    out = model.policy(model.actor, torch.randn(3, 7, 2))
    assert out.shape == (3, 7, 2)
    assert torch.allclose(out.norm(dim=-1), torch.ones(3, 7), atol=1e-5)


# ----- critic target -------------------------------------------------------------------------
def test_critic_target_uses_the_next_states_target_module_and_sinks_are_zero():
    ldba = melas_ldba()  # 0 wait t1, 1 wait t2, 2 accepting, 3 sink
    layout = ModuleLayout.from_ldba(ldba, "modular")
    assert list(layout.module_of) == [0, 1, 2, -1]
    model = ensemble(3)
    for m, c in enumerate([10.0, 20.0, 30.0]):
        constant_critic(model.critic_target, m, c)
        constant_critic(model.critic, m, -99.0)  # live critics must not be used
    gamma = 0.5
    # samples of module 0 (state 0) landing in 0, 1 and the sink 3
    y = critic_target(model, layout, torch.tensor([0]), batch_of([0, 1, 3]), gamma)
    assert y.tolist() == [[5.0, 10.0, 0.0]]
    # module 1's samples land in 1 or 2
    y = critic_target(model, layout, torch.tensor([1]), batch_of([1, 2], q=1), gamma)
    assert y.tolist() == [[10.0, 15.0]]


def test_terminal_zeroes_the_future_and_reward_is_added():
    layout = ModuleLayout.from_ldba(melas_ldba(), "modular")
    model = ensemble(3)
    constant_critic(model.critic_target, 1, 4.0)
    b = batch_of([1, 1], reward=[1.0, -1.0], terminal=[0.0, 1.0])
    y = critic_target(model, layout, torch.tensor([0]), b, 0.9)
    assert torch.allclose(y, torch.tensor([[1.0 + 0.9 * 4.0, -1.0]]))


def test_clipped_targets_stay_in_the_range_of_true_values():
    layout = ModuleLayout.from_ldba(melas_ldba(), "modular")
    model = ensemble(3)
    constant_critic(model.critic_target, 1, 400.0)  # an overestimate beyond r_p / (1 − γ)
    b = batch_of([1, 1], reward=[1.0, -1.0], terminal=[0.0, 1.0])
    y = critic_target(model, layout, torch.tensor([0]), b, 0.9, bounds=(-10.0, 10.0))
    assert y.tolist() == [[10.0, -1.0]]
    env = ProductEnv(melas_ldba(), make_map(reach_avoid_labels(), ("t1", "u", "t2")), num_envs=2)
    unscaled = DDPGConfig(hidden=(8, 8), clip_targets=True, gamma=0.99, reward_scale=1.0)
    learner = ModularDDPG(env, melas_ldba(), unscaled)
    assert learner.target_bounds == pytest.approx((-100.0, 100.0))
    scaled = DDPGConfig(hidden=(8, 8), clip_targets=True, gamma=0.99, reward_scale=0.01)
    assert ModularDDPG(env, melas_ldba(), scaled).target_bounds == pytest.approx((-1.0, 1.0))


def test_n_step_transitions_sum_rewards_inside_the_segment_and_discount_by_their_length():
    seg = {
        "obs": np.arange(4, dtype=np.float32)[:, None].repeat(2, 1),
        "q": np.zeros(4, np.int64),
        "action": np.zeros((4, 2), np.float32),
        "reward": np.array([0.0, 0.0, 1.0, 2.0], np.float32),
        "next_obs": np.arange(1, 5, dtype=np.float32)[:, None].repeat(2, 1),
        "next_q": np.array([0, 0, 0, 1]),
        "terminal": np.zeros(4, np.float32),
    }
    out = n_step(seg, 3, 0.5)
    assert out["reward"].tolist() == [0.25, 0.5 + 0.5, 1.0 + 1.0, 2.0]
    assert out["steps"].tolist() == [3, 3, 2, 1]  # windows stop at the segment's end
    assert out["next_obs"][:, 0].tolist() == [3, 4, 4, 4]
    assert out["next_q"].tolist() == [0, 1, 1, 1]  # the bootstrap reads the new state's module
    assert n_step(seg, 1, 0.5)["reward"].tolist() == seg["reward"].tolist()
    replay = ModuleReplay(1, 10, 2)
    stager = SegmentStager(1, 2, n=3, gamma=0.5)
    for t in range(4):
        stager.push(np.array([0]), **{k: v[t : t + 1] for k, v in seg.items()})
    assert stager.flush(0, SUCCESS, 0, replay) == 4
    assert replay.steps[SUCCESS, 0, :4].tolist() == [3, 3, 2, 1]


def test_n_step_target_discounts_the_bootstrap_by_gamma_to_the_k():
    layout = ModuleLayout.from_ldba(melas_ldba(), "modular")
    model = ensemble(3)
    constant_critic(model.critic_target, 1, 4.0)
    b = batch_of([1, 1], reward=[1.0, 1.0])._replace(steps=torch.tensor([[1.0, 3.0]]))
    y = critic_target(model, layout, torch.tensor([0]), b, 0.5)
    assert torch.allclose(y, torch.tensor([[1.0 + 0.5 * 4.0, 1.0 + 0.125 * 4.0]]))


def test_fourier_features_encode_the_position_only():
    layout = ModuleLayout.from_ldba(melas_ldba(), "modular", fourier=3)
    obs = torch.tensor([[0.5, -0.25, 1.0]])  # (x, y) and one frontier bit
    feat = layout.features(obs, torch.tensor([0]))
    assert layout.feature_dim(3) == feat.shape[-1] == 3 + 12
    angles = torch.pi * torch.tensor([0.5, 1.0, 2.0, -0.25, -0.5, -1.0])
    assert torch.allclose(feat[0, :3], obs[0])
    assert torch.allclose(feat[0, 3:9], torch.sin(angles), atol=1e-6)
    assert torch.allclose(feat[0, 9:], torch.cos(angles), atol=1e-6)
    std = ModuleLayout.from_ldba(melas_ldba(), "standard", fourier=2)
    assert std.feature_dim(2) == 2 + 8 + 4  # + one-hot over the 4 automaton states


def test_epsilon_targets_take_the_best_of_staying_and_jumping():
    ldba = fga_ldba()  # 0 (Q_N) --ε--> 1 (G a), sink 2
    layout = ModuleLayout.from_ldba(ldba, "modular")
    model = ensemble(2)
    constant_critic(model.critic_target, 0, 1.0)
    constant_critic(model.critic_target, 1, 3.0)
    y = critic_target(model, layout, torch.tensor([0]), batch_of([0]), 1.0)
    assert y.tolist() == [[3.0]]  # V(s', q0) = max(Q'_0, Q'_1)
    constant_critic(model.critic_target, 1, -3.0)
    y = critic_target(model, layout, torch.tensor([0]), batch_of([0]), 1.0)
    assert y.tolist() == [[1.0]]
    # greedy choice: jump (1) where the ε-target's value is higher
    constant_critic(model.critic, 0, 0.0)
    constant_critic(model.critic, 1, 2.0)
    pol = GreedyPolicy(layout, model.actor, model.critic)
    choice = pol.epsilon_choices(np.zeros((3, 2), np.float32), np.array([0, 1, 0]))
    assert choice.tolist() == [1, 0, 1]
    constant_critic(model.critic, 1, -2.0)
    choice = pol.epsilon_choices(np.zeros((3, 2), np.float32), np.array([0, 1, 0]))
    assert choice.tolist() == [0, 0, 0]


def test_a_jump_wins_a_near_tie_within_the_margin_only():
    layout = ModuleLayout.from_ldba(fga_ldba(), "modular")
    model = ensemble(2)
    constant_critic(model.critic, 0, 0.0)
    constant_critic(model.critic, 1, -0.005)
    obs, q = np.zeros((2, 2), np.float32), np.array([0, 0])
    assert GreedyPolicy(layout, model.actor, model.critic, 0.01).epsilon_choices(
        obs, q
    ).tolist() == [1, 1]
    assert GreedyPolicy(layout, model.actor, model.critic, 0.0).epsilon_choices(
        obs, q
    ).tolist() == [0, 0]


def test_standard_layout_is_one_module_fed_the_one_hot_state():
    layout = ModuleLayout.from_ldba(melas_ldba(), "standard")
    assert layout.num_modules == 1 and layout.one_hot
    feat = layout.features(torch.zeros(2, 2), torch.tensor([1, 2]))
    assert feat.tolist() == [[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0]]
    model = ensemble(1, feat=6)
    with torch.no_grad():  # critic = 10 · (one-hot weight of its state): distinguishes states
        model.critic_target[-2].zero_()
        model.critic_target[-1].fill_(1.0)
    y = critic_target(model, layout, torch.tensor([0]), batch_of([0, 3]), 1.0)
    assert y[0, 1] == 0.0 and y[0, 0] != 0.0


# ----- truncation ----------------------------------------------------------------------------
def test_time_outs_are_not_terminal():
    labels = np.zeros((20, 20), np.int16)
    labels[0, 19] = 1
    labels[19, 19] = 2
    lmap = make_map(
        labels,
        ("g", "u"),
        max_steps=3,
        step=0.1,
        start=StartSpec("region", region=(1.0, 5.0, 3.0, 15.0)),
    )
    ldba = reach_avoid_ldba()
    cfg = DDPGConfig(
        num_envs=4, hidden=(8,), learning_starts=10**6, exploring_starts=0.0, n_step=1, seed=0
    )
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=4, seed=0), ldba, cfg)
    for _ in range(9):
        learner.iterate()
    assert learner.episodes == 12
    rec = np.array(learner.recent)
    assert rec[:, 2].all()  # all time-outs
    size = int(learner.replay.size[FAILURE, 0])
    assert size == 36
    assert not learner.replay.terminal[FAILURE, 0, :size].any()


# ----- soft update and SWA -------------------------------------------------------------------
def test_soft_update_moves_only_the_chosen_modules_by_tau():
    model = ensemble(3)
    with torch.no_grad():
        for p in model.actor + model.critic:
            p.add_(1.0)
    before = [t.clone() for t in model.actor_target + model.critic_target]
    model.soft_update(0.25, torch.tensor([0, 2]))
    for live, tgt, old in zip(
        model.actor + model.critic, model.actor_target + model.critic_target, before, strict=True
    ):
        assert torch.allclose(tgt[[0, 2]], 0.25 * live[[0, 2]] + 0.75 * old[[0, 2]])
        assert torch.equal(tgt[1], old[1])
    model.soft_update(1.0, None)
    assert all(torch.equal(a, b) for a, b in zip(model.actor, model.actor_target, strict=True))


def test_swa_averages_the_collected_weights_of_active_modules():
    model = ensemble(2)
    snaps = []
    model.swa_start(torch.tensor([1]))
    snaps.append([p[1].clone() for p in model.actor])
    for step in range(3):
        with torch.no_grad():
            for p in model.actor + model.critic:
                p.mul_(0.5).add_(step)
        model.swa_collect(torch.tensor([0, 1]))
        snaps.append([p[1].clone() for p in model.actor])
    assert model.swa_count.tolist() == [0, 4]
    for i, avg in enumerate(model.swa_actor):
        assert torch.allclose(avg[1], torch.stack([s[i] for s in snaps]).mean(0), atol=1e-6)
    deployed = model.policy_params()
    assert torch.equal(deployed[0][1], model.swa_actor[0][1])
    assert torch.equal(deployed[0][0], model.actor[0][0])  # module 0: no SWA, live weights


@pytest.mark.parametrize("restart", [False, True])
def test_swa_restart_restarts_the_modules_that_read_the_new_ones_values(restart):
    melas = load_map(MELAS)
    env = ProductEnv(melas_ldba(), melas, num_envs=4, seed=0)
    learner = ModularDDPG(env, melas_ldba(), DDPGConfig(hidden=(8, 8), swa_restart=restart))
    assert [learner.layout.upstream_of(m) for m in range(3)] == [[], [0], [1]]
    model = learner.model
    learner.start_swa(0)
    for _ in range(4):
        with torch.no_grad():
            for p in model.actor + model.critic:
                p.add_(1.0)
        model.swa_collect(torch.tensor([0, 1, 2]))
    learner.start_swa(2)  # module q3: q1 reads its values, but q1 is not averaging yet
    assert model.swa_count.tolist() == [5, 0, 1]
    learner.start_swa(1)  # q0 reads q1's values: its average restarts from its live weights
    assert model.swa_count.tolist() == ([1, 1, 1] if restart else [5, 1, 1])
    assert torch.equal(model.swa_actor[0][0], model.actor[0][0]) == restart


def test_a_grid_check_is_a_coarser_stride_of_the_evaluation_grid():
    melas = load_map(MELAS)
    ldba, env_config = melas_ldba(), EnvConfig()
    cfg = DDPGConfig(eval_starts=256, eval_grid=True)
    grid = GreedyCheck(ldba, melas, env_config, cfg).starts
    assert 200 <= len(grid) <= 300  # the stride is set from the safe share of the map
    assert np.array_equal(grid, GreedyCheck(ldba, melas, env_config, cfg.replace(seed=7)).starts)
    width, height = melas.width_m, melas.height_m  # stratified: every quarter of the map has some
    for x0, y0 in ((0, 0), (0.5, 0), (0, 0.5), (0.5, 0.5)):
        inside = (grid[:, 0] >= x0 * width) & (grid[:, 0] < (x0 + 0.5) * width)
        inside &= (grid[:, 1] >= y0 * height) & (grid[:, 1] < (y0 + 0.5) * height)
        assert inside.any()
    drawn = GreedyCheck(ldba, melas, env_config, cfg.replace(eval_grid=False)).starts
    assert len(drawn) == 256 and not np.array_equal(drawn[: len(grid)], grid)
    landed = replace(melas, start=StartSpec("point", point=(171_000.0, 143_000.0)))
    assert GreedyCheck(ldba, landed, env_config, cfg).starts.shape == (256, 2)


def test_the_grid_of_a_map_with_a_point_start_repeats_the_point_runs_times():
    melas = load_map(MELAS)
    landed = replace(melas, start=StartSpec("point", point=(171_000.0, 143_000.0)))
    starts = start_positions("grid", melas_ldba(), landed, runs=200)
    assert starts.shape == (200, 2) and (starts == [171_000.0, 143_000.0]).all()


# ----- replay --------------------------------------------------------------------------------
def fill(buf: ModuleReplay, split: int, module: int, n: int, reward: float) -> None:
    buf.add(
        split,
        module,
        obs=np.zeros((n, 2), np.float32),
        q=np.zeros(n, np.int64),
        action=np.zeros((n, 2), np.float32),
        reward=np.full(n, reward, np.float32),
        next_obs=np.zeros((n, 2), np.float32),
        next_q=np.zeros(n, np.int64),
        terminal=np.zeros(n, np.float32),
        steps=np.ones(n, np.float32),
    )


def test_buffers_split_success_and_failure_and_sample_at_the_ratio():
    buf = ModuleReplay(3, 50, 2, success_fraction=0.25)
    fill(buf, SUCCESS, 0, 30, 1.0)
    fill(buf, FAILURE, 0, 40, -1.0)
    fill(buf, FAILURE, 1, 10, -1.0)  # module 1: no successes yet
    fill(buf, SUCCESS, 2, 5, 1.0)  # module 2: no failures yet
    assert buf.sizes().tolist() == [70, 10, 5]
    b = buf.sample(np.array([0, 1, 2]), 64, np.random.default_rng(0), torch.device("cpu"))
    assert b.reward.shape == (3, 64)
    assert int((b.reward[0] > 0).sum()) == 16  # round(64 · 0.25) from the success ring
    assert (b.reward[1] < 0).all() and (b.reward[2] > 0).all()


def test_a_small_failure_ring_is_sampled_in_proportion_until_split_min():
    buf = ModuleReplay(2, 400, 2, success_fraction=0.5, split_min=100)
    fill(buf, SUCCESS, 0, 300, 1.0)
    fill(buf, FAILURE, 0, 20, -1.0)  # below split_min: 20/320 of the batch
    fill(buf, SUCCESS, 1, 3, 1.0)
    fill(buf, FAILURE, 1, 300, -1.0)  # rare successes get their fixed half at once
    b = buf.sample(np.array([0, 1]), 64, np.random.default_rng(0), torch.device("cpu"))
    assert int((b.reward[0] < 0).sum()) == round(64 * 20 / 320)
    assert int((b.reward[1] > 0).sum()) == 32


def test_heading_noise_keeps_its_direction_and_redraws_on_reset():
    from ltlsynth.learn.noise import make_noise

    noise = make_noise("heading", 64, 2, 2, 1.0, 0.15, 1.0, drift=0.05)
    rng = np.random.default_rng(0)
    mods = np.zeros(64, np.int64)
    first = noise.sample(mods, rng)
    later = [noise.sample(mods, rng) for _ in range(10)][-1]
    assert np.allclose(np.linalg.norm(first, axis=1), 1.0, atol=1e-5)
    assert (np.sum(first * later, axis=1) > 0.8).mean() > 0.9  # 10 steps later: same way
    noise.reset(np.ones(64, bool))
    fresh = noise.sample(mods, rng)
    assert (np.sum(first * fresh, axis=1) < 0.5).mean() > 0.2  # new episode: new headings


def test_buffers_are_fifo_rings():
    buf = ModuleReplay(1, 8, 2)
    fill(buf, FAILURE, 0, 6, 1.0)
    fill(buf, FAILURE, 0, 5, 2.0)
    assert buf.size[FAILURE, 0] == 8
    assert sorted(buf.reward[FAILURE, 0].tolist()) == [1.0] * 3 + [2.0] * 5
    unsplit = ModuleReplay(1, 8, 2, split=False)
    fill(unsplit, FAILURE, 0, 3, 1.0)
    assert unsplit.size[SUCCESS, 0] == 3 and unsplit.size[FAILURE, 0] == 0


# ----- ensemble == per-module loop -------------------------------------------------------------
def per_module_nets(model: ActorCriticEnsemble, m: int, which: str) -> torch.nn.Sequential:
    params = getattr(model, which)
    layers: list[torch.nn.Module] = []
    for i in range(0, len(params), 2):
        lin = torch.nn.Linear(params[i].shape[1], params[i].shape[2])
        with torch.no_grad():
            lin.weight.copy_(params[i][m].T)
            lin.bias.copy_(params[i + 1][m, 0])
        layers += [lin, torch.nn.ReLU()]
    return torch.nn.Sequential(*layers[:-1])


@pytest.fixture
def float64():
    old = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(old)


def test_ensemble_update_equals_updating_each_module_alone(float64):
    """Same numbers (to 1e-10 in float64; float32 rounding alone differs by ~1e-6)."""
    torch.manual_seed(0)
    m, b = 3, 16
    model = ensemble(m, hidden=(12, 12))
    critics = [per_module_nets(model, i, "critic") for i in range(m)]
    actors = [per_module_nets(model, i, "actor") for i in range(m)]
    c_opts = [torch.optim.Adam(c.parameters(), lr=1e-2) for c in critics]
    a_opts = [torch.optim.Adam(a.parameters(), lr=1e-2) for a in actors]
    schedule = [[0, 2], [0, 1, 2], [1], [0, 1, 2], [2, 0]]
    for active in schedule:
        active = sorted(active)
        idx = torch.tensor(active)
        full = None if len(active) == m else idx
        feat = torch.randn(len(active), b, 2)
        act = normalise_heading(torch.randn(len(active), b, 2))
        y = torch.randn(len(active), b)
        # ensemble: one pass, loss = Σ_m mean_B
        leaves = [
            p.detach().requires_grad_() if full is None else p.index_select(0, idx).requires_grad_()
            for p in model.critic
        ]
        loss = ((model.value(leaves, feat, act) - y) ** 2).mean(1).sum()
        model.critic_opt.step(torch.autograd.grad(loss, leaves), full)
        a_leaves = [
            p.detach().requires_grad_() if full is None else p.index_select(0, idx).requires_grad_()
            for p in model.actor
        ]
        q_now = model.take("critic", full)
        a_loss = -model.value(q_now, feat, model.policy(a_leaves, feat)).mean(1).sum()
        model.actor_opt.step(torch.autograd.grad(a_loss, a_leaves), full)
        # reference: each module alone with its own torch.optim.Adam
        for j, mod in enumerate(active):
            c_opts[mod].zero_grad()
            q = critics[mod](torch.cat([feat[j], act[j]], -1)).squeeze(-1)
            ((q - y[j]) ** 2).mean().backward()
            c_opts[mod].step()
            a_opts[mod].zero_grad()
            a = normalise_heading(actors[mod](feat[j]))
            for p in critics[mod].parameters():
                p.requires_grad_(False)
            (-critics[mod](torch.cat([feat[j], a], -1)).mean()).backward()
            for p in critics[mod].parameters():
                p.requires_grad_(True)
            a_opts[mod].step()
    for i in range(m):
        for which, nets in (("critic", critics), ("actor", actors)):
            ref = per_module_nets(model, i, which)
            for p_ens, p_ref in zip(ref.parameters(), nets[i].parameters(), strict=True):
                assert torch.allclose(p_ens, p_ref, atol=1e-10), (which, i)
    assert model.critic_opt.steps.tolist() == [4, 3, 4]


def test_batched_adam_leaves_inactive_modules_untouched():
    w = [torch.ones(3, 2, 2)]
    opt = BatchedAdam(w, lr=0.1)
    opt.step([torch.ones(2, 2, 2)], torch.tensor([0, 2]))
    assert torch.equal(w[0][1], torch.ones(2, 2))
    assert torch.allclose(w[0][0], torch.full((2, 2), 0.9))


# ----- divergence ------------------------------------------------------------------------------
def test_nan_loss_raises_training_error_naming_the_module():
    ldba = melas_ldba()
    labels = np.zeros((20, 20), np.int16)
    labels[0:3, 15:20], labels[15:20, 15:20], labels[8:12, 8:12] = 1, 2, 3
    lmap = make_map(labels, ("t1", "t2", "u"))
    cfg = DDPGConfig(num_envs=4, hidden=(8,), learning_starts=1, batch_size=4, seed=0)
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=4, seed=0), ldba, cfg)
    while not learner.ready()[0]:
        learner.iterate()
    with torch.no_grad():
        learner.model.critic[0][0].fill_(math.nan)
    with pytest.raises(TrainingError, match="module q0"):
        learner.train_step()


# ----- config ----------------------------------------------------------------------------------
def test_unknown_config_key_names_it_and_lists_valid_keys(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("gama = 0.9\n")
    with pytest.raises(ConfigError, match=r"unknown config key 'gama'.*gamma"):
        load_settings(p)
    with pytest.raises(ConfigError, match="batch_size"):
        config_from_dict({"batch_size": "big"})
    with pytest.raises(ConfigError):
        DDPGConfig(algo="ppo")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[env]\ndisturbance = -1\n", "disturbance"),
        ("[env]\nmax_steps = 2.5\n", r"'env.max_steps': expected int or none"),
        ("[env]\nr_pos = 'big'\n", r"'env.r_pos': expected float"),
        ("[env]\nspeed = 1\n", r"unknown config key 'env.speed'.*disturbance"),
        ("[rover]\nspeed = 1\n", r"unknown table \[rover\]"),
        ("gamma = 0.9\n[ddpg]\ntau = 0.01\n", "both at the top and under"),
    ],
)
def test_bad_env_table_is_one_error_naming_the_key(tmp_path, text, message):
    p = tmp_path / "c.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_settings(p)


def test_settings_file_sets_learner_and_environment(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[ddpg]\ngamma = 0.95\n[env]\ndisturbance = 0.1\nsuccess_cycles = 2\n")
    cfg, env = load_settings(p)
    assert cfg == DDPGConfig(gamma=0.95)
    assert env == EnvConfig(disturbance=0.1, success_cycles=2)
    p.write_text("gamma = 0.9\n")  # flat keys are the learner's, the env keeps its defaults
    assert load_settings(p) == (DDPGConfig(gamma=0.9), EnvConfig())


def test_config_round_trips_through_toml(tmp_path):
    cfg = DDPGConfig(hidden=(32, 16), gamma=0.95, noise="gaussian", swa=False)
    p = tmp_path / "c.toml"
    p.write_text(config_to_toml(cfg))
    assert load_settings(p) == (cfg, EnvConfig())
    env = EnvConfig(disturbance=0.25, max_steps=700, success_dwell=5)
    p.write_text(config_to_toml(cfg, env))
    assert load_settings(p) == (cfg, env)
    p.write_text(config_to_toml(cfg, EnvConfig()))  # max_steps None: left out, read back None
    assert load_settings(p).env == EnvConfig()
    assert DDPGConfig().learning_starts_for(13) == 16384
    assert DDPGConfig().learning_starts_for(3) == 4096


def test_explorers_restart_in_their_own_automaton_state_and_stay_out_of_the_rates():
    melas = load_map(MELAS)
    env = ProductEnv(melas_ldba(), melas, num_envs=8, seed=0)
    cfg = DDPGConfig(hidden=(8, 8), exploring_starts=0.5, learning_starts=10**9)
    learner = ModularDDPG(env, melas_ldba(), cfg)
    assert learner.explorer_state.tolist() == [-1, -1, -1, -1, 0, 1, 2, 0]
    assert learner.explored.tolist() == [False] * 4 + [True] * 4
    assert learner.q[6] == 2  # the accepting loop's explorer starts on t2
    for _ in range(300):
        learner.iterate()
    assert learner.episodes > len(learner.recent)  # explorers' episodes are not in the rates
    assert learner.explored.tolist() == [False] * 4 + [True] * 4


@pytest.mark.parametrize("explorers", [0.0, 1.0])
def test_only_the_rovers_at_the_base_noise_count_towards_the_swa_streak(explorers):
    ldba = reach_avoid_ldba()
    near_g = StartSpec("region", region=(12.0, 6.5, 13.5, 13.5))
    lmap = make_map(open_reach_avoid_labels(), ("g", "u"), start=near_g)
    env = ProductEnv(ldba, lmap, num_envs=8, seed=0)
    cfg = DDPGConfig(
        hidden=(8, 8), exploring_starts=explorers, learning_starts=0, batch_size=16, seed=1
    )
    learner = ModularDDPG(env, ldba, cfg)
    longest = 0
    for _ in range(200):
        learner.iterate()
        longest = max(longest, int(learner.streak.max()))
    if explorers:  # explorers reach g too, but gather data only: no streak, no average
        assert longest == 0 and int(learner.model.swa_count.sum()) == 0
    else:
        assert longest > 0


def test_explorers_explore_with_their_own_noise_scale():
    melas = load_map(MELAS)
    env = ProductEnv(melas_ldba(), melas, num_envs=4, seed=0)
    cfg = DDPGConfig(
        hidden=(8, 8),
        exploring_starts=0.5,
        noise="gaussian",
        noise_sigma=0.5,
        explorer_noise_sigma=2.0,
        learning_starts=0,
    )
    learner = ModularDDPG(env, melas_ldba(), cfg)
    assert learner.noise_scale.tolist() == [1.0, 1.0, 4.0, 4.0]
    learner.rng = np.random.default_rng(3)
    wide = learner.explore_actions(learner.obs, learner.q)
    plain = ModularDDPG(env, melas_ldba(), cfg.replace(explorer_noise_sigma=0.0))
    assert plain.noise_scale.tolist() == [1.0] * 4
    plain.rng = np.random.default_rng(3)
    same = plain.explore_actions(learner.obs, learner.q)
    assert np.allclose(wide[:2], same[:2]) and not np.allclose(wide[2:], same[2:])
    with pytest.raises(ConfigError, match="needs noise_sigma"):
        DDPGConfig(noise_sigma=0.0, explorer_noise_sigma=1.0)


def test_guided_explorers_take_the_planners_heading_and_epsilon_choice():
    from ltlsynth.env.guide import Guide

    lmap = make_map(np.array([[0] * 12 + [1] * 8] * 20, np.int16), ("a",), step=1.0)
    ldba = fga_ldba()
    cfg = DDPGConfig(num_envs=16, hidden=(8,), exploring_starts=0.5, guide_share=0.5)
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=16, seed=0), ldba, cfg)
    assert learner.guided.sum() == 4 and not (learner.guided & ~learner.explored).any()
    assert set(learner.explorer_state[learner.guided].tolist()) == {0, 1}  # both live states
    action = np.tile(np.array([[1.0, 0.0]], np.float32), (16, 1))
    state = learner.rng.bit_generator.state
    got, eps = learner.guided_actions(action, np.zeros(16, np.int64))
    rng = np.random.default_rng()
    rng.bit_generator.state = state
    g = learner.guided
    want, jump = Guide(learner.env.tables, lmap).act(
        learner.env.positions[g], learner.env.product_state[g], rng
    )
    assert np.array_equal(got[g], want) and np.array_equal(eps[g], jump)
    assert np.array_equal(got[~g], action[~g]) and (eps[~g] == 0).all()


def test_the_paper_preset_and_the_automatic_settings():
    from ltlsynth.learn.config import preset

    paper = preset("paper")
    assert paper.hidden == (400, 400) and paper.n_step == 1 and paper.gamma == 0.99
    assert paper.exploring_starts == 0 and paper.guide_share == 0 and paper.eval_every == 0
    with pytest.raises(ConfigError, match="unknown preset 'fast'; presets: paper"):
        preset("fast")
    melas = DDPGConfig().resolved(456_980.0, 2_000.0, 1000)  # Melas: extent, D, max_steps
    assert melas.fourier_features == 7 and melas.gamma == pytest.approx(0.997)  # horizon cap
    assert melas.reward_scale == pytest.approx(0.003)
    large = DDPGConfig().resolved(600_000.0, 3_000.0, 2400)  # a 2,400-step limit: capped too
    assert large.gamma == pytest.approx(1 - 1 / MAX_HORIZON) == pytest.approx(0.997)
    tiny = DDPGConfig().resolved(20.0, 1.5, 60)
    assert tiny.fourier_features == 3 and tiny.gamma == pytest.approx(1 - 2 / 60)
    fixed = DDPGConfig(gamma=0.99, reward_scale=0.5, fourier_features=0)
    assert fixed.resolved(20.0, 1.5, 60) == fixed  # explicit settings stay
    with pytest.raises(ConfigError, match="gamma must be in"):
        DDPGConfig(gamma=-0.5)


def test_retired_settings_load_when_off_and_are_refused_when_on():
    assert config_from_dict({"counterfactual": False, "twin_critics": False}) == DDPGConfig()
    with pytest.raises(ConfigError, match="'twin_critics' = True: this version no longer"):
        config_from_dict({"twin_critics": True})
