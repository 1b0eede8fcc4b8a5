"""What a run was trained on, as digests: the spec, the map's legend and image, the configs.

run.json and every checkpoint record them; ``--resume`` compares them with what it is given and
refuses a different spec, map or config with one line naming what differs, and ``evaluate`` /
``render`` refuse a map file that changed since training.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap
from ltlsynth.learn.config import DDPGConfig

__all__ = ["changed_map_part", "config_changes", "digests", "map_digests", "resolve_for", "sha256"]


def sha256(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def map_digests(lmap: LabelledMap) -> dict[str, str]:
    """Digests of the map's legend and image bytes, as run.json stores them (for a map built in
    memory, without files: of its geometry and of its label grid)."""
    try:
        legend = sha256(Path(lmap.legend_path).read_bytes())
    except OSError:
        legend = sha256(
            repr(
                (lmap.width_m, lmap.height_m, lmap.step_length_m, lmap.max_steps, lmap.unit)
            ).encode()
            + repr((lmap.start, [lmap.class_name(k) for k in range(len(lmap.classes))])).encode()
        )
    try:
        image = sha256(Path(lmap.image_path).read_bytes())
    except OSError:
        image = sha256(np.ascontiguousarray(lmap.labels).tobytes())
    return {"map_legend": legend, "map_image": image}


def _plain(config: Any) -> str:
    return sha256(json.dumps(dataclasses.asdict(config), sort_keys=True).encode())


def changed_map_part(stored: dict[str, Any], lmap: LabelledMap) -> str | None:
    """ "legend" or "image" where ``lmap``'s files differ from the ``stored`` digests (run.json's),
    else None; the map is hashed once."""
    now = map_digests(lmap)
    for key, what in (("map_legend", "legend"), ("map_image", "image")):
        if stored.get(key) != now[key]:
            return what
    return None


def digests(
    spec_text: str, lmap: LabelledMap, config: DDPGConfig, env_config: EnvConfig
) -> dict[str, str]:
    """Every digest of a run: spec text, map legend and image, resolved DDPG and env configs."""
    return {
        "spec": sha256(spec_text.encode("utf-8")),
        **map_digests(lmap),
        "config": _plain(config),
        "env_config": _plain(env_config),
    }


def resolve_for(config: DDPGConfig, lmap: LabelledMap, env_config: EnvConfig) -> DDPGConfig:
    """``config`` with its automatic settings worked out for this map, as the learner does."""
    if min(config.fourier_features, config.gamma, config.reward_scale) >= 0:
        return config
    steps = int(env_config.max_steps or lmap.max_steps)
    return config.resolved(max(lmap.width_m, lmap.height_m), lmap.step_length_m, steps)


def config_changes(stored: dict[str, Any], given: dict[str, Any]) -> str:
    """'key (run: a, given: b), …' for the keys whose values differ; '' when none do."""
    diffs = [
        f"{k} (run: {stored.get(k)!r}, given: {given.get(k)!r})"
        for k in sorted(set(stored) | set(given))
        if _norm(stored.get(k)) != _norm(given.get(k))
    ]
    return ", ".join(diffs)


def _norm(v: Any) -> Any:
    return list(v) if isinstance(v, tuple | list) else v
