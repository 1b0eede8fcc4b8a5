"""The environment's success rule as a finite monitor of the automaton states a path visits.

``ProductEnv`` counts a trial a success when the path's own moves have made K full accepting
cycles (every set F_j visited since the previous cycle) and it then stayed out of the sink for
the dwell N and is in the accepting region — or it hits the step limit after the K-th cycle, in
the region (docs/environment.md). What the rule tracks (the cycles made, the sets visited in the
current cycle, the steps since the K-th cycle) is a deterministic function of q₁, q₂, …, so it
is a finite automaton read beside the LDBA: ``Rule.step``. The ceiling's dynamic programme
(``ltlsynth.env.bound``) runs over grid cells × the (automaton state, phase) pairs reachable
from the starts, the ``Layers``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ltlsynth.env.config import EnvConfig
from ltlsynth.env.product import ProductTables

__all__ = ["LOSE", "START", "WIN", "Layers", "Phase", "Rule", "success_layers"]


@dataclass(frozen=True, order=True)
class Phase:
    """Where a path stands in the rule: ``cycles`` made (K once they are all made), the accepting
    sets visited in the current cycle (``mask``, bit j = F_j; 0 once cycles = K) and ``dwell``,
    the steps since the K-th cycle (-1 before it; N once dwelt and still outside the region)."""

    cycles: int
    mask: int
    dwell: int


START = Phase(0, 0, -1)
"""A path's phase after ``reset``: the start's own label never counts."""
WIN = "win"
"""``Rule.step``'s answer for the step on which ``ProductEnv`` raises ``success``."""
LOSE = "lose"
"""``Rule.step``'s answer for a step into a sink (``terminated``)."""


@dataclass(frozen=True, eq=False)
class Rule:
    """The success rule of ``ProductEnv`` for automaton tables and an ``EnvConfig``."""

    set_bits: np.ndarray
    region: np.ndarray
    sinks: np.ndarray
    num_sets: int
    cycles: int
    dwell: int

    @classmethod
    def of(cls, tables: ProductTables, config: EnvConfig) -> Rule:
        """The rule ``ProductEnv(…, config=config)`` applies to automaton ``tables``."""
        return cls(
            tables.set_bits,
            tables.region & ~tables.sinks,
            tables.sinks,
            tables.num_sets,
            config.success_cycles,
            config.success_dwell,
        )

    def step(self, phase: Phase, q: int) -> Phase | str:
        """The phase after a step (a move or an ε-jump) into automaton state ``q``: ``LOSE`` at a
        sink, ``WIN`` where the environment raises ``success``, else the new ``Phase``."""
        if self.sinks[q]:
            return LOSE
        if phase.cycles < self.cycles:
            full = (1 << self.num_sets) - 1
            mask = phase.mask | int(self.set_bits[q])
            made = phase.cycles
            if full and mask == full:
                made, mask = made + 1, 0
            if made < self.cycles:
                return Phase(made, mask, -1)
            dwell = 0
        else:
            dwell = min(phase.dwell + 1, self.dwell)
        if dwell >= self.dwell and self.region[q]:
            return WIN
        return Phase(self.cycles, 0, dwell)

    def at_limit(self, phase: Phase, q: int) -> bool:
        """Whether a path in ``phase`` and automaton state ``q`` when the step limit hits counts
        as a success: the K cycles are made and q is in the accepting region."""
        return phase.cycles >= self.cycles and bool(self.region[q])


@dataclass(frozen=True, eq=False)
class Layers:
    """The reachable (automaton state, phase) pairs, numbered 0..L-1, and two fixed rows: ``lose``
    = L (value 0) and ``win`` = L + 1 (value 1). ``move[l, class]`` is the row a move onto a cell
    of that label class leads to, ``jump[l]`` the row of each ε-edge (targets in ascending order),
    ``final`` [L + 2] the value with no step left, ``start[q]`` the layer (q, START) or -1."""

    states: np.ndarray
    phases: tuple[Phase, ...]
    move: np.ndarray
    jump: tuple[tuple[int, ...], ...]
    final: np.ndarray
    start: np.ndarray

    @property
    def count(self) -> int:
        """L: the number of layers (without the two fixed rows)."""
        return len(self.phases)

    @property
    def lose(self) -> int:
        """The row of the sinks (value 0)."""
        return self.count

    @property
    def win(self) -> int:
        """The row of success (value 1)."""
        return self.count + 1

    def first(self, num_states: int) -> np.ndarray:
        """int64 [n]: each automaton state's first layer in order (starts first, then by the
        fewest steps from them), -1 for a state no layer has."""
        out = np.full(num_states, -1, np.int64)
        for layer in range(self.count - 1, -1, -1):
            out[self.states[layer]] = layer
        return out


def success_layers(
    epsilon: Sequence[tuple[int, ...]],
    tables: ProductTables,
    config: EnvConfig,
    classes: Iterable[int],
    start_states: Iterable[int],
) -> Layers:
    """The layers reachable from (q, START) for each of ``start_states`` by moves onto the label
    ``classes`` present (``tables.delta``) and by ε-edges (``epsilon[q]``, ascending),
    numbered breadth first."""
    rule = Rule.of(tables, config)
    present = sorted({int(c) for c in classes})
    index: dict[tuple[int, Phase], int] = {}
    order: list[tuple[int, Phase]] = []
    for q in sorted({int(s) for s in start_states}):
        if not tables.sinks[q]:
            index[q, START] = len(order)
            order.append((q, START))
    Edge = tuple[int, Phase | str]
    edges: list[tuple[list[Edge], list[Edge]]] = []
    i = 0
    while i < len(order):
        q, phase = order[i]
        moves: list[Edge] = [(t, rule.step(phase, t)) for t in tables.delta[q, present].tolist()]
        jumps: list[Edge] = [(t, rule.step(phase, t)) for t in epsilon[q]]
        for t, then in moves + jumps:
            if isinstance(then, Phase) and (t, then) not in index:
                index[t, then] = len(order)
                order.append((t, then))
        edges.append((moves, jumps))
        i += 1
    count = len(order)

    def row(edge: Edge) -> int:
        t, then = edge
        if isinstance(then, Phase):
            return index[t, then]
        return count + 1 if then == WIN else count

    move = np.full((count, tables.num_classes), count, np.int64)
    for layer, (moves, _) in enumerate(edges):
        for c, target in zip(present, moves, strict=True):
            move[layer, c] = row(target)
    final = np.zeros(count + 2, np.float32)
    final[count + 1] = 1.0
    for layer, (q, phase) in enumerate(order):
        final[layer] = float(rule.at_limit(phase, q))
    start = np.full(tables.num_states, -1, np.int64)
    for (q, phase), layer in index.items():
        if phase == START:
            start[q] = layer
    return Layers(
        states=np.array([q for q, _ in order], np.int64),
        phases=tuple(p for _, p in order),
        move=move,
        jump=tuple(tuple(row(t) for t in jumps) for _, jumps in edges),
        final=final,
        start=start,
    )
