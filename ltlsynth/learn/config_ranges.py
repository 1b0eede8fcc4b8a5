"""The allowed range of every numeric ``DDPGConfig`` field, checked by its ``__post_init__``.

A field added to ``DDPGConfig`` needs an entry here (``tests/test_cli_fuzz.py`` checks that
every numeric field has one); until it has, it is only required to be finite.
"""

from __future__ import annotations

from ltlsynth.ranges import Range

__all__ = ["DDPG_RANGES", "MAX_HIDDEN_LAYERS", "MAX_WIDTH", "SEED_MAX"]

SEED_MAX = 2**32 - 1
"""Largest seed: numpy's legacy seeding and every generator we make accept 0..2**32-1."""
MAX_WIDTH = 2**16
"""Widest hidden layer accepted (the memory check refuses most of these on a small machine)."""
MAX_HIDDEN_LAYERS = 16
"""Most hidden layers accepted."""

_UNIT = Range(0.0, 1.0)
_SHARE_OPEN = Range(0.0, 1.0, open_lo=True)
_COUNT = Range(1, 2**40)
_COUNT0 = Range(0, 2**40)
_SCALE = Range(0.0, 1e3)

DDPG_RANGES: dict[str, Range] = {
    "fourier_features": Range(0, 16, auto=(-1,)),
    "gamma": Range(0.0, 1.0, open_lo=True, auto=(-1,)),
    "n_step": Range(1, 10_000),
    "tau": _SHARE_OPEN,
    "reward_scale": Range(0.0, 1e6, open_lo=True, auto=(-1,)),
    "actor_lr": Range(0.0, 1.0, open_lo=True),
    "critic_lr": Range(0.0, 1.0, open_lo=True),
    "policy_frequency": Range(1, 1_000_000),
    "batch_size": Range(1, 2**24),
    "gradient_steps": Range(1, 10_000),
    "buffer_size": _COUNT,
    "learning_starts": _COUNT0,
    "learning_starts_long": _COUNT0,
    "long_chain_modules": Range(1, 1_000_000),
    "success_fraction": _UNIT,
    "split_min": _COUNT,
    "num_envs": Range(1, 2**24),
    "exploring_starts": _UNIT,
    "guide_share": _UNIT,
    "noise_sigma": _SCALE,
    "explorer_noise_sigma": _SCALE,
    "ou_theta": _SCALE,
    "ou_dt": Range(0.0, 1e3, open_lo=True),
    "heading_drift": _SCALE,
    "epsilon_explore": _UNIT,
    "epsilon_margin": Range(0.0, 1e6),
    "explore_failures": _UNIT,
    "explore_failures_after": _UNIT,
    "swa_after": _COUNT,
    "swa_every": _COUNT,
    "eval_every": _COUNT0,
    "eval_starts": Range(1, 2**24),
    "log_every": _COUNT,
    "checkpoint_every": _COUNT,
    "threads": Range(1, 1024),
    "seed": Range(0, SEED_MAX),
}
"""Field name → allowed values; -1 is "automatic" where the field's docstring says so."""
