"""The parts of an LDBA in a given automaton: Q_N / Q_D (paper, Def. 4) and the sink set N (Def. 5).

``is_limit_deterministic`` finds the largest deterministic part closed under successors and
says whether every accepting set lies in it (or names the states and letters that prevent it);
``sink_components`` is the union N of the non-accepting components that cannot be left.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ltlsynth.automata.analysis.graph import (
    has_internal_letter_edge,
    predecessors,
    successors,
)
from ltlsynth.automata.analysis.scc import strong_components
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.guards import format_guard

__all__ = ["LimitDeterminism", "is_limit_deterministic", "sink_components"]


@dataclass(frozen=True)
class LimitDeterminism:
    """Result of ``is_limit_deterministic``: Def. 4's partition Q_N / Q_D, or why there is none.

    ``q_d`` is the largest set of states that is closed under successors (labelled and ε),
    has no ε-edges and at most one successor per letter; the automaton is limit-deterministic
    iff every accepting set lies inside it. A missing move is allowed (read it as a move into
    an implicit rejecting sink); ``complete`` says whether Q_D has no missing move.
    """

    ok: bool
    q_n: frozenset[int]
    q_d: frozenset[int]
    complete: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


def _first_conflict(aut: Automaton, q: int) -> tuple[Guard, int, int] | None:
    """Letters on which q has two labelled successors, and those two successors, or None:
    the first move (in ``out`` order) that shares a letter with an earlier one, and the first
    such earlier move. The earlier moves' union is kept, so a deterministic state costs one
    test per move rather than one per pair of moves."""
    earlier = []
    seen = aut.alphabet.false
    for e in aut.out(q):
        if seen.meets(e.guard):
            other = next(o for o in earlier if o.guard.meets(e.guard))
            return other.guard & e.guard, other.dst, e.dst
        earlier.append(e)
        seen |= e.guard
    return None


def is_limit_deterministic(
    aut: Automaton, describe: Callable[[int], str] = "state {}".format
) -> LimitDeterminism:
    """Find the partition Q_N / Q_D of Def. 4, or say which accepting state reaches which
    state that has two successors on which letters (``describe`` names a state)."""
    eps_out = {s for s, _ in aut.epsilon}
    why: dict[int, str] = {}
    # a deterministic automaton (remembered from its construction) has no conflict to find
    disjoint = aut.known_deterministic() is True
    for q in range(aut.num_states):
        conflict = None if disjoint else _first_conflict(aut, q)
        if conflict is not None:
            clash, a, b = conflict
            if clash == aut.alphabet.true:
                letters = "every letter"
            else:
                letters = f"the letters of {format_guard(clash, aut.alphabet)}"
            why[q] = f"has two successors on {letters} ({describe(a)} and {describe(b)})"
        elif q in eps_out:
            why[q] = "has an ε-edge"
    bad = set(why)
    pred = predecessors(aut)
    todo = list(bad)
    parent: dict[int, int] = {}
    while todo:
        p = todo.pop()
        for q in pred[p]:
            if q not in bad:
                bad.add(q)
                parent[q] = p
                todo.append(q)
    q_d = frozenset(range(aut.num_states)) - bad
    q_n = frozenset(bad)
    full = aut.alphabet.true
    complete = all(aut.domain(q) == full for q in q_d)
    for j, f in enumerate(aut.acceptance):
        outside = sorted(f & q_n)
        if outside:
            q = outside[0]
            path = [q]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            reason = f"accepting {describe(q)} (in F{j + 1})"
            if len(path) > 1:
                reason += " reaches " + " -> ".join(map(describe, path[1:])) + ", which"
            reason += " " + why[path[-1]]
            return LimitDeterminism(False, q_n, q_d, complete, reason)
    return LimitDeterminism(True, q_n, q_d, complete)


def sink_components(aut: Automaton) -> frozenset[int]:
    """The set N of Def. 5: union of the SCCs that miss some accepting set and cannot be left.

    "Cannot be escaped": a component is a sink when no edge
    (labelled or ε) leaves it — a bottom SCC — and it does not meet every F_j (or it
    carries no cycle at all, e.g. a dead end). On trimmed automata (``reduce.trim``), these are
    exactly the states from which no accepting cycle is reachable, i.e. the sink.
    """
    succ = successors(aut)
    result: set[int] = set()
    for comp in strong_components(range(aut.num_states), succ.__getitem__):
        members = frozenset(comp)
        if any(d not in members for q in comp for d in succ[q]):
            continue  # an edge leaves the component
        accepting = has_internal_letter_edge(aut, members) and all(
            members & f for f in aut.acceptance
        )
        if not accepting:
            result |= members
    return frozenset(result)
