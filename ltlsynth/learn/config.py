"""Every hyperparameter of the learner in one frozen, typed dataclass (CleanRL style).

Fields are grouped (networks, targets, optimisation, replay, exploration, SWA, checks); each
docstring says what the setting does and cites its source: the paper (Yuan et al., Sec. 3–4 and
the appendix), the literature, or "ours" (measured in docs/results.md). The defaults are the
recipe; ``PRESETS`` holds named alternatives (``--preset paper``: the paper's settings, for
reproducing Table 1). ``load_settings`` reads a TOML file of field names (``[ddpg]``, and the
environment's ``[env]``); an unknown key is a ``ConfigError`` that lists the valid ones.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import ConfigError
from ltlsynth.learn.config_ranges import DDPG_RANGES, MAX_HIDDEN_LAYERS, MAX_WIDTH
from ltlsynth.ranges import check_fields
from ltlsynth.settings import read_toml, replace_from_mapping, to_toml_lines

__all__ = [
    "MAX_HORIZON",
    "PRESETS",
    "DDPGConfig",
    "Settings",
    "config_from_dict",
    "config_to_toml",
    "fourier_octaves",
    "load_settings",
    "preset",
]


MAX_HORIZON = 1.0 / (1.0 - 0.997)
"""Longest automatic horizon 1/(1 − γ), about 333 steps. A step changes a value by about 1 − γ;
at 1/2,400 that was under the critics' errors and the middle modules of an eight-target chain
learnt nothing in 10 minutes, at 1/333 they learn it, and Melas learns faster (docs/results.md)."""


@dataclass(frozen=True)
class DDPGConfig:
    """Hyperparameters of modular (and standard) DDPG; the defaults are the recipe that learns
    a user's mission on a user's map in minutes, ``PRESETS["paper"]`` the paper's settings."""

    # --- networks ----------------------------------------------------------------------------
    algo: str = "modular"
    """"modular": one actor/critic/buffer per automaton state (Alg. 1); "standard": one network
    fed (s, one-hot q), the paper's Table 1 baseline."""
    hidden: tuple[int, ...] = (64, 64)
    """Hidden ReLU widths of every actor and critic; 2 × 400 (paper) is ~7× slower per step on a
    CPU core and learnt no faster (ours, docs/results.md)."""
    fourier_features: int = -1
    """Octaves K of a sin/cos position encoding (Tancik et al., 2020) so small MLPs resolve small
    targets; -1 = ⌊log2(map extent / D)⌋, 0 = raw (x, y) as the paper."""

    # --- critic targets ----------------------------------------------------------------------
    gamma: float = -1.0
    """Discount γ (Alg. 1 line 13; unstated in the paper); -1 = 1 − 2 / max_steps, a horizon of
    half the episode limit, at most ``MAX_HORIZON`` steps (ours, docs/results.md)."""
    n_step: int = 20
    """n-step critic targets (Sutton & Barto, 2018, Sec. 7.1): a sparse reward travels n steps
    back per update; 1 = the paper's one-step target."""
    tau: float = 0.01
    """Soft target update θ' ← τθ + (1−τ)θ' (Alg. 1 line 18); twice CleanRL's 0.005: values
    travel along an automaton chain twice as fast per update (ours, docs/results.md)."""
    clip_targets: bool = True
    """Clip critic targets into [r_n, r_p]/(1 − γ) × reward_scale, where every true value lies:
    rare replayed successes otherwise made critics overestimate (ours)."""
    reward_scale: float = -1.0
    """Factor on stored rewards (no optimal policy changes); -1 = 1 − γ, which keeps values in
    [−1, 1], a fresh network's output scale (ours)."""

    # --- optimisation ------------------------------------------------------------------------
    actor_lr: float = 1e-4
    """Adam rate of the actors: slower than the critics', so an actor follows a settled critic."""
    critic_lr: float = 1e-3
    """Adam rate of the critics (DDPG, Lillicrap et al., 2016)."""
    policy_frequency: int = 2
    """Actor and target updates every this many critic updates (TD3, Fujimoto et al., 2018)."""
    batch_size: int = 128
    """Minibatch size B per module per gradient step (Alg. 1 line 12); 128 makes a step about
    half as long as 256 for the same progress per step with τ = 0.01 (ours, docs/results.md)."""
    gradient_steps: int = 4
    """Batched gradient steps of every ready module per environment iteration (ours)."""

    # --- replay ------------------------------------------------------------------------------
    buffer_size: int = 100_000
    """Capacity of each FIFO replay ring, per module and per success/failure split (Sec. 3.1)."""
    learning_starts: int = 4096
    """A module trains once its buffers hold this many samples (appendix A)."""
    learning_starts_long: int = 16384
    """learning_starts for long chains (appendix C: 2^14, for Victoria's 13 modules)."""
    long_chain_modules: int = 8
    """Modules from which a mission counts as a long chain (ours: between Melas and Victoria)."""
    split_buffers: bool = True
    """Separate success / failure replay per automaton state (appendix C)."""
    success_fraction: float = 0.5
    """Share of each minibatch from the success ring (appendix C: "a fixed ratio")."""
    split_min: int = 1024
    """The fixed shares start once the failure ring holds this many samples; before, shares
    follow the ring sizes, so a near-empty ring is not replayed at 50 % (ours)."""

    # --- exploration -------------------------------------------------------------------------
    num_envs: int = 256
    """Rovers stepped at once by the batched environment (ours, for throughput)."""
    exploring_starts: float = 0.5
    """Share of rovers that restart each episode in their own live automaton state anywhere its
    label allows (exploring starts, Sutton & Barto, 2018, Sec. 5.3); not in the success rates."""
    guide_share: float = 0.5
    """Share of the explorers that act by the map's planner (``ltlsynth.env.guide``): off-policy
    demonstrations that fill every module's success ring from the start (Nair et al., 2018)."""
    noise: str = "heading"
    """Exploration noise: "ou" (Alg. 1 line 6), "gaussian", or "heading", a slowly drifting
    random heading: exploration that travels (ours)."""
    noise_sigma: float = 0.5
    """Noise scale on the (sin, cos) action before renormalisation."""
    explorer_noise_sigma: float = 1.0
    """noise_sigma of the unguided explorers (0 = noise_sigma): wider noise finds rare targets
    while the other rovers follow the policy closely (ours)."""
    ou_theta: float = 0.15
    """OU mean reversion θ (DDPG, Lillicrap et al., 2016)."""
    ou_dt: float = 1.0
    """OU time step (one environment step)."""
    heading_drift: float = 0.2
    """"heading" noise: std of the heading's change per step, in radians (~50 steps straight)."""
    epsilon_explore: float = 0.1
    """Probability per step of a random ε-choice for the unguided explorers; random jumps by
    every rover ended long walks at the jump's place (ours)."""
    epsilon_margin: float = 0.01
    """A jump is taken when its value comes within this margin of staying's: one step late costs
    1 − γ, under the critics' errors; a wrong jump costs the whole value (ours)."""
    explore_failures: float = 0.5
    """Share of a learnt state's exploring starts placed where the last greedy check failed in
    it: data where the policy fails (reverse curricula, Florensa et al., 2017)."""
    explore_failures_after: float = 0.9
    """A module counts as learnt for ``explore_failures`` once this share of its check segments
    reach the next state; before, failures are everywhere (ours)."""

    # --- stochastic weight averaging ---------------------------------------------------------
    swa: bool = True
    """Stochastic Weight Averaging of actor and critic; the deployed policy uses it (appendix B)."""
    swa_after: int = 8
    """SWA starts after this many consecutive successful segments of a module (appendix B)."""
    swa_every: int = 50
    """Gradient steps between two SWA weight collections (Nikishin et al., 2018)."""
    swa_restart: bool = True
    """Restart a module's average when a module its targets read starts averaging: its targets
    mean something only from then on (ours)."""

    # --- greedy checks -----------------------------------------------------------------------
    eval_every: int = 1000
    """Iterations between greedy checks of the deployed policy (SB3's EvalCallback): 'best' is
    the best confirmed check, ``--until`` stops at one; 0 = off."""
    eval_starts: int = 1024
    """Starts per check: about this many on a stride of the safe-start grid, or runs from a
    point start; a new best is confirmed on as many others (``ltlsynth.learn.checks``; ours)."""
    eval_grid: bool = True
    """Check from the stratified grid, not random draws that can miss a failing pocket (ours)."""
    eval_modules: bool = True
    """Also score the live weights and the assembly of each module's best weights; 'best' is
    the best of all (``ltlsynth.learn.checks``; ours)."""

    # --- the run: seed, logs, checkpoints, threads, device (only the seed changes results) ---
    log_every: int = 50
    """Iterations between two metrics.csv rows."""
    checkpoint_every: int = 2000
    """Iterations between two 'last' checkpoints (plus one at the end)."""
    threads: int = 1
    """torch intra-op threads: 1 is fastest on a shared 2-core machine."""
    device: str = "auto"
    """"auto" (CUDA when available), "cpu" or "cuda"."""
    seed: int = 0
    """Seeds numpy Generators and torch: same seed on CPU, same metrics."""

    def __post_init__(self) -> None:
        checks = [
            (self.algo in ("modular", "standard"), "algo must be 'modular' or 'standard'"),
            (
                self.noise in ("ou", "gaussian", "heading"),
                "noise must be 'ou', 'gaussian' or 'heading'",
            ),
            (self.device in ("auto", "cpu", "cuda"), "device must be 'auto', 'cpu' or 'cuda'"),
            (
                1 <= len(self.hidden) <= MAX_HIDDEN_LAYERS
                and all(1 <= w <= MAX_WIDTH for w in self.hidden),
                f"hidden needs 1 to {MAX_HIDDEN_LAYERS} widths, each in 1..{MAX_WIDTH}, "
                f"got {list(self.hidden)}",
            ),
        ]
        for ok, msg in checks:
            if not ok:
                raise ConfigError(msg)
        check_fields(self, DDPG_RANGES)
        if self.noise_sigma == 0.0 and self.explorer_noise_sigma != 0.0:
            raise ConfigError("explorer_noise_sigma scales the noise: it needs noise_sigma > 0")
        if self.buffer_size < self.batch_size:
            raise ConfigError(
                f"buffer_size ({self.buffer_size}) must be at least batch_size "
                f"({self.batch_size}): a minibatch is drawn from one buffer"
            )

    def learning_starts_for(self, num_modules: int) -> int:
        """The learning_starts that applies to a mission with this many modules (appendix C)."""
        if num_modules >= self.long_chain_modules:
            return self.learning_starts_long
        return self.learning_starts

    def resolved(self, extent_m: float, step_m: float, max_steps: int) -> DDPGConfig:
        """This config with its automatic settings (-1) worked out for a map of the given
        extent (the longer side), step length D and episode limit."""
        changes: dict[str, Any] = {}
        if self.fourier_features < 0:
            changes["fourier_features"] = fourier_octaves(extent_m, step_m)
        gamma = self.gamma
        if gamma < 0:
            horizon = min(max(max_steps, 1) / 2.0, MAX_HORIZON)
            gamma = changes["gamma"] = max(0.9, 1.0 - 1.0 / horizon)
        if self.reward_scale < 0:
            changes["reward_scale"] = 1.0 - gamma if gamma < 1 else 1.0
        return self.replace(**changes) if changes else self

    def replace(self, **changes: Any) -> DDPGConfig:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


PRESETS: dict[str, dict[str, Any]] = {
    "paper": {
        # Sec. 4 and the appendix where they say; CleanRL's / LCRL's DDPG defaults where not.
        "hidden": (400, 400),
        "fourier_features": 0,
        "gamma": 0.99,
        "n_step": 1,
        "tau": 0.005,
        "clip_targets": False,
        "reward_scale": 1.0,
        "actor_lr": 3e-4,
        "policy_frequency": 1,
        "batch_size": 128,
        "gradient_steps": 2,
        "split_min": 1,
        "num_envs": 32,
        "exploring_starts": 0.0,
        "guide_share": 0.0,
        "noise": "ou",
        "explorer_noise_sigma": 0.0,
        "explore_failures": 0.0,
        "swa_restart": False,
        "eval_every": 0,
        "eval_starts": 256,
        "eval_grid": False,
        "eval_modules": False,
        "epsilon_margin": 0.0,
    },
}
"""Named settings over the defaults: ``paper`` is Algorithm 1 as the paper states it."""


def preset(name: str) -> DDPGConfig:
    """The defaults with preset ``name``'s settings; ConfigError for an unknown name."""
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r}; presets: {', '.join(sorted(PRESETS))}")
    return config_from_dict(PRESETS[name])


def fourier_octaves(extent_m: float, step_m: float) -> int:
    """The automatic ``fourier_features``: ⌊log2(extent / D)⌋ in 1..10, so that the finest
    octave's period is about the step length D."""
    ratio = max(extent_m / max(step_m, 1e-12), 2.0)
    return int(min(10, max(1, math.floor(math.log2(ratio)))))


RETIRED: dict[str, Any] = {
    "counterfactual": False,
    "twin_critics": False,
    "progress_potential": 0.0,
    "distance_potential": 0.0,
}
"""Settings earlier versions had, with the value that meant "off": a run folder that kept them
off still loads; docs/results.md says why each went."""


def config_from_dict(data: dict[str, Any], base: DDPGConfig | None = None) -> DDPGConfig:
    """A config from a flat mapping of field names; unknown keys are a ConfigError (retired
    keys at their "off" value are ignored)."""
    for key, value in data.items():
        if key in RETIRED and value != RETIRED[key]:
            raise ConfigError(
                f"config key {key!r} = {value!r}: this version no longer has that setting "
                "(docs/results.md says why)"
            )
    return replace_from_mapping(base or DDPGConfig(), data, skip=frozenset(RETIRED))


class Settings(NamedTuple):
    """What a settings file sets: the learner's config and the environment's."""

    ddpg: DDPGConfig
    env: EnvConfig


def load_settings(
    path: str | Path, base: DDPGConfig | None = None, env_base: EnvConfig | None = None
) -> Settings:
    """Read a TOML settings file over ``base`` and ``env_base``: DDPGConfig keys flat or under
    a ``[ddpg]`` table, EnvConfig keys under an ``[env]`` table (reward constants, episode
    limit, disturbance, success rule). Any other table is a ConfigError naming it."""
    path = Path(path)
    data = read_toml(path, "config file")
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    flat = {k: v for k, v in data.items() if k not in tables}
    for name in tables:
        if name not in ("ddpg", "env"):
            raise ConfigError(f"{path}: unknown table [{name}]; tables: [ddpg], [env]")
    if flat and "ddpg" in tables:
        raise ConfigError(f"{path}: DDPG keys both at the top and under [ddpg]; use one")
    try:
        ddpg = config_from_dict(tables.get("ddpg", flat), base)
        env = replace_from_mapping(env_base or EnvConfig(), tables.get("env", {}), where="env.")
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return Settings(ddpg, env)


def config_to_toml(config: DDPGConfig, env: EnvConfig | None = None) -> str:
    """The resolved settings as TOML, one key per line under [ddpg] (and [env]), loadable by
    ``load_settings``."""
    lines = ["# resolved ltlsynth settings", "[ddpg]", *to_toml_lines(config)]
    if env is not None:
        lines += ["", "[env]", *to_toml_lines(env)]
    return "\n".join(lines) + "\n"
