"""Language-preserving reductions of state-based generalized Büchi automata (without ε-edges).

* ``trim`` — keep the states that are reachable from the initial state and can reach an
  accepting cycle (SCC analysis with networkx; standard, e.g. Etessami & Holzmann,
  CONCUR 2000, and Somenzi & Bloem, CAV 2000, "remove states that cannot reach a fair SCC").
* ``clean_acceptance`` — a state outside every accepting SCC is visited finitely often on
  every run, so it is taken out of all accepting sets; then a set that contains every state
  of every accepting SCC, or that contains another set, is redundant and dropped (at least one
  set is kept). This is the SCC-based acceptance simplification of Somenzi & Bloem (2000).
* ``simulation_reduce`` — direct simulation (Etessami & Holzmann 2000; Somenzi & Bloem
  2000): p simulates q when p is in every accepting set q is in and every move of q on a
  letter is matched by a move of p on that letter to a state simulating q's target. States
  that simulate each other are merged (quotient), and an edge s→q is removed on the letters
  where s also moves to a state p that strictly simulates q ("little brothers"). Both
  preserve the language of (generalized) Büchi automata under direct simulation.
* ``renumber`` — states 0..n-1 in breadth-first order from the initial state, edges explored
  in order of their lowest letter, so equal inputs give byte-identical automata.

``reduce`` applies them until nothing changes. Parallel edges are merged by
``Automaton.build`` (one guard per (source, target) pair).
"""

from __future__ import annotations

import itertools

from ltlsynth.automata.analysis.graph import accepting_sccs, bfs_order, productive, reachable
from ltlsynth.automata.analysis.simulation import (
    bisimulation_classes,
    direct_simulation,
    first_members,
    mutual_classes,
    strictly_above,
)
from ltlsynth.automata.model.alphabet import BDD, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.bdd import FALSE, bits
from ltlsynth.errors import AutomatonError

__all__ = [
    "SIMULATION_LIMIT",
    "clean_acceptance",
    "reduce",
    "renumber",
    "settled_states",
    "simulation_reduce",
    "trim",
]

SIMULATION_LIMIT = 1500
"""Above this many states the (quadratic) simulation step is skipped; the rest still runs."""


def empty_automaton(aut: Automaton) -> Automaton:
    """The one-state automaton with no edges: the empty language over ``aut``'s alphabet."""
    return Automaton.build(aut.alphabet, 1, [0], [], [[] for _ in aut.acceptance] or [[]])


def trim(aut: Automaton) -> Automaton:
    """Keep only states that are reachable and can reach an accepting cycle."""
    useful = reachable(aut) & productive(aut)
    if not useful & aut.initial:
        return empty_automaton(aut)
    if len(useful) == aut.num_states:
        return aut
    return aut.restricted(sorted(aut.initial & useful) + sorted(useful - aut.initial))


def clean_acceptance(aut: Automaton) -> Automaton:
    """Remove transient states from the accepting sets and drop redundant sets."""
    sccs = accepting_sccs(aut)
    inside = frozenset().union(*sccs) if sccs else frozenset()
    sets = [f & inside for f in aut.acceptance]
    kept: list[frozenset[int]] = []
    for j, f in enumerate(sets):
        if f >= inside and len(sets) > 1:
            continue
        if any(
            g < f or (g == f and i < j) for i, g in enumerate(sets) if i != j and not g >= inside
        ):
            continue
        kept.append(f)
    if not kept:
        kept = [inside]
    if tuple(kept) == aut.acceptance:
        return aut
    return aut.with_acceptance(kept)


def simulation_reduce(aut: Automaton) -> Automaton:
    """Quotient by mutual direct simulation, then prune edges to strictly simulated targets."""
    if aut.epsilon:
        raise AutomatonError("simulation reduction expects an automaton without ε-edges")
    n = aut.num_states
    if n > SIMULATION_LIMIT:
        return aut
    if aut.is_deterministic:
        # deterministic: mutual simulation is bisimilarity, and no two moves of a state share
        # a letter, so nothing is a little brother (the U chain's reduced GBA, 150 states
        # and 11,000 edges: no simulation to compute)
        block = bisimulation_classes(aut)
        if max(block, default=-1) + 1 == n:
            return aut  # nothing merges: the quotient would be the automaton itself
        cls = block
        reps = first_members(block)
        better = [0] * len(reps)
    else:
        sim = direct_simulation(aut)
        cls, reps = mutual_classes(sim)
        better = strictly_above(sim, reps)
    m = len(reps)
    by_src: dict[int, dict[int, int]] = {}  # class -> target class -> the letters (a node)
    for src, dst, guard in aut.edges:
        outs = by_src.setdefault(cls[src], {})
        d = cls[dst]
        outs[d] = BDD.disj(outs[d], guard.node) if d in outs else guard.node
    order = _Ranked(better)
    space = aut.alphabet.space
    edges = []
    chains = True  # every state's kept targets totally ordered by strict simulation
    for s, outs in by_src.items():
        kept, chain = _without_little_brothers(outs, order)
        chains = chains and chain
        edges += [(s, d, Guard(g, space)) for d, g in kept]
    # members of a class simulate each other, so they lie in the same accepting sets
    acceptance = [{c for c in range(m) if reps[c] in f} for f in aut.acceptance]
    names = [aut.names[q] for q in reps] if aut.names else []
    result = Automaton.build(
        aut.alphabet, m, {cls[q] for q in aut.initial}, edges, acceptance, names=names
    )
    # members of a class move on the same letters, and a little brother's letters stay with
    # the move that pruned it: each class moves on its representative's letters
    result.remember_domains((c, aut.domain(q)) for c, q in enumerate(reps))
    # a kept move avoids the letters of every move into a target above its own, so moves
    # into a chain of targets have disjoint guards (a deterministic quotient stays so)
    return result.remember_deterministic(True if chains and len(result.initial) == 1 else None)


def _one_chain(ranks: list[int], order: _Ranked) -> bool:
    """Are the classes of these ranks (ascending) pairwise comparable by strict simulation?
    A class ranks after those above it, and strict simulation is transitive, so checking
    each class against the next lower rank suffices."""
    return all(order.above[r] >> low & 1 for low, r in itertools.pairwise(ranks))


class _Ranked:
    """The strict simulation on classes (``better[d]``: a bitset of the classes above d)
    over ranks: a linear extension, fewest classes above first, so a class ranks after
    every class above it, and the highest rank of a set of classes is one of its lowest."""

    def __init__(self, better: list[int]) -> None:
        by_rank = sorted(range(len(better)), key=lambda d: (better[d].bit_count(), d))
        self.rank = [0] * len(better)
        for r, d in enumerate(by_rank):
            self.rank[d] = r
        self.at = by_rank  # at[r]: the class of rank r
        self.above = [0] * len(better)  # above[r]: the ranks of the classes above class at[r]
        for r, d in enumerate(by_rank):
            mask = 0
            for d2 in bits(better[d]):
                mask |= 1 << self.rank[d2]
            self.above[r] = mask


def _without_little_brothers(
    outs: dict[int, int], order: _Ranked
) -> tuple[list[tuple[int, int]], bool]:
    """One state's moves (target -> its letters, a BDD node), each without the letters on
    which a sibling move reaches a strictly simulating target (on nodes, not guards: the
    1,000-term U chain has 500,000 moves), and whether the kept targets form one chain of
    strict simulation.

    In rank order a target above d comes first. When the targets form one chain (``p0 U …
    U p999``: each state's 1,000), the targets above d are all those before it, so its
    letters lose those of the moves before it. Otherwise, strict simulation being
    transitive, the letters that reach a target above d are those of the lowest targets
    above d together with the letters above *them*: one union per lowest target, found by
    taking the highest rank left and removing what lies above it."""
    rank, at = order.rank, order.at
    ranks = sorted(rank[d] for d in outs)
    if _one_chain(ranks, order):  # each move keeps the letters of no move before it
        targets = [at[r] for r in ranks]
        claimed = BDD.claims([outs[d] for d in targets])
        return [(d, g) for d, g in zip(targets, claimed, strict=True) if g != FALSE], True
    disj, diff = BDD.disj, BDD.diff
    kept = []
    present = 0
    for r in ranks:
        present |= 1 << r
    reaching_above: dict[int, int] = {}  # d -> the letters of the moves into targets above d
    for r in ranks:
        d = at[r]
        left = order.above[r] & present
        letters = FALSE
        while left:
            top = left.bit_length() - 1  # a lowest target above d
            d2 = at[top]
            letters = disj(letters, disj(outs[d2], reaching_above[d2]))
            left &= ~(order.above[top] | 1 << top)
        reaching_above[d] = letters
        g = diff(outs[d], letters)
        if g != FALSE:
            kept.append((d, g))
    return kept, _one_chain(sorted(rank[d] for d, _ in kept), order)


def renumber(aut: Automaton) -> Automaton:
    """States in breadth-first order from the initial states; unreachable states are dropped."""
    order = bfs_order(aut)
    if order == list(range(aut.num_states)):
        return aut
    return aut.restricted(order)


def _size(aut: Automaton) -> tuple:
    return (aut.num_states, len(aut.edges), tuple(sorted(map(len, aut.acceptance))), aut.edges)


def settled_states(aut: Automaton, *, simulation: bool = True) -> int | None:
    """The states ``reduce(aut, simulation=simulation)`` will have, when known without
    reducing: the useful states when no pass can merge them (no simulation, or more than
    ``SIMULATION_LIMIT`` of them: acceptance clean-up keeps every accepting cycle, so no
    later trim or renumbering drops a state); else None. Lets a candidate that cannot win
    go unreduced (the 1,000-term U chain's counter tableau: 1,999 states, 1M edges)."""
    useful = reachable(aut) & productive(aut)
    if not useful & aut.initial:
        return 1
    if simulation and not aut.epsilon and len(useful) <= SIMULATION_LIMIT:
        return None
    return len(useful)


def reduce(aut: Automaton, *, simulation: bool = True) -> Automaton:
    """All reductions above, repeated to a fixpoint, then ``renumber``. Trimmed once: every
    pass keeps each state's language, so a productive state stays productive, and
    ``renumber`` drops what became unreachable (the 1,000-term U chain: a second backward
    search over 500,000 edges that could not drop a state). A round whose simulation step
    changes nothing is the last: the next would meet the same automaton renumbered (the
    counter tableau of a 7-client arbiter: 672 states, a second bisimulation of 0.8 s)."""
    aut = trim(aut)
    for _ in range(20):
        before = _size(aut)
        aut = clean_acceptance(aut)
        reduced = simulation_reduce(aut) if simulation and not aut.epsilon else aut
        settled = reduced is aut
        aut = renumber(reduced)
        if settled or _size(aut) == before:
            break
    return aut
