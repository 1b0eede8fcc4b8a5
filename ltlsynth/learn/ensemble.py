"""All per-automaton-state actors and critics as ONE batched ensemble of weights.

Module m's layer i is the slice ``W_i[m]`` of a tensor shaped ``[M, in, out]`` (bias
``[M, 1, out]``); a forward pass over the modules ``idx`` is ``torch.baddbmm`` on the gathered
slices, so every module with data is updated in one forward/backward pass — no Python loop over
modules. ``BatchedAdam`` keeps Adam's moments per element and its step count per module, so
one update of the stacked tensors with the loss ``Σ_m mean-loss_m`` equals running torch's
Adam on each module separately (tested in ``tests/test_learn_units.py``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F

__all__ = [
    "ActorCriticEnsemble",
    "BatchedAdam",
    "Params",
    "init_mlp",
    "mlp_forward",
    "critic_value",
    "normalise_heading",
]

Params = list[torch.Tensor]
"""[W_1, b_1, W_2, b_2, ...] with W_i shaped [M, in, out] and b_i shaped [M, 1, out]."""


def init_mlp(
    num_modules: int,
    sizes: Sequence[int],
    generator: torch.Generator,
    device: torch.device,
) -> Params:
    """Stacked MLP weights initialised as ``torch.nn.Linear`` does: U(±1/√fan_in)."""
    params: Params = []
    for fan_in, fan_out in itertools.pairwise(sizes):
        bound = 1.0 / math.sqrt(fan_in)
        w = (torch.rand(num_modules, fan_in, fan_out, generator=generator) * 2 - 1) * bound
        b = (torch.rand(num_modules, 1, fan_out, generator=generator) * 2 - 1) * bound
        params += [w.to(device), b.to(device)]
    return params


def mlp_forward(params: Params, x: torch.Tensor) -> torch.Tensor:
    """ReLU MLP over stacked weights: x [M', B, in] → [M', B, out] (no activation at the end)."""
    last = len(params) - 2
    for i in range(0, len(params), 2):
        x = torch.baddbmm(params[i + 1], x, params[i])
        if i != last:
            x = torch.relu(x)
    return x


def critic_value(params: Params, feat: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
    """Q(s, a) for stacked critic slices: [M', B, F], [M', B, 2] → [M', B]."""
    return mlp_forward(params, torch.cat([feat, action], dim=-1)).squeeze(-1)


def normalise_heading(raw: torch.Tensor) -> torch.Tensor:
    """The appendix's action head: the 2-vector scaled onto the unit circle, (sin, cos).

    No tanh first: after normalising, the components lie in [-1, 1] anyway, and a saturated
    tanh would pin headings to the diagonals with vanishing gradients.
    """
    return F.normalize(raw, dim=-1, eps=1e-6)


def _take(params: Params, idx: torch.Tensor | None) -> Params:
    """The slices of modules idx (all modules when idx is None)."""
    return list(params) if idx is None else [p.index_select(0, idx) for p in params]


class BatchedAdam:
    """Adam (Kingma & Ba; torch's formula) over stacked weights with a step count per module.

    ``step(grads, idx)`` updates only the modules idx, whose gradients ``grads`` are shaped
    like the gathered slices, exactly as if each module had its own ``torch.optim.Adam``.
    """

    def __init__(
        self,
        params: Params,
        lr: float,
        betas: tuple[float, float] = (0.9, 0.999),
        eps: float = 1e-8,
    ) -> None:
        self.params = params
        self.lr, self.betas, self.eps = lr, betas, eps
        self.exp_avg = [torch.zeros_like(p) for p in params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in params]
        self.steps = torch.zeros(params[0].shape[0], dtype=torch.float64, device=params[0].device)

    @torch.no_grad()
    def step(self, grads: Sequence[torch.Tensor], idx: torch.Tensor | None) -> None:
        """One Adam step on modules idx (None = all) with the gradients of their slices."""
        beta1, beta2 = self.betas
        if idx is None:
            self.steps += 1
            t = self.steps
        else:
            self.steps[idx] += 1
            t = self.steps[idx]
        bc1 = (1 - beta1**t).to(self.params[0].dtype)
        bc2_sqrt = (1 - beta2**t).sqrt().to(self.params[0].dtype)
        for p, g, m_all, v_all in zip(
            self.params, grads, self.exp_avg, self.exp_avg_sq, strict=True
        ):
            shape = (-1,) + (1,) * (p.dim() - 1)
            if idx is None:
                m, v = m_all, v_all
            else:
                m, v = m_all[idx], v_all[idx]
            m.lerp_(g, 1 - beta1)
            v.mul_(beta2).addcmul_(g, g, value=1 - beta2)
            denom = (v.sqrt() / bc2_sqrt.view(shape)).add_(self.eps)
            update = m / denom * (self.lr / bc1).view(shape)
            if idx is None:
                p.sub_(update)
            else:
                m_all[idx], v_all[idx] = m, v
                p.index_put_((idx,), p[idx] - update)

    def state(self) -> dict[str, object]:
        """Tensors to checkpoint."""
        return {"exp_avg": self.exp_avg, "exp_avg_sq": self.exp_avg_sq, "steps": self.steps}

    def load(self, state: dict[str, object]) -> None:
        """Restore from ``state()`` (in place, so views stay valid)."""
        for dst, src in zip(self.exp_avg, state["exp_avg"], strict=True):  # type: ignore[arg-type]
            dst.copy_(src)
        for dst, src in zip(self.exp_avg_sq, state["exp_avg_sq"], strict=True):  # type: ignore[arg-type]
            dst.copy_(src)
        self.steps.copy_(state["steps"])  # type: ignore[arg-type]


class ActorCriticEnsemble:
    """M actors μ_m, critics Q_m, their targets μ'_m, Q'_m, Adam states and SWA averages."""

    def __init__(
        self,
        num_modules: int,
        feature_dim: int,
        action_dim: int,
        hidden: Sequence[int],
        *,
        actor_lr: float,
        critic_lr: float,
        generator: torch.Generator,
        device: torch.device,
    ) -> None:
        self.num_modules, self.device = num_modules, device
        self.actor = init_mlp(num_modules, [feature_dim, *hidden, action_dim], generator, device)
        self.critic = init_mlp(
            num_modules, [feature_dim + action_dim, *hidden, 1], generator, device
        )
        self.actor_target = [p.clone() for p in self.actor]  # Alg. 1 line 3: θ' = θ
        self.critic_target = [p.clone() for p in self.critic]
        self.actor_opt = BatchedAdam(self.actor, actor_lr)
        self.critic_opt = BatchedAdam(self.critic, critic_lr)
        self.swa_actor = [p.clone() for p in self.actor]
        self.swa_critic = [p.clone() for p in self.critic]
        self.swa_count = torch.zeros(num_modules, dtype=torch.int64, device=device)

    # ----- forward passes -------------------------------------------------------------------
    @staticmethod
    def policy(params: Params, feat: torch.Tensor) -> torch.Tensor:
        """μ(s) on the unit circle for stacked actor slices: feat [M', B, F] → [M', B, 2]."""
        return normalise_heading(mlp_forward(params, feat))

    @staticmethod
    def value(params: Params, feat: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q(s, a) for stacked critic slices: [M', B, F], [M', B, 2] → [M', B] (see
        ``critic_value``)."""
        return critic_value(params, feat, action)

    def take(self, which: str, idx: torch.Tensor | None) -> Params:
        """Slices of one weight set ('actor', 'critic', 'actor_target', ...) for modules idx."""
        return _take(getattr(self, which), idx)

    def act(self, feat: torch.Tensor, idx: torch.Tensor, *, swa: bool = False) -> torch.Tensor:
        """Greedy actions of modules idx (optionally their SWA weights where SWA is active)."""
        return self.policy(self.policy_params(idx) if swa else self.take("actor", idx), feat)

    def policy_params(self, idx: torch.Tensor | None = None) -> Params:
        """The actor weights to deploy: SWA averages where a module's SWA is active."""
        active = self.swa_count > 0
        out = []
        for live, avg in zip(self.actor, self.swa_actor, strict=True):
            shape = (-1,) + (1,) * (live.dim() - 1)
            out.append(torch.where(active.view(shape), avg, live))
        return _take(out, idx)

    def deployed_critic(self, idx: torch.Tensor | None = None) -> Params:
        """The critic weights to deploy: SWA averages where a module's SWA is active."""
        active = self.swa_count > 0
        out = []
        for live, avg in zip(self.critic, self.swa_critic, strict=True):
            shape = (-1,) + (1,) * (live.dim() - 1)
            out.append(torch.where(active.view(shape), avg, live))
        return _take(out, idx)

    # ----- updates --------------------------------------------------------------------------
    @torch.no_grad()
    def soft_update(self, tau: float, idx: torch.Tensor | None) -> None:
        """θ' ← τθ + (1−τ)θ' for actor and critic of modules idx (Alg. 1 line 18)."""
        for live, target in zip(
            self.actor + self.critic, self.actor_target + self.critic_target, strict=True
        ):
            if idx is None:
                target.lerp_(live, tau)
            else:
                target.index_put_((idx,), target[idx].lerp(live[idx], tau))

    @torch.no_grad()
    def swa_start(self, modules: torch.Tensor) -> None:
        """Begin averaging for these modules from their current weights (appendix B)."""
        for live, avg in zip(
            self.actor + self.critic, self.swa_actor + self.swa_critic, strict=True
        ):
            avg.index_put_((modules,), live[modules])
        self.swa_count[modules] = 1

    @torch.no_grad()
    def swa_collect(self, idx: torch.Tensor) -> None:
        """Fold the current weights of modules idx whose SWA is active into their running mean."""
        idx = idx[self.swa_count[idx] > 0]
        if idx.numel() == 0:
            return
        self.swa_count[idx] += 1
        n = self.swa_count[idx].to(self.actor[0].dtype)
        for live, avg in zip(
            self.actor + self.critic, self.swa_actor + self.swa_critic, strict=True
        ):
            shape = (-1,) + (1,) * (live.dim() - 1)
            a = avg[idx]
            avg.index_put_((idx,), a + (live[idx] - a) / n.view(shape))

    # ----- (de)serialisation ----------------------------------------------------------------
    def state(self) -> dict[str, object]:
        """Every tensor, for a checkpoint."""
        return {
            "actor": self.actor,
            "critic": self.critic,
            "actor_target": self.actor_target,
            "critic_target": self.critic_target,
            "swa_actor": self.swa_actor,
            "swa_critic": self.swa_critic,
            "swa_count": self.swa_count,
            "actor_opt": self.actor_opt.state(),
            "critic_opt": self.critic_opt.state(),
        }

    @torch.no_grad()
    def load(self, state: dict[str, object]) -> None:
        """Restore from ``state()``; shapes must match (else ValueError/RuntimeError)."""
        for name in ("actor", "critic", "actor_target", "critic_target", "swa_actor", "swa_critic"):
            dst_list, src_list = getattr(self, name), state[name]
            if len(dst_list) != len(src_list):  # type: ignore[arg-type]
                raise ValueError(f"{name}: {len(src_list)} tensors, expected {len(dst_list)}")  # type: ignore[arg-type]
            for dst, src in zip(dst_list, src_list, strict=True):  # type: ignore[call-overload]
                if dst.shape != src.shape:
                    raise ValueError(f"{name}: shape {tuple(src.shape)} != {tuple(dst.shape)}")
                dst.copy_(src)
        self.swa_count.copy_(state["swa_count"])  # type: ignore[arg-type]
        self.actor_opt.load(state["actor_opt"])  # type: ignore[arg-type]
        self.critic_opt.load(state["critic_opt"])  # type: ignore[arg-type]
