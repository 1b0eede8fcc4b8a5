"""Gymnasium faces: check_env on one rover, ε in the action space, the vector env's autoreset."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from env_automata import fga_ldba, gfa_gfb_ldba, melas_ldba
from gymnasium.utils.env_checker import check_env

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.gym import RoverEnv, RoverVectorEnv
from ltlsynth.env.maps import LabelledMap, StartSpec, load_map

MAPS = Path(__file__).parents[1] / "specs" / "maps"


@pytest.fixture(scope="module")
def melas() -> LabelledMap:
    return load_map(MAPS / "melas.toml")


def strip_map(labels: list[int], props: tuple[str, ...]) -> LabelledMap:
    arr = np.array([labels], dtype=np.int16)
    return LabelledMap(
        labels=arr,
        propositions=props,
        width_m=float(arr.shape[1]),
        height_m=1.0,
        step_length_m=1.0,
        start=StartSpec("point", point=(0.5, 0.5)),
        max_steps=20,
        image_path=Path("strip.png"),
        legend_path=Path("strip.toml"),
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda m: RoverEnv(melas_ldba(), m, render_mode="rgb_array"),
        lambda m: RoverEnv(gfa_gfb_ldba(), strip_map([0, 1, 2, 0], ("a", "b"))),
        lambda m: RoverEnv(fga_ldba(), strip_map([1, 1, 0], ("a",))),
    ],
    ids=["melas", "two-sets", "epsilon"],
)
def test_check_env_passes(melas: LabelledMap, make) -> None:
    env = make(melas)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*alternative render modes.*")
        check_env(env, skip_render_check=env.render_mode is None)


def test_spaces_and_a_rendered_frame(melas: LabelledMap) -> None:
    env = RoverEnv(melas_ldba(), melas, render_mode="rgb_array")
    assert env.action_space.shape == (2,)
    assert env.observation_space["state"].shape == (2,) and env.observation_space["q"].n == 4
    obs, info = env.reset(seed=4, options={"start": (440_000.0, 165_000.0)})
    assert obs["q"] == 0 and info["q"] == 0
    for _ in range(5):
        obs, reward, _, _, info = env.step(np.array([0.0, -1.0], np.float32))
    assert set(info) >= {"q", "label", "reset", "resets", "success"} and reward == 0.0
    frame = env.render()
    assert frame.shape == (323, 457, 3) and frame.dtype == np.uint8
    assert env.observation_space.contains(obs)


def test_two_sets_expose_the_frontier_in_the_observation() -> None:
    env = RoverEnv(gfa_gfb_ldba(), strip_map([0, 1, 2, 0], ("a", "b")))
    assert env.observation_space["state"].shape == (4,)
    obs, _ = env.reset(seed=0)
    assert obs["state"][2:].tolist() == [1.0, 1.0]


def test_epsilon_is_a_discrete_action_component() -> None:
    env = RoverEnv(fga_ldba(), strip_map([1, 1, 0], ("a",)))
    assert env.action_space["epsilon"].n == 2
    env.reset(seed=0)
    obs, reward, term, _, info = env.step({"heading": np.array([0.0, 1.0]), "epsilon": 1})
    assert obs["q"] == 1 and info["q"] == 1 and reward == 1.0 and not term
    assert env.product.positions[0].tolist() == [0.5, 0.5]
    # state 1 has no ε-edge: the choice is ignored and the rover moves instead
    obs, *_ = env.step({"heading": np.array([0.0, 1.0]), "epsilon": 1})
    assert obs["q"] in (1, 2) and env.product.positions[0, 0] > 0.5


def test_vector_env_same_step_autoreset(melas: LabelledMap) -> None:
    venv = RoverVectorEnv(melas_ldba(), melas, num_envs=8, config=EnvConfig(max_steps=3))
    obs, _ = venv.reset(seed=2)
    assert obs["state"].shape == (8, 2) and obs["q"].shape == (8,)
    assert venv.observation_space.contains(obs)
    for _ in range(2):
        obs, r, term, trunc, infos = venv.step(venv.action_space.sample())
        assert not trunc.any()
    obs, r, term, trunc, infos = venv.step(venv.action_space.sample())
    assert (trunc | term).all() and infos["_final_obs"].all()
    assert np.all(venv.product.steps == 0)  # reset inside the step
    assert r.dtype == np.float32 and infos["final_obs"]["state"].shape == (8, 2)
    again, _ = RoverVectorEnv(melas_ldba(), melas, num_envs=8).reset(seed=2)
    first, _ = RoverVectorEnv(melas_ldba(), melas, num_envs=8).reset(seed=2)
    assert np.array_equal(again["state"], first["state"])


def test_vector_env_takes_batched_epsilon_choices() -> None:
    venv = RoverVectorEnv(fga_ldba(), strip_map([1, 1, 0], ("a",)), num_envs=3)
    venv.reset(seed=0)
    action = {"heading": np.tile([0.0, 1.0], (3, 1)), "epsilon": np.array([1, 0, 1])}
    assert venv.action_space.contains(
        {"heading": action["heading"].astype(np.float32), "epsilon": action["epsilon"]}
    )
    obs, reward, *_ = venv.step(action)
    assert obs["q"].tolist() == [1, 0, 1] and reward.tolist() == [1.0, 0.0, 1.0]
