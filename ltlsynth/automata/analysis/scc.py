"""Strongly connected components of small integer graphs, without networkx overhead.

The exact checks (product emptiness, merge verification) build many small graphs and ask for
their SCCs once each; an iterative Tarjan (Tarjan, SIAM J. Comput. 1972) over adjacency
lists is an order of magnitude faster there than building ``networkx`` graphs, and on the
large automata (500,000 edges) it needs no graph object at all.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence

__all__ = ["cyclic_sccs", "strong_components"]


def strong_components(
    nodes: Iterable[Hashable],
    succ: Callable[[Hashable], Sequence[Hashable]],
    roots: Iterable[Hashable] | None = None,
) -> list[list[Hashable]]:
    """Every SCC of the graph on ``nodes`` (edges to other nodes ignored), a component after
    every component it reaches (reverse topological order: Tarjan's order of completion).
    With ``roots``, only the SCCs reachable from those (within ``nodes``)."""
    allowed = set(nodes)
    index: dict[Hashable, int] = {}
    low: dict[Hashable, int] = {}
    stack: list[Hashable] = []
    on: set[Hashable] = set()
    found: list[list[Hashable]] = []
    for root in allowed if roots is None else roots:
        if root in index or root not in allowed:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            nexts = succ(v)
            if i == 0:
                index[v] = low[v] = len(index)
                stack.append(v)
                on.add(v)
            while i < len(nexts) and (nexts[i] not in allowed or nexts[i] in index):
                w = nexts[i]
                if w in on:
                    low[v] = min(low[v], index[w])
                i += 1
            if i < len(nexts):
                work.append((v, i + 1))
                work.append((nexts[i], 0))
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                found.append(comp)
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return found


def cyclic_sccs(
    nodes: Iterable[Hashable],
    succ: Callable[[Hashable], Sequence[Hashable]],
    roots: Iterable[Hashable] | None = None,
) -> list[list[Hashable]]:
    """The SCCs of ``strong_components`` that carry a cycle: more than one node, or one
    node with a self-loop."""
    return [
        comp
        for comp in strong_components(nodes, succ, roots)
        if len(comp) > 1 or comp[0] in succ(comp[0])
    ]
