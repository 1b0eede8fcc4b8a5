"""What the subset and breakpoint constructions share: letter classes, rounds, state names.

Both the semi-determinisation (``semideterminize``) and the deterministic candidates
(``dba``) track sets of GBA states: ``letter_classes`` splits the letters by where those
sets go, ``settle_round`` is the breakpoint bookkeeping (Miyano & Hayashi, TCS 1984,
generalized to several accepting sets), and ``subset_name`` names a set of GBA states after
their obligations.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from ltlsynth.automata.model.alphabet import BDD, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.bdd import bits

__all__ = ["letter_classes", "obligation", "one_of", "settle_round", "subset_name"]


def letter_classes(
    aut: Automaton, groups: Sequence[frozenset[int]], within: Guard | None = None
) -> tuple[tuple[Guard, tuple[frozenset[int], ...]], ...]:
    """The letters of ``within`` (default: all) split by the successor set of each group:
    ``(guard, successors of each group)`` with disjoint guards, ordered by the successor sets
    (a class where a group has no successor is kept).

    Remembered per automaton: the variants of the semi-determinisation and the DBAs built
    from one GBA meet the same subsets and breakpoints (a third of the calls on a random
    size-50 formula's 122-state GBA)."""
    known = aut.remembered("letter_classes", lambda _: {})
    key = (tuple(groups), within)
    hit = known.get(key)
    if hit is None:
        hit = known[key] = _letter_classes(aut, groups, within)
    return hit


def _letter_classes(
    aut: Automaton, groups: Sequence[frozenset[int]], within: Guard | None
) -> tuple[tuple[Guard, tuple[frozenset[int], ...]], ...]:
    """``letter_classes``, computed. The letters are split by all distinct guards at once
    (``BDD.partition``), guards with the same targets joined first: the states of a subset
    share most of their guards (a breakpoint state's B is inside its R), and splitting per
    edge repeated the same splits (the dac-nest patterns: 4,700 calls, 9 million splits)."""
    start = aut.alphabet.true if within is None else within
    reached: dict[int, list[set[int]]] = {}  # guard node -> the targets of each group on it
    for i, states in enumerate(groups):
        for q in states:
            for e in aut.out(q):
                targets = reached.get(e.guard.node)
                if targets is None:
                    targets = reached[e.guard.node] = [set() for _ in groups]
                targets[i].add(e.dst)
    # guards with the same targets act as their union (which of them holds does not matter)
    alike: dict[tuple[frozenset[int], ...], int] = {}
    for g, more in reached.items():
        key = tuple(map(frozenset, more))
        alike[key] = BDD.disj(alike[key], g) if key in alike else g
    reach = list(alike)
    merged: dict[tuple[frozenset[int], ...], int] = {}
    for mask, letters in BDD.partition(start.node, list(alike.values())).items():
        chosen = [reach[i] for i in bits(mask)]
        targets = (
            tuple(frozenset().union(*(c[i] for c in chosen)) for i in range(len(groups)))
            if len(chosen) != 1
            else chosen[0]
        )
        merged[targets] = BDD.disj(merged[targets], letters) if targets in merged else letters
    space = start.space
    classes = [(Guard(node, space), targets) for targets, node in merged.items()]
    return tuple(sorted(classes, key=lambda x: [sorted(t) for t in x[1]]))


def settle_round(
    acceptance: Sequence[frozenset[int]], r: frozenset[int], b: frozenset[int], j: int
) -> tuple[frozenset[int], int, bool]:
    """The breakpoint (R, B, j) after completed rounds: while B = R the round for F_j is
    complete, j advances and B restarts as R ∩ F_j. Returns B, j and whether the last
    accepting set completed (the round of every set is then done: an accepting state)."""
    f = len(acceptance)
    flag = False
    rounds = 0
    while b == r and rounds < f:
        j += 1
        rounds += 1
        if j == f:
            j = 0
            flag = True
        b = r & acceptance[j]
    return b, j, flag


def obligation(gba: Automaton, q: int) -> str:
    """What GBA state q still has to satisfy: its tableau name without the bookkeeping."""
    if not gba.names or not gba.names[q]:
        return f"q{q}"
    return gba.names[q].split("  [", 1)[0]


def one_of(names: Iterable[str]) -> str:
    """One name for a choice between states: the name they share, or ``one of: a ; b``."""
    parts = sorted(set(names))
    return parts[0] if len(parts) == 1 else "one of: " + " ; ".join(parts)


def subset_name(gba: Automaton, subset: Iterable[int]) -> str:
    """A name for a set of GBA states: their obligations (tableau names, bookkeeping cut)."""
    return one_of(obligation(gba, q) for q in subset)
