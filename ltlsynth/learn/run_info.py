"""A run folder's ``run.json`` checked before a policy is loaded from it.

``evaluate`` and ``render`` read the map path and the environment settings from ``run.json``;
a hand-edited file (not UTF-8, not JSON, a list instead of an object, a missing key, a value
of the wrong type) becomes one ``CheckpointError`` naming the file and the problem.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import CheckpointError, ConfigError
from ltlsynth.settings import replace_from_mapping

__all__ = ["check_run_info"]


def _check_env_config(path: Path, data: Any) -> None:
    if not isinstance(data, dict):
        raise CheckpointError(f"{path}: 'env_config' must be an object, got {type(data).__name__}")
    try:
        replace_from_mapping(EnvConfig(), data, where="env_config.")
    except ConfigError as exc:
        raise CheckpointError(f"{path}: {exc}") from None


def check_run_info(root: str | Path) -> dict[str, Any]:
    """The parsed ``root/run.json``; CheckpointError naming the file unless it is a JSON object
    with a ``map`` path and (if present) a valid ``env_config``."""
    root = Path(root)
    path = root / "run.json"
    if not root.is_dir():
        raise CheckpointError(f"{root}: not a run folder (no such directory)")
    if not path.is_file():
        raise CheckpointError(f"{root}: not a run folder (no run.json)")
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise CheckpointError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise CheckpointError(f"{path}: empty file (expected a JSON object)")
    try:
        info = json.loads(text)
    except (ValueError, RecursionError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CheckpointError(f"{path}: not valid JSON ({first})") from None
    if not isinstance(info, dict):
        raise CheckpointError(f"{path}: expected a JSON object, got {type(info).__name__}")
    if "map" not in info:
        raise CheckpointError(f"{path}: missing key 'map' (the map legend the run trained on)")
    if not isinstance(info["map"], str) or not info["map"]:
        raise CheckpointError(f"{path}: 'map' must be a path, got {info['map']!r}")
    if "env_config" in info:
        _check_env_config(path, info["env_config"])
    return info
