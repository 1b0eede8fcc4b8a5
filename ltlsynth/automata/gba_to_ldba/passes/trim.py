"""Trim: the clean-up that starts the pipeline and follows every pass that changed something.

Contract: the states that are unreachable or cannot reach an accepting cycle go (their
moves become missing moves, i.e. moves into the sink that ``complete`` adds); the initial
state is renumbered 0, the others keep their order. The language is unchanged.
"""

from __future__ import annotations

from ltlsynth.automata.analysis.graph import productive, reachable
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA

__all__ = ["trim"]


def trim(part: PartialLDBA) -> PartialLDBA:
    """Drop unreachable states and those that cannot reach an accepting cycle."""
    aut = part.automaton
    useful = productive(aut) & reachable(aut)
    keep = sorted(aut.initial) + sorted(useful - aut.initial)
    if keep == list(range(aut.num_states)) and aut.initial == {0} and not aut.names:
        return part  # nothing goes and the initial state is 0: the same automaton
    new = {q: i for i, q in enumerate(keep)}
    q_n = frozenset(new[q] for q in part.q_n if q in new)
    return PartialLDBA(aut.restricted(keep, names=()), q_n, tuple(part.names[q] for q in keep))
