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
from collections.abc import Callable, Iterable

import networkx as nx

from ltlsynth.automata.analysis.graph import backward_reachable
from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = [
    "BOTTOM",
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
    linear time; the rest are checked pairwise. Remembered: the product checks ask about the
    same guard lists again and again while their targets change."""
    at = {g: j for j, g in enumerate(ys)}
    twins = {i: at[g] for i, g in enumerate(xs) if g in at}
    taken = set(twins.values())
    rest = [(j, h) for j, h in enumerate(ys) if j not in taken]
    pairs = list(twins.items())
    for i, g in enumerate(xs):
        if i not in twins:
            pairs += [(i, j) for j, h in rest if g.meets(h)]
    return tuple(sorted(pairs))


def _bad_sccs(
    g: nx.DiGraph, left: Iterable[frozenset[int]], ok: Callable[[tuple[int, int]], bool]
) -> list[frozenset]:
    """Non-trivial SCCs of ``g`` restricted to nodes passing ``ok`` that meet every ``left``
    set on the first component."""
    sub = g.subgraph([v for v in g.nodes if ok(v)])
    found = []
    sets = list(left)
    for comp in nx.strongly_connected_components(sub):
        if len(comp) == 1:
            (v,) = comp
            if not sub.has_edge(v, v):
                continue
        if all(any(x in f for x, _ in comp) for f in sets):
            found.append(frozenset(comp))
    return found


def deterministic_inclusions(
    aut: Automaton, det: frozenset[int], left: Iterable[int] | None = None
) -> dict[int, frozenset[int]]:
    """``incl[t]`` = the states d of ``det`` with L(t) ⊆ L(d), for t in ``left`` (default:
    ``det``; any states, ε-free from there on). ``det`` must be closed under successors,
    ε-free and deterministic."""
    g = nx.DiGraph()
    left = sorted(det if left is None else left)
    for t in left:
        for d in det:
            g.add_node((t, d))
    todo = list(g.nodes)
    seen = set(todo)
    while todo:
        x, y = node = todo.pop()
        for e in aut.out(x):
            for _, y2 in deterministic_moves(aut, y, e.guard):
                nxt = (e.dst, y2)
                g.add_edge(node, nxt)
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
    bad: set = set()
    for f in aut.acceptance:
        for comp in _bad_sccs(g, aut.acceptance, lambda v, f=f: v[1] not in f):
            bad |= comp
    bad = backward_reachable(g, bad)
    return {t: frozenset(d for d in det if (t, d) not in bad) for t in left}


def intersection_empty(a: Automaton, b: Automaton) -> bool:
    """Is L(a) ∩ L(b) empty? ``a`` may have ε-edges (they move a alone), ``b`` has none.

    The product is accepting on an SCC that reads a letter and meets every set of both."""
    eps: dict[int, list[int]] = {}
    for s, d in a.epsilon:
        eps.setdefault(s, []).append(d)
    succ: dict[tuple[int, int], list[tuple[int, int]]] = {}
    letter: dict[tuple[int, int], set[tuple[int, int]]] = {}
    todo = [(x, y) for x in a.initial for y in b.initial]
    seen = set(todo)
    while todo:
        x, y = node = todo.pop()
        moves = {(e.dst, h.dst) for e in a.out(x) for h in b.out(y) if e.guard.meets(h.guard)}
        nexts = sorted(moves | {(x2, y) for x2 in eps.get(x, ())})
        succ[node] = nexts
        letter[node] = moves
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
        if any(v in inside for u in comp for v in letter[u]):
            return False
    return True
