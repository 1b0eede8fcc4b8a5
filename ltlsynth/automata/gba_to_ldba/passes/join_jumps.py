"""Join jumps: the ε-jumps of a Q_N state become one jump into a union state, where exact.

Pass contract: the result has the same language (unreachable targets are left for the
pipeline's trim), or is the input itself when no state has two such targets; the pipeline
keeps it only when it ends up smaller.

A Q_N state S that jumps to t_1 … t_m ∈ Q_D accepts, through its jumps, the union
L(t_1) ∪ … ∪ L(t_m). When the t_i move on pairwise disjoint sets of letters (their *domains*:
every other letter goes to the rejecting sink), the first letter decides which t_i a run
continues from, so one state u with all their moves (t_i's moves on t_i's domain) is
deterministic and has exactly that union as its language. u is entered only by ε-jumps, so
every run meets it at most once and its marks are irrelevant (it gets none). Replacing S's
jumps to the t_i by one jump to u keeps S's language; when the t_i are entered only by
such jumps they become unreachable and go, and the automaton shrinks by m - 1 states.

This is how, in ``F(c & ((X a & G(d -> X a)) | (X b & G(d -> X b))) & X X c)`` with exclusive
a and b, one jump serves both branches: which one is taken is visible on the next letter,
so the learner need not guess it. Targets are grouped greedily (in state order) into sets
with pairwise disjoint domains.
"""

from __future__ import annotations

from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.subsets import one_of
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["join_jumps"]


class _Union:
    """The name of a union state: the names of the states it joins."""

    def __init__(self, parts: list[object]) -> None:
        self.parts = parts

    def __str__(self) -> str:
        return one_of(str(p) for p in self.parts)


def join_jumps(part: PartialLDBA) -> PartialLDBA:
    """``part`` with the jumps of each Q_N state to targets with disjoint domains replaced by
    one jump to their union state (see the module docstring), or ``part`` itself when no
    state has two such targets."""
    aut, q_n, keys = part.automaton, part.q_n, part.names
    jumps: dict[int, list[int]] = {}
    for s, d in aut.epsilon:
        jumps.setdefault(s, []).append(d)
    if all(len(targets) < 2 for targets in jumps.values()):
        return part  # nothing to join (a DBA's 500,000 edges: no domains to compute)
    domain = {q: aut.domain(q) for q in range(aut.num_states)}
    unions: dict[frozenset[int], int] = {}
    new_eps: list[tuple[int, int]] = []
    for s in sorted(jumps):
        groups: list[tuple[int, list[int]]] = []  # (joint domain, targets)
        for t in sorted(jumps[s]):
            for i, (g, members) in enumerate(groups):
                if not g & domain[t]:
                    groups[i] = (g | domain[t], [*members, t])
                    break
            else:
                groups.append((domain[t], [t]))
        for _, members in groups:
            if len(members) == 1:
                new_eps.append((s, members[0]))
                continue
            key = frozenset(members)
            if key not in unions:
                unions[key] = aut.num_states + len(unions)
            new_eps.append((s, unions[key]))
    if not unions:
        return part
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    names = list(keys)
    for members, u in sorted(unions.items(), key=lambda x: x[1]):
        for t in sorted(members):
            edges += [(u, e.dst, e.guard) for e in aut.out(t)]
        names.append(_Union([keys[t] for t in sorted(members)]))
    joined = Automaton.build(
        aut.alphabet,
        aut.num_states + len(unions),
        aut.initial,
        edges,
        [sorted(f) for f in aut.acceptance],
        new_eps,
    )
    return PartialLDBA(joined, q_n, tuple(names))
