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
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import ConfigError
from ltlsynth.learn.config_ranges import DDPG_RANGES, MAX_HIDDEN_LAYERS, MAX_WIDTH
from ltlsynth.ranges import check_fields
from ltlsynth.settings import replace_from_mapping, to_toml_lines

__all__ = [
    "PRESETS",
    "DDPGConfig",
    "Settings",
    "config_from_dict",
    "config_to_toml",
    "fourier_octaves",
    "load_settings",
    "preset",
]


@dataclass(frozen=True)
class DDPGConfig:
    """Hyperparameters of modular (and standard) DDPG; the defaults are the recipe that learns
    a user's mission on a user's map in minutes, ``PRESETS["paper"]`` the paper's settings."""

    # --- algorithm and networks -------------------------------------------------------------
    algo: str = "modular"
    """"modular" = one actor/critic/targets/buffer per automaton state (Alg. 1); "standard" = one
    network fed (s, one-hot q), the paper's Table 1 baseline."""
    hidden: tuple[int, ...] = (64, 64)
    """Hidden ReLU layer widths of every actor and critic. The paper's 2 × 400 trains about 7×
    fewer gradient steps per second on one CPU core and learnt no faster (ours)."""
    fourier_features: int = -1
    """Octaves K of a sinusoidal position encoding in the network input: sin and cos of
    2^k·π·(x, y), k < K, beside (x, y) (Tancik et al., 2020), so that a small MLP can resolve
    targets a few steps wide. -1 = from the map: K = ⌊log2(map extent / D)⌋ (7 on Melas);
    0 = raw (x, y), as the paper."""

    # --- critic targets ----------------------------------------------------------------------
    gamma: float = -1.0
    """Discount factor γ (Alg. 1 line 13; the paper does not state it). -1 = from the episode
    limit: γ = 1 − 2 / max_steps, a horizon 1/(1 − γ) of half the limit (0.998 on Melas, whose
    paths take 500–900 of its 1000 steps), so the last reward of a full-length path still counts
    e^−2 and values on a small map settle in a few hundred updates (ours)."""
    n_step: int = 20
    """n-step critic targets (Sutton & Barto, 2018, Sec. 7.1; Rainbow, D4PG): a sparse reward
    travels n steps back per update instead of one. 1 = the paper's one-step target."""
    tau: float = 0.005
    """Soft target update rate θ' ← τθ + (1−τ)θ' (Alg. 1 line 18); CleanRL's DDPG default."""
    clip_targets: bool = True
    """Clip critic targets into [r_n, r_p]/(1 − γ) (times ``reward_scale``), the range of every
    true value (ours): rare successes replayed at a fixed share made critics overestimate."""
    reward_scale: float = -1.0
    """Stored rewards are multiplied by this positive factor, which changes no optimal policy.
    -1 = 1 − γ, which keeps every value in [−1, 1], a fresh network's output scale (ours)."""

    # --- optimisation ------------------------------------------------------------------------
    actor_lr: float = 1e-4
    """Adam learning rate of the actors: a slow actor follows a critic that has settled."""
    critic_lr: float = 1e-3
    """Adam learning rate of the critics (DDPG, Lillicrap et al., 2016)."""
    policy_frequency: int = 2
    """Actor and target updates every this many critic updates (TD3, Fujimoto et al., 2018)."""
    batch_size: int = 256
    """Minibatch size B per module per gradient step (Alg. 1 line 12)."""
    gradient_steps: int = 4
    """Batched gradient steps of every ready module per environment iteration (ours)."""

    # --- replay ------------------------------------------------------------------------------
    buffer_size: int = 100_000
    """Capacity of each replay buffer (per module, per success/failure split), FIFO (Sec. 3.1)."""
    learning_starts: int = 4096
    """A module trains once its buffers hold this many samples (appendix A: 4096)."""
    learning_starts_long: int = 16384
    """learning_starts for long chains (appendix C: 16384 = 2^14, for Victoria's 13 modules)."""
    long_chain_modules: int = 8
    """A mission with at least this many modules counts as a long chain (our threshold)."""
    split_buffers: bool = True
    """Separate success / failure replay buffers per automaton state (appendix C)."""
    success_fraction: float = 0.5
    """Share of each minibatch drawn from the success buffer (appendix C: "a fixed ratio")."""
    split_min: int = 1024
    """The rings take their fixed shares only once the failure ring holds this many samples;
    before, in proportion to their sizes, so a near-empty ring is not replayed at 50 % (ours)."""

    # --- exploration -------------------------------------------------------------------------
    num_envs: int = 256
    """Rovers stepped at once by the batched environment (ours, for throughput)."""
    exploring_starts: float = 0.5
    """Share of the rovers that are explorers (exploring starts, Sutton & Barto, 2018, Sec. 5.3):
    each restarts every episode in its own live automaton state, anywhere on the map its label
    keeps alive, so every module gets data from the start; left out of the success rates."""
    guide_share: float = 0.5
    """Share of the explorers that act by the map's planner (``ltlsynth.env.guide``): the
    heading, and ε-choice, that most shortens the product distance to the next reward. DDPG is
    off-policy, so their paths fill every module's success buffer from the first minute, as
    demonstrations do (Nair et al., 2018); the deployed policy is still the learnt actor (ours)."""
    noise: str = "heading"
    """Exploration noise: "ou" (Ornstein–Uhlenbeck, Alg. 1 line 6), "gaussian", or "heading" (a
    slowly drifting random heading of size noise_sigma: exploration that travels; ours)."""
    noise_sigma: float = 0.5
    """Noise scale on the (sin, cos) action before renormalisation."""
    explorer_noise_sigma: float = 1.0
    """noise_sigma of the explorers that are not guided; 0 = noise_sigma. Explorers gather
    data: wider noise finds rare targets while the other rovers follow the policy closely."""
    ou_theta: float = 0.15
    """OU mean reversion θ (DDPG, Lillicrap et al., 2016)."""
    ou_dt: float = 1.0
    """OU time step (one environment step)."""
    heading_drift: float = 0.2
    """"heading" noise: std (radians) of the heading's change per step (about 50 steps straight)."""
    epsilon_explore: float = 0.1
    """Probability per step of a random ε-edge choice (stay or jump) for the unguided explorers;
    every other choice is critic-scored (``modular_ddpg``). Random jumps by every rover ended
    nearly every long walk to the jump's place (the rooms tour: 0 % after 8 minutes; ours)."""
    epsilon_margin: float = 0.01
    """An ε-edge is taken when its target's value comes within this margin of staying's (values
    lie in [−1, 1] at the default ``reward_scale``). Jumping one step late costs one step's
    reward, 1 − γ = 0.002, less than the critics' errors, so an exact comparison left the F G a
    rover waiting at home for ever; a wrong jump loses the whole value, far more (ours)."""
    explore_failures: float = 0.5
    """Share of a state's exploring starts placed where the latest greedy check's live policy
    failed in that state, once its module has learnt (``explore_failures_after``): data where
    the policy fails (reverse curricula, Florensa et al., 2017). Acts only with exploring starts
    and greedy checks."""
    explore_failures_after: float = 0.9
    """Share of a module's segments in the latest check that must reach the next automaton state
    before ``explore_failures`` focuses its explorers: before, failures are everywhere (ours)."""

    # --- stochastic weight averaging ---------------------------------------------------------
    swa: bool = True
    """Stochastic Weight Averaging of actor and critic; the deployed policy uses it (appendix B)."""
    swa_after: int = 8
    """SWA starts once a module reached its next automaton state this many times in a row
    (appendix B: 8), counted over the rovers that are not explorers."""
    swa_every: int = 50
    """Gradient steps between two SWA weight collections (Nikishin et al., 2018)."""
    swa_restart: bool = True
    """Restart a module's average when a module its critic targets read starts averaging: its
    targets only mean something from then on (ours)."""

    # --- greedy checks -----------------------------------------------------------------------
    eval_every: int = 1000
    """Iterations between two greedy checks of the deployed policy (SB3's EvalCallback); the best
    check is the 'best' checkpoint and ``--until`` stops at one. 0 = off."""
    eval_starts: int = 1024
    """Starts of each greedy check: about this many on a coarse stride of the safe-start grid
    (``eval_grid``), or runs from a point start."""
    eval_grid: bool = True
    """Take the check's starts from the evaluation grid (stratified) instead of random draws,
    which can miss a pocket of failing starts by chance (ours)."""
    eval_modules: bool = True
    """Also score the live weights at each check, module by module, and the assembly of each
    module's best weights; 'best' is the best of all (``ltlsynth.learn.checks``; ours)."""

    # --- bookkeeping -------------------------------------------------------------------------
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
            gamma = changes["gamma"] = min(0.9995, max(0.9, 1.0 - 2.0 / max(max_steps, 1)))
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
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read config: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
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
