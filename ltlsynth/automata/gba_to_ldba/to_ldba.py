"""GBA → complete LDBA (paper, Def. 4): the smallest of the constructions that apply.

Every candidate is a raw LDBA from ``semideterminize`` (in its variants) or, for a
non-deterministic GBA, from a deterministic automaton of ``dba`` (kept only after exact
language checks), each finished by the same ``pipeline.finish``; the smallest LDBA wins.
"""

from __future__ import annotations

from ltlsynth.automata.gba_to_ldba.dba import breakpoint_dba, buchi_dba, weak_dba
from ltlsynth.automata.gba_to_ldba.pipeline import finish
from ltlsynth.automata.gba_to_ldba.semideterminize import semi_determinize
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.errors import AutomatonError, TooManyStatesError

__all__ = ["VARIANT_LIMIT", "to_ldba"]

VARIANT_LIMIT = 64
"""LDBAs with Q_N up to this size are also built in the other variants; the smallest wins."""


def to_ldba(
    gba: Automaton,
    *,
    max_states: int = 10_000,
    negation: Automaton | None = None,
    quick: bool = False,
) -> LDBA:
    """A complete LDBA with the same language as ``gba`` (see the module docstring).

    With ``negation`` (a GBA of the complement language) the jumps are redirected under exact
    checks, and a non-deterministic GBA is also tried through the DBAs of ``dba`` (weak, then
    Büchi, then breakpoint: the first that exists); the smaller result is kept (ties: the
    one without ε). ``quick``: the direct construction only (no variants, no DBAs), for a
    GBA that is only a second opinion.
    """
    if gba.epsilon:
        raise AutomatonError("to_ldba expects a GBA without ε-edges")
    if not gba.acceptance:  # every infinite run accepts: one set holding every state
        gba = Automaton.build(
            gba.alphabet,
            gba.num_states,
            gba.initial,
            [(e.src, e.dst, e.guard) for e in gba.edges],
            [range(gba.num_states)],
        )
    if quick:
        return finish(semi_determinize(gba, max_states), negation)
    ldba = _smallest_variant(gba, max_states, negation)
    if negation is not None and not gba.is_deterministic and len(gba.initial) == 1:
        limit = min(max_states, 4 * gba.num_states + 16)
        for make in (weak_dba, buchi_dba, breakpoint_dba):
            dba = make(gba, negation, limit)
            if dba is None:
                continue
            other = _smallest_variant(dba, max_states)
            if (other.num_states, len(other.automaton.epsilon)) <= (
                ldba.num_states,
                len(ldba.automaton.epsilon),
            ):
                ldba = other
            break
    return ldba


def _smallest_variant(gba: Automaton, max_states: int, negation: Automaton | None = None) -> LDBA:
    """The direct variant, and when it has a small Q_N also the others; the smallest wins
    (a variant that builds a raw LDBA already finished, names aside, is not finished again:
    it would only tie)."""
    raw = semi_determinize(gba, max_states)
    best = finish(raw, negation)
    if best.q_n and best.num_states <= VARIANT_LIMIT:
        finished = {raw.shape}
        for direct, full, lazy in ((False, False, False), (True, True, False), (True, False, True)):
            if (full or lazy) and gba.num_states > VARIANT_LIMIT:
                continue
            try:
                raw = semi_determinize(gba, max_states, direct=direct, full=full, lazy=lazy)
                if raw.shape in finished:
                    continue
                finished.add(raw.shape)
                other = finish(raw, negation)
            except TooManyStatesError:
                continue
            if other.num_states < best.num_states:
                best = other
    return best
