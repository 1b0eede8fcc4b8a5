"""Which module serves each automaton state, and acting with the ensemble (training and greedy).

``ModuleLayout`` is derived from the LDBA alone. Modular DDPG (Alg. 1) has one module per
non-sink automaton state and feeds it the observation s; the standard baseline has one module fed
(s, one-hot q). Sinks have no module: their value is 0 (the episode ends there anyway).

The critic target reads the *next* automaton state's module. Transitions stored in R_m land in a
small set of automaton states (m's labelled successors), so for each module m the layout lists
the K automaton states ``slots[m]`` whose target values a sample of m may need, and
``slot_valid[m, q', k]`` says whether slot k is an option at next state q': q' itself, and the
targets of q''s ε-edges (the agent may jump, so V(s', q') is the best of staying and jumping).
The target is then one batched pass over every (active module, slot) pair instead of a loop
over modules.
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.learn.ensemble import Params, critic_value, mlp_forward, normalise_heading

__all__ = ["GreedyPolicy", "ModuleLayout", "grouped_apply"]


@dataclass(frozen=True)
class ModuleLayout:
    """Module per automaton state (-1 for sinks), the input features and critic-target slots."""

    num_states: int
    num_modules: int
    module_of: np.ndarray  # int64 [S]
    one_hot: bool
    slots: np.ndarray  # int64 [M, K]: automaton states evaluated for module m's targets
    slot_valid: np.ndarray  # bool [M, S, K]
    epsilon_targets: tuple[tuple[int, ...], ...]
    depth: np.ndarray  # int64 [S]: BFS distance from q0 (labelled and ε-edges)
    sinks: np.ndarray  # bool [S]
    fourier: int = 0  # octaves of the sinusoidal position encoding (0 = raw (x, y))

    @classmethod
    def from_ldba(cls, ldba: LDBA, algo: str, fourier: int = 0) -> ModuleLayout:
        """The layout of ``algo`` ("modular" or "standard") for this LDBA; ``fourier`` octaves
        of position encoding in the network input (``DDPGConfig.fourier_features``)."""
        n = ldba.num_states
        sinks = np.zeros(n, bool)
        sinks[list(ldba.sinks)] = True
        live = [q for q in range(n) if not sinks[q]]
        module_of = np.full(n, -1, np.int64)
        if algo == "standard":
            module_of[live] = 0
        else:
            module_of[live] = np.arange(len(live))
        num_modules = 1 if algo == "standard" else len(live)
        eps = tuple(tuple(ldba.epsilon_targets(q)) for q in range(n))
        moves = tuple(ldba.targets(q) for q in range(n))

        def options(q: int) -> list[int]:
            return [] if sinks[q] else [q, *(t for t in eps[q] if not sinks[t])]

        slot_lists: list[list[int]] = []
        for m in range(num_modules):
            states = live if algo == "standard" else [live[m]]
            succ = sorted({s for q in states for s in moves[q]})
            slot_lists.append(sorted({j for s in succ for j in options(s)}))
        k_max = max(1, max((len(s) for s in slot_lists), default=1))
        slots = np.zeros((num_modules, k_max), np.int64)
        slot_valid = np.zeros((num_modules, n, k_max), bool)
        for m, lst in enumerate(slot_lists):
            padded = lst + [lst[0] if lst else live[0]] * (k_max - len(lst))
            slots[m] = padded
            for q2 in range(n):
                opts = set(options(q2))
                for k, j in enumerate(lst):
                    slot_valid[m, q2, k] = j in opts
        depth = np.full(n, -1, np.int64)
        depth[ldba.initial] = 0
        frontier = deque([ldba.initial])
        while frontier:
            q = frontier.popleft()
            for nxt in {*moves[q], *eps[q]}:
                if depth[nxt] < 0:
                    depth[nxt] = depth[q] + 1
                    frontier.append(nxt)
        return cls(
            n,
            num_modules,
            module_of,
            algo == "standard",
            slots,
            slot_valid,
            eps,
            depth,
            sinks,
            fourier,
        )

    @functools.cached_property
    def epsilon_options(self) -> np.ndarray:
        """int64 [S, 1 + W]: each state's options, itself then its ε-targets, padded with -1
        (W = the most ε-edges of any state)."""
        width = max((len(e) for e in self.epsilon_targets), default=0)
        table = np.full((self.num_states, 1 + width), -1, np.int64)
        for q, targets in enumerate(self.epsilon_targets):
            table[q, : 1 + len(targets)] = (q, *targets)
        return table

    def features(self, obs: torch.Tensor, q: torch.Tensor) -> torch.Tensor:
        """Network input: s (modular), or (s, one-hot q) for the standard baseline; with
        ``fourier`` = K > 0, s is followed by sin and cos of 2^k·π·(x, y), k < K (Tancik et al.,
        2020: an MLP on raw low-dimensional coordinates cannot fit features a few km wide)."""
        parts = [obs]
        if self.fourier:
            octaves = torch.pi * 2.0 ** torch.arange(self.fourier, device=obs.device)
            angles = (obs[..., :2, None] * octaves.to(obs.dtype)).flatten(-2)
            parts += [torch.sin(angles), torch.cos(angles)]
        if self.one_hot:
            onehot = torch.nn.functional.one_hot(q.clamp(min=0), self.num_states).to(obs.dtype)
            parts.append(onehot)
        return parts[0] if len(parts) == 1 else torch.cat(parts, dim=-1)

    def feature_dim(self, obs_dim: int) -> int:
        """Length of the network input."""
        return obs_dim + 4 * self.fourier + (self.num_states if self.one_hot else 0)

    def upstream_of(self, m: int) -> list[int]:
        """The other modules whose critic targets read module m's values (its predecessors)."""
        return [
            p
            for p in range(self.num_modules)
            if p != m and m in {int(self.module_of[q]) for q in self.slots[p]}
        ]

    def module_names(self) -> list[str]:
        """A name per module for metrics: the automaton state it serves ("all" for standard)."""
        if self.one_hot:
            return ["all"]
        return [f"q{q}" for q in range(self.num_states) if self.module_of[q] >= 0]


def grouped_apply(
    fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor],
    rows: torch.Tensor,
    modules: np.ndarray,
) -> torch.Tensor:
    """Apply per-module ``fn(x [U, C, F], module_ids [U]) -> [U, C, out]`` to rows [N, F] whose
    module is ``modules[i]``: rows are grouped (padded) by module, one batched call in all."""
    uniq, inv = np.unique(modules, return_inverse=True)
    counts = np.bincount(inv, minlength=len(uniq))
    order = np.argsort(inv, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos = np.empty(len(modules), np.int64)
    pos[order] = np.arange(len(modules)) - starts[inv[order]]
    device = rows.device
    pad = rows.new_zeros((len(uniq), int(counts.max()), rows.shape[-1]))
    inv_t, pos_t = torch.as_tensor(inv, device=device), torch.as_tensor(pos, device=device)
    pad[inv_t, pos_t] = rows
    out = fn(pad, torch.as_tensor(uniq, device=device))
    return out[inv_t, pos_t]


class GreedyPolicy:
    """The deployed policy: actor per module, critic-scored ε-choices, no noise."""

    def __init__(
        self, layout: ModuleLayout, actor: Params, critic: Params, epsilon_margin: float = 0.0
    ) -> None:
        self.layout, self.actor, self.critic = layout, actor, critic
        self.epsilon_margin = epsilon_margin  # DDPGConfig.epsilon_margin
        self.device = actor[0].device

    def _take(self, params: Params, idx: torch.Tensor) -> Params:
        return [p.index_select(0, idx) for p in params]

    @torch.no_grad()
    def actions(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray:
        """μ_q(s) for every rover (float32 [N, 2], on the unit circle)."""
        lay = self.layout
        q = np.where(lay.sinks[q], 0, q)
        obs_t = torch.as_tensor(obs, device=self.device)
        feat = lay.features(obs_t, torch.as_tensor(q, device=self.device))

        def fn(x: torch.Tensor, mods: torch.Tensor) -> torch.Tensor:
            return normalise_heading(mlp_forward(self._take(self.actor, mods), x))

        return grouped_apply(fn, feat, lay.module_of[q]).cpu().numpy()

    @torch.no_grad()
    def state_values(self, obs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Q_j(s, μ_j(s)) for rows (obs[i], automaton state states[i]) — the score of being in j."""
        lay = self.layout
        obs_t = torch.as_tensor(obs, device=self.device)
        feat = lay.features(obs_t, torch.as_tensor(states, device=self.device))

        def fn(x: torch.Tensor, mods: torch.Tensor) -> torch.Tensor:
            a = normalise_heading(mlp_forward(self._take(self.actor, mods), x))
            return critic_value(self._take(self.critic, mods), x, a).unsqueeze(-1)

        return grouped_apply(fn, feat, lay.module_of[states]).squeeze(-1).cpu().numpy()

    def epsilon_choices(
        self,
        obs: np.ndarray,
        q: np.ndarray,
        rng: np.random.Generator | None = None,
        explore: float | np.ndarray = 0.0,
        forced_stay: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """Per rover: 0 = move, k ≥ 1 = take the k-th ε-edge of its state (env.step's epsilon).

        Critic-scored: the rover jumps to ε-target j when V_j(s) = Q_j(s, μ_j(s)) comes within
        ``epsilon_margin`` of staying, V_q(s), or beats it; with probability ``explore`` (one
        for all, or one per rover) a uniformly random option instead. Where ``forced_stay`` is
        true (modules still without data) the rover stays, except for the random ``explore``
        draws. None when no rover is at a state with ε-edges.
        """
        table = self.layout.epsilon_options
        counts = (table[q, 1:] >= 0).sum(axis=1)
        has = counts > 0
        if not has.any():
            return None
        rovers = np.flatnonzero(has)
        options = table[q[rovers]]  # [R, 1 + W]
        ok = options >= 0
        ok[ok] = ~self.layout.sinks[options[ok]]
        row, k = np.nonzero(ok)
        values = self.state_values(obs[rovers[row]], options[row, k])
        scores = np.full(options.shape, -np.inf, np.float32)
        scores[row, k] = values + np.where(k > 0, self.epsilon_margin, 0.0).astype(np.float32)
        choice = np.zeros(len(q), np.int64)
        choice[rovers] = scores.argmax(axis=1)  # the first best: a jump wins near-ties by margin
        if forced_stay is not None:
            choice[forced_stay] = 0
        if rng is not None and np.any(np.asarray(explore) > 0):
            draw = rng.random(len(q)) < explore
            rand = (rng.random(len(q)) * (counts + 1)).astype(np.int64)
            choice = np.where(has & draw, rand, choice)
        return np.where(has, choice, 0)
