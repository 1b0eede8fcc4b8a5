"""Minimise: the bisimulation quotient of the LDBA under construction.

Contract: states with the same part (Q_N or Q_D), the same marks, moves into the same
classes on the same letters and ε-jumps into the same classes are merged; a transient state
(on no cycle: every run meets it at most once, so its marks are moot) also joins a
non-transient class with the same moves. The result has the same language; each class
keeps the name of a representative, the initial state's class the initial state's name.
"""

from __future__ import annotations

import networkx as nx

from ltlsynth.automata.analysis.graph import graph, transient_states
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["SWEEP_AFTER", "minimise"]

SWEEP_AFTER = 16
"""Rounds of plain refinement before one successors-first sweep: a chain of n states
(``X X … X a``) needs n rounds of O(n) each, the sweep splits it in one."""


def minimise(part: PartialLDBA) -> PartialLDBA:
    """Bisimulation quotient (part, marks, per-letter successor classes, ε-target classes);
    each class keeps the name of its representative (all members have the same language)."""
    aut, q_n, keys = part.automaton, part.q_n, part.names
    n = aut.num_states
    marks = [tuple(q in f for f in aut.acceptance) for q in range(n)]
    loose = transient_states(aut)
    eps: list[list[int]] = [[] for _ in range(n)]
    for s, d in aut.epsilon:
        eps[s].append(d)
    block = [0] * n
    for round_ in range(2 * n + 2):
        if round_ == SWEEP_AFTER:
            block = _sweep(aut, q_n, marks, eps, block)
        sigs = [_signature(aut, q, q_n, eps, block) for q in range(n)]
        init: dict[tuple, int] = {}
        new = [0] * n
        for q in range(n):
            key = (block[q], *sigs[q], marks[q])
            new[q] = init.setdefault(key, len(init))
        # a transient state joins a non-transient class with the same moves (marks moot)
        firm: dict[tuple, int] = {}
        for q in range(n):
            if q not in loose:
                firm.setdefault(sigs[q], new[q])
        for q in sorted(loose):
            target = firm.get(sigs[q])
            if target is not None:
                new[q] = target
        renum: dict[int, int] = {}
        new = [renum.setdefault(c, len(renum)) for c in new]
        if new == block or (len(set(new)) == len(set(block)) and _same_partition(new, block)):
            block = new
            break
        block = new
        if len(renum) == n:  # every state alone: no later round can split or join
            break
    m = max(block) + 1 if n else 0
    if block == list(range(n)) and not aut.names:
        return part  # nothing merges: the quotient would be the automaton itself
    rep = [-1] * m
    for q in range(n):
        if rep[block[q]] == -1 or (rep[block[q]] in loose and q not in loose):
            rep[block[q]] = q
    edges = [(block[e.src], block[e.dst], e.guard) for e in aut.edges if e.src == rep[block[e.src]]]
    epsilon = [(block[s], block[d]) for s, d in aut.epsilon if s == rep[block[s]]]
    acceptance = [{block[q] for q in f if q == rep[block[q]]} for f in aut.acceptance]
    new_aut = Automaton.build(
        aut.alphabet, m, {block[q] for q in aut.initial}, edges, acceptance, epsilon
    )
    # a class moves as its representative, whose moves into one class are joined
    new_aut.remember_deterministic(True if aut.known_deterministic() else None)
    named = [keys[r] for r in rep]
    for q in aut.initial:  # the initial state's class is named after the whole task
        named[block[q]] = keys[q]
    return PartialLDBA(new_aut, frozenset(block[q] for q in q_n), tuple(named))


def _same_partition(a: list[int], b: list[int]) -> bool:
    pairs = set(zip(a, b, strict=True))
    return len(pairs) == len(set(a)) == len(set(b))


def _signature(
    aut: Automaton, q: int, q_n: frozenset[int], eps: list[list[int]], block: list[int]
) -> tuple:
    """The part of q, its letter moves into classes (the letters as BDD nodes, canonical)
    and its ε-jumps into classes."""
    into = aut.letters_into(q, block)
    return (q in q_n, tuple(sorted(into.items())), frozenset(block[d] for d in eps[q]))


def _sweep(
    aut: Automaton,
    q_n: frozenset[int],
    marks: list[tuple[bool, ...]],
    eps: list[list[int]],
    block: list[int],
) -> list[int]:
    """One refinement of ``block`` that visits the strongly connected components successors
    first, each state's key reading the classes its successors already got in this sweep:
    a refinement (states split only where their moves differ), which the rounds of
    ``minimise`` then bring to its fixpoint."""
    g = graph(aut)
    dag = nx.condensation(g)
    members = dag.graph["mapping"]
    groups: list[list[int]] = [[] for _ in range(dag.number_of_nodes())]
    for q, c in members.items():
        groups[c].append(q)
    current = list(block)
    fresh: dict[tuple, int] = {}
    for c in reversed(list(nx.topological_sort(dag))):
        keys = [(block[q], *_signature(aut, q, q_n, eps, current), marks[q]) for q in groups[c]]
        for q, key in zip(groups[c], keys, strict=True):
            current[q] = len(block) + fresh.setdefault(key, len(fresh))  # not an old id
    renum: dict[int, int] = {}
    return [renum.setdefault(c, len(renum)) for c in current]
