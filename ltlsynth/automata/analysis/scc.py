"""Strongly connected components of small integer graphs, without networkx overhead.

The exact checks (product emptiness, merge verification) build many small graphs and ask for
their SCCs once each; an iterative Tarjan (Tarjan, SIAM J. Comput. 1972) over adjacency
lists is an order of magnitude faster there than building ``networkx`` graphs.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence

__all__ = ["cyclic_sccs"]


def cyclic_sccs(
    nodes: Iterable[Hashable],
    succ: Callable[[Hashable], Sequence[Hashable]],
    roots: Iterable[Hashable] | None = None,
) -> list[list[Hashable]]:
    """The SCCs of the graph on ``nodes`` (edges to other nodes ignored) that carry a cycle:
    more than one node, or one node with a self-loop. With ``roots``, only the SCCs
    reachable from those (within ``nodes``)."""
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
                if len(comp) > 1 or v in nexts:
                    found.append(comp)
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return found
