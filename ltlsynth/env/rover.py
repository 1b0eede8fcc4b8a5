"""The rover MDP of the paper's section 4, batched: N rovers move at once with numpy.

State: a position (x, y) in metres inside the map rectangle [0, W] × [0, H] (origin
top-left, y along the image rows). Action: a heading as the appendix's (sin θ, cos θ)
pair — any nonzero 2-vector, normalised here — where θ is measured from the +x axis
towards +y, so the rover moves by d·(cos θ, sin θ). The distance d is drawn uniformly
from (0, D]; a position past the boundary is clamped onto it. An optional bounded
disturbance adds a displacement uniform in the disc of radius ``disturbance · D``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Rover", "move", "normalise_headings"]


def normalise_headings(action: np.ndarray) -> np.ndarray:
    """Unit (sin θ, cos θ) rows of ``action [N, 2]``; ValueError on a zero or non-finite row."""
    a = np.asarray(action, dtype=np.float64).reshape(-1, 2)
    norm = np.sqrt(a[:, 0] * a[:, 0] + a[:, 1] * a[:, 1])
    bad = ~(norm > 0) | ~np.isfinite(norm)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"action {i} is {a[i].tolist()}: a heading must be a nonzero finite (sin, cos) pair"
        )
    return a / norm[:, None]


def move(
    pos: np.ndarray,
    heading: np.ndarray,
    dist: np.ndarray,
    width: float,
    height: float,
    push: np.ndarray | None = None,
) -> np.ndarray:
    """New positions: ``pos + dist·(cos, sin) (+ push)``, clamped to [0, width] × [0, height].

    ``heading`` holds unit (sin θ, cos θ) rows; ``dist`` the step lengths [N]; ``push`` an
    optional disturbance displacement [N, 2] in metres. Pure: the caller draws the noise.
    """
    new = np.empty_like(pos)
    new[:, 0] = pos[:, 0] + dist * heading[:, 1]
    new[:, 1] = pos[:, 1] + dist * heading[:, 0]
    if push is not None:
        new += push
    np.clip(new[:, 0], 0.0, width, out=new[:, 0])
    np.clip(new[:, 1], 0.0, height, out=new[:, 1])
    return new


class Rover:
    """N rovers on a W × H rectangle with step length D and their own seeded random generator."""

    def __init__(
        self,
        width_m: float,
        height_m: float,
        step_length_m: float,
        *,
        disturbance: float = 0.0,
        seed: int | None = None,
    ) -> None:
        self.width = float(width_m)
        self.height = float(height_m)
        self.step_length = float(step_length_m)
        self.disturbance = float(disturbance)
        self.rng = np.random.default_rng(seed)

    def reseed(self, seed: int | None) -> None:
        """Restart the random stream (same seed, same draws)."""
        self.rng = np.random.default_rng(seed)

    def draw_distances(self, n: int) -> np.ndarray:
        """n step lengths uniform on (0, D]."""
        return self.step_length * (1.0 - self.rng.random(n))

    def draw_push(self, n: int) -> np.ndarray | None:
        """n disturbance displacements uniform in the disc of radius disturbance·D, or None."""
        if self.disturbance <= 0:
            return None
        u = self.rng.random((2, n))
        r = self.disturbance * self.step_length * np.sqrt(u[0])
        phi = 2.0 * np.pi * u[1]
        return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)

    def step(self, pos: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Move every rover toward its heading (any nonzero 2-vector); returns the new positions."""
        heading = normalise_headings(action)
        n = heading.shape[0]
        return move(
            pos, heading, self.draw_distances(n), self.width, self.height, self.draw_push(n)
        )
