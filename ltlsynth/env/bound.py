"""The ceiling: the best probability any policy has of meeting the environment's success rule.

The product of a discretised rover (grid cells, ``kernel.rover_kernel``'s headings), the LDBA and
the success rule's monitor (``success_rule``: the cycles made, the sets of the current cycle, the
dwell) is a finite MDP whose discrete part is deterministic given the label of the cell reached.
``solve`` computes, by finite-horizon value iteration over the step budget, the maximal
probability that a path from each cell meets the rule within the episode limit — what
``evaluate`` counts: V_0 = 1 where the limit itself counts as success (K cycles made, in the
accepting region), V_b(cell, layer) = max over headings of the stencil's expectation of
V_{b-1}(cell', move(layer, L(cell'))), or an ε-edge's V_{b-1}(cell, jump(layer)); sinks 0,
success 1. Vectorised over the cells (each stencil offset is one shifted slice of an edge-padded
array); a layer is swept only over the box of cells whose successors changed in the previous
iteration, so the rule's short tail (the last cycles, the dwell) costs a few iterations, a wave
of values is swept where it is, and the iteration stops once nothing moves.

The table policy (cell, q) → heading, ε-choice is stationary, so it takes its actions from a
second value function swept alongside (success only at the dwell's end: the exact optimum may
time its last cycles to the step limit, which no table can), from each state's first layer, and
keeps to a sure heading where ``safe_region`` has one (docs/bound.md).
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
from ltlsynth.env.success_rule import Layers, success_layers

__all__ = [
    "OBJECTIVE",
    "Bound",
    "BoundGrid",
    "auto_factor",
    "bound_grid",
    "safe_region",
    "solve",
    "start_map",
    "start_values",
]

OBJECTIVE = "success-rule"
"""What the value table is the probability of (bound.json's ``objective``): the environment's
success rule within the episode limit. A cached table of another objective is not reused."""
MAX_CELLS = 160_000
"""``auto_factor`` coarsens a map with more pixels than this (Victoria: 2 × 2 px cells)."""
PROGRESS = 1e-3
"""The table keeps a cell's action until a new one raises its (second, never falling) value by
more than this: the action that first carried the value there, which makes progress. Where every
value creeps up to 1 by tiny steps, the latest argmax (any move to an equally good neighbour)
let the rover circle (``choice``, Victoria)."""
CHUNK = 32 * 2**20
"""Bytes of shifted copies a sweep holds at once: a layer's box is swept in bands of rows."""
Box = tuple[int, int, int, int]
"""Rows r0:r1 and columns c0:c1 of the grid (half-open)."""


@dataclass(frozen=True, eq=False)
class BoundGrid:
    """The discretised product: cell labels [H, W] (the pixel at each cell's centre), cells of
    ``factor`` × ``factor`` pixels, the automaton's move ``delta[q, class]``, the states where
    every step completes a cycle (``complete``: in the accepting region and in every accepting
    set), the success rule's layers, the kernel and the horizon (the episode limit)."""

    labels: np.ndarray
    factor: int
    delta: np.ndarray
    complete: np.ndarray
    layers: Layers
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

    def arrive(self, table: np.ndarray, dest: np.ndarray, box: Box | None = None) -> np.ndarray:
        """What a move finds in each cell of ``box`` (default: the grid): ``table[...,
        dest[L(cell)], cell]`` (``dest`` maps a label class to a row of ``table`` [..., R, H,
        W]), padded by the kernel radius with the cells around the box, and past the border with
        the edge values (a move past the border is clamped)."""
        r = self.kernel.radius
        r0, r1, c0, c1 = box or (0, self.shape[0], 0, self.shape[1])
        lo_r, hi_r, lo_c, hi_c = _grown((r0, r1, c0, c1), r, self.shape)
        sub = table[..., lo_r:hi_r, lo_c:hi_c]
        index = dest[self.labels[lo_r:hi_r, lo_c:hi_c]]
        here = np.take_along_axis(sub, index.reshape((1,) * (sub.ndim - 2) + index.shape), -3)
        edges = [(r - (r0 - lo_r), r - (hi_r - r1)), (r - (c0 - lo_c), r - (hi_c - c1))]
        return np.pad(here[..., 0, :, :], [(0, 0)] * (sub.ndim - 3) + edges, mode="edge")

    def shifted(self, padded: np.ndarray, dr: int, dc: int) -> np.ndarray:
        """The view of ``padded`` (from ``arrive``) seen from every cell at offset (dr, dc)."""
        r = self.kernel.radius
        rows, cols = padded.shape[-2] - 2 * r, padded.shape[-1] - 2 * r
        return padded[..., r + dr : r + dr + rows, r + dc : r + dc + cols]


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
    """Discretise ``lmap`` for ``ldba`` with the environment's dynamics, success rule and
    episode limit."""
    config = config or EnvConfig()
    f = factor or auto_factor(lmap)
    rows, cols = lmap.shape
    centre_r = np.minimum(np.arange(0, rows, f) + f // 2, rows - 1)
    centre_c = np.minimum(np.arange(0, cols, f) + f // 2, cols - 1)
    labels = lmap.labels.astype(np.int64)[np.ix_(centre_r, centre_c)]
    tables = build_tables(ldba, lmap.classes)
    n = ldba.num_states
    full = (1 << tables.num_sets) - 1
    starts = tables.delta[ldba.initial][np.unique(lmap.labels)]
    layers = success_layers(
        [ldba.epsilon_targets(q) for q in range(n)],
        tables,
        config,
        np.unique(labels).tolist(),
        starts.tolist(),
    )
    kernel = rover_kernel(
        lmap.width_m / cols * f,
        lmap.height_m / rows * f,
        lmap.step_length_m,
        disturbance=config.disturbance,
        headings=headings,
    )
    return BoundGrid(
        labels=labels,
        factor=f,
        delta=tables.delta,
        complete=tables.region & ~tables.sinks & (tables.set_bits == full) & (full > 0),
        layers=layers,
        kernel=kernel,
        horizon=int(config.max_steps or lmap.max_steps),
    )


def _staying(grid: BoundGrid, inside: np.ndarray) -> dict[int, np.ndarray]:
    """Per state q with cells in ``inside`` [n, H, W]: bool [A, H, W], heading a keeps every
    successor inside."""
    k = grid.kernel
    out = {}
    for q in np.flatnonzero(inside.any(axis=(1, 2))):
        there = grid.arrive(inside, grid.delta[q])
        stay = np.ones((k.num_headings, *grid.shape), bool)
        for a in range(k.num_headings):
            for dr, dc in k.support(a):
                stay[a] &= grid.shifted(there, dr, dc)
        out[int(q)] = stay
    return out


def safe_region(grid: BoundGrid) -> tuple[np.ndarray, np.ndarray]:
    """(S bool [n, H, W], heading int16 [n, H, W]): the largest set of cells × ``complete``
    states from which some heading keeps every successor in S, and in S the first such heading.
    Every step in S completes a cycle, so keeping to S meets the rule as early as any path can."""
    inside = np.broadcast_to(grid.complete[:, None, None], (grid.num_states, *grid.shape)).copy()
    while True:
        stay = _staying(grid, inside)
        keep = np.zeros_like(inside)
        for q, s in stay.items():
            keep[q] = inside[q] & s.any(axis=0)
        if np.array_equal(keep, inside):
            break
        inside = keep
    heading = np.zeros(inside.shape, np.int16)
    for q, s in stay.items():
        heading[q] = s.argmax(axis=0)
    return inside, heading


@dataclass(frozen=True, eq=False)
class Bound:
    """The DP's result on a ``BoundGrid``: ``value[q, r, c]`` the maximal probability of meeting
    the success rule within the episode limit from a start in cell (r, c) whose label sends the
    automaton to q (0 for a state no start reaches), the table policy (``heading`` index into
    the kernel's headings, ``epsilon`` 0 = move, k = the k-th ε-edge), the ``safe`` region,
    iterations run and whether they converged before the horizon."""

    value: np.ndarray
    heading: np.ndarray
    epsilon: np.ndarray
    safe: np.ndarray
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


def _grown(box: Box, by: int, shape: tuple[int, int]) -> Box:
    """``box`` widened by ``by`` cells on every side, within the grid."""
    r0, r1, c0, c1 = box
    return (max(0, r0 - by), min(shape[0], r1 + by), max(0, c0 - by), min(shape[1], c1 + by))


def _union(a: Box | None, b: Box | None) -> Box | None:
    """The least box holding both."""
    if a is None or b is None:
        return a or b
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


def _extent(mask: np.ndarray, at: Box) -> Box | None:
    """The least box holding the True cells of ``mask`` (a window at ``at``), in grid cells."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return None
    return (at[0] + rows[0], at[0] + rows[-1] + 1, at[2] + cols[0], at[2] + cols[-1] + 1)


def _bands(box: Box, rows_per_band: int) -> list[Box]:
    """``box`` cut into bands of at most ``rows_per_band`` rows."""
    r0, r1, c0, c1 = box
    return [(r, min(r1, r + rows_per_band), c0, c1) for r in range(r0, r1, rows_per_band)]


def solve(grid: BoundGrid, tol: float = 1e-6) -> Bound:
    """Finite-horizon value iteration (Jacobi over the step budget) of two value functions: [0]
    the success rule as the environment counts it (the ceiling), [1] success only at the dwell's
    end (the step limit counts nothing), whose values never fall as the budget grows, so that the
    action which first carried a value is the quickest way there: the table policy's. A layer is
    swept only over the box of cells whose successors changed in the previous iteration."""
    lay = grid.layers
    rows, cols = grid.shape
    n = grid.num_states
    radius = grid.kernel.radius
    strict = np.zeros(lay.count + 2, np.float32)
    strict[lay.win] = 1.0
    final = np.stack([lay.final, strict])
    values = np.broadcast_to(final[:, :, None, None], (2, lay.count + 2, rows, cols)).copy()
    first = lay.first(n)
    kept = {int(layer) for layer in first if layer >= 0}
    heading = {layer: np.zeros(grid.shape, np.int16) for layer in kept}
    jumped = {layer: np.zeros(grid.shape, np.int8) for layer in kept}
    present = np.unique(grid.labels)
    fixed = {lay.lose, lay.win}
    moves_to = [{int(x) for x in lay.move[layer][present]} - fixed for layer in range(lay.count)]
    jumps_to = [set(lay.jump[layer]) - fixed for layer in range(lay.count)]
    offsets, matrix = _stencil_matrix(grid.kernel)
    per_row = max(1, CHUNK // (len(offsets) * 2 * 4 * cols))
    everywhere: Box = (0, rows, 0, cols)
    changed: dict[int, Box] = {}
    iterations, converged = 0, False
    while iterations < grid.horizon:
        iterations += 1
        new = {}
        for layer in range(lay.count):
            box: Box | None = everywhere if iterations == 1 else None
            for target in moves_to[layer] & changed.keys():
                box = _union(box, _grown(changed[target], radius, grid.shape))
            for target in jumps_to[layer] & changed.keys():
                box = _union(box, changed[target])
            if box is None:
                continue
            parts = []
            for band in _bands(box, per_row):
                best, moves, jump = _sweep(grid, values, layer, band, offsets, matrix)
                if layer in kept:
                    _carry(heading[layer], jumped[layer], values[:, layer], band, best, moves, jump)
                parts.append(best)
            new[layer] = (box, np.concatenate(parts, axis=1))
        changed = {}
        for layer, (box, best) in new.items():
            r0, r1, c0, c1 = box
            old = values[:, layer, r0:r1, c0:c1]
            moved = _extent((np.abs(best - old) > tol).any(axis=0), box)
            if moved is not None:
                changed[layer] = moved
            values[:, layer, r0:r1, c0:c1] = best
        if not changed:
            converged = True
            break
    value = np.zeros((n, rows, cols), np.float32)
    table = np.zeros((n, rows, cols), np.int16)
    epsilon = np.zeros((n, rows, cols), np.int8)
    for q in range(n):
        if lay.start[q] >= 0:
            value[q] = values[0, lay.start[q]]
        if first[q] >= 0:
            table[q], epsilon[q] = heading[int(first[q])], jumped[int(first[q])]
    safe, sure = safe_region(grid)
    table[safe], epsilon[safe] = sure[safe], 0
    return Bound(np.clip(value, 0.0, 1.0), table, epsilon, safe, iterations, converged)


def _sweep(
    grid: BoundGrid,
    values: np.ndarray,
    layer: int,
    band: Box,
    offsets: list[tuple[int, int]],
    matrix: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One Bellman update of ``layer`` over the cells of ``band``, for both value functions:
    (best [2, h, w], each heading's expectation [A, 2, h, w], the ε-edge each takes [2, h, w])."""
    r0, r1, c0, c1 = band
    there = grid.arrive(values, grid.layers.move[layer], band)
    seen = np.stack([grid.shifted(there, dr, dc) for dr, dc in offsets])
    moves = (matrix @ seen.reshape(len(offsets), -1)).reshape(-1, 2, r1 - r0, c1 - c0)
    best = moves.max(axis=0)
    jump = np.zeros(best.shape, np.int8)
    for e, target in enumerate(grid.layers.jump[layer], start=1):
        there_v = values[:, target, r0:r1, c0:c1]
        jump[there_v > best] = e
        best = np.maximum(best, there_v)
    return best, moves, jump


def _carry(
    heading: np.ndarray,
    jumped: np.ndarray,
    before: np.ndarray,
    band: Box,
    best: np.ndarray,
    moves: np.ndarray,
    jump: np.ndarray,
) -> None:
    """Set the table's action in the cells of ``band`` where the second value function rose by
    more than ``PROGRESS`` or, while it is still 0 there (no success before the step limit), the
    first did (``before`` [2, H, W]: the values before this iteration)."""
    r0, r1, c0, c1 = band
    old = before[:, r0:r1, c0:c1]
    step = np.float32(PROGRESS)
    for which, rose in (
        (0, (best[0] > old[0] + step) & (best[1] == 0)),
        (1, best[1] > old[1] + step),
    ):
        if rose.any():
            expect = moves[:, which].reshape(moves.shape[0], -1)
            heading[r0:r1, c0:c1][rose] = expect[:, np.flatnonzero(rose)].argmax(axis=0)
            jumped[r0:r1, c0:c1][rose] = jump[which][rose]


def start_values(
    value: np.ndarray, factor: int, ldba: LDBA, lmap: LabelledMap, points: np.ndarray
) -> np.ndarray:
    """The ceiling of a rover starting at each of ``points`` [N, 2] (metres): the value of its
    cell in the state the start's label sends q0 to, as ``ProductEnv.reset`` reads it."""
    delta = build_tables(ldba, lmap.classes).delta
    q = delta[ldba.initial][lmap.label_at(points)]
    row, col = lmap.pixel_of(points)
    return value[q, row // factor, col // factor].astype(np.float64)


def start_map(value: np.ndarray, factor: int, ldba: LDBA, lmap: LabelledMap) -> np.ndarray:
    """float [rows, cols]: the ceiling of a start at each pixel (its cell's value in
    Δ(q0, L(pixel))), NaN where that label sends q0 into a sink."""
    tables = build_tables(ldba, lmap.classes)
    q = tables.delta[ldba.initial][lmap.labels.astype(np.int64)]
    rows, cols = lmap.shape
    rr, cc = np.mgrid[0:rows, 0:cols]
    out = value[q, rr // factor, cc // factor].astype(np.float64)
    out[tables.sinks[q]] = np.nan
    return out
