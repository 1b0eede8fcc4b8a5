"""The synchronous product of two ε-free generalized Büchi automata: L(a × b) = L(a) ∩ L(b).

A state (p, q) moves on the letters both p and q move on, to the pair of their targets; it
lies in the accepting sets of a lifted to pairs, then in those of b. A run of the product is
a run of each automaton, and it visits every set of both infinitely often exactly when both
runs accept (the standard construction, e.g. Baier & Katoen, *Principles of Model Checking*,
2008, §4.3). Only the pairs reachable from the initial pairs are built.
"""

from __future__ import annotations

from collections.abc import Iterator

from ltlsynth.automata.analysis.graph import explore
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError, TooManyStatesError

__all__ = ["product"]


def product(a: Automaton, b: Automaton, max_states: int) -> Automaton:
    """``a × b`` over their common alphabet; ``TooManyStatesError`` past ``max_states``."""
    if a.epsilon or b.epsilon:
        raise AutomatonError("the product expects automata without ε-edges")
    if a.alphabet != b.alphabet:
        raise AutomatonError("the product expects automata over one alphabet")

    def moves(pair: tuple[int, int]) -> Iterator[tuple[Guard, tuple[int, int]]]:
        p, q = pair
        for e in a.out(p):
            for h in b.out(q):
                g = e.guard & h.guard
                if g:
                    yield g, (e.dst, h.dst)

    if len(a.initial) != 1 or len(b.initial) != 1:
        raise AutomatonError("the product expects automata with one initial state each")
    (p0,), (q0,) = a.initial, b.initial
    found = explore((p0, q0), moves, max_states)
    if found is None:
        raise TooManyStatesError(f"the product needs more than {max_states:,} states")
    pairs, edges, _ = found
    sets = [{i for i, (p, _) in enumerate(pairs) if p in f} for f in a.acceptance]
    sets += [{i for i, (_, q) in enumerate(pairs) if q in f} for f in b.acceptance]
    return Automaton.build(a.alphabet, len(pairs), [0], edges, sets or [range(len(pairs))])
