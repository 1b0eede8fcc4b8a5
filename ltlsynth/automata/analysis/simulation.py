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

import functools
from collections.abc import Callable, Iterable, Sequence

from ltlsynth.automata.analysis.graph import predecessors
from ltlsynth.automata.analysis.scc import strong_components
from ltlsynth.automata.model.alphabet import BDD, Guard
from ltlsynth.automata.model.automaton import Automaton, Edge
from ltlsynth.automata.model.bdd import FALSE, bits

__all__ = [
    "bisimulation_classes",
    "direct_simulation",
    "first_members",
    "mutual_classes",
    "strictly_above",
]


_COVER_GUARDS = 32
"""``_covering`` compares the distinct guards into one target pairwise up to this many."""


def direct_simulation(aut: Automaton) -> tuple[int, ...]:
    """``sim[q]`` = bitset of the states that directly simulate q (q itself included).

    Computed on the bisimulation quotient: bisimilar states simulate each other, and p
    simulates q exactly when p's class simulates q's class in the quotient (the
    counter-degeneralized tableau of the Victoria sequence, 315 states, has 160 classes: a
    quarter of the pairs to check; that of the 100-term ``U`` chain over 5 propositions, 161
    states, has 81, found by a refinement cheaper than one pass of the simulation over its
    pairs). Greatest fixpoint by refinement with a
    worklist: the pairs that ``_covering`` proves are never checked; every other candidate
    pair is checked once in full; after that, dropping (q', p') can only break the one edge
    q → q' of a pair (q, p) with p → p', so only that edge is checked again. Remembered by
    the automaton's structure (names aside): the reductions of one translation meet the same
    automaton again (a reduction's last round, the tableaux of two forms).
    """
    block = bisimulation_classes(aut)
    if max(block, default=-1) + 1 == aut.num_states:
        return _simulation(aut.alphabet.false, aut.num_states, aut.edges, aut.acceptance)
    quotient = _quotient(aut, block)
    on_classes = _simulation(
        aut.alphabet.false, quotient.num_states, quotient.edges, quotient.acceptance
    )
    members = [0] * quotient.num_states
    for q, c in enumerate(block):
        members[c] |= 1 << q
    lifted = []
    for c in range(quotient.num_states):
        row = 0
        for d in bits(on_classes[c]):
            row |= members[d]
        lifted.append(row)
    return tuple(lifted[c] for c in block)


def bisimulation_classes(aut: Automaton) -> list[int]:
    """The coarsest partition of the states (classes numbered by first member) in which
    members share their marks and move on the same letters into the same classes. Signature
    refinement with a worklist: the first round reads each state's remembered domain (one
    class, into which every state moves), and after each split only the states with a move
    into a state that changed class are looked at again (a chain of n states takes n rounds
    of one state each, not of every state: the exclusive Victoria sequence's GBA)."""
    n = aut.num_states
    marks = [tuple(q in f for f in aut.acceptance) for q in range(n)]
    first: dict[tuple, int] = {}
    block = [first.setdefault((marks[q], aut.domain(q).node), len(first)) for q in range(n)]
    if len(first) in (1, n):  # one class: nothing tells states apart; n: nothing to split
        return block
    members: list[list[int]] = [[] for _ in first]
    for q, b in enumerate(block):
        members[b].append(q)
    pred = predecessors(aut)
    signature: list[frozenset[tuple[int, int]]] = [frozenset()] * n
    dirty: Iterable[int] = range(n)
    while True:
        for q in dirty:  # the others move into the classes they moved into before
            signature[q] = frozenset(aut.letters_into(q, block).items())
        changed: list[int] = []
        for b in sorted({block[q] for q in dirty}):
            parts: dict[frozenset[tuple[int, int]], list[int]] = {}
            for q in members[b]:
                parts.setdefault(signature[q], []).append(q)
            if len(parts) == 1:
                continue
            split = iter(parts.values())
            members[b] = next(split)  # the part of the first member keeps the number
            for part in split:
                for q in part:
                    block[q] = len(members)
                members.append(part)
                changed += part
        if not changed or len(members) == n:
            break
        dirty = sorted({p for q in changed for p in pred[q]})
    number: dict[int, int] = {}
    return [number.setdefault(b, len(number)) for b in block]


def first_members(block: Sequence[int]) -> list[int]:
    """For classes numbered by first member (``block[q]``: q's class), each class's first."""
    first: dict[int, int] = {}
    for q, c in enumerate(block):
        first.setdefault(c, q)
    return [first[c] for c in range(len(first))]


def _quotient(aut: Automaton, block: list[int]) -> Automaton:
    """The automaton of the classes: each class moves and is marked as its first member."""
    reps = set(first_members(block))
    edges = [(block[e.src], block[e.dst], e.guard) for e in aut.edges if e.src in reps]
    acceptance = [{block[q] for q in f if q in reps} for f in aut.acceptance]
    initial = {block[q] for q in aut.initial}
    return Automaton.build(aut.alphabet, len(reps), initial, edges, acceptance)


@functools.lru_cache(maxsize=64)
def _simulation(
    false: Guard, n: int, edges: tuple[Edge, ...], acceptance: tuple[frozenset[int], ...]
) -> tuple[int, ...]:
    """``direct_simulation`` of the automaton with these states, edges and accepting sets.

    Works on the guards' BDD nodes (``BDD.disj``, ``BDD.implies``): the checks below run
    millions of times on automata of a few hundred dense states (the Victoria sequence
    without exclusivity), where the ``Guard`` wrappers would be most of the cost."""
    moves: list[dict[int, int]] = [{} for _ in range(n)]  # moves[q][q2]: node of q → q2
    pred: list[set[int]] = [set() for _ in range(n)]
    for e in edges:
        moves[e.src][e.dst] = e.guard.node
        pred[e.dst].add(e.src)
    marked = _marked(acceptance, n)
    sure = _covering(moves, pred, marked)
    sim = _candidates(moves, marked, sure)
    matched = _matcher(moves, sim)
    preds = [sum(1 << p for p in pred[q]) for q in range(n)]  # pred as bitsets
    # states successors first (Tarjan's order of completion), so a pair's checks mostly read
    # pairs already settled (``F(p0 & F(p1 & …))`` over five labels: checking all pairs,
    # then again around each failure, went down the chain in waves); a state's own row
    # changes once its pairs are checked, so they ask the same unions of target letters
    order = [q for comp in strong_components(range(n), lambda q: tuple(moves[q])) for q in comp]
    rank = [0] * n
    for i, q in enumerate(order):
        rank[q] = i
    checked = [0] * n  # checked[q]: the states p checked to simulate q (and kept since)
    for q in order:
        needs = list(moves[q].items())
        lost = 0
        for p in sorted(bits(sim[q] & ~sure[q]), key=rank.__getitem__):
            if all(matched(g, p, q2) for q2, g in needs):
                checked[q] |= 1 << p
            else:
                lost |= 1 << p
        sim[q] &= ~lost
        # a checked pair with a move answered through a lost pair is checked again (one not
        # checked yet reads the relation when it is), round by round, each lost set at once
        rows = {q: lost} if lost else {}
        while rows:
            dropped: dict[int, int] = {}
            for q2, lost in rows.items():
                around = 0  # the states with a move into a state that stopped simulating q2
                for p2 in bits(lost):
                    around |= preds[p2]
                for q1 in pred[q2]:
                    g = moves[q1][q2]
                    for p1 in bits(sim[q1] & checked[q1] & around):
                        if not matched(g, p1, q2):
                            dropped[q1] = dropped.get(q1, 0) | 1 << p1
            for q1, gone in dropped.items():
                sim[q1] &= ~gone
            rows = dropped
    return tuple(sim)


def _marked(acceptance: tuple[frozenset[int], ...], n: int) -> list[int]:
    """``up[q]``: the bitset of the states in every accepting set q is in."""
    marks = [frozenset(j for j, f in enumerate(acceptance) if q in f) for q in range(n)]
    having: dict[frozenset[int], int] = {}  # distinct marks -> the states with exactly them
    for q, m in enumerate(marks):
        having[m] = having.get(m, 0) | 1 << q
    up = {m: sum(b for m2, b in having.items() if m <= m2) for m in having}
    return [up[m] for m in marks]


def _candidates(moves: list[dict[int, int]], marked: list[int], sure: list[int]) -> list[int]:
    """The pairs the refinement starts from: p may simulate q when p is in every accepting
    set q is in (``marked``) and p moves on every letter q moves on (``sim[q]``: a bitset of
    such p). A covering pair (``sure``) moves on q's letters by definition: only the others
    ask the implication, the one that costs a whole walk when it holds, and only when p
    moves on at least as many letters (the 1,000-term U chain: 500,000 pairs, none of them
    candidates, each a 1,000-deep walk otherwise)."""
    n = len(moves)
    support = [FALSE] * n
    for q in range(n):
        for g in moves[q].values():
            support[q] = BDD.disj(support[q], g)
    sim = list(sure)
    letters: list[int] = []  # an implication needs no more letters on the left
    for q in range(n):
        for p in bits(marked[q] & ~sure[q]):
            if not letters:
                letters = _letter_counts(support)
            if letters[q] <= letters[p] and BDD.implies(support[q], support[p]):
                sim[q] |= 1 << p
    return sim


def _letter_counts(nodes: list[int]) -> list[int]:
    """The nodes' densities (``BDD.density``) as integers over one common power of two:
    exact, and compared far faster than fractions."""
    density = [BDD.density(u) for u in nodes]
    scale = max(d.denominator for d in density)
    return [d.numerator * (scale // d.denominator) for d in density]


def _covering(moves: list[dict[int, int]], pred: list[set[int]], sim: list[int]) -> list[int]:
    """``sure[q]``: the states p of ``sim[q]`` (q itself included) that move into each of
    q's targets on at least q's letters there. Each answers q's moves with q's own targets,
    so it simulates q whatever the rest of the relation: the pairs are in the greatest
    fixpoint and the refinement never checks them (``p_i U … U p_n``: state i moves to every
    j ≥ i, so every state below covers every state above — O(n²) pairs that a pair-by-pair
    check would confirm in O(n³)). Guards into one target are compared by implication when
    they are few (``_COVER_GUARDS``), else only for equality."""
    holders: dict[tuple[int, int], int] = {}  # (target, letters): who moves there on ⊇ letters
    for q2, sources in enumerate(pred):
        into: dict[int, int] = {}  # guard into q2 -> bitset of the states moving on exactly it
        for s in sources:
            g = moves[s][q2]
            into[g] = into.get(g, 0) | 1 << s
        compare = len(into) <= _COVER_GUARDS
        for g, mask in into.items():
            if compare:
                for h, more in into.items():
                    if h != g and BDD.implies(g, h):
                        mask |= more
            holders[q2, g] = mask
    sure = []
    for q in range(len(moves)):
        mask = sim[q]
        for q2, g in moves[q].items():
            mask &= holders[q2, g]
            if not mask:
                break
        sure.append(mask | 1 << q)
    return sure


def _matcher(moves: list[dict[int, int]], sim: list[int]) -> Callable[[int, int, int], bool]:
    """``matched(g, p, q2)``: does p answer a move on letters g into q2, on every letter
    into a state that simulates q2 by the current ``sim`` (read at each call)? Remembers
    the letters p moves on into each set of its targets (a relation that loses a pair
    elsewhere leaves p's entry as it was), and each implication asked."""
    reach: dict[tuple[int, int], int] = {}  # (p, targets) -> letters p moves into targets
    known: dict[int, bool] = {}  # g << 32 | letters -> g ⇒ letters
    disj, implies = BDD.disj, BDD.implies
    succ = [sum(1 << p2 for p2 in out) for out in moves]  # each state's targets, a bitset

    def matched(g: int, p: int, q2: int) -> bool:
        targets = sim[q2] & succ[p]
        letters = reach.get((p, targets))
        if letters is None:
            letters = FALSE
            for p2, g2 in moves[p].items():
                if targets >> p2 & 1:
                    letters = disj(letters, g2)
            reach[p, targets] = letters
        key = g << 32 | letters
        hit = known.get(key)
        if hit is None:
            hit = known[key] = implies(g, letters)
        return hit

    return matched


def mutual_classes(sim: Sequence[int]) -> tuple[list[int], list[int]]:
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


def strictly_above(sim: Sequence[int], reps: Sequence[int]) -> list[int]:
    """Per class c (represented by ``reps[c]``): the bitset of the other classes whose
    representative simulates c's, the strict simulation on the quotient."""
    above = [0] * len(reps)
    for c, q in enumerate(reps):
        for d, p in enumerate(reps):
            if d != c and sim[q] >> p & 1:
                above[c] |= 1 << d
    return above
