"""Trim: the clean-up that starts the pipeline and follows every pass that changed something.

Contract: the states that are unreachable or cannot reach an accepting cycle go (their
moves become missing moves, i.e. moves into the sink that ``complete`` adds); the initial
state is renumbered 0, the others keep their order. The language is unchanged.
"""

from __future__ import annotations

from ltlsynth.automata.analysis.graph import productive, reachable
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["trim"]


def trim(part: PartialLDBA) -> PartialLDBA:
    """Drop unreachable states and those that cannot reach an accepting cycle."""
    aut = part.automaton
    useful = productive(aut) & reachable(aut)
    keep = sorted(aut.initial) + sorted(useful - aut.initial)
    if keep == list(range(aut.num_states)) and aut.initial == {0} and not aut.names:
        return part  # nothing goes and the initial state is 0: the same automaton
    new = {q: i for i, q in enumerate(keep)}
    edges = [(new[e.src], new[e.dst], e.guard) for e in aut.edges if e.src in new and e.dst in new]
    epsilon = [(new[s], new[d]) for s, d in aut.epsilon if s in new and d in new]
    acceptance = [[new[q] for q in f if q in new] for f in aut.acceptance]
    trimmed = Automaton.build(aut.alphabet, len(keep), [0], edges, acceptance, epsilon)
    q_n = frozenset(new[q] for q in part.q_n if q in new)
    return PartialLDBA(trimmed, q_n, tuple(part.names[q] for q in keep))
