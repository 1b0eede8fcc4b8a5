"""The success rule as a monitor (``ltlsynth.env.success_rule``) agrees with ``ProductEnv``: fed the
automaton states of random paths, it says WIN on the step the environment first raises
``success``, LOSE where it terminates, and at the step limit what the environment counts; the
DP's layers follow the same phases."""

from __future__ import annotations

import numpy as np
import pytest
from env_automata import fga_ldba, gfa_gfb_ldba, melas_ldba
from hypothesis import given, settings
from hypothesis import strategies as st
from learn_fixtures import make_map

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.translate import translate
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import StartSpec
from ltlsynth.env.product import ProductEnv
from ltlsynth.env.success_rule import LOSE, START, WIN, Rule, success_layers
from ltlsynth.logic.parser import parse


def surveillance() -> LDBA:
    """The translated ``G F a & G F b & G !u``: two accepting sets, a sink."""
    return translate(parse("G F a & G F b & G !u"), exclusive=("a", "b", "u")).ldba


MISSIONS = {
    "melas": (melas_ldba, ("t1", "t2", "u")),
    "gfa-gfb": (gfa_gfb_ldba, ("a", "b")),
    "fga": (fga_ldba, ("a",)),
    "surveillance": (surveillance, ("a", "b", "u")),
}


def outcomes(mission: str, config: EnvConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(environment, monitor) outcome per rover, 0 success, 1 sink, 2 time-out, of 64 random
    paths (random headings, ε-jumps taken at random) on a random 6 × 6 m map of big blobs."""
    make, props = MISSIONS[mission]
    ldba = make()
    rng = np.random.default_rng(seed)
    cells = rng.integers(0, len(props) + 1, (3, 3))
    cells[0, 0] = 0  # one unlabelled cell: the map always has a safe start
    labels = np.kron(cells, np.ones((2, 2), np.int64))
    start = StartSpec("region", region=(0.0, 0.0, 6.0, 6.0))
    lmap = make_map(labels.astype(np.int16), props, width=6.0, step=1.5, start=start)
    env = ProductEnv(ldba, lmap, num_envs=64, config=config, seed=seed)
    env.reset(seed=seed)
    rule = Rule.of(env.tables, config)
    layers = success_layers(
        [ldba.epsilon_targets(q) for q in range(ldba.num_states)],
        env.tables,
        config,
        range(env.tables.num_classes),
        range(ldba.num_states),
    )
    phase: list[object] = [START] * 64
    layer = [int(layers.start[q]) for q in env.q]
    mine = np.full(64, -1)
    theirs = np.full(64, -1)
    for t in range(1, env.max_steps + 1):
        counts = env.epsilon_counts[env.q]
        jump = np.where(rng.random(64) < 0.3, rng.integers(0, counts + 1), 0)
        st = env.step(rng.normal(size=(64, 2)), jump)
        for i in range(64):
            if theirs[i] < 0:
                theirs[i] = 0 if st.success[i] else 1 if st.terminated[i] else -1
                theirs[i] = 2 if theirs[i] < 0 and st.truncated[i] else theirs[i]
            if mine[i] >= 0:
                continue
            q = int(st.q[i])
            phase[i] = rule.step(phase[i], q)  # type: ignore[arg-type]
            if jump[i]:
                layer[i] = layers.jump[layer[i]][int(jump[i]) - 1]
            else:
                layer[i] = int(layers.move[layer[i], int(st.info["label"][i])])
            if phase[i] in (WIN, LOSE):
                assert layer[i] == (layers.win if phase[i] == WIN else layers.lose)
                mine[i] = 0 if phase[i] == WIN else 1
                continue
            assert (layers.states[layer[i]], layers.phases[layer[i]]) == (q, phase[i])
            if t == env.max_steps:
                mine[i] = 0 if rule.at_limit(phase[i], q) else 2  # type: ignore[arg-type]
                assert layers.final[layer[i]] == float(mine[i] == 0)
    return theirs, mine


@pytest.mark.parametrize("mission", sorted(MISSIONS))
@settings(max_examples=6, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    cycles=st.integers(1, 3),
    dwell=st.integers(0, 6),
    limit=st.integers(1, 40),
)
def test_the_monitor_ends_every_path_as_the_environment_does(
    mission: str, seed: int, cycles: int, dwell: int, limit: int
) -> None:
    config = EnvConfig(success_cycles=cycles, success_dwell=dwell, max_steps=limit)
    theirs, mine = outcomes(mission, config, seed)
    assert theirs.tolist() == mine.tolist()
