"""Complete: the last step, from the LDBA under construction to the validated ``LDBA``.

Contract: every missing move goes to one rejecting sink (a state that already is one — a
lone ``true`` self-loop outside every accepting set, without ε-jumps — is reused, else one
is added), so the labelled part is complete as the learner needs it; states are renumbered
in BFS order (``analysis.graph.bfs_order``), names become text, and the sink set N of Def. 5
is computed. The language is unchanged; ``LDBA`` validates the result (Def. 4).
"""

from __future__ import annotations

from ltlsynth.automata.analysis.graph import bfs_order
from ltlsynth.automata.analysis.limit_determinism import sink_components
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton, Edge
from ltlsynth.automata.model.ldba import LDBA

__all__ = ["SINK_NAME", "complete"]

SINK_NAME = "sink: the task can no longer be satisfied"
"""The name of an added rejecting sink."""


def complete(part: PartialLDBA) -> LDBA:
    """The finished LDBA of ``part`` (see the module docstring)."""
    names = [str(name) for name in part.names]
    aut = _with_sink(part.automaton)
    names += [SINK_NAME] * (aut.num_states - len(names))
    order = bfs_order(aut)
    new = {q: i for i, q in enumerate(order)}
    aut = aut.restricted(order, names)
    q_n = frozenset(new[q] for q in part.q_n if q in new)
    q_d = frozenset(range(aut.num_states)) - q_n
    return LDBA(aut, q_n, q_d, sink_components(aut))


def _with_sink(aut: Automaton) -> Automaton:
    """``aut`` with its missing moves sent to one rejecting sink (an existing one if any)."""
    full = aut.alphabet.true
    missing = {}
    for q in range(aut.num_states):
        g = aut.domain(q)
        if g != full:
            missing[q] = full & ~g
    if not missing:
        return aut
    accepting = set().union(*aut.acceptance) if aut.acceptance else set()
    existing = [
        q
        for q in range(aut.num_states)
        if q not in accepting and not aut.epsilon_targets(q) and aut.loops_on_everything(q)
    ]
    sink = existing[0] if existing else aut.num_states
    edges = [*aut.edges, *(Edge(q, sink, g) for q, g in missing.items())]
    if not existing:
        edges.append(Edge(sink, sink, full))
    n = aut.num_states + (0 if existing else 1)
    done = Automaton.build(aut.alphabet, n, aut.initial, edges, aut.acceptance, aut.epsilon)
    # the added moves take only letters a state had no move on, and now every state moves
    # on every letter
    done.remember_domains((q, full) for q in range(n))
    return done.remember_deterministic(True if aut.known_deterministic() else None)
