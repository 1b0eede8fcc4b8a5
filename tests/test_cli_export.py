"""``ltlsynth export``: the deployed policy as TorchScript, loadable with torch alone, acting as
the run's GreedyPolicy does; the automaton tracking it carries matches the environment's."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from learn_fixtures import TINY, make_map, reach_avoid_labels, train_reach_avoid, write_map_files

from ltlsynth.automata.translate import translate
from ltlsynth.cli.main import main
from ltlsynth.env.product import ProductEnv
from ltlsynth.learn.checkpoint import RunDir
from ltlsynth.learn.export import scripted
from ltlsynth.learn.modular_ddpg import ModularDDPG
from ltlsynth.learn.run import load_policy
from ltlsynth.logic.parser import parse

torch.set_num_threads(1)
pytestmark = pytest.mark.filterwarnings("ignore:`torch.jit.*` is deprecated:DeprecationWarning")


def observations(pos: np.ndarray, frontier: np.ndarray | None = None) -> np.ndarray:
    """ProductEnv.observe's (x, y) in [-1, 1] on the 20 m test map (+ frontier bits)."""
    xy = (pos * np.array([2.0 / 20.0, 2.0 / 20.0]) - 1.0).astype(np.float32)
    return xy if frontier is None else np.concatenate([xy, frontier.astype(np.float32)], 1)


def test_export_writes_torchscript_that_acts_as_the_run(tmp_path, capsys):
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    run = tmp_path / "run"
    train_reach_avoid(legend, run, 160)
    out = tmp_path / "deploy" / "policy.pt"
    assert main(["export", str(run), "-o", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    extra = {"ldba.hoa": "", "map.json": ""}
    program = torch.jit.load(str(out), _extra_files=extra)  # torch alone, no ltlsynth class
    assert extra["ldba.hoa"].decode() == RunDir(run).hoa.read_text()
    geometry = json.loads(extra["map.json"])
    assert geometry["width_m"] == 20.0 and geometry["label_classes"] == ["", "g", "u"]
    loaded = load_policy(run, "best", "cpu")
    rng = np.random.default_rng(1)
    pos = rng.uniform(0.0, 20.0, (300, 2))
    q = rng.integers(0, 3, 300)  # sinks included
    heading, eps = program(torch.as_tensor(pos), torch.as_tensor(q))
    assert np.array_equal(heading.numpy(), loaded.policy.actions(observations(pos), q))
    assert not eps.any()  # this mission has no ε-edges
    assert sorted(p.name for p in out.parent.iterdir()) == ["policy.pt"]


def test_export_of_a_missing_run_is_one_clean_line(tmp_path, capsys):
    assert main(["export", str(tmp_path / "nowhere"), "-o", str(tmp_path / "p.pt")]) == 1
    err = capsys.readouterr().err
    assert "not a run folder" in err and err.count("\n") == 1
    assert not (tmp_path / "p.pt").exists()


@pytest.mark.parametrize("mission", ["F G g & G !u", "G F g & G F u"])
def test_epsilon_choices_and_frontiers_match_the_greedy_policy(mission):
    ldba = translate(parse(mission), exclusive=("g", "u")).ldba
    lmap = make_map(reach_avoid_labels(), ("g", "u"))
    env = ProductEnv(ldba, lmap, num_envs=64, seed=0)
    policy = ModularDDPG(env, ldba, TINY).policy()
    rng = np.random.default_rng(2)
    pos = rng.uniform(0.0, 20.0, (400, 2))
    z = rng.integers(0, env.tables.q_of_z.size, 400)
    q, bits = env.tables.q_of_z[z], env.tables.frontier_bits[z]
    frontier = bits if env.num_sets > 1 else None
    obs = observations(pos, frontier)
    if env.max_epsilon:  # a margin at the median gap: about half the rovers there jump
        at = env.epsilon_counts[q] > 0
        target = np.array([ldba.epsilon_targets(int(s))[0] for s in q[at]])
        gap = policy.state_values(obs[at], q[at]) - policy.state_values(obs[at], target)
        policy.epsilon_margin = float(np.median(gap))
    program = scripted(policy, lmap, ldba)
    heading, eps = program(
        torch.as_tensor(pos),
        torch.as_tensor(q),
        None if frontier is None else torch.as_tensor(bits),
    )
    assert np.array_equal(heading.numpy(), policy.actions(obs, q))
    want = policy.epsilon_choices(obs, q)
    assert np.array_equal(eps.numpy(), np.zeros(400) if want is None else want)
    if env.max_epsilon:
        assert 0.2 < eps.numpy()[env.epsilon_counts[q] > 0].mean() < 0.8  # both choices occur
    # the program tracks the automaton and its frontier as the environment does
    env.reset()
    zt = program.start(torch.as_tensor(env.positions))
    assert np.array_equal(zt.numpy(), env.product_state)
    for _ in range(20):
        action = rng.standard_normal((64, 2))
        jump = (rng.random(64) < 0.3) & (env.epsilon_counts[env.q] > 0)
        env.step(action, jump.astype(np.int64))
        zt = program.advance(zt, torch.as_tensor(env.positions), torch.as_tensor(jump * 1))
        assert np.array_equal(zt.numpy(), env.product_state)
        assert np.array_equal(program.state_of(zt).numpy(), env.q)
