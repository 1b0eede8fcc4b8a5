"""Direct simulation (Etessami & Holzmann, CONCUR 2000; Somenzi & Bloem, CAV 2000) of an
ε-free state-based generalized Büchi automaton.

p directly simulates q when p is in every accepting set q is in and every move of q on a
letter is matched by a move of p on that letter to a state that simulates q's target (a
missing move is a move into a rejecting sink, so p must move wherever q does). Mutually
simulating states have the same language and may be merged, and an edge to a state that a
sibling edge's target strictly simulates may be dropped ("little brothers"): both reductions
keep the language of (generalized) Büchi automata. Used on the tableau GBA
(``ltl_to_gba.reduce``) and on the LDBA (``gba_to_ldba.passes.simulation``).
"""

from __future__ import annotations

from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["direct_simulation", "mutual_classes"]


def direct_simulation(aut: Automaton) -> list[int]:
    """``sim[q]`` = bitset of the states that directly simulate q (q itself included).

    Greatest fixpoint by refinement with a worklist: when a pair (q', p') is dropped, only
    the pairs (q, p) with edges q → q' and p → p' are checked again.
    """
    n, false = aut.num_states, aut.alphabet.false
    marks = [frozenset(j for j, f in enumerate(aut.acceptance) if q in f) for q in range(n)]
    outs = [[(e.guard, e.dst) for e in aut.out(q)] for q in range(n)]
    support = [false] * n
    pred: list[set[int]] = [set() for _ in range(n)]
    for q in range(n):
        for g, d in outs[q]:
            support[q] |= g
            pred[d].add(q)
    sim = [0] * n
    for q in range(n):
        for p in range(n):
            if marks[q] <= marks[p] and support[q].implies(support[p]):
                sim[q] |= 1 << p

    reach: dict[tuple[int, int], Guard] = {}  # (p, targets) -> letters p moves into targets

    def covered(p: int, targets: int) -> Guard:
        hit = reach.get((p, targets))
        if hit is None:
            hit = aut.alphabet.union(g2 for g2, p2 in outs[p] if targets >> p2 & 1)
            reach[p, targets] = hit
        return hit

    def holds(q: int, p: int) -> bool:
        return all(g.implies(covered(p, sim[q2])) for g, q2 in outs[q])

    todo = [(q, p) for q in range(n) for p in range(n) if p != q and sim[q] >> p & 1]
    while todo:
        removed = []
        for q, p in todo:
            if sim[q] >> p & 1 and not holds(q, p):
                sim[q] &= ~(1 << p)
                removed.append((q, p))
        todo = []
        seen: set[tuple[int, int]] = set()
        for q2, p2 in removed:
            for q in pred[q2]:
                row = sim[q]
                for p in pred[p2]:
                    if p != q and row >> p & 1 and (q, p) not in seen:
                        seen.add((q, p))
                        todo.append((q, p))
    return sim


def mutual_classes(sim: list[int]) -> tuple[list[int], list[int]]:
    """The classes of mutual simulation: ``cls[q]`` numbers them in order of their first
    state, ``reps[c]`` is class c's first state."""
    n = len(sim)
    cls = [-1] * n
    reps: list[int] = []
    for q in range(n):
        if cls[q] != -1:
            continue
        cls[q] = len(reps)
        for p in range(q + 1, n):
            if cls[p] == -1 and sim[q] >> p & 1 and sim[p] >> q & 1:
                cls[p] = len(reps)
        reps.append(q)
    return cls, reps
