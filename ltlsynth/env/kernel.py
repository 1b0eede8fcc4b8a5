"""The rover's dynamics as a cell-to-cell transition kernel, for dynamic programming over a grid.

A rover somewhere in a grid cell (uniformly, the cell-mapping assumption) that heads along θ
moves by d·(cos θ, sin θ) with d uniform on (0, D], plus the environment's disturbance (uniform
in the disc of radius β·D) when it has one: ``rover.move``'s model. Which cell it lands in does
not depend on where the cell is, so each heading is one stencil of cell offsets (dr, dc) with
probabilities, found by quadrature: stratified start points in the cell × midpoints in d (×
a polar grid over the disturbance disc). A move past the border is clamped onto it, which on
the grid is clipping the landing row and column separately (``BoundGrid`` pads by the edge).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Kernel", "rover_kernel"]


@dataclass(frozen=True, eq=False)
class Kernel:
    """Per heading a: stencil offsets ``dr[a, k]``, ``dc[a, k]`` (cells) with probabilities
    ``w[a, k]`` (each row sums to 1; rows are padded with w = 0), ``headings[a]`` the
    (sin θ, cos θ) action the environment takes, ``radius`` the largest |offset|."""

    headings: np.ndarray
    dr: np.ndarray
    dc: np.ndarray
    w: np.ndarray
    radius: int

    @property
    def num_headings(self) -> int:
        """How many headings the kernel offers."""
        return int(self.headings.shape[0])

    def support(self, a: int) -> list[tuple[int, int]]:
        """The offsets heading ``a`` lands on with positive probability."""
        keep = self.w[a] > 0
        return list(zip(self.dr[a][keep].tolist(), self.dc[a][keep].tolist(), strict=True))


def rover_kernel(
    cell_w_m: float,
    cell_h_m: float,
    step_m: float,
    *,
    disturbance: float = 0.0,
    headings: int = 32,
    sub: int = 4,
    per_cell: int = 8,
) -> Kernel:
    """The stencils of ``headings`` equally spaced headings on cells of ``cell_w_m`` × ``cell_h_m``
    for step length D = ``step_m``: ``sub`` × ``sub`` start points per cell, ``per_cell``
    quadrature points in d per cell length (at least 16), and, with a disturbance β > 0, 4 rings
    × 12 angles over its disc (equal-area rings)."""
    theta = np.arange(headings) * (2 * np.pi / headings)
    u = (np.arange(sub) + 0.5) / sub
    su, sv = (g.ravel() for g in np.meshgrid(u, u))  # start, in cell units (x, y)
    nd = max(16, int(np.ceil(per_cell * step_m / min(cell_w_m, cell_h_m))))
    d = step_m * (np.arange(nd) + 0.5) / nd
    push = np.zeros((1, 2))
    if disturbance > 0:
        r = disturbance * step_m * np.sqrt((np.arange(4) + 0.5) / 4)
        phi = np.arange(12) * (2 * np.pi / 12)
        push = np.stack(
            [(r[:, None] * np.cos(phi)).ravel(), (r[:, None] * np.sin(phi)).ravel()], axis=1
        )
    stencils = []
    for th in theta:
        dx = (d[:, None] * np.cos(th) + push[None, :, 0]).ravel() / cell_w_m
        dy = (d[:, None] * np.sin(th) + push[None, :, 1]).ravel() / cell_h_m
        col = np.floor(su[:, None] + dx[None]).astype(np.int64).ravel()
        row = np.floor(sv[:, None] + dy[None]).astype(np.int64).ravel()
        pairs, counts = np.unique(np.stack([row, col], axis=1), axis=0, return_counts=True)
        stencils.append((pairs, counts / counts.sum()))
    k = max(len(p) for p, _ in stencils)
    dr = np.zeros((headings, k), np.int64)
    dc = np.zeros((headings, k), np.int64)
    w = np.zeros((headings, k))
    for a, (pairs, prob) in enumerate(stencils):
        dr[a, : len(pairs)], dc[a, : len(pairs)], w[a, : len(pairs)] = (
            pairs[:, 0],
            pairs[:, 1],
            prob,
        )
    radius = int(max(np.abs(dr).max(), np.abs(dc).max()))
    return Kernel(np.stack([np.sin(theta), np.cos(theta)], axis=1), dr, dc, w, radius)
