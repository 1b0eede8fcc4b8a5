"""A run folder's deployed policy rolled out from the map's starts: what ``ltlsynth evaluate``
and every run of ``ltlsynth sweep`` do before they write the run's ``eval.json``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from ltlsynth.env.maps import LabelledMap
from ltlsynth.learn.evaluate import evaluate
from ltlsynth.learn.run import LoadedRun, TableRun, load_policy
from ltlsynth.learn.run_info import check_run_info

__all__ = ["evaluate_run"]


def evaluate_run(
    root: str | Path,
    checkpoint: str = "last",
    *,
    starts: str = "grid",
    runs: int = 200,
    grid_size: int = 4000,
    seed: int = 0,
    device: str = "auto",
) -> tuple[LoadedRun | TableRun, LabelledMap, dict[str, Any]]:
    """(the loaded run, its map, the result) of rolling out ``checkpoint`` ("last" or "best")
    under a start protocol, one torch thread; CheckpointError for a run folder that is not one."""
    check_run_info(root)
    torch.set_num_threads(1)
    loaded = load_policy(root, checkpoint, device)
    lmap = loaded.load_map()
    result = evaluate(
        loaded.policy,
        loaded.ldba,
        lmap,
        starts=starts,
        runs=runs,
        env_config=loaded.env_config,
        seed=seed,
        max_grid=grid_size,
    )
    result["checkpoint"] = checkpoint
    return loaded, lmap, result
