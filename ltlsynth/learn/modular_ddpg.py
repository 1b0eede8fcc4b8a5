"""Modular DDPG (paper, Algorithm 1) over a batched product environment — read top to bottom.

One iteration: every rover acts with the module of its automaton state q (μ_q(s) + 𝔑_q, or a
random heading while that module has no data yet), the environment steps all rovers, each
transition ((s, q), a, r, (s', q')) joins the rover's open segment and ends up in R_q (success or
failure split, appendix C), and then every module whose buffers hold ``learning_starts`` samples
takes ``gradient_steps`` DDPG steps — all modules in ONE batched forward/backward pass:

    y      = r + γ · (1 − terminal) · V'_{q'}(s')        V'_{q'}(s') = Q'_{q'}(s', μ'_{q'}(s'))
    L_q    = mean_B (y − Q_q(s, a))²                      (critic, Alg. 1 line 14)
    U_q    = mean_B Q_q(s, μ_q(s))                        (actor, line 15, maximised)
    θ'     ← τθ + (1 − τ)θ'                               (line 18)

The target reads the NEXT automaton state's target module; sinks have no module and value 0;
a time-out is not terminal (the future is bootstrapped). Where q' has ε-edges, V'_{q'} is the best
of staying and jumping (the agent chooses). ε-edges are chosen critic-scored: at a state with
ε-edges the rover compares V_q(s) = Q_q(s, μ_q(s)) for staying with V_j(s) for each ε-target j and
takes the best, a jump winning within ``epsilon_margin``; the unguided explorers (every rover,
without explorers) take a uniformly random choice with probability ``epsilon_explore`` (a random
jump on every tenth step would end almost every long walk to the jump's place); while a
candidate module has no data yet the rover stays unless that random draw says otherwise. A jump
moves no rover and is not stored (it has no continuous action).

Stochastic Weight Averaging (appendix B): once a training module's segments have reached the next
automaton state ``swa_after`` times in a row (by labelled moves: ε-jumps, always possible, do not
count; nor do explorers), its actor and critic weights are averaged every ``swa_every`` gradient
steps from then on; the deployed policy uses the average. With ``swa_restart``, a module's
average starts again from its live weights when a module its critic targets read begins
averaging: before that, its targets were the values of an untrained successor. An episode ends
at the environment's success flag (K accepting cycles and the dwell), bootstrapped like a
time-out. ``--algo standard`` is the same code with one module fed (s, one-hot q).

Where the recipe departs from the paper (``PRESETS["paper"]`` undoes it; docs/results.md
measures each): ``n_step`` targets computed inside each rover's segment when it is flushed
(``replay.n_step``); ``exploring_starts`` (explorers restart every episode in their own live
automaton state, anywhere on the map, left out of the success rates); ``guide_share`` (some
explorers act by the map's planner, ``ltlsynth.env.guide``, so every module's success buffer
fills from the first minute); ``fourier_features`` (a sinusoidal encoding of the position,
``ModuleLayout.features``); ``reward_scale`` (values stay in [−1, 1] at γ close to 1); TD3's
delayed actor (``policy_frequency``); and the greedy checks' choice of the deployed weights
(``ltlsynth.learn.checks``).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.guide import Guide
from ltlsynth.errors import ConfigError, TrainingError
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.ensemble import ActorCriticEnsemble, Params, critic_value
from ltlsynth.learn.env_interface import TrainingEnv
from ltlsynth.learn.noise import make_noise
from ltlsynth.learn.policy import GreedyPolicy, ModuleLayout, grouped_apply
from ltlsynth.learn.replay import FAILURE, SUCCESS, Batch, ModuleReplay, SegmentStager

__all__ = ["RECENT", "Budget", "ModularDDPG", "critic_target", "resolve_device"]

RECENT = 100
"""Episodes in the rolling success-rate window (the progress bar's 'last 100 episodes')."""


def resolve_device(name: str) -> torch.device:
    """'auto' → CUDA when available, else CPU; 'cuda' without CUDA is a ConfigError."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise ConfigError("--device cuda: this torch build sees no CUDA device")
    return torch.device(name)


@dataclass(frozen=True)
class Budget:
    """When training stops: the first of total episodes, total rover-steps, or wall seconds."""

    episodes: int | None = None
    steps: int | None = None
    seconds: float | None = None


def critic_target(
    model: ActorCriticEnsemble,
    layout: ModuleLayout,
    idx: torch.Tensor,
    batch: Batch,
    gamma: float,
    bounds: tuple[float, float] | None = None,
) -> torch.Tensor:
    """y = r + γ^k·(1 − terminal)·V'_{q'}(s') for a batch of modules idx, shaped [M', B]
    (k = ``batch.steps``: 1, or the length of an n-step transition).

    V'_{q'} uses the target actor and critic of q''s module (max over staying and q''s
    ε-targets); 0 when q' is a sink (no module). K = slots per module: one batched pass over
    the M'·K (module, slot) pairs. ``bounds`` = (lo, hi) clips y into the range every true
    value lies in (``clip_targets``).
    """
    slots = torch.as_tensor(layout.slots, device=idx.device)[idx]  # [M', K]
    valid_tab = torch.as_tensor(layout.slot_valid, device=idx.device)
    valid = valid_tab[idx[:, None], batch.next_q]  # [M', B, K]
    module_of = torch.as_tensor(layout.module_of, device=idx.device)
    m, k = slots.shape
    b = batch.next_q.shape[1]
    obs = batch.next_obs.repeat_interleave(k, dim=0)  # [M'·K, B, obs]: module-major, slot-minor
    feat = layout.features(obs, slots.reshape(-1, 1).expand(m * k, b))
    mods = module_of[slots.reshape(-1)]
    a = model.policy(model.take("actor_target", mods), feat)
    v = model.value(model.take("critic_target", mods), feat, a).view(m, k, b).transpose(1, 2)
    v = v.masked_fill(~valid, -math.inf).amax(dim=-1)
    v = torch.where(valid.any(dim=-1), v, torch.zeros_like(v))
    y = batch.reward + gamma**batch.steps * (1.0 - batch.terminal) * v
    return y if bounds is None else y.clamp(*bounds)


class ModularDDPG:
    """The learner: ensemble, buffers, noise, counters; ``iterate()`` is one batched env step."""

    def __init__(self, env: TrainingEnv, ldba: LDBA, config: DDPGConfig) -> None:
        if min(config.fourier_features, config.gamma, config.reward_scale) < 0:  # automatic
            lm = env.map
            config = config.resolved(max(lm.width_m, lm.height_m), lm.step_length_m, env.max_steps)
        self.env, self.ldba, self.cfg = env, ldba, config
        torch.set_num_threads(config.threads)
        self.device = resolve_device(config.device)
        self.layout = lay = ModuleLayout.from_ldba(ldba, config.algo, config.fourier_features)
        n, m = env.num_envs, lay.num_modules
        self.learning_starts = config.learning_starts_for(int((~lay.sinks).sum()))
        self.rng = np.random.default_rng(config.seed)
        gen = torch.Generator().manual_seed(config.seed)
        self.model = ActorCriticEnsemble(
            m,
            lay.feature_dim(env.obs_dim),
            env.action_dim,
            config.hidden,
            actor_lr=config.actor_lr,
            critic_lr=config.critic_lr,
            generator=gen,
            device=self.device,
        )
        self.replay = ModuleReplay(
            m,
            config.buffer_size,
            env.obs_dim,
            env.action_dim,
            split=config.split_buffers,
            success_fraction=config.success_fraction,
            split_min=config.split_min,
        )
        self.stager = SegmentStager(
            n, env.obs_dim, env.action_dim, n=config.n_step, gamma=config.gamma
        )
        self.noise = make_noise(
            config.noise,
            n,
            m,
            env.action_dim,
            config.noise_sigma,
            config.ou_theta,
            config.ou_dt,
            config.heading_drift,
        )
        self.streak = np.zeros(m, np.int64)  # consecutive successful segments per module (SWA)
        self.iterations = self.env_steps = self.episodes = self.grad_steps = 0
        self.sample_updates = 0
        self.ep_return = np.zeros(n, np.float64)
        self.ep_depth = np.zeros(n, np.int64)
        self.explorer_state = np.full(n, -1, np.int64)  # the explorers' automaton states
        explorers = round(config.exploring_starts * n)
        if explorers:
            states = env.exploring_states
            self.explorer_state[n - explorers :] = states[np.arange(explorers) % states.size]
        self.explored = self.explorer_state >= 0  # explorers' episodes are not in the rates
        self.guided = np.zeros(n, bool)  # explorers that act by the map's planner
        self.guide: Guide | None = None
        if config.guide_share > 0 and explorers:
            ex = np.flatnonzero(self.explored)  # round robin over states: guides in each
            self.guided[ex[: round(config.guide_share * ex.size)]] = True
            self.guide = Guide(env.tables, env.map)
        wide = config.explorer_noise_sigma / config.noise_sigma if config.noise_sigma else 1.0
        self.noise_scale = np.where(self.explored & (wide > 0), wide, 1.0).astype(np.float32)
        self.target_bounds = None
        if config.clip_targets:  # |returns| of eq. 6 rewards are bounded by max|r| / (1 − γ)
            horizon = 1.0 / (1.0 - config.gamma) if config.gamma < 1 else math.inf
            scale = config.reward_scale
            r_neg, r_pos = env.reward_range
            self.target_bounds = (scale * r_neg * horizon, scale * r_pos * horizon)
        self.recent: deque[tuple[int, int, int, float, int]] = deque(maxlen=RECENT)
        self.loss_sum = torch.zeros(2, m, dtype=torch.float64, device=self.device)
        self.loss_count = torch.zeros(2, m, dtype=torch.float64, device=self.device)
        self.obs, self.q = env.reset(seed=config.seed)
        if explorers:
            self.obs, self.q = env.reset_done(self.explored, self.explorer_state)
        self.ep_depth[:] = lay.depth[self.q]

    # ----- acting -----------------------------------------------------------------------------
    def ready(self) -> np.ndarray:
        """Modules whose buffers hold enough data to train (appendix A), bool [M]."""
        return self.replay.sizes() >= self.learning_starts

    def policy(self, *, swa: bool = False) -> GreedyPolicy:
        """Greedy policy with the live weights (or the deployed SWA averages)."""
        model = self.model
        if swa:
            return GreedyPolicy(
                self.layout, model.policy_params(), model.deployed_critic(), self.cfg.epsilon_margin
            )
        return GreedyPolicy(self.layout, model.actor, model.critic, self.cfg.epsilon_margin)

    @torch.no_grad()
    def explore_actions(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray:
        """a = μ_q(s) + 𝔑_q (Alg. 1 line 9), renormalised; while q has no data yet, the noise alone
        (for OU a temporally correlated random heading: wider coverage than a fresh one per step).
        """
        lay = self.layout
        mods = lay.module_of[q]
        feat = lay.features(
            torch.as_tensor(obs, device=self.device), torch.as_tensor(q, device=self.device)
        )
        mu = grouped_apply(
            lambda x, i: self.model.policy(self.model.take("actor", i), x), feat, mods
        )
        noise = self.noise.sample(mods, self.rng) * self.noise_scale[:, None]
        act = np.where(self.ready()[mods][:, None], mu.cpu().numpy() + noise, noise)
        norm = np.linalg.norm(act, axis=1, keepdims=True)
        tiny = norm[:, 0] < 1e-6
        if tiny.any():  # a zero vector has no heading: draw one uniformly
            theta = self.rng.uniform(0.0, 2 * np.pi, int(tiny.sum()))
            act[tiny] = np.stack([np.sin(theta), np.cos(theta)], axis=1)
            norm[tiny] = 1.0
        return (act / norm).astype(np.float32)

    def guided_actions(
        self, action: np.ndarray, eps: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The guided explorers' rows replaced by the map planner's heading and ε-choice."""
        assert self.guide is not None
        g = self.guided
        heading, jump = self.guide.act(self.env.positions[g], self.env.product_state[g], self.rng)
        action = action.copy()
        action[g] = heading
        if eps is None and not jump.any():
            return action, None
        eps = np.zeros(len(action), np.int64) if eps is None else eps.copy()
        eps[g] = jump
        return action, eps

    def epsilon_choices(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray | None:
        """Critic-scored ε-edge choices with exploration (see the module docstring)."""
        lay = self.layout
        options = lay.epsilon_options  # [S, 1 + W], -1 padded
        if not (options[np.unique(q), 1:] >= 0).any():
            return None
        live = (options >= 0) & ~lay.sinks[options]
        ready = self.ready()[lay.module_of[options]]
        cold_state = (live & ~ready).any(axis=1)  # a candidate module of the state has no data
        cold = cold_state[q]
        who = self.explored & ~self.guided if self.explored.any() else np.ones(len(q), bool)
        explore = self.cfg.epsilon_explore * who
        return self.policy().epsilon_choices(obs, q, self.rng, explore, cold)

    # ----- one iteration of Algorithm 1, for all rovers --------------------------------------
    def iterate(self) -> None:
        """Act, step the env, store transitions, end episodes, then train all ready modules."""
        env, lay, cfg = self.env, self.layout, self.cfg
        obs, q = self.obs, self.q
        mods = lay.module_of[q]
        action = self.explore_actions(obs, q)
        eps = self.epsilon_choices(obs, q)
        if self.guide is not None:
            action, eps = self.guided_actions(action, eps)
        st = env.step(action, eps)
        moved = np.ones(len(q), bool) if eps is None else eps == 0
        # the env's rule: K accepting cycles, then success_dwell steps. An unguided explorer
        # runs on, gathering data where it is; a guided one has shown a whole path and restarts
        succeeded = st.success & ~self.explored
        finished = st.success & (~self.explored | self.guided)
        terminal = st.terminated  # only the sink zeroes the future; time-outs bootstrap
        reward = st.reward * np.float32(cfg.reward_scale)
        rovers = np.flatnonzero(moved)
        self.stager.push(
            rovers,
            obs=obs[rovers],
            q=q[rovers],
            action=action[rovers],
            reward=reward[rovers],
            next_obs=st.obs[rovers],
            next_q=st.q[rovers],
            terminal=terminal[rovers].astype(np.float32),
        )
        done = st.terminated | st.truncated | finished
        ready = self.ready()
        for r in np.flatnonzero((st.q != q) | done):
            progressed = (st.q[r] != q[r] and not lay.sinks[st.q[r]]) or bool(
                done[r] and st.success[r]
            )
            self.stager.flush(int(r), SUCCESS if progressed else FAILURE, int(mods[r]), self.replay)
            m = int(mods[r])
            if not ready[m] or not moved[r] or self.explored[r]:
                continue  # the SWA streak counts the trained policy's labelled moves only
            self.streak[m] = self.streak[m] + 1 if progressed else 0
            if cfg.swa and self.streak[m] >= cfg.swa_after and self.model.swa_count[m] == 0:
                self.start_swa(m)
        self.ep_return += st.reward
        self.ep_depth = np.maximum(self.ep_depth, lay.depth[st.q])
        for r in np.flatnonzero(done & ~self.explored):
            outcome = (
                int(succeeded[r]),
                int(st.terminated[r]),
                int(~succeeded[r] & ~st.terminated[r]),
            )
            self.recent.append((*outcome, float(self.ep_return[r]), int(self.ep_depth[r])))
        self.episodes += int(done.sum())
        self.env_steps += len(q)
        self.iterations += 1
        self.ep_return[done] = 0.0
        self.noise.reset(done)
        if done.any():
            starts = np.where(done, self.explorer_state, -1) if self.explored.any() else None
            self.obs, self.q = env.reset_done(done, starts)
            self.ep_depth[done] = lay.depth[self.q[done]]
        else:
            self.obs, self.q = st.obs, st.q
        for _ in range(cfg.gradient_steps):
            self.train_step()

    def focus_explorers(self, failures: dict[int, np.ndarray], radius_m: float) -> None:
        """After a greedy check: a share (``explore_failures``) of each state's exploring starts
        goes where the check's live policy failed in that state (reverse curricula)."""
        if self.cfg.explore_failures:
            self.env.focus_exploring(failures, self.cfg.explore_failures, radius_m)

    def start_swa(self, m: int) -> None:
        """Begin module m's weight average (appendix B); with ``swa_restart`` also restart the
        averages of the active modules whose critic targets read module m's values."""
        modules = [m]
        if self.cfg.swa_restart:
            counts = self.model.swa_count.cpu().numpy()
            modules += [p for p in self.layout.upstream_of(m) if counts[p] > 0]
        self.model.swa_start(torch.tensor(modules, device=self.device))

    # ----- one gradient step of every ready module at once -----------------------------------
    def train_step(self) -> None:
        """Sample B transitions per ready module and update them all in one pass."""
        active = np.flatnonzero(self.ready())
        if active.size == 0:
            return
        idx = torch.as_tensor(active, device=self.device)
        batch = self.replay.sample(active, self.cfg.batch_size, self.rng, self.device)
        self.update(idx, batch)

    def update(self, idx: torch.Tensor, batch: Batch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """One DDPG step for modules idx; returns per-module (critic loss, actor loss)."""
        model, lay, cfg = self.model, self.layout, self.cfg
        full = None if idx.numel() == model.num_modules else idx
        with torch.no_grad():
            y = critic_target(model, lay, idx, batch, cfg.gamma, self.target_bounds)
        feat = lay.features(batch.obs, batch.q)
        critic = _leaves(model.critic, full)
        critic_loss = ((critic_value(critic, feat, batch.action) - y) ** 2).mean(dim=1)  # [M']
        self._check_finite(critic_loss, idx, "critic")
        grads = torch.autograd.grad(critic_loss.sum(), critic)
        model.critic_opt.step(grads, full)
        self.grad_steps += 1
        self.sample_updates += idx.numel() * cfg.batch_size
        self.loss_sum[0, idx] += critic_loss.detach().double()
        self.loss_count[0, idx] += 1
        actor_loss = None
        if self.grad_steps % cfg.policy_frequency == 0:
            actor = _leaves(model.actor, full)
            q_now = critic_value(model.take("critic", full), feat, model.policy(actor, feat))
            actor_loss = -q_now.mean(dim=1)
            self._check_finite(actor_loss, idx, "actor")
            grads = torch.autograd.grad(actor_loss.sum(), actor)
            model.actor_opt.step(grads, full)
            model.soft_update(cfg.tau, full)
            self.loss_sum[1, idx] += actor_loss.detach().double()
            self.loss_count[1, idx] += 1
        if cfg.swa and self.grad_steps % cfg.swa_every == 0:
            model.swa_collect(idx)
        return critic_loss.detach(), None if actor_loss is None else actor_loss.detach()

    def _check_finite(self, loss: torch.Tensor, idx: torch.Tensor, what: str) -> None:
        """TrainingError naming the automaton state whose module's loss is not finite."""
        bad = ~torch.isfinite(loss)
        if bool(bad.any()):
            module = int(idx[bad.nonzero()[0, 0]])
            names = self.layout.module_names()
            value = float(loss.detach()[bad][0])
            raise TrainingError(
                f"the {what} loss of module {names[module]} (automaton state "
                f"{names[module].lstrip('q')}) diverged to {value} at gradient step "
                f"{self.grad_steps}"
            )

    # ----- metrics ----------------------------------------------------------------------------
    def metrics(self) -> dict[str, float]:
        """Counters, rolling rates over the last 100 episodes, and mean losses since last call."""
        rec = np.array(self.recent, dtype=np.float64).reshape(-1, 5)
        n = max(len(rec), 1)
        row: dict[str, float] = {
            "iteration": self.iterations,
            "env_steps": self.env_steps,
            "episodes": self.episodes,
            "grad_steps": self.grad_steps,
            "sample_updates": self.sample_updates,
            "success_rate": rec[:, 0].sum() / n,
            "fail_rate": rec[:, 1].sum() / n,
            "timeout_rate": rec[:, 2].sum() / n,
            "mean_return": rec[:, 3].mean() if len(rec) else 0.0,
            "furthest_depth": rec[:, 4].max() if len(rec) else 0.0,
            "ready_modules": int(self.ready().sum()),
            "swa_modules": int((self.model.swa_count > 0).sum()),
        }
        mean = (self.loss_sum / self.loss_count.clamp(min=1)).cpu().numpy()
        for m, name in enumerate(self.layout.module_names()):
            row[f"critic_loss_{name}"] = float(mean[0, m])
            row[f"actor_loss_{name}"] = float(mean[1, m])
        self.loss_sum.zero_()
        self.loss_count.zero_()
        return row

    def furthest_state(self) -> int:
        """The deepest automaton state (BFS from q0) reached in the last 100 episodes."""
        if not self.recent:
            return int(self.ldba.initial)
        d = max(r[4] for r in self.recent)
        live = np.flatnonzero((self.layout.depth == d) & ~self.layout.sinks)
        return int(live[0]) if live.size else int(np.flatnonzero(self.layout.depth == d)[0])

    def done(self, budget: Budget, started: float) -> bool:
        """Whether the budget is spent (episodes and steps are totals over resumes)."""
        return (
            (budget.episodes is not None and self.episodes >= budget.episodes)
            or (budget.steps is not None and self.env_steps >= budget.steps)
            or (budget.seconds is not None and time.monotonic() - started >= budget.seconds)
        )

    # ----- checkpoint state -------------------------------------------------------------------
    def state(self) -> dict[str, Any]:
        """Everything needed to continue bit-for-bit, as data (the env's state is separate)."""
        return {
            "model": self.model.state(),
            "replay": self.replay.state(),
            "stager": self.stager.state(),
            "noise": self.noise.state.copy(),
            "rng": self.rng.bit_generator.state,
            "torch_rng": torch.get_rng_state(),
            "streak": self.streak.copy(),
            "counters": (
                self.iterations,
                self.env_steps,
                self.episodes,
                self.grad_steps,
                self.sample_updates,
            ),
            "ep_return": self.ep_return.copy(),
            "ep_depth": self.ep_depth.copy(),
            "recent": list(self.recent),
            "loss_sum": self.loss_sum.clone(),
            "loss_count": self.loss_count.clone(),
            "obs": self.obs.copy(),
            "q": self.q.copy(),
        }

    def load(self, state: dict[str, Any]) -> None:
        """Restore from ``state()`` (the env is restored separately)."""
        self.model.load(state["model"])
        self.replay.load(state["replay"])
        self.stager.load(state["stager"])
        self.noise.state[...] = state["noise"]
        self.rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        self.streak[...] = state["streak"]
        (
            self.iterations,
            self.env_steps,
            self.episodes,
            self.grad_steps,
            self.sample_updates,
        ) = state["counters"]
        self.ep_return[...] = state["ep_return"]
        self.ep_depth[...] = state["ep_depth"]
        self.recent = deque((tuple(r) for r in state["recent"]), maxlen=RECENT)  # type: ignore[misc]
        self.loss_sum.copy_(state["loss_sum"])
        self.loss_count.copy_(state["loss_count"])
        self.obs, self.q = state["obs"], state["q"]


def _leaves(params: Params, idx: torch.Tensor | None) -> list[torch.Tensor]:
    """Gradient leaves for the modules idx: their slices (or views of all weights)."""
    if idx is None:
        return [p.detach().requires_grad_() for p in params]
    return [p.index_select(0, idx).requires_grad_() for p in params]
