"""A map-distance potential for reward shaping: how far each pixel is from eq. 6's next reward.

D(p, q) is the fewest rover moves between 8-connected pixels (a move may stay in its pixel)
that take a rover at pixel p in automaton state q to a move that eq. 6 pays (q' in the accepting
frontier), never entering a sink: a shortest path in the product of the pixel graph and the
LDBA, ε-edges free. Φ(p, q) = w · (1 − D / D_max) is largest next to a paid move, 0 where no
paid move can be reached and at sinks, so entering a sink always costs −Φ. Potential-based
shaping γΦ(s') − Φ(s) keeps every optimal policy (Ng, Harada and Russell, 1999); it reads the
whole label map, which the paper's agent does not (it sees only its own label).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductTables

__all__ = ["DistancePotential", "acceptance_distance", "distance_potential"]


_OFFSETS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)]


def acceptance_distance(tables: ProductTables, labels: np.ndarray) -> np.ndarray:
    """D [Z, H, W] over product states z (``ProductTables``) and pixels; inf where no paid move
    can be reached. A breadth-first search backwards from the paid moves, one level per move
    (ε-edges cost nothing), so each (z, pixel) is visited once."""
    t = tables
    rows, cols = labels.shape
    lab = labels.astype(np.int64).ravel()
    n_pix, num_z, s = lab.size, t.num_states * t.num_frontiers, t.num_symbols
    by_class = np.arange(num_z)[:, None] * s + np.arange(t.num_classes)[None]  # [Z, C]
    nxt, paid, dead = t.next_z[by_class], t.in_frontier[by_class], t.sink_next[by_class]
    # pred[z', c]: the states z that move onto a pixel of class c and become z' (unpaid, alive)
    pred_lists = [[[] for _ in range(t.num_classes)] for _ in range(num_z)]
    for z in range(num_z):
        for c in range(t.num_classes):
            if not paid[z, c] and not dead[z, c]:
                pred_lists[nxt[z, c]][c].append(z)
    width = max(1, max(len(p) for per in pred_lists for p in per))
    pred = np.full((num_z, t.num_classes, width), -1, np.int64)
    for z2, per in enumerate(pred_lists):
        for c, zs in enumerate(per):
            pred[z2, c, : len(zs)] = zs
    eps = np.arange(num_z)[:, None] * s + np.arange(t.num_classes, s)[None]  # [Z, E]
    eps_src = np.repeat(np.arange(num_z), eps.shape[1])
    eps_dst, eps_paid = t.next_z[eps].ravel(), t.in_frontier[eps].ravel()
    eps_src, eps_paid = eps_src[eps_dst >= 0], eps_paid[eps_dst >= 0]
    eps_dst = eps_dst[eps_dst >= 0]

    d = np.full(num_z * n_pix, np.inf)
    row_of, col_of = np.divmod(np.arange(n_pix), cols)

    def around(pix: np.ndarray, owner: np.ndarray) -> np.ndarray:
        """Flat (owner, pixel) indices of the 3 × 3 neighbourhood of each pixel."""
        out = []
        for dr, dc in _OFFSETS:
            r, c = row_of[pix] + dr, col_of[pix] + dc
            ok = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
            out.append(owner[ok] * n_pix + r[ok] * cols + c[ok])
        return np.concatenate(out)

    def close(level: float, nodes: np.ndarray) -> np.ndarray:
        """Set unvisited ``nodes`` to ``level``, with their ε-predecessors (free jumps)."""
        found = []
        while nodes.size:
            nodes = np.unique(nodes[d[nodes] > level])
            d[nodes] = level
            found.append(nodes)
            z, pix = np.divmod(nodes, n_pix)
            hit = eps_dst[:, None] == z[None]  # [edges, nodes]
            e, k = np.nonzero(hit & ~eps_paid[:, None])
            nodes = eps_src[e] * n_pix + pix[k]
        return np.concatenate(found) if found else nodes

    def predecessors(nodes: np.ndarray) -> np.ndarray:
        """The (z, pixel) whose one unpaid move lands on one of ``nodes``."""
        z2, pix = np.divmod(nodes, n_pix)
        zs = pred[z2, lab[pix]]  # [F, width]
        k, j = np.nonzero(zs >= 0)
        return around(pix[k], zs[k, j])

    every = np.arange(n_pix)
    start = [z * n_pix + every for z in np.unique(eps_src[eps_paid])]  # a paid ε-jump: D = 0
    frontier = close(0.0, np.concatenate(start) if start else np.empty(0, np.int64))
    paid_z, paid_pix = np.nonzero(paid[:, lab])  # moves onto these pixels pay at once
    nodes = np.concatenate([around(paid_pix, paid_z), predecessors(frontier)])
    level = 1.0
    while nodes.size:
        frontier = close(level, nodes)
        nodes, level = predecessors(frontier), level + 1.0
    d = d.reshape(num_z, rows, cols)
    d[t.sink_of_z] = np.inf
    return d


@dataclass(frozen=True)
class DistancePotential:
    """Φ [S, H, W] per automaton state and map pixel, looked up from observations."""

    values: np.ndarray
    map: LabelledMap

    def __call__(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Φ(s, q) for observations [N, obs_dim] (their (x, y) in [-1, 1]) and states q [N]."""
        half = np.array([self.map.width_m, self.map.height_m]) / 2.0
        row, col = self.map.pixel_of((obs[:, :2].astype(np.float64) + 1.0) * half)
        return self.values[q, row, col]


def distance_potential(
    tables: ProductTables, lmap: LabelledMap, weight: float
) -> DistancePotential:
    """Φ(p, q) = weight · (1 − D(p, q) / D_max), D the least over q's frontiers; 0 where D = inf.
    ``tables`` are the environment's (``ProductEnv.tables``), ``lmap`` its map."""
    d = acceptance_distance(tables, lmap.labels)
    d = d.reshape(tables.num_states, tables.num_frontiers, *d.shape[1:]).min(axis=1)
    finite = np.isfinite(d)
    d_max = float(d[finite].max(initial=0.0)) + 1.0
    phi = np.where(finite, weight * (1.0 - d / d_max), 0.0)
    return DistancePotential(phi.astype(np.float32), lmap)
