"""The accepting frontier 𝔸 and its update Acc (paper, Def. 7), as pure functions.

The product environment (``env.product``) rewards r_p when the new automaton state lies in
the frontier (eq. 6) and then updates it with ``acc``; nothing else reads it.

A frontier is a frozenset of accepting-set indices j (standing for F_j), initially all of
them. One step with the new automaton state q:

1. q lies in no F_j of the frontier: 𝔸 is unchanged (Def. 7, "otherwise"; a set already
   removed from 𝔸 is not removed again).
2. q lies in some sets of the frontier but not all of them: those sets are removed
   (Def. 7, first case, applied to every F_j that contains q at once).
3. q lies in every set of the frontier (Def. 7, second case: 𝔸 = F_j): the frontier
   *resets* to all sets except those containing q.
4. Where 3. leaves nothing — q lies in every accepting set, which includes every
   accepting state of a one-set (Büchi) automaton — the frontier resets to all sets.
   Def. 7 read literally would give the empty frontier here, after which no state would
   ever be rewarded again; the paper's text ("once all of the sets are visited, 𝔸 is
   reset") and its single-set experiments need the full reset.

``in_frontier`` is the r_p condition of eq. 6: q lies in some F_j with j ∈ 𝔸. Every function
takes the accepting sets as a tuple of state sets, or anything with ``.acceptance`` (an
``LDBA`` or ``Automaton``); ``initial_frontier`` also takes the number of sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["FrontierStep", "acc", "in_frontier", "initial_frontier", "step"]

Frontier = frozenset[int]


def _sets(source: Any) -> tuple[frozenset[int], ...]:
    return tuple(getattr(source, "acceptance", source))


def initial_frontier(source: Any) -> Frontier:
    """𝔸_0 = {F_1..F_f}: the indices 0..f-1 (``source`` is f, the sets, or an automaton)."""
    count = source if isinstance(source, int) else len(_sets(source))
    return frozenset(range(count))


@dataclass(frozen=True)
class FrontierStep:
    """The frontier after one step, whether the step reset it, and the sets q visited."""

    frontier: Frontier
    reset: bool
    visited: frozenset[int]


def step(source: Any, q: int, frontier: Frontier) -> FrontierStep:
    """Acc(q, 𝔸) with the reset flag (see the module docstring for the four cases)."""
    sets = _sets(source)
    visited = frozenset(j for j, f in enumerate(sets) if q in f)
    hit = visited & frontier
    if not hit:
        return FrontierStep(frozenset(frontier), False, visited)
    rest = frozenset(frontier) - hit
    if rest:
        return FrontierStep(rest, False, visited)
    fresh = initial_frontier(len(sets)) - visited
    return FrontierStep(fresh or initial_frontier(len(sets)), True, visited)


def acc(source: Any, q: int, frontier: Frontier) -> Frontier:
    """Acc(q, 𝔸) of Def. 7: the frontier after visiting q."""
    return step(source, q, frontier).frontier


def in_frontier(source: Any, q: int, frontier: Frontier) -> bool:
    """Is q in some F_j of the frontier (the r_p case of eq. 6)?"""
    sets = _sets(source)
    return any(q in sets[j] for j in frontier)
