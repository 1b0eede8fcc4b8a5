"""A tiny mission for the sweep tests: the reach-avoid spec, its map files and a small learner
config with frequent checkpoints and greedy checks, written into a folder."""

from __future__ import annotations

from pathlib import Path

from learn_fixtures import SPEC, TINY, open_reach_avoid_labels, write_map_files

from ltlsynth.learn.config import config_to_toml

SWEEP_TINY = TINY.replace(eval_every=40, eval_starts=64, checkpoint_every=10)
"""TINY with a greedy check every 40 iterations and a checkpoint every 10."""


def tiny_mission(folder: Path) -> tuple[Path, Path, Path]:
    """(spec, map legend, config file) of the tiny mission, written into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    legend = write_map_files(folder, open_reach_avoid_labels(), ("g", "u"), max_steps=60)
    spec = folder / "ra.ltl"
    spec.write_text(SPEC)
    config = folder / "tiny.toml"
    config.write_text(config_to_toml(SWEEP_TINY))
    return spec, legend, config
