"""Exact language inclusion and emptiness of automata, by product constructions.

* ``deterministic_inclusions`` — for the deterministic, ε-free part D of an automaton:
  all pairs (t, d) of D states with L(t) ⊆ L(d). With d deterministic, a word of L(t) \\ L(d)
  is a run of the pair automaton (t's runs × d's unique run, a missing move of d going to a
  rejecting ⊥) that ends in an SCC meeting every accepting set on t's side while avoiding
  some set F_j on d's side. One pair graph over D × (D ∪ {⊥}) answers every pair at once
  (backward reachability from those SCCs).
* ``intersection_empty`` — L(a) ∩ L(b) = ∅ for two generalized Büchi automata (``a`` may
  have ε-edges): product emptiness, an SCC that reads a letter and meets every set of both.

Both are the standard product constructions for inclusion/emptiness (e.g. Baier & Katoen,
*Principles of Model Checking*, 2008, §4.4 and §5.2); they are exact, not simulations.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable

from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.model.alphabet import BDD, Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = [
    "BOTTOM",
    "Product",
    "deterministic_inclusions",
    "deterministic_moves",
    "intersection_empty",
    "meeting_pairs",
]

BOTTOM = -1
"""⊥: the rejecting state a deterministic state's missing moves lead to."""


def deterministic_moves(aut: Automaton, y: int, guard: Guard) -> list[tuple[Guard, int]]:
    """The letters of ``guard`` split by the successor of deterministic state y on them (⊥ for
    a missing move): symbolic, one part per edge that meets ``guard``."""
    if y == BOTTOM:
        return [(guard, BOTTOM)]
    out = []
    rest = guard
    for e in aut.out(y):
        g = guard & e.guard
        if g:
            out.append((g, e.dst))
            rest &= ~e.guard
    if rest:
        out.append((rest, BOTTOM))
    return out


@functools.lru_cache(maxsize=1 << 16)
def meeting_pairs(xs: tuple[Guard, ...], ys: tuple[Guard, ...]) -> tuple[tuple[int, int], ...]:
    """The index pairs (i, j), sorted, for which ``xs[i]`` and ``ys[j]`` share a letter; the
    guards of each list must be pairwise disjoint (a deterministic state's moves). A guard
    that is also in the other list meets only its twin there, so congruent states pair up in
    linear time; the rest are found by ``BDD.meeting``. Remembered: the product checks ask
    about the same guard lists again and again while their targets change."""
    at = {g: j for j, g in enumerate(ys)}
    twins = {i: at[g] for i, g in enumerate(xs) if g in at}
    taken = set(twins.values())
    left = [i for i in range(len(xs)) if i not in twins]
    right = [j for j in range(len(ys)) if j not in taken]
    met = BDD.meeting([xs[i].node for i in left], [ys[j].node for j in right])
    return tuple(sorted([*twins.items(), *((left[a], right[b]) for a, b in met)]))


def deterministic_inclusions(
    aut: Automaton, det: frozenset[int], left: Iterable[int] | None = None
) -> dict[int, frozenset[int]]:
    """``incl[t]`` = the states d of ``det`` with L(t) ⊆ L(d), for t in ``left`` (default:
    ``det``; any states, ε-free from there on). ``det`` must be closed under successors,
    ε-free and deterministic. The pair graph is plain adjacency lists (``analysis.scc``):
    ``redirect_jumps`` asks this of every LDBA it sees."""
    left = sorted(det if left is None else left)
    after: dict[tuple[int, int], list[int]] = {}  # (y, a guard's node) -> y's targets on it
    succ: dict[tuple[int, int], list[tuple[int, int]]] = {}
    todo = [(t, d) for t in left for d in det]
    seen = set(todo)
    while todo:
        x, y = node = todo.pop()
        nexts = succ[node] = []
        for e in aut.out(x):
            ys = after.get((y, e.guard.node))
            if ys is None:
                ys = after[y, e.guard.node] = [y2 for _, y2 in deterministic_moves(aut, y, e.guard)]
            nexts += [(e.dst, y2) for y2 in ys]
        for nxt in nexts:
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    # a word of L(t) \ L(d): a cycle meeting every set on t's side and avoiding one on d's
    bad: set[tuple[int, int]] = set()
    for f in aut.acceptance:
        avoiding = [v for v in succ if v[1] not in f]
        for comp in cyclic_sccs(avoiding, succ.__getitem__):
            if all(any(x in g for x, _ in comp) for g in aut.acceptance):
                bad.update(comp)
    pred: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for u, nexts in succ.items():
        for v in nexts:
            pred.setdefault(v, []).append(u)
    todo = list(bad)
    while todo:
        for u in pred.get(todo.pop(), ()):
            if u not in bad:
                bad.add(u)
                todo.append(u)
    return {t: frozenset(d for d in det if (t, d) not in bad) for t in left}


def intersection_empty(a: Automaton, b: Automaton) -> bool:
    """Is L(a) ∩ L(b) empty? ``a`` may have ε-edges (they move a alone), ``b`` has none."""
    return Product(a, b).empty(a.epsilon)


class Product:
    """The product of ``a``'s labelled edges with ε-free ``b``, for emptiness checks under
    changing ε-jumps of ``a``: each pair's letter moves are found once (a guard test per pair
    of edges) and shared by every check (``redirect_jumps`` asks up to 40 jump sets of one
    LDBA)."""

    def __init__(self, a: Automaton, b: Automaton) -> None:
        self.a, self.b = a, b
        self._moves: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def moves(self, node: tuple[int, int]) -> list[tuple[int, int]]:
        """The pairs one letter leads to from ``node`` (both automata move on it)."""
        hit = self._moves.get(node)
        if hit is None:
            x, y = node
            out = self.b.out(y)
            hit = self._moves[node] = sorted(
                {(e.dst, h.dst) for e in self.a.out(x) for h in out if e.guard.meets(h.guard)}
            )
        return hit

    def empty(self, jumps: Iterable[tuple[int, int]]) -> bool:
        """Is L(a) ∩ L(b) empty when ``a``'s ε-jumps are ``jumps`` (its own ones ignored)?
        The product accepts on an SCC that reads a letter and meets every set of both."""
        a, b = self.a, self.b
        eps: dict[int, list[int]] = {}
        for s, d in jumps:
            eps.setdefault(s, []).append(d)
        succ: dict[tuple[int, int], list[tuple[int, int]]] = {}
        todo = [(x, y) for x in a.initial for y in b.initial]
        seen = set(todo)
        while todo:
            x, y = node = todo.pop()
            nexts = self.moves(node)
            if x in eps:
                nexts = sorted({*nexts, *((x2, y) for x2 in eps[x])})
            succ[node] = nexts
            for nxt in nexts:
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        for comp in cyclic_sccs(succ, succ.__getitem__):
            if not all(any(x in f for x, _ in comp) for f in a.acceptance):
                continue
            if not all(any(y in f for _, y in comp) for f in b.acceptance):
                continue
            inside = set(comp)
            if any(v in inside for u in comp for v in self.moves(u)):
                return False
        return True
