"""Deterministic Büchi automata for a GBA, when they exist: powerset and breakpoint, verified.

``to_ldba`` tries these for a non-deterministic GBA (``weak_dba``, then ``buchi_dba``, then
``breakpoint_dba``: the first that exists) and keeps the result's LDBA when it is smaller.

For obligation properties (e.g. ``F p0 -> (!p1 U p0)``), the powerset construction with
acceptance decided per SCC gives a weak deterministic Büchi automaton (Dax, Eisinger &
Klaedtke, "Mechanizing the powerset construction for restricted classes of ω-automata",
ATVA 2007; Spot's WDBA minimisation). Each non-trivial SCC of the powerset automaton is made
accepting iff one of its cycles, reached by a path from the initial state, is a lasso the
GBA accepts. The result is only used after an exact check of language equality — two
product emptiness tests: GBA × (DBA's rejecting SCCs) and DBA's accepting SCCs × GBA of ¬φ —
so it is correct for every input, and simply not used when the property is no obligation.
"""

from __future__ import annotations

from collections import deque

import networkx as nx

from ltlsynth.automata.analysis.graph import explore
from ltlsynth.automata.analysis.language import intersection_empty
from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.gba_to_ldba.subsets import letter_classes, settle_round, subset_name
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.logic.semantics import Lasso

__all__ = ["breakpoint_dba", "buchi_dba", "weak_dba"]


def _classes(aut: Automaton, states: frozenset[int]) -> list[tuple[int, frozenset[int]]]:
    """The letter classes of a subset that lead somewhere (its powerset successors)."""
    return [(g, t) for g, (t,) in letter_classes(aut, [states]) if t]


def _letter(aut: Automaton, k: int) -> frozenset[str]:
    return aut.alphabet.letter_aps(k)


def _product_nonempty(a: Automaton, d: Automaton, d_target: frozenset[int]) -> bool:
    """Is there a word with an accepting run of ``a`` on which ``d`` ends in ``d_target``'s SCCs?"""
    start = [(q, p) for q in a.initial for p in d.initial]
    g = nx.DiGraph()
    g.add_nodes_from(start)
    todo = list(start)
    while todo:
        q, p = todo.pop()
        for e in a.out(q):
            for h in d.out(p):
                if e.guard.meets(h.guard):
                    nxt = (e.dst, h.dst)
                    if nxt not in g:
                        todo.append(nxt)
                    g.add_edge((q, p), nxt)
    for comp in nx.strongly_connected_components(g):
        if len(comp) == 1:
            (node,) = comp
            if not g.has_edge(node, node):
                continue
        if not all(p in d_target for _, p in comp):
            continue
        if all(any(q in f for q, _ in comp) for f in a.acceptance):
            return True
    return False


def weak_dba(gba: Automaton, negation: Automaton, limit: int) -> Automaton | None:
    """A weak deterministic Büchi automaton equal in language to ``gba``, or None.

    ``negation`` must be a GBA for the complement language (the tableau of ¬φ); ``limit``
    bounds the number of powerset states tried.
    """
    built = _powerset(gba, limit)
    if built is None:
        return None
    order, edges, parent = built
    n = len(order)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(n))
    out: dict[int, list[tuple[int, int]]] = {}
    for s, d, g in edges:
        graph.add_edge(s, d)
        out.setdefault(s, []).append((d, g))
    accepting: set[int] = set()
    for comp in nx.strongly_connected_components(graph):
        s = min(comp)
        if len(comp) == 1 and not graph.has_edge(s, s):
            continue
        prefix = []
        node = s
        while node in parent:
            node, k = parent[node]
            prefix.append(k)
        prefix.reverse()
        # a cycle through s inside the component (BFS back to s)
        back: dict[int, tuple[int, int]] = {}
        queue = deque([s])
        found = None
        while queue and found is None:
            x = queue.popleft()
            for d, g in out.get(x, []):
                if d not in comp:
                    continue
                k = g.lowest()
                if d == s:
                    found = (x, k)
                    break
                if d not in back:
                    back[d] = (x, k)
                    queue.append(d)
        assert found is not None
        loop = [found[1]]
        node = found[0]
        while node != s:
            node, k = back[node]
            loop.append(k)
        loop.reverse()
        word = Lasso(tuple(_letter(gba, k) for k in prefix), tuple(_letter(gba, k) for k in loop))
        if accepts(gba, word):
            accepting |= comp
    names = [subset_name(gba, subset) for subset in order]
    dba = Automaton.build(gba.alphabet, n, [0], edges, [sorted(accepting)], names=names)
    rejecting = frozenset(range(n)) - accepting
    if _product_nonempty(gba, dba, rejecting):
        return None
    if _product_nonempty(negation, dba, frozenset(accepting)):
        return None
    return dba


def buchi_dba(gba: Automaton, negation: Automaton, limit: int) -> Automaton | None:
    """A deterministic generalized Büchi automaton equal in language to ``gba``, or None.

    The powerset automaton (as in ``weak_dba``) with a guessed acceptance — a subset is in
    the j-th set when all its states are in the GBA's F_j, else when some member is — kept
    only after an exact check of both inclusions: the DBA × ``negation`` is empty, and no
    word accepted by the GBA makes the DBA's unique run avoid some set from some time on.
    Works for many recurrence properties such as ``G(p0 -> G((p1 & X F p2) -> ...))``.
    """
    built = _powerset(gba, limit)
    if built is None:
        return None
    order, edges, _ = built
    n = len(order)
    names = [subset_name(gba, subset) for subset in order]
    guesses = [
        lambda subset, f: all(q in f for q in subset),
        lambda subset, f: any(q in f for q in subset),
    ]
    for guess in guesses:
        acceptance = [
            [i for i, subset in enumerate(order) if guess(subset, f)] for f in gba.acceptance
        ]
        if any(not f for f in acceptance):
            continue
        dba = Automaton.build(gba.alphabet, n, [0], edges, acceptance, names=names)
        if not intersection_empty(dba, negation):
            continue
        if _misses_some_set(gba, dba):
            continue
        return dba
    return None


def _powerset(
    gba: Automaton, limit: int
) -> tuple[list[frozenset[int]], list[tuple[int, int, Guard]], dict[int, tuple[int, int]]] | None:
    """The reachable subsets of ``gba`` (from its single initial state) by ``explore``."""
    (q0,) = gba.initial
    return explore(frozenset((q0,)), lambda s: _classes(gba, s), limit)


def _misses_some_set(a: Automaton, d: Automaton) -> bool:
    """Is there a word accepted by ``a`` on which the deterministic ``d`` (complete or not)
    rejects: its run dies, or from some time on it avoids some accepting set of ``d``?"""
    dead = -1
    start = [(q, p) for q in a.initial for p in d.initial]
    g = nx.DiGraph()
    g.add_nodes_from(start)
    todo = list(start)
    while todo:
        q, p = node = todo.pop()
        for e in a.out(q):
            rest = e.guard
            nexts = []
            if p != dead:
                for h in d.out(p):
                    if e.guard.meets(h.guard):
                        nexts.append((e.dst, h.dst))
                        rest &= ~h.guard
            if rest:
                nexts.append((e.dst, dead))
            for nxt in nexts:
                if nxt not in g:
                    todo.append(nxt)
                g.add_edge(node, nxt)
    for f in d.acceptance:
        sub = g.subgraph([v for v in g.nodes if v[1] not in f])
        for comp in nx.strongly_connected_components(sub):
            if len(comp) == 1:
                (v,) = comp
                if not sub.has_edge(v, v):
                    continue
            if all(any(q in fa for q, _ in comp) for fa in a.acceptance):
                return True
    return False


def breakpoint_dba(gba: Automaton, negation: Automaton, limit: int) -> Automaton | None:
    """A deterministic Büchi automaton by the subset-and-breakpoint construction over the
    whole GBA, or None: states (R, B, j), R the reachable subset, B ⊆ R the states reached
    through F_j since the last breakpoint; when B = R the round for F_j ends. A round that
    ends infinitely often for every set gives an accepting run (König's lemma), so the DBA
    never accepts too much; that it accepts enough is not guaranteed, and is checked
    exactly as in ``buchi_dba`` before the result is used (Miyano & Hayashi, TCS 1984)."""
    f = len(gba.acceptance)
    if f == 0:
        return None
    (q0,) = gba.initial

    def normal(r: frozenset[int], b: frozenset[int], j: int) -> tuple:
        b, j, flag = settle_round(gba.acceptance, r, b, j)
        return (r, b, j, flag)

    def moves(key: tuple) -> list[tuple[Guard, tuple]]:
        r, b, j, _ = key
        return [
            (g2, normal(t, (t2 & t) | (t & gba.acceptance[j]), j))
            for g, t in _classes(gba, r)
            # g is one letter class of r, but b ⊆ r may split it further
            for g2, (t2,) in letter_classes(gba, [b], within=g)
        ]

    start = normal(frozenset((q0,)), frozenset((q0,)) & gba.acceptance[0], 0)
    built = explore(start, moves, limit)
    if built is None:
        return None
    order, edges, _ = built
    accepting = [i for i, key in enumerate(order) if key[3]]
    if not accepting:
        return None
    names = [
        subset_name(gba, r) + ("  [round complete]" if done else "") for r, _, _, done in order
    ]
    dba = Automaton.build(gba.alphabet, len(order), [0], edges, [accepting], names=names)
    if not intersection_empty(dba, negation) or _misses_some_set(gba, dba):
        return None
    return dba
