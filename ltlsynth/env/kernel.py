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
    sub: int = 8,
) -> Kernel:
    """The stencils of ``headings`` equally spaced headings on cells of ``cell_w_m`` × ``cell_h_m``
    for step length D = ``step_m``.

    The step length is integrated exactly: d uniform on (0, D] spreads the landing point
    uniformly along the segment from the start, so a cell's probability is the share of the
    segment inside it. The start is integrated by the trapezoid rule on a (``sub`` + 1)² grid
    that includes the cell's edges and corners (exact for east along a row: 1/4, 1/2, 1/4), so
    the support holds every cell a move from anywhere in the cell reaches: a heading the DP
    calls safe is safe from anywhere in the cell. A disturbance β > 0 shifts the segment by
    4 rings × 12 angles over its disc (equal-area rings, midpoints).
    """
    theta = np.arange(headings) * (2 * np.pi / headings)
    sin_cos = np.stack([np.sin(theta), np.cos(theta)], axis=1)
    sin_cos[np.abs(sin_cos) < 1e-12] = 0.0  # due east is due east: no stray 1e-16 drift
    u = np.linspace(0.0, 1.0 - 1e-9, sub + 1)
    tw = np.full(sub + 1, 1.0)
    tw[[0, -1]] = 0.5
    su, sv = (g.ravel() for g in np.meshgrid(u, u))
    start_w = np.outer(tw, tw).ravel()
    push = np.zeros((1, 2))
    if disturbance > 0:
        r = disturbance * step_m * np.sqrt((np.arange(4) + 0.5) / 4)
        phi = np.arange(12) * (2 * np.pi / 12)
        push = np.stack(
            [(r[:, None] * np.cos(phi)).ravel(), (r[:, None] * np.sin(phi)).ravel()], axis=1
        )
    starts = np.stack(
        [
            (su[:, None] + push[None, :, 0] / cell_w_m).ravel(),
            (sv[:, None] + push[None, :, 1] / cell_h_m).ravel(),
        ],
        axis=1,
    )
    weights = np.repeat(start_w, len(push))
    stencils = []
    for sc in sin_cos:
        span = np.array([step_m * sc[1] / cell_w_m, step_m * sc[0] / cell_h_m])
        pairs, mass = _segment_cells(starts, weights, span)
        keep = mass > 1e-12
        stencils.append((pairs[keep], mass[keep] / mass[keep].sum()))
    k = max(len(p) for p, _ in stencils)
    dr = np.zeros((headings, k), np.int64)
    dc = np.zeros((headings, k), np.int64)
    w = np.zeros((headings, k))
    for a, (pairs, prob) in enumerate(stencils):
        dr[a, : len(pairs)] = pairs[:, 0]
        dc[a, : len(pairs)] = pairs[:, 1]
        w[a, : len(pairs)] = prob
    radius = int(max(np.abs(dr).max(), np.abs(dc).max()))
    return Kernel(sin_cos, dr, dc, w, radius)


def _segment_cells(
    starts: np.ndarray, weights: np.ndarray, span: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Cell offsets [K, 2] (dr, dc) that the segments from ``starts`` [S, 2] (x, y in cell
    units, relative to the start cell) to ``starts + span`` cross, with the ``weights``-weighted
    length share of the segments in each: the segment is cut where it crosses a cell edge."""
    cuts = [np.zeros((len(starts), 1)), np.ones((len(starts), 1))]
    for axis in (0, 1):
        if span[axis] == 0:
            continue
        lo = np.floor(min(starts[:, axis].min(), (starts[:, axis] + span[axis]).min()))
        edges = np.arange(lo, np.ceil(max(starts[:, axis].max() + span[axis], 1.0)) + 1)
        t = (edges[None, :] - starts[:, axis : axis + 1]) / span[axis]
        cuts.append(np.where((t > 0) & (t < 1), t, 1.0))
    t = np.sort(np.concatenate(cuts, axis=1), axis=1)
    length = np.diff(t, axis=1)
    mid = (t[:, :-1] + t[:, 1:]) / 2
    col = np.floor(starts[:, :1] + mid * span[0]).astype(np.int64)
    row = np.floor(starts[:, 1:] + mid * span[1]).astype(np.int64)
    mass = (length * weights[:, None]).ravel()
    row, col = row.ravel(), col.ravel()
    r0, c0 = row.min(), col.min()
    width = col.max() - c0 + 1
    key = (row - r0) * width + (col - c0)  # (row, col) in lexicographic order, as one integer
    seen = np.flatnonzero(np.bincount(key))
    total = np.bincount(key, weights=mass)[seen]
    return np.stack([seen // width + r0, seen % width + c0], axis=1), total
