"""Short learning tests: modular DDPG must solve a small reach-avoid mission (F g & G !u) from
every safe start of its start region, greedy, ≥ 90 % success, after 1,500 iterations (well
under a minute on one core; speed is bench/synthesis.py's business, not a timed assertion); and
an F G mission, which needs the critic-scored ε-choice."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch
from env_automata import fga_ldba
from learn_fixtures import make_map, open_reach_avoid_labels, reach_avoid_ldba

from ltlsynth.env.maps import StartSpec
from ltlsynth.env.product import ProductEnv
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.evaluate import evaluate
from ltlsynth.learn.modular_ddpg import ModularDDPG


def test_modular_ddpg_learns_reach_avoid():
    torch.set_num_threads(1)
    ldba = reach_avoid_ldba()
    lmap = make_map(open_reach_avoid_labels(), ("g", "u"))
    cfg = DDPGConfig(
        num_envs=16,
        hidden=(64, 64),
        learning_starts=512,
        batch_size=64,
        actor_lr=1e-3,
        critic_lr=1e-3,
        seed=4,
    )
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=cfg.num_envs, seed=cfg.seed), ldba, cfg)
    for _ in range(1500):
        learner.iterate()
    result = evaluate(learner.policy(swa=True), ldba, lmap, starts="grid")
    assert result["trials"] == 120 and result["starts"] == "grid"
    assert result["success_rate"] >= 0.9, result
    landed = replace(lmap, start=StartSpec("point", point=(3.0, 10.0)))
    from_point = evaluate(learner.policy(swa=True), ldba, landed, starts="grid", runs=7)
    assert from_point["trials"] == 7 and from_point["starts"] == "start point"


def test_critic_scored_epsilon_choices_learn_f_g():
    """F G a: the rover must take the LDBA's ε-jump (Q_N → Q_D) only inside a, then stay there."""
    torch.set_num_threads(1)
    ldba = fga_ldba()
    labels = np.zeros((20, 20), np.int16)
    labels[7:14, 12:19] = 1
    lmap = make_map(labels, ("a",))
    cfg = DDPGConfig(
        num_envs=16, hidden=(64, 64), learning_starts=512, batch_size=64, actor_lr=1e-3, seed=1
    )
    learner = ModularDDPG(ProductEnv(ldba, lmap, num_envs=cfg.num_envs, seed=cfg.seed), ldba, cfg)
    for _ in range(1500):
        learner.iterate()
    result = evaluate(learner.policy(swa=True), ldba, lmap, starts="grid")
    assert result["success_rate"] >= 0.8, result
