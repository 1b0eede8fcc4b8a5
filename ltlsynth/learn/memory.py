"""An up-front estimate of a training run's memory, so that an oversized setting is refused
with a message naming it instead of ending in the allocator (or the kernel's OOM killer).

The estimate counts the networks (live, target, SWA and two Adam moments per parameter, a
gradient, checkpoint copies), the replay rings at full capacity (they fill as training goes)
and each rover's staged segment; it is a lower bound of what the run will touch, rounded up.
"""

from __future__ import annotations

import itertools

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductTables, build_tables
from ltlsynth.errors import ConfigError
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.policy import ModuleLayout
from ltlsynth.sysmem import available_bytes

__all__ = ["check_memory", "estimate_bytes", "map_bytes"]

PARAM_COPIES = 10
"""float32 copies of every parameter: live, target, SWA, Adam m and v, gradient, state dicts."""
STAGED_STEPS = 256
"""Transitions staged per rover before its segment buffer grows (``SegmentStager``)."""
ROVER_BYTES = 2048
"""Other per-rover arrays (positions, counters, noise, guide), a generous round figure."""
ACTION_DIM = 2
ENV_BYTES_PER_STATE_PIXEL = 16
"""The environment's per-pixel lists (safe starts, exploring starts per automaton state)."""
GUIDE_BYTES_PER_NODE = 128
"""The planner's breadth-first search per (product state, pixel): its float64 distance, the
float32 copy it keeps, and the search's frontiers (measured: over 100 bytes per node on an
8000 × 8000 map, where it passed 19 GB)."""


def _mlp_params(sizes: list[int]) -> int:
    return sum(a * b + b for a, b in itertools.pairwise(sizes))


def estimate_bytes(
    config: DDPGConfig, num_modules: int, feature_dim: int, obs_dim: int
) -> dict[str, int]:
    """Bytes by the setting that drives them: ``hidden`` (networks and activations),
    ``buffer_size`` (replay rings) and ``num_envs`` (rovers)."""
    hidden = list(config.hidden)
    params = _mlp_params([feature_dim, *hidden, ACTION_DIM])
    params += _mlp_params([feature_dim + ACTION_DIM, *hidden, 1])
    activations = 8 * config.batch_size * (sum(hidden) + feature_dim) * 4
    networks = num_modules * (PARAM_COPIES * params * 4 + activations)
    sample = 2 * obs_dim * 4 + 2 * 8 + ACTION_DIM * 4 + 3 * 4
    replay = 2 * num_modules * config.buffer_size * sample
    staged = STAGED_STEPS * (2 * obs_dim * 4 + 2 * 8 + ACTION_DIM * 4 + 2 * 4)
    rovers = config.num_envs * (staged + ROVER_BYTES)
    return {"hidden": networks, "buffer_size": replay, "num_envs": rovers}


def _gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**28 else f"{n / 2**20:.0f} MiB"


def map_bytes(config: DDPGConfig, tables: ProductTables, pixels: int, explorers: bool) -> int:
    """Bytes the map's per-pixel tables take: the environment's start and exploring-start pixel
    lists and, with guided explorers, the planner's distance over every (product state, pixel)."""
    nodes = tables.num_states * tables.num_frontiers * pixels
    out = ENV_BYTES_PER_STATE_PIXEL * tables.num_states * pixels
    if explorers and config.guide_share > 0:
        out += GUIDE_BYTES_PER_NODE * nodes
    return out


def check_memory(
    config: DDPGConfig, ldba: LDBA, lmap: LabelledMap | None = None, available: int | None = None
) -> dict[str, int]:
    """The estimate for training ``config`` on ``ldba`` (and ``lmap``); ConfigError naming the
    setting that needs the most when the total exceeds the available memory."""
    sets = len(ldba.acceptance)
    obs_dim = 2 + (sets if sets > 1 else 0)  # as ProductEnv: position, then visited sets
    fourier = max(config.fourier_features, 0) if config.fourier_features >= 0 else 10
    layout = ModuleLayout.from_ldba(ldba, config.algo, fourier)
    parts = estimate_bytes(config, layout.num_modules, layout.feature_dim(obs_dim), obs_dim)
    if config.device == "cuda":
        parts["hidden"] = 0  # the networks live on the GPU
    if lmap is not None:
        rows, cols = lmap.shape
        tables = build_tables(ldba, lmap.classes)
        explorers = round(config.exploring_starts * config.num_envs) > 0
        parts["map"] = map_bytes(config, tables, rows * cols, explorers)
    total = sum(parts.values())
    limit = available_bytes() if available is None else available
    if total > limit:
        name = max(parts, key=lambda k: parts[k])
        detail = ", ".join(f"{k} {_gib(v)}" for k, v in parts.items())
        need = (
            f"about {_gib(total)} ({detail}; {layout.num_modules} modules) but only "
            f"{_gib(limit)} is available"
        )
        if name == "map":
            assert lmap is not None
            rows, cols = lmap.shape
            raise ConfigError(
                f"the map {lmap.legend_path} ({cols:,} × {rows:,} px) needs too much memory "
                f"for training: {need}; scale its image down (a pixel of D/10 to D/2 is enough) "
                "or set guide_share = 0"
            )
        value = ",".join(map(str, config.hidden)) if name == "hidden" else getattr(config, name)
        raise ConfigError(
            f"{name} = {value} needs too much memory: the run would take {need}; lower {name}"
        )
    return parts
