"""Checks of numeric command-line values (seeds, counts) with one-line errors naming the flag."""

from __future__ import annotations

from ltlsynth.errors import ConfigError
from ltlsynth.learn.config_ranges import SEED_MAX

__all__ = ["check_count", "check_seed"]


def check_seed(seed: int | None, option: str = "--seed") -> None:
    """ConfigError unless ``seed`` is None or in 0..SEED_MAX (what numpy and torch accept)."""
    if seed is not None and not 0 <= seed <= SEED_MAX:
        raise ConfigError(f"{option} must be in 0..{SEED_MAX} (2**32 - 1), got {seed}")


def check_count(value: int, option: str, most: int, least: int = 1) -> None:
    """ConfigError unless ``least ≤ value ≤ most``."""
    if not least <= value <= most:
        raise ConfigError(f"{option} must be in {least}..{most:,}, got {value}")
