"""Every hyperparameter of the learner in one flat, frozen, typed dataclass (CleanRL style).

Each field's docstring cites the paper (``../shared/paper/modular-ddpg-ltl.tex``, Sec. 3–4 and
the appendix) or says why we chose the default. ``load_config`` reads a TOML file whose keys are
field names; an unknown key is a ``ConfigError`` that lists the valid ones.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, get_type_hints

from ltlsynth.errors import ConfigError

__all__ = ["DDPGConfig", "config_from_dict", "config_to_toml", "load_config"]


@dataclass(frozen=True)
class DDPGConfig:
    """Hyperparameters of modular (and standard) DDPG; see the module docstring."""

    algo: str = "modular"
    """"modular" = one actor/critic/targets/buffer per automaton state (Alg. 1); "standard" = one
    network fed (s, one-hot q), the paper's Table 1 baseline."""
    hidden: tuple[int, ...] = (400, 400)
    """Hidden layer widths of every actor and critic: 2 × 400 ReLU (paper, Sec. 4)."""
    fourier_features: int = 0
    """Octaves K of a sinusoidal encoding of the position in the network input: sin and cos of
    2^k·π·(x, y) for k < K beside (x, y) (Tancik et al., 2020). 0 = raw (x, y), as the paper;
    the Melas targets are 3–4 km dots on a 457 km map, a scale a small MLP on raw coordinates
    fits only slowly (ours)."""
    exploring_starts: float = 0.0
    """Share of the rovers that are explorers (exploring starts, Sutton & Barto, 2018, Sec. 5.3):
    each is given a live automaton state (round robin) and starts every episode in it, at a
    random position whose label keeps it out of the sink (``ProductEnv.reset_done``). Every
    module then gets a steady share of the data from the start, however short its episodes (an
    accepting loop's end at the first slip) and however rarely rovers reach its state; explorers
    run until the sink or the step limit and are left out of the success rates. 0 = the paper."""
    explore_failures: float = 0.0
    """Share of each automaton state's exploring starts placed near where the latest greedy
    check's live policy failed in that state (within half a check cell of each failed segment's
    entry point), the rest anywhere as before: data where the policy fails (the idea of reverse
    curricula, Florensa et al., 2017, and prioritized level replay, Jiang et al., 2021). Only
    for states whose module has learnt (``explore_failures_after``). Needs ``exploring_starts``
    and ``eval_every``; 0 = off, as the paper (``melas-fast.toml``: 0.5)."""
    explore_failures_after: float = 0.9
    """Share of a module's segments in the latest check's live rollout that must reach the next
    automaton state before ``explore_failures`` focuses its state's explorers: until then the
    starts all over the map are what finds its reward, and failures are everywhere (focused
    from the first check, Melas seeds 0 and 1 first succeeded 2–4 minutes later; focused once
    the module averaged, seed 0 learnt nothing in 13 minutes; docs/results.md). Ours."""
    gamma: float = 0.99
    """Discount factor γ of the critic target (Alg. 1 line 13); the paper does not state it."""
    n_step: int = 1
    """n of n-step critic targets (Sutton & Barto, 2018, Sec. 7.1; as in Rainbow and D4PG): a
    stored transition sums up to n rewards of the rover's own segment and bootstraps γ^k·V' from
    where it ends, so a sparse reward travels n steps back per update instead of one. 1 = the
    paper's one-step target (Alg. 1 line 13); counterfactual transitions are always one-step."""
    tau: float = 0.005
    """Soft target update rate θ' ← τθ + (1−τ)θ' (Alg. 1 line 18); CleanRL's DDPG default."""
    actor_lr: float = 3e-4
    """Adam learning rate of the actors (CleanRL's DDPG default; the paper does not state it)."""
    critic_lr: float = 1e-3
    """Adam learning rate of the critics (DDPG, Lillicrap et al., 2016)."""
    batch_size: int = 128
    """Minibatch size B per module per gradient step (Alg. 1 line 12); LCRL's setting."""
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
    """Share of each minibatch drawn from the success buffer (appendix C: 'a fixed ratio to be
    tuned'; 0.5 is our default)."""
    clip_targets: bool = False
    """Clip critic targets into [r_n, r_p]/(1 − γ) (± the shaping potential), the range of every
    true value (ours, off = Alg. 1): with rare successes replayed at a fixed share the Melas
    critics overestimated to 3× the largest possible return within two minutes."""
    split_min: int = 1
    """The success / failure rings take their fixed shares of the minibatch only once the failure
    ring holds this many samples; before, rings are drawn in proportion to their sizes (ours:
    with counterfactual experience an accepting state's failure ring can hold a handful of sink
    entries, which a fixed 50 % share made the module pessimistic everywhere on the reach-avoid
    test map). 1 = the appendix's fixed ratio from the start."""
    swa: bool = True
    """Stochastic Weight Averaging of actor and critic (appendix B)."""
    swa_after: int = 8
    """SWA starts once a module reached its next automaton state this many times in a row
    (appendix B: 8), counted over the rovers that are not explorers: an explorer's wider noise
    and restarts gather data, and at Melas's t2 loop their slips kept the streak at 0."""
    swa_every: int = 50
    """Gradient steps between two SWA weight collections (Nikishin et al., 2018: a fixed
    frequency; 50 is our default)."""
    swa_restart: bool = False
    """Restart a module's average from its current weights when a module whose values its
    critic targets read starts its own SWA (ours: the upstream module's targets only mean
    something from then on, so what it averaged before aims at the wrong values)."""
    noise: str = "ou"
    """Exploration noise per module: "ou" (Ornstein–Uhlenbeck, Alg. 1 line 6), "gaussian", or
    "heading" (a slowly drifting random heading of size noise_sigma: exploration that travels)."""
    noise_sigma: float = 0.5
    """Noise scale on the (sin, cos) action before renormalisation (ours: 0.3 got stuck more often
    than 0.5 on the reach-avoid test map)."""
    explorer_noise_sigma: float = 0.0
    """noise_sigma of the explorers (``exploring_starts``); 0 = noise_sigma. Explorers exist to
    gather data, not to succeed: wider noise lets them find rare targets (Melas's t2 dots) while
    the other rovers follow the policy more closely (ours)."""
    ou_theta: float = 0.15
    """OU mean reversion θ (DDPG, Lillicrap et al., 2016)."""
    ou_dt: float = 1.0
    """OU time step (one environment step)."""
    heading_drift: float = 0.2
    """"heading" noise: std (radians) of the heading's change per step; it keeps its direction
    for about 2/drift² = 50 steps (ours)."""
    epsilon_explore: float = 0.1
    """Probability of a random ε-edge choice (stay or jump) where the automaton state has ε-edges;
    otherwise the choice is critic-scored (see ``modular_ddpg``)."""
    num_envs: int = 32
    """Rovers stepped at once by the batched environment (ours, for throughput)."""
    gradient_steps: int = 2
    """Ensemble gradient steps per batched environment step (ours: 16 rover-steps per update)."""
    policy_frequency: int = 1
    """Actor and target updates every this many critic updates (1 = plain DDPG, as Alg. 1;
    TD3, Fujimoto et al., 2018: 2)."""
    twin_critics: bool = False
    """Two critics per module, each trained on the target from the smaller of their two target
    values (TD3's clipped double-Q); the actor follows the first, ε-choices score with the
    smaller. Off = one critic (Alg. 1)."""
    reward_scale: float = 1.0
    """Stored rewards (eq. 6, shaping included) are multiplied by this positive factor, which
    changes no optimal policy (ours): eq. 6 pays 1 per accepting visit, so values reach
    1/(1 − γ) = 500 at γ = 0.998, far from a fresh network's output scale; 1 − γ brings them
    into [−1, 1]. 1 = the paper's rewards."""
    progress_potential: float = 0.0
    """Potential-based shaping (Ng et al., 1999; leaves optimal policies unchanged): stored rewards
    get γΦ(q') − Φ(q) with Φ(q) = this × BFS depth of q (0 at sinks). 0 = the paper's eq. 6 alone;
    an opt-in for long sequential missions whose only reward sits at the end (ours)."""
    distance_potential: float = 0.0
    """Potential-based shaping from the map (Ng et al., 1999): Φ(s, q) = this × (1 − D / D_max),
    D the fewest pixel moves from s in state q to a move eq. 6 pays, through the product of map
    and LDBA avoiding sinks (``ltlsynth.env.potential``), in eq. 6's reward units. It reads the
    whole label map, which the paper's agent does not: ours, an opt-in; 0 = the paper."""
    counterfactual: bool = False
    """Counterfactual experience across automaton states (CRM: Toro Icarte et al., 2018/2022):
    each move is also stored, relabelled, in the buffer of every other live automaton state, so
    every module trains from the start and learns from any rover that crosses its targets. Off =
    Alg. 1 (the paper). Known limits: relabelled moves are one-step, and on Melas they crowded
    out the ``n_step`` transitions (exploring starts feed every module better, docs/results.md);
    on the F G a test map it stops the ε-jump from being learnt."""
    eval_every: int = 0
    """Batched environment steps between two greedy checks of the deployed policy from
    ``eval_starts`` fixed starts (metrics.csv ``eval_success``); the best check keeps the 'best'
    checkpoint. 0 = off: 'best' then follows the training success rate, which exploration noise
    lowers (ours; SB3's EvalCallback)."""
    eval_starts: int = 256
    """Starts of each greedy check, drawn once by the map's start rule (seed + 1)."""
    eval_grid: bool = False
    """Take the check's starts from the evaluation grid at a wider stride (about
    ``eval_starts`` of them) instead of random draws: a stratified sample cannot miss a pocket
    of failing starts by chance, as Melas seed 0's random draw did (ours). A map that starts
    every rover at one point keeps its ``eval_starts`` runs from there."""
    eval_modules: bool = False
    """Also score the live weights at each check, every module on its own (the share of its
    segments that reach the next automaton state), and the assembly of each module's best
    weights from any check; 'best' is the best of all of them (``ltlsynth.learn.checks``).
    Melas seed 0's q0 average lost 12 points in its last minute while its live weights held
    (ours; docs/results.md)."""
    log_every: int = 50
    """Batched environment steps between two metrics.csv rows."""
    checkpoint_every: int = 2000
    """Batched environment steps between two 'last' checkpoints (plus one at the end)."""
    threads: int = 1
    """torch intra-op threads: 1 measured fastest on the shared 2-core machine (bench/synthesis.py:
    2 threads ran about 25× slower while other processes used the second core)."""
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
            (0.0 < self.gamma <= 1.0, "gamma must be in (0, 1]"),
            (0.0 < self.tau <= 1.0, "tau must be in (0, 1]"),
            (self.reward_scale > 0.0, "reward_scale must be positive"),
            (0.0 <= self.success_fraction <= 1.0, "success_fraction must be in [0, 1]"),
            (0.0 <= self.epsilon_explore <= 1.0, "epsilon_explore must be in [0, 1]"),
            (0.0 <= self.exploring_starts <= 1.0, "exploring_starts must be in [0, 1]"),
            (0.0 <= self.explore_failures <= 1.0, "explore_failures must be in [0, 1]"),
            (
                0.0 <= self.explore_failures_after <= 1.0,
                "explore_failures_after must be in [0, 1]",
            ),
            (
                self.explore_failures == 0.0 or (self.exploring_starts > 0 and self.eval_every),
                "explore_failures moves exploring starts to the greedy checks' failures: it "
                "needs exploring_starts > 0 and eval_every > 0",
            ),
            (self.explorer_noise_sigma >= 0.0, "explorer_noise_sigma must be at least 0"),
            (self.distance_potential >= 0.0, "distance_potential must be at least 0"),
            (
                self.noise_sigma > 0.0 or self.explorer_noise_sigma == 0.0,
                "explorer_noise_sigma scales the noise: it needs noise_sigma > 0",
            ),
            (0 <= self.fourier_features <= 16, "fourier_features must be in 0..16"),
            (len(self.hidden) >= 1 and min(self.hidden) >= 1, "hidden needs positive widths"),
        ]
        for name in (
            "batch_size",
            "buffer_size",
            "num_envs",
            "gradient_steps",
            "n_step",
            "policy_frequency",
            "swa_after",
            "split_min",
            "swa_every",
            "log_every",
            "eval_starts",
            "checkpoint_every",
            "threads",
        ):
            checks.append((getattr(self, name) >= 1, f"{name} must be at least 1"))
        for name in ("learning_starts", "learning_starts_long", "eval_every"):
            checks.append((getattr(self, name) >= 0, f"{name} must be at least 0"))
        for ok, msg in checks:
            if not ok:
                raise ConfigError(msg)

    def learning_starts_for(self, num_modules: int) -> int:
        """The learning_starts that applies to a mission with this many modules (appendix C)."""
        if num_modules >= self.long_chain_modules:
            return self.learning_starts_long
        return self.learning_starts

    def replace(self, **changes: Any) -> DDPGConfig:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


def _coerce(name: str, typ: Any, value: Any) -> Any:
    """Check a TOML value against the field's type; ints are accepted for floats."""
    if typ is bool:
        ok = isinstance(value, bool)
    elif typ is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif typ is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
    elif typ is str:
        ok = isinstance(value, str)
    else:  # tuple[int, ...]
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value
        )
        value = tuple(value) if ok else value
    if not ok:
        raise ConfigError(
            f"config key {name!r}: expected {getattr(typ, '__name__', typ)}, got {value!r}"
        )
    return value


def config_from_dict(data: dict[str, Any], base: DDPGConfig | None = None) -> DDPGConfig:
    """A config from a flat mapping of field names; unknown keys are a ConfigError."""
    base = base or DDPGConfig()
    hints = get_type_hints(DDPGConfig)
    valid = [f.name for f in fields(DDPGConfig)]
    changes = {}
    for key, value in data.items():
        if key not in hints:
            raise ConfigError(f"unknown config key {key!r}; valid keys: {', '.join(valid)}")
        changes[key] = _coerce(key, hints[key], value)
    return dataclasses.replace(base, **changes)


def load_config(path: str | Path, base: DDPGConfig | None = None) -> DDPGConfig:
    """Read a TOML file of config keys (flat, or under a [ddpg] table) over ``base``."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read config: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    if set(data) == {"ddpg"} and isinstance(data["ddpg"], dict):
        data = data["ddpg"]
    try:
        return config_from_dict(data, base)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def config_to_toml(config: DDPGConfig) -> str:
    """The resolved config as TOML text, one key per line, loadable by ``load_config``."""
    lines = ["# resolved ltlsynth DDPG config"]
    for f in fields(config):
        v = getattr(config, f.name)
        if isinstance(v, bool):
            text = "true" if v else "false"
        elif isinstance(v, str):
            text = f'"{v}"'
        elif isinstance(v, tuple):
            text = "[" + ", ".join(str(x) for x in v) + "]"
        else:
            text = repr(v)
        lines.append(f"{f.name} = {text}")
    return "\n".join(lines) + "\n"
