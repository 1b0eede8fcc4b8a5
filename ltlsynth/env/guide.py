"""The map's planner: how far each pixel is from eq. 6's next reward, and the heading that
shortens it.

D(p, z) is the fewest rover moves between 8-connected pixels (a move may stay in its pixel) that
take a rover at pixel p in product state z = (q, 𝔸) to a labelled move that eq. 6 pays (q' in
the accepting frontier), never entering a sink: a shortest path in the product of the pixel
graph and the LDBA, ε-edges free (a jump itself is not the reward: F G home pays for staying
home, not for the jump). ``Guide`` turns D into actions for the learner's guided explorers
(``DDPGConfig.guide_share``); it reads the whole label map, which the paper's agent does not.
"""

from __future__ import annotations

import numpy as np

from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductEnv, ProductTables

__all__ = ["Guide", "acceptance_distance", "guided_paths"]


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
    eps_dst = t.next_z[eps].ravel()
    eps_src = eps_src[eps_dst >= 0]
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
            e, k = np.nonzero(hit)
            nodes = eps_src[e] * n_pix + pix[k]
        return np.concatenate(found) if found else nodes

    def predecessors(nodes: np.ndarray) -> np.ndarray:
        """The (z, pixel) whose one unpaid move lands on one of ``nodes``."""
        z2, pix = np.divmod(nodes, n_pix)
        zs = pred[z2, lab[pix]]  # [F, width]
        k, j = np.nonzero(zs >= 0)
        return around(pix[k], zs[k, j])

    paid_z, paid_pix = np.nonzero(paid[:, lab])  # moves onto these pixels pay at once
    nodes, level = around(paid_pix, paid_z), 1.0
    while nodes.size:
        frontier = close(level, nodes)
        nodes, level = predecessors(frontier), level + 1.0
    d = d.reshape(num_z, rows, cols)
    d[t.sink_of_z] = np.inf
    return d


class Guide:
    """A planner's heading for each rover: the move that most shortens the product distance D
    to eq. 6's next reward on average over the step length (0, D], a paid move counting as
    one move better than every unpaid one and a sink or a dead end as far beyond them all.

    D counts pixel moves while a rover step covers up to D metres, so a paid move must outweigh
    the distances of the step lengths that overshoot a thin target; otherwise a step along its
    edge (D = 1 at every length) beats a step into it."""

    def __init__(
        self,
        tables: ProductTables,
        lmap: LabelledMap,
        directions: int = 16,
        radii: int = 8,
        reach: float = 2.0,
    ) -> None:
        self.tables, self.map = tables, lmap
        d = acceptance_distance(tables, lmap.labels)
        far = 10.0 * (float(d[np.isfinite(d)].max(initial=0.0)) + 1.0)
        self.distance = np.where(np.isfinite(d), d, far).astype(np.float32)
        self.distance[tables.sink_of_z] = far
        self.paid = far / 10.0  # one more than the largest reachable distance
        theta = np.arange(directions) * (2 * np.pi / directions)
        self.headings = np.stack([np.sin(theta), np.cos(theta)], axis=1)  # (sin, cos) actions
        steps = reach * lmap.step_length_m * np.arange(1, radii + 1) / radii
        unit = np.stack([np.cos(theta), np.sin(theta)], axis=1)  # (dx, dy) per direction
        self.offsets = unit[:, None, :] * steps[None, :, None]  # [K, R, 2] metres

    def _costs(self, positions: np.ndarray, z: np.ndarray) -> np.ndarray:
        """[N, K]: the mean distance D after a move along each heading, over the step length."""
        pts = positions[:, None, None, :] + self.offsets[None]
        pts[..., 0] = np.clip(pts[..., 0], 0.0, self.map.width_m)
        pts[..., 1] = np.clip(pts[..., 1], 0.0, self.map.height_m)
        row, col = self.map.pixel_of(pts)
        t = self.tables
        k = z[:, None, None] * t.num_symbols + self.map.labels[row, col].astype(np.int64)
        after = np.where(t.in_frontier[k], -self.paid, self.distance[t.next_z[k], row, col])
        return after.mean(axis=2)

    def act(
        self, positions: np.ndarray, z: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """(sin, cos) headings [N, 2] and ε-choices [N] (0 = move, k = the k-th ε-edge) for
        rovers at ``positions`` (metres) in product states ``z``: an ε-edge is taken where the
        best move from its target state beats the best move from the current one."""
        t = self.tables
        cost = self._costs(positions, z) + rng.random((len(z), len(self.headings))) * 1e-3
        best, heading = cost.min(axis=1), cost.argmin(axis=1)
        eps = np.zeros(len(z), np.int64)
        for e in range(1, int(t.epsilon_counts.max(initial=0)) + 1):
            target = t.next_z[z * t.num_symbols + t.num_classes - 1 + e]
            ok = np.flatnonzero(target >= 0)
            if ok.size == 0:
                continue
            jump = self._costs(positions[ok], target[ok]).min(axis=1)
            better = jump < best[ok]
            eps[ok[better]], best[ok[better]] = e, jump[better]
        return self.headings[heading].astype(np.float32), eps


def guided_paths(
    env: ProductEnv, guide: Guide, rng: np.random.Generator, settled: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Roll ``guide`` out over the rovers of ``env`` (reset already) until each succeeds,
    enters the sink or reaches the step limit: outcome [N] (0 success, 1 sink, 2 time-out) and
    steps [N] taken until then. With ``settled``, once that share of rovers is decided the rest
    count as time-outs unless they arrive within twice the slowest success so far."""
    outcome = np.full(env.num_envs, -1, np.int64)
    steps = np.zeros(env.num_envs, np.int64)
    for t in range(1, env.max_steps + 1):
        heading, jump = guide.act(env.positions, env.product_state, rng)
        st = env.step(heading, jump)
        open_ = outcome < 0
        outcome[open_ & st.terminated] = 1
        outcome[open_ & st.success] = 0
        outcome[open_ & st.truncated & ~st.success] = 2
        steps[open_ & (outcome >= 0)] = t
        undecided = outcome < 0
        if not undecided.any():
            break
        settling = settled is not None and undecided.mean() <= 1 - settled
        if settling and t >= 2 * steps[outcome == 0].max(initial=0):
            break
    steps[outcome < 0] = env.max_steps
    outcome[outcome < 0] = 2
    return outcome, steps
