"""The state graph of an automaton and what it says: reachable, productive, transient states.

``graph`` is the networkx view (labelled and ε-edges alike) that the condensation questions
of the package are asked on, ``successors`` the same edges as adjacency lists, on which the
SCC questions here are answered (``scc.cyclic_sccs``: long chains without networkx's
overhead); ``accepting_sccs`` are the components that carry an
accepting cycle, ``productive`` the states that can reach one (the others are useless and
``trim`` drops them), ``transient_states`` the states on no cycle (every run meets each of
them at most once, so their marks are moot).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Iterable
from typing import TypeVar

import networkx as nx

from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = [
    "accepting_sccs",
    "bfs_order",
    "explore",
    "graph",
    "has_internal_letter_edge",
    "predecessors",
    "productive",
    "reachable",
    "successors",
    "transient_states",
]


def graph(aut: Automaton) -> nx.DiGraph:
    """The state graph of ``aut``: labelled and ε-edges alike (edge attribute ``eps``)."""
    g = nx.DiGraph()
    g.add_nodes_from(range(aut.num_states))
    for e in aut.edges:
        g.add_edge(e.src, e.dst, eps=False)
    for s, d in aut.epsilon:
        if not g.has_edge(s, d):
            g.add_edge(s, d, eps=True)
    return g


def reachable(aut: Automaton, sources: Iterable[int] | None = None) -> frozenset[int]:
    """States reachable (by labelled or ε-edges) from ``sources`` (default: the initial states)."""
    todo = list(aut.initial if sources is None else sources)
    seen = set(todo)
    eps: dict[int, list[int]] = {}
    for s, d in aut.epsilon:
        eps.setdefault(s, []).append(d)
    while todo:
        q = todo.pop()
        for nxt in [e.dst for e in aut.out(q)] + eps.get(q, []):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return frozenset(seen)


def has_internal_letter_edge(aut: Automaton, scc: frozenset[int]) -> bool:
    """Does some labelled edge stay inside ``scc`` (so a run can read letters forever there)?"""
    return any(e.dst in scc for q in scc for e in aut.out(q))


def successors(aut: Automaton) -> tuple[tuple[int, ...], ...]:
    """Each state's targets by labelled or ε-edges (once each), as adjacency lists
    (remembered by the automaton: the SCC questions of one automaton each ask for them)."""
    return aut.remembered("successors", _successors)


def _successors(aut: Automaton) -> tuple[tuple[int, ...], ...]:
    succ: list[list[int]] = [[] for _ in range(aut.num_states)]
    for e in aut.edges:
        succ[e.src].append(e.dst)
    _add_jumps(succ, aut.epsilon)
    return tuple(map(tuple, succ))


def _add_jumps(adjacent: list[list[int]], jumps: Iterable[tuple[int, int]]) -> None:
    """Append each jump (q, r) to ``adjacent[q]`` unless r is there already (a set per
    state reached: a Master LDBA's states have hundreds of edges and of jumps)."""
    present: dict[int, set[int]] = {}
    for q, r in jumps:
        have = present.get(q)
        if have is None:
            have = present[q] = set(adjacent[q])
        if r not in have:
            have.add(r)
            adjacent[q].append(r)


def predecessors(aut: Automaton) -> list[list[int]]:
    """Each state's sources by labelled edges (in edge order), then by ε-edges (once each)."""
    pred: list[list[int]] = [[] for _ in range(aut.num_states)]
    for e in aut.edges:
        pred[e.dst].append(e.src)
    _add_jumps(pred, ((d, s) for s, d in aut.epsilon))
    return pred


def accepting_sccs(aut: Automaton) -> list[frozenset[int]]:
    """SCCs that carry an accepting cycle: a letter-reading edge inside and a state of every F_j
    (remembered by the automaton)."""
    return list(aut.remembered("accepting_sccs", _accepting_sccs))


def _accepting_sccs(aut: Automaton) -> list[frozenset[int]]:
    result = []
    for comp in cyclic_sccs(range(aut.num_states), successors(aut).__getitem__):
        scc = frozenset(comp)
        if has_internal_letter_edge(aut, scc) and all(scc & f for f in aut.acceptance):
            result.append(scc)
    return sorted(result, key=min)


def productive(aut: Automaton) -> frozenset[int]:
    """States from which some accepting cycle can be reached (all others are useless;
    remembered by the automaton)."""
    return aut.remembered("productive", _productive)


def _productive(aut: Automaton) -> frozenset[int]:
    seen = set().union(*accepting_sccs(aut)) if aut.num_states else set()
    pred = predecessors(aut)
    todo = list(seen)
    while todo:
        for u in pred[todo.pop()]:
            if u not in seen:
                seen.add(u)
                todo.append(u)
    return frozenset(seen)


def transient_states(aut: Automaton) -> frozenset[int]:
    """States on no cycle: every run visits each of them at most once, so their marks are moot."""
    on_cycle = {
        q for comp in cyclic_sccs(range(aut.num_states), successors(aut).__getitem__) for q in comp
    }
    return frozenset(q for q in range(aut.num_states) if q not in on_cycle)


def bfs_order(aut: Automaton) -> list[int]:
    """The states reachable from the initial ones in breadth-first order, a state's edges
    taken by their lowest letter, then target, its ε-targets last: the canonical numbering
    that makes equal inputs give byte-identical automata. Only the edges into states not
    yet seen are sorted: the lowest letter of a fresh guard is a walk over its BDD (the
    1,000-term U chain's 500,000 guards, whose targets the first state already finds)."""
    order = []
    seen = set(aut.initial)
    todo = deque(sorted(aut.initial))
    lowest = aut.alphabet.space.lowest  # on the guards' nodes: the hot call
    while todo:
        q = todo.popleft()
        order.append(q)
        fresh = [e for e in aut.out(q) if e.dst not in seen]
        nexts = [e.dst for e in sorted(fresh, key=lambda e: (lowest(e.guard.node), e.dst))]
        for d in nexts + sorted(aut.epsilon_targets(q)):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return order


K = TypeVar("K", bound=Hashable)


def explore(
    start: K, moves: Callable[[K], Iterable[tuple[Guard, K]]], limit: int
) -> tuple[list[K], list[tuple[int, int, Guard]], dict[int, tuple[int, int]]] | None:
    """The states reachable from ``start`` in BFS order (each state's ``moves`` in their
    order), the edges (source, target, guard) between their numbers, and for each state but
    the first the number and lowest letter it was first reached from; None beyond ``limit``
    states."""
    index = {start: 0}
    order = [start]
    parent: dict[int, tuple[int, int]] = {}
    edges: list[tuple[int, int, Guard]] = []
    todo = deque([start])
    while todo:
        key = todo.popleft()
        src = index[key]
        for g, nxt in moves(key):
            dst = index.get(nxt)
            if dst is None:
                if len(order) >= limit:
                    return None
                dst = len(order)
                index[nxt] = dst
                order.append(nxt)
                parent[dst] = (src, g.lowest())
                todo.append(nxt)
            edges.append((src, dst, g))
    return order, edges, parent
