"""Every cell of bench/suite.toml is a mission a user can train as shipped: its spec compiles
against its map's labels and the map has a safe start for it."""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import pytest

from ltlsynth.cli.missions import load_mission
from ltlsynth.env.product import ProductEnv

ROOT = Path(__file__).resolve().parents[1]
CELLS = tomllib.loads((ROOT / "bench" / "suite.toml").read_text())["cells"]


@pytest.mark.parametrize("cell", CELLS, ids=[c["name"] for c in CELLS])
def test_each_suite_mission_loads_on_its_map_and_starts_safe(cell: dict) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a map may hold labels this mission does not use
        mission = load_mission(ROOT / cell["spec"], ROOT / cell["map"], 10_000)
        env = ProductEnv(mission.ldba, mission.lmap, num_envs=4, seed=0)
    env.reset(seed=0)
    assert not mission.ldba.sinks & set(env.q.tolist())
