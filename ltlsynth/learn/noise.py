"""Exploration noise per (rover, module): Ornstein–Uhlenbeck (the paper, Alg. 1 line 6), Gaussian,
or a drifting random heading (ours, for exploration that travels).

Algorithm 1 keeps one random process 𝔑_q per automaton state, re-initialised every episode;
with many rovers at once each rover has its own set, stored as one array [N, M, 2] and
advanced only for the module each rover is in. All draws come from one seeded numpy Generator.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ExplorationNoise", "GaussianNoise", "HeadingNoise", "OUNoise", "make_noise"]


class ExplorationNoise:
    """Interface: ``sample(modules) -> [N, dim]`` and ``reset(mask)`` at episode starts."""

    def __init__(self, num_envs: int, num_modules: int, dim: int, sigma: float) -> None:
        self.num_envs, self.num_modules, self.dim, self.sigma = num_envs, num_modules, dim, sigma
        self.state = np.zeros((num_envs, num_modules, dim), np.float64)

    def sample(self, modules: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noise for every rover from the process of its current module (int64 [N])."""
        raise NotImplementedError

    def reset(self, mask: np.ndarray) -> None:
        """Re-initialise all processes of the rovers where mask is true (a new episode)."""
        self.state[mask] = 0.0


class OUNoise(ExplorationNoise):
    """dx = θ(0 − x)dt + σ√dt · N(0, 1), one process per (rover, module)."""

    def __init__(
        self,
        num_envs: int,
        num_modules: int,
        dim: int,
        sigma: float,
        theta: float = 0.15,
        dt: float = 1.0,
    ) -> None:
        super().__init__(num_envs, num_modules, dim, sigma)
        self.theta, self.dt = theta, dt

    def sample(self, modules: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Advance each rover's process of its current module one step and return it."""
        rows = np.arange(self.num_envs)
        x = self.state[rows, modules]
        x = (
            x
            - self.theta * x * self.dt
            + self.sigma * np.sqrt(self.dt) * rng.standard_normal(x.shape)
        )
        self.state[rows, modules] = x
        return x.astype(np.float32)


class GaussianNoise(ExplorationNoise):
    """Independent N(0, σ²) per step."""

    def sample(self, modules: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Fresh Gaussian noise for every rover."""
        return (self.sigma * rng.standard_normal((self.num_envs, self.dim))).astype(np.float32)


class HeadingNoise(ExplorationNoise):
    """σ·(sin φ, cos φ) with an angle φ per (rover, module) that drifts by N(0, drift²) a step.

    The OU process on (sin, cos) reverts to 0 within ~1/θ steps, so a rover acting on noise alone
    random-walks (about √T·D from its start after T steps); a slowly drifting heading keeps going
    the same way for ~2/drift² steps and covers hundreds of km per episode on Melas.
    φ starts uniform at every episode (NaN marks "draw a fresh one").
    """

    def __init__(
        self, num_envs: int, num_modules: int, dim: int, sigma: float, drift: float
    ) -> None:
        super().__init__(num_envs, num_modules, dim, sigma)
        self.drift = drift
        self.state = np.full((num_envs, num_modules, 1), np.nan)

    def sample(self, modules: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Advance each rover's heading of its current module one step; return σ·(sin, cos)."""
        rows = np.arange(self.num_envs)
        phi = self.state[rows, modules, 0]
        fresh = np.isnan(phi)
        phi = np.where(fresh, rng.uniform(0.0, 2 * np.pi, len(phi)), phi)
        phi = phi + self.drift * rng.standard_normal(len(phi))
        self.state[rows, modules, 0] = phi
        return (self.sigma * np.stack([np.sin(phi), np.cos(phi)], axis=1)).astype(np.float32)

    def reset(self, mask: np.ndarray) -> None:
        """New episodes draw fresh headings."""
        self.state[mask] = np.nan


def make_noise(
    kind: str,
    num_envs: int,
    num_modules: int,
    dim: int,
    sigma: float,
    theta: float,
    dt: float,
    drift: float = 0.2,
) -> ExplorationNoise:
    """The noise process named by the config ("ou", "gaussian" or "heading")."""
    if kind == "ou":
        return OUNoise(num_envs, num_modules, dim, sigma, theta, dt)
    if kind == "heading":
        return HeadingNoise(num_envs, num_modules, dim, sigma, drift)
    return GaussianNoise(num_envs, num_modules, dim, sigma)
