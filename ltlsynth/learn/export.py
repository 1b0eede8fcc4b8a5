"""The deployed policy as a self-contained TorchScript program, for a robot stack with torch alone.

``export_policy`` scripts ``DeployedPolicy`` (``torch.jit.script``) with the run's deployed
weights and the tables it needs, and stores the LDBA (``ldba.hoa``) and the map's geometry
(``map.json``: extent, unit, step length D, label classes) beside it as TorchScript extra files.
Loaded with ``torch.jit.load`` it answers, without ltlsynth:

- ``forward(position, q, frontier)``: position [N, 2] in metres (origin top-left, y along the
  image rows), automaton state q [N] (int64) and, for a mission with several accepting sets,
  the frontier bits [N, f] → (heading [N, 2] as (sin θ, cos θ), ε-choice [N]: 0 = move, k = take
  the k-th ε-edge of q instead);
- ``label_at(position)``: the map's label class under each position (0 = none);
- ``start(position)`` and ``advance(z, position, epsilon)``: the product state z of the automaton
  and its accepting frontier (``ltlsynth.env.product.ProductTables``) after the start's label and
  after each move or jump; ``state_of(z)`` and ``frontier_of(z)`` give forward's q and frontier.

The numbers equal ``GreedyPolicy``'s (tests/test_cli_export.py). No ``from __future__ import
annotations`` here: TorchScript reads the class's attribute annotations as types, not strings.
"""

import io
import json
import math
import warnings
from pathlib import Path

import torch

from ltlsynth.automata.io.files import write_atomic
from ltlsynth.automata.io.hoa import to_hoa
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.maps import UNITS, LabelledMap
from ltlsynth.env.product import ProductTables, build_tables
from ltlsynth.learn.policy import GreedyPolicy

__all__ = ["DeployedPolicy", "export_policy", "geometry", "scripted"]


class DeployedPolicy(torch.nn.Module):
    """Greedy actions and critic-scored ε-choices of a modular (or standard) DDPG policy."""

    actor: list[torch.Tensor]
    critic: list[torch.Tensor]
    num_modules: int
    num_states: int
    num_sets: int
    fourier: int
    one_hot: bool
    margin: float
    num_classes: int
    num_symbols: int
    num_frontiers: int
    initial_z: int

    def __init__(self, policy: GreedyPolicy, lmap: LabelledMap, tables: ProductTables) -> None:
        super().__init__()
        lay = policy.layout
        t = tables
        self.actor = [p.detach().cpu().float().clone() for p in policy.actor]
        self.critic = [p.detach().cpu().float().clone() for p in policy.critic]
        self.num_modules = int(lay.num_modules)
        self.num_states = int(lay.num_states)
        self.num_sets = int(t.num_sets)
        self.fourier = int(lay.fourier)
        self.one_hot = bool(lay.one_hot)
        self.margin = float(policy.epsilon_margin)
        self.num_classes = int(t.num_classes)
        self.num_symbols = int(t.num_symbols)
        self.num_frontiers = int(t.num_frontiers)
        self.initial_z = int(t.initial_z)
        targets = lay.epsilon_options[:, 1:]  # -1 padded; at least one column
        eps = torch.full((lay.num_states, max(targets.shape[1], 1)), -1, dtype=torch.int64)
        eps[:, : targets.shape[1]] = torch.as_tensor(targets)
        self.register_buffer("module_of", torch.as_tensor(lay.module_of, dtype=torch.int64))
        self.register_buffer("sinks", torch.as_tensor(lay.sinks, dtype=torch.bool))
        self.register_buffer("epsilon_targets", eps)
        self.register_buffer("epsilon_counts", (eps >= 0).sum(dim=1))
        self.register_buffer("labels", torch.as_tensor(lmap.labels.astype("int64")))
        self.register_buffer(
            "extent", torch.tensor([lmap.width_m, lmap.height_m], dtype=torch.float64)
        )
        self.register_buffer("next_z", torch.as_tensor(t.next_z, dtype=torch.int64))
        self.register_buffer("q_of_z", torch.as_tensor(t.q_of_z, dtype=torch.int64))
        self.register_buffer("frontier_bits", torch.as_tensor(t.frontier_bits).float())

    def features(self, obs: torch.Tensor, q: torch.Tensor) -> torch.Tensor:
        """The network input of ``ModuleLayout.features``."""
        parts = [obs]
        if self.fourier > 0:
            octaves = math.pi * 2.0 ** torch.arange(self.fourier, dtype=obs.dtype)
            angles = (obs[:, :2, None] * octaves).flatten(-2)
            parts.append(torch.sin(angles))
            parts.append(torch.cos(angles))
        if self.one_hot:
            onehot = torch.nn.functional.one_hot(q.clamp(min=0), self.num_states)
            parts.append(onehot.to(obs.dtype))
        return torch.cat(parts, dim=-1)

    def _mlp(self, params: list[torch.Tensor], m: int, x: torch.Tensor) -> torch.Tensor:
        """Module m's ReLU MLP on rows x [B, in] (baddbmm, as the training code computes it)."""
        last = len(params) - 2
        y = x[None]
        for i in range(0, len(params), 2):
            y = torch.baddbmm(params[i + 1][m : m + 1], y, params[i][m : m + 1])
            if i != last:
                y = torch.relu(y)
        return y[0]

    def _heading(self, m: int, feat: torch.Tensor) -> torch.Tensor:
        return torch.nn.functional.normalize(self._mlp(self.actor, m, feat), dim=-1, eps=1e-6)

    def _act(self, feat: torch.Tensor, states: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Per row: heading μ_s(feat) and value Q_s(feat, μ_s(feat)) of automaton state s."""
        mods = self.module_of[states]
        heading = torch.zeros(feat.shape[0], 2, dtype=feat.dtype)
        value = torch.zeros(feat.shape[0], dtype=feat.dtype)
        for m in range(self.num_modules):
            rows = (mods == m).nonzero().squeeze(1)
            if rows.numel() > 0:
                x = feat[rows]
                a = self._heading(m, x)
                heading[rows] = a
                value[rows] = self._mlp(self.critic, m, torch.cat([x, a], dim=-1)).squeeze(-1)
        return heading, value

    def observe(self, position: torch.Tensor, frontier: torch.Tensor | None) -> torch.Tensor:
        """The observation: (x, y) scaled to [-1, 1] (+ the frontier bits when f > 1)."""
        xy = (position.to(torch.float64) * (2.0 / self.extent) - 1.0).to(torch.float32)
        if self.num_sets > 1:
            if frontier is None:
                raise ValueError("this mission has several accepting sets: pass the frontier")
            return torch.cat([xy, frontier.to(torch.float32)], dim=-1)
        return xy

    def forward(
        self, position: torch.Tensor, q: torch.Tensor, frontier: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """(heading [N, 2], ε-choice [N]) at positions [N, 2] metres in automaton states q [N]."""
        obs = self.observe(position, frontier)
        q = q.to(torch.int64)
        here = torch.where(self.sinks[q], torch.zeros_like(q), q)
        heading, _ = self._act(self.features(obs, here), here)
        choice = torch.zeros_like(q)
        has = self.epsilon_counts[q] > 0
        if bool(has.any()):
            rows = has.nonzero().squeeze(1)
            sub_q = q[rows]
            options = torch.cat([sub_q[:, None], self.epsilon_targets[sub_q]], dim=1)
            scores = torch.full(options.shape, -math.inf, dtype=torch.float64)
            sub_obs = obs[rows]
            for k in range(options.shape[1]):
                s = options[:, k]
                valid = s >= 0
                valid = valid & ~self.sinks[s.clamp(min=0)]
                idx = valid.nonzero().squeeze(1)
                if idx.numel() > 0:
                    states = s[idx]
                    _, v = self._act(self.features(sub_obs[idx], states), states)
                    bonus = self.margin if k > 0 else 0.0
                    scores[idx, k] = v.to(torch.float64) + bonus
            choice[rows] = scores.argmax(dim=1)
        return heading, choice

    @torch.jit.export
    def label_at(self, position: torch.Tensor) -> torch.Tensor:
        """Label class (0 = none) under positions [N, 2] metres (the map's pixel rule)."""
        rows, cols = self.labels.shape[0], self.labels.shape[1]
        p = position.to(torch.float64)
        col = torch.floor(p[:, 0] * (cols / self.extent[0])).clamp(0, cols - 1).to(torch.int64)
        row = torch.floor(p[:, 1] * (rows / self.extent[1])).clamp(0, rows - 1).to(torch.int64)
        return self.labels[row, col]

    @torch.jit.export
    def start(self, position: torch.Tensor) -> torch.Tensor:
        """Product state z at start positions [N, 2]: the automaton has read the start label."""
        z0 = torch.full((position.shape[0],), self.initial_z, dtype=torch.int64)
        return self.next_z[z0 * self.num_symbols + self.label_at(position)]

    @torch.jit.export
    def advance(
        self, z: torch.Tensor, position: torch.Tensor, epsilon: torch.Tensor
    ) -> torch.Tensor:
        """Product state after a move to positions [N, 2] (epsilon 0) or the ε-jump epsilon = k."""
        jump = (self.num_classes - 1 + epsilon).to(torch.int64)
        sym = torch.where(epsilon > 0, jump, self.label_at(position))
        return self.next_z[z * self.num_symbols + sym]

    @torch.jit.export
    def state_of(self, z: torch.Tensor) -> torch.Tensor:
        """Automaton state q of product states z (forward's q)."""
        return self.q_of_z[z]

    @torch.jit.export
    def frontier_of(self, z: torch.Tensor) -> torch.Tensor:
        """Frontier bits of product states z (forward's frontier)."""
        return self.frontier_bits[z]


def scripted(policy: GreedyPolicy, lmap: LabelledMap, ldba: LDBA) -> torch.jit.ScriptModule:
    """``DeployedPolicy`` of ``policy`` on ``lmap`` for ``ldba``, compiled by torch.jit.script."""
    tables = build_tables(ldba, lmap.classes)
    with warnings.catch_warnings():  # torch 2.13 deprecates TorchScript; robot stacks load it
        warnings.simplefilter("ignore", DeprecationWarning)
        return torch.jit.script(DeployedPolicy(policy, lmap, tables))


def geometry(lmap: LabelledMap) -> dict[str, object]:
    """map.json: what a robot stack needs of the map besides the label grid (a buffer)."""
    return {
        "width_m": lmap.width_m,
        "height_m": lmap.height_m,
        "unit": lmap.unit,
        "unit_m": UNITS[lmap.unit],
        "step_length_m": lmap.step_length_m,
        "max_steps": lmap.max_steps,
        "label_classes": [lmap.class_name(k) for k in range(len(lmap.classes))],
        "label_grid": list(lmap.labels.shape),
        "position": "metres, origin top-left, y along the image rows",
        "heading": "(sin θ, cos θ), θ from +x towards +y",
    }


def export_policy(policy: GreedyPolicy, lmap: LabelledMap, ldba: LDBA, path: str | Path) -> Path:
    """Write the TorchScript program with ldba.hoa and map.json as extra files, atomically."""
    module = scripted(policy, lmap, ldba)
    extra = {
        "ldba.hoa": to_hoa(ldba),
        "map.json": json.dumps(geometry(lmap), indent=2, sort_keys=True) + "\n",
    }
    buf = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.jit.save(module, buf, _extra_files=extra)
    write_atomic(path, buf.getvalue())
    return Path(path)
