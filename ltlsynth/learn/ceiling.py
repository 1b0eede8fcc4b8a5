"""The ceiling beside learnt results: the dynamic programme of ``ltlsynth.env.bound`` run for a
mission on a map, its value at each start protocol of ``evaluate``, and its files in a run folder.

``ltlsynth bound`` writes a run folder whose policy is the DP's table (run.json ``"policy":
"table"``, policy.npz) beside the ceiling (bound.npz: the value table; bound.json: settings,
timing, ceilings per protocol; bound.png: the picture). ``ltlsynth evaluate --ceiling`` writes
bound.npz / bound.json into a learnt run's folder the same way and reuses them while the map,
environment settings and DP settings stay the same.
"""

from __future__ import annotations

import dataclasses
import io
import json
import time
import tracemalloc
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ltlsynth.automata.io.files import write_atomic
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.bound import (
    OBJECTIVE,
    Bound,
    BoundGrid,
    bound_grid,
    solve,
    start_map,
    start_values,
)
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.table_policy import TablePolicy
from ltlsynth.learn.checkpoint import RunDir
from ltlsynth.learn.evaluate import start_positions
from ltlsynth.learn.render import draw_values, write_image

__all__ = [
    "Ceiling",
    "cached_values",
    "compute",
    "protocol_ceilings",
    "save_values",
    "write_run",
]


@dataclass(frozen=True, eq=False)
class Ceiling:
    """A solved DP with what it took: wall-clock seconds and peak traced memory (MiB)."""

    grid: BoundGrid
    bound: Bound
    wall_s: float
    peak_mib: float

    def settings(self, map_path: str | Path, env_config: EnvConfig) -> dict[str, Any]:
        """What the value table depends on (the cache key), plus how the DP ran."""
        k = self.grid.kernel
        return {
            "objective": OBJECTIVE,
            "map": str(Path(map_path).resolve()),
            "env_config": dataclasses.asdict(env_config),
            "headings": k.num_headings,
            "factor": self.grid.factor,
            "cells": list(self.grid.shape),
            "horizon": self.grid.horizon,
            "layers": self.grid.layers.count,
            "iterations": self.bound.iterations,
            "converged": self.bound.converged,
            "safe_cells": int(self.bound.safe.sum()),
            "wall_s": self.wall_s,
            "peak_mib": self.peak_mib,
        }


def compute(
    ldba: LDBA,
    lmap: LabelledMap,
    env_config: EnvConfig | None = None,
    *,
    headings: int = 32,
    factor: int | None = None,
) -> Ceiling:
    """Discretise and solve, timed, with the peak of numpy's traced allocations."""
    t0 = time.monotonic()
    tracemalloc.start()
    try:
        grid = bound_grid(ldba, lmap, env_config, headings=headings, factor=factor)
        bound = solve(grid)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return Ceiling(grid, bound, time.monotonic() - t0, peak / 2**20)


def protocol_ceilings(
    value: np.ndarray,
    factor: int,
    ldba: LDBA,
    lmap: LabelledMap,
    *,
    grid_size: int = 4000,
    random_starts: int = 20_000,
    seed: int = 0,
) -> dict[str, dict[str, Any]]:
    """The mean ceiling over the very starts ``evaluate`` would use: ``grid`` (at most about
    ``grid_size`` of them), ``random:N`` (seed ``seed``) and, for a map that starts at a point,
    ``point``."""
    out = {}
    for kind in ("grid", f"random:{random_starts}"):
        pts = start_positions(kind, ldba, lmap, seed=seed, max_grid=grid_size)
        v = start_values(value, factor, ldba, lmap, pts)
        out[kind] = {"ceiling": float(v.mean()), "starts": len(pts)}
    if lmap.start.kind == "point" and lmap.start.point is not None:
        v = start_values(value, factor, ldba, lmap, np.array([lmap.start.point]))
        out["point"] = {"ceiling": float(v[0]), "starts": 1}
    return out


def save_values(run: RunDir, value: np.ndarray, factor: int, info: dict[str, Any]) -> None:
    """bound.npz (the value table) and bound.json (``info``) into the run folder."""
    buf = io.BytesIO()
    np.savez_compressed(buf, value=value.astype(np.float32), factor=np.int64(factor))
    write_atomic(run.bound_values, buf.getvalue())
    run.write_json(run.bound_info, info)


def cached_values(
    run: RunDir, map_path: str | Path, env_config: EnvConfig, headings: int | None = None
) -> tuple[np.ndarray, int] | None:
    """The run folder's value table when it was computed for this objective, this map and these
    environment settings (and ``headings``, when given); None otherwise."""
    if not (run.bound_values.is_file() and run.bound_info.is_file()):
        return None
    try:
        info = json.loads(run.bound_info.read_text(encoding="utf-8"))
        with np.load(run.bound_values, allow_pickle=False) as data:
            value, factor = data["value"], int(data["factor"])
    except (OSError, ValueError, KeyError):
        return None
    same = (
        info.get("objective") == OBJECTIVE
        and info.get("map") == str(Path(map_path).resolve())
        and info.get("env_config") == dataclasses.asdict(env_config)
    )
    if not same or (headings is not None and info.get("headings") != headings):
        return None
    return value, factor


def write_run(
    out: str | Path,
    *,
    spec_text: str,
    ldba: LDBA,
    lmap: LabelledMap,
    map_path: str | Path,
    env_config: EnvConfig,
    ceiling: Ceiling,
    ceilings: dict[str, dict[str, Any]],
) -> RunDir:
    """A run folder that ``evaluate`` and ``render`` load as a table policy, with the ceiling."""
    from ltlsynth.automata.io.hoa import to_hoa

    run = RunDir(out)
    run.root.mkdir(parents=True, exist_ok=True)
    run.write_text(run.spec_for(spec_text), spec_text)
    run.write_text(run.hoa, to_hoa(ldba))
    b, g = ceiling.bound, ceiling.grid
    policy = TablePolicy(
        headings=g.kernel.headings,
        heading=b.heading,
        epsilon=b.epsilon,
        factor=g.factor,
        size_m=(lmap.width_m, lmap.height_m),
        pixels=lmap.shape,
    )
    write_atomic(run.table, policy.to_bytes())
    info = ceiling.settings(map_path, env_config)
    save_values(run, b.value, g.factor, {**info, "ceilings": ceilings})
    run.write_json(
        run.info,
        {
            "map": info["map"],
            "algo": "bound",
            "policy": "table",
            "num_states": ldba.num_states,
            "modules": [],
            "env_config": info["env_config"],
        },
    )
    write_image(run.bound_picture, draw_values(lmap, start_map(b.value, g.factor, ldba, lmap)))
    return run
