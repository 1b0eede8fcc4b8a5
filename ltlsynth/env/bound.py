"""The ceiling: the best probability any policy has of satisfying the mission, by DP.

The product of a discretised rover (grid cells, ``kernel.rover_kernel``'s headings) and the LDBA
is a finite MDP whose automaton part is deterministic given the label of the cell reached. Its
Büchi value is the probability of reaching an accepting end component; computed here as:

1. ``winning_region`` — the almost-sure winning region for the generalised Büchi condition,
   inside the automaton's accepting SCCs (an end component projects into one): the largest set
   W from which some heading keeps every successor in W (safety) and from which every accepting
   set is reachable with positive probability by such headings (levels, a breadth-first
   search). The uniformly random staying policy then visits every set infinitely often almost
   surely; ``Bound.heading`` holds the one that lowers the level of the next set instead.
2. ``solve`` — value iteration for reaching W within the episode's horizon: V_t(cell, q) =
   max over headings of the stencil's expectation of V_{t-1}(cell', Δ(q, L(cell'))), or an
   ε-jump's V_{t-1}(cell, q'), 1 on W and 0 at the sinks; vectorised over the cells (each
   stencil offset is one shifted slice of an edge-padded array), stopped early once no value
   moves by more than ``tol``. A state is recomputed only while one of its successor states
   (the automaton's SCC DAG below it) still changes.

docs/bound.md says what this is and how it relates to the environment's success rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.kernel import Kernel, rover_kernel
from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import build_tables

__all__ = [
    "Bound",
    "BoundGrid",
    "auto_factor",
    "bound_grid",
    "solve",
    "start_map",
    "start_values",
    "winning_region",
]

MAX_CELLS = 160_000
"""``auto_factor`` coarsens a map with more pixels than this (Victoria: 2 × 2 px cells)."""
PROGRESS = 1e-3
"""The table keeps a cell's action until a new one raises its value by more than this: the action
that first carried the value there, which makes progress. Where every value creeps up to 1 by tiny
steps, the latest argmax (any move to an equally good neighbour) would let the rover circle."""
_FAR = np.iinfo(np.int32).max


@dataclass(frozen=True, eq=False)
class BoundGrid:
    """The discretised product: cell labels [H, W] (the pixel at each cell's centre), cells of
    ``factor`` × ``factor`` pixels, the automaton's move ``delta[q, class]``, ε-targets,
    sinks, accepting sets ``sets[j, q]``, accepting-SCC states, the kernel and the horizon."""

    labels: np.ndarray
    factor: int
    delta: np.ndarray
    epsilon: tuple[tuple[int, ...], ...]
    sinks: np.ndarray
    sets: np.ndarray
    region: np.ndarray
    kernel: Kernel
    horizon: int

    @property
    def num_states(self) -> int:
        """Automaton states."""
        return int(self.delta.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of cells."""
        return (int(self.labels.shape[0]), int(self.labels.shape[1]))

    def arrive(self, values: np.ndarray, q: int) -> np.ndarray:
        """What a move from state q finds in each cell: ``values[Δ(q, L(cell)), cell]``, padded
        by the kernel radius with the edge values (a move past the border is clamped)."""
        rows, cols = self.shape
        flat = values.reshape(self.num_states, -1)
        dest = self.delta[q][self.labels].ravel()
        here = flat[dest, np.arange(rows * cols)].reshape(rows, cols)
        return np.pad(here, self.kernel.radius, mode="edge")

    def shifted(self, padded: np.ndarray, dr: int, dc: int) -> np.ndarray:
        """The view of ``padded`` (from ``arrive``) seen from every cell at offset (dr, dc)."""
        rows, cols = self.shape
        r = self.kernel.radius
        return padded[r + dr : r + dr + rows, r + dc : r + dc + cols]


def auto_factor(lmap: LabelledMap) -> int:
    """Pixels per cell side: 1, or the least that brings the map under ``MAX_CELLS`` cells,
    never coarser than D/2."""
    rows, cols = lmap.shape
    need = math.ceil(math.sqrt(rows * cols / MAX_CELLS))
    step_px = lmap.step_length_m * cols / lmap.width_m
    return max(1, min(need, int(step_px // 2)))


def bound_grid(
    ldba: LDBA,
    lmap: LabelledMap,
    config: EnvConfig | None = None,
    *,
    headings: int = 32,
    factor: int | None = None,
) -> BoundGrid:
    """Discretise ``lmap`` for ``ldba`` with the environment's dynamics and episode limit."""
    config = config or EnvConfig()
    f = factor or auto_factor(lmap)
    rows, cols = lmap.shape
    centre_r = np.minimum(np.arange(0, rows, f) + f // 2, rows - 1)
    centre_c = np.minimum(np.arange(0, cols, f) + f // 2, cols - 1)
    labels = lmap.labels.astype(np.int64)[np.ix_(centre_r, centre_c)]
    tables = build_tables(ldba, lmap.propositions)
    n = ldba.num_states
    sets = np.zeros((max(1, len(ldba.acceptance)), n), bool)
    for j, fj in enumerate(ldba.acceptance):
        sets[j, list(fj)] = True
    kernel = rover_kernel(
        lmap.width_m / cols * f,
        lmap.height_m / rows * f,
        lmap.step_length_m,
        disturbance=config.disturbance,
        headings=headings,
    )
    max_steps = int(config.max_steps or lmap.max_steps)
    return BoundGrid(
        labels=labels,
        factor=f,
        delta=tables.delta,
        epsilon=tuple(ldba.epsilon_targets(q) for q in range(n)),
        sinks=tables.sinks,
        sets=sets,
        region=tables.region & ~tables.sinks,
        kernel=kernel,
        horizon=max(1, max_steps - (config.success_cycles - 1)),
    )


def _staying(grid: BoundGrid, inside: np.ndarray) -> dict[int, np.ndarray]:
    """Per state q with cells in ``inside`` [n, H, W]: bool [A, H, W], heading a keeps every
    successor inside."""
    k = grid.kernel
    out = {}
    for q in np.flatnonzero(inside.any(axis=(1, 2))):
        there = grid.arrive(inside, int(q))
        stay = np.ones((k.num_headings, *grid.shape), bool)
        for a in range(k.num_headings):
            for dr, dc in k.support(a):
                stay[a] &= grid.shifted(there, dr, dc)
        out[int(q)] = stay
    return out


def _safe(grid: BoundGrid, inside: np.ndarray) -> np.ndarray:
    """The largest subset of ``inside`` where some heading keeps every successor in the subset."""
    inside = inside.copy()
    while True:
        stay = _staying(grid, inside)
        keep = np.zeros_like(inside)
        for q, s in stay.items():
            keep[q] = inside[q] & s.any(axis=0)
        if np.array_equal(keep, inside):
            return inside
        inside = keep


def _levels(
    grid: BoundGrid, inside: np.ndarray, stay: dict[int, np.ndarray], target: np.ndarray
) -> np.ndarray:
    """int32 [n, H, W]: the fewest staying moves with which ``target`` can be reached with
    positive probability from each cell of ``inside`` (``_FAR`` where it cannot)."""
    k = grid.kernel
    reached = inside & target
    level = np.where(reached, 0, _FAR).astype(np.int32)
    i = 0
    while True:
        i += 1
        new = np.zeros_like(reached)
        for q, s in stay.items():
            there = grid.arrive(reached, q)
            for a in range(k.num_headings):
                hit = np.zeros(grid.shape, bool)
                for dr, dc in k.support(a):
                    hit |= grid.shifted(there, dr, dc)
                new[q] |= s[a] & hit
        new &= inside & ~reached
        if not new.any():
            return level
        reached |= new
        level[new] = i


def winning_region(grid: BoundGrid) -> tuple[np.ndarray, np.ndarray]:
    """(W bool [n, H, W], heading int16 [n, H, W]): the almost-sure winning region of the
    generalised Büchi condition, and in it a staying heading that lowers the level of the first
    accepting set the state is not in (for a state in every set: any staying heading)."""
    n = grid.num_states
    inside = np.broadcast_to(grid.region[:, None, None], (n, *grid.shape)).copy()
    while True:
        inside = _safe(grid, inside)
        stay = _staying(grid, inside)
        levels = [
            _levels(grid, inside, stay, np.broadcast_to(fj[:, None, None], inside.shape))
            for fj in grid.sets
        ]
        keep = inside.copy()
        for lv in levels:
            keep &= lv < _FAR
        if np.array_equal(keep, inside):
            break
        inside = keep
    heading = np.zeros(inside.shape, np.int16)
    k = grid.kernel
    for q, s in stay.items():
        pending = np.flatnonzero(~grid.sets[:, q])
        lv = levels[int(pending[0]) if pending.size else 0].astype(np.float64)
        there = grid.arrive(np.where(inside, lv, _FAR), q)
        best = np.full(grid.shape, np.inf)
        for a in range(k.num_headings):
            cost = np.zeros(grid.shape)
            for dr, dc, w in zip(k.dr[a], k.dc[a], k.w[a], strict=True):
                if w > 0:
                    cost += w * grid.shifted(there, int(dr), int(dc))
            cost[~s[a]] = np.inf
            better = cost < best
            heading[q][better], best[better] = a, cost[better]
    return inside, heading


@dataclass(frozen=True, eq=False)
class Bound:
    """The DP's result on a ``BoundGrid``: ``value[q, r, c]`` the maximal probability of reaching
    the winning region within the horizon from cell (r, c) in automaton state q, the policy that
    attains it (``heading`` index into the kernel's headings, ``epsilon`` 0 = move, k = the k-th
    ε-edge), the winning region, iterations run and whether they converged before the horizon."""

    value: np.ndarray
    heading: np.ndarray
    epsilon: np.ndarray
    winning: np.ndarray
    iterations: int
    converged: bool


def _stencil_matrix(kernel: Kernel) -> tuple[list[tuple[int, int]], np.ndarray]:
    """The offsets any heading uses and the float32 matrix [A, offsets] of their probabilities,
    so that all headings' expectations are one matrix product."""
    offsets = sorted({o for a in range(kernel.num_headings) for o in kernel.support(a)})
    column = {o: i for i, o in enumerate(offsets)}
    matrix = np.zeros((kernel.num_headings, len(offsets)), np.float32)
    for a in range(kernel.num_headings):
        for dr, dc, w in zip(kernel.dr[a], kernel.dc[a], kernel.w[a], strict=True):
            if w > 0:
                matrix[a, column[int(dr), int(dc)]] += w
    return offsets, matrix


def solve(grid: BoundGrid, tol: float = 1e-6) -> Bound:
    """Winning region, then finite-horizon value iteration (Jacobi) for reaching it."""
    win, heading = winning_region(grid)
    k = grid.kernel
    n = grid.num_states
    value = win.astype(np.float32)
    epsilon = np.zeros(value.shape, np.int8)
    succ = [
        {int(x) for x in np.unique(grid.delta[q][grid.labels])} | set(grid.epsilon[q])
        for q in range(n)
    ]
    live = [q for q in range(n) if not grid.sinks[q] and not win[q].all()]
    changed = set(range(n))
    offsets, matrix = _stencil_matrix(k)
    iterations, converged = 0, False
    while iterations < grid.horizon:
        iterations += 1
        new = value.copy()
        moved = set()
        for q in live:
            if not succ[q] & changed:
                continue
            there = grid.arrive(value, q)
            seen = np.stack([grid.shifted(there, dr, dc) for dr, dc in offsets])
            moves = (matrix @ seen.reshape(len(offsets), -1)).reshape(-1, *grid.shape)
            arg = moves.argmax(axis=0).astype(np.int16)
            best = moves.max(axis=0)
            jump = np.zeros(grid.shape, np.int8)
            for e, target in enumerate(grid.epsilon[q], start=1):
                better = value[target] > best
                best[better], jump[better] = value[target][better], e
            best = np.where(win[q], np.float32(1.0), best)
            improved = ~win[q] & (best > value[q] + np.float32(PROGRESS))
            heading[q][improved], epsilon[q][improved] = arg[improved], jump[improved]
            if float(np.abs(best - value[q]).max()) > tol:
                moved.add(q)
            new[q] = best
        value = new
        changed = moved
        if not changed:
            converged = True
            break
    return Bound(np.clip(value, 0.0, 1.0), heading, epsilon, win, iterations, converged)


def start_values(
    value: np.ndarray, factor: int, ldba: LDBA, lmap: LabelledMap, points: np.ndarray
) -> np.ndarray:
    """The ceiling of a rover starting at each of ``points`` [N, 2] (metres): the value of its
    cell in the state the start's label sends q0 to, as ``ProductEnv.reset`` reads it."""
    delta = build_tables(ldba, lmap.propositions).delta
    q = delta[ldba.initial][lmap.label_at(points)]
    row, col = lmap.pixel_of(points)
    return value[q, row // factor, col // factor].astype(np.float64)


def start_map(value: np.ndarray, factor: int, ldba: LDBA, lmap: LabelledMap) -> np.ndarray:
    """float [rows, cols]: the ceiling of a start at each pixel (its cell's value in
    Δ(q0, L(pixel))), NaN where that label sends q0 into a sink."""
    tables = build_tables(ldba, lmap.propositions)
    q = tables.delta[ldba.initial][lmap.labels.astype(np.int64)]
    rows, cols = lmap.shape
    rr, cc = np.mgrid[0:rows, 0:cols]
    out = value[q, rr // factor, cc // factor].astype(np.float64)
    out[tables.sinks[q]] = np.nan
    return out
