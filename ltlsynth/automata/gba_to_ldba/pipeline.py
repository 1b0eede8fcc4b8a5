"""The pipeline that finishes every raw LDBA: named passes over one ``PartialLDBA``, in order.

Every construction (``semideterminize``, the DBAs of ``dba``, the ``gf_fg`` fragment) ends
here. A pass maps a ``PartialLDBA`` to one with the same language, or returns its input
itself when it does not apply (each pass's contract is in its module docstring). After a
pass that changed something the result is trimmed and shrunk again; a pass marked
``only_if_smaller`` is kept only when that leaves fewer states, and a pass with
``rounds`` > 1 is repeated while it changes something. In order:

1. ``trim`` (``passes.trim``), then ``shrink``: the bisimulation quotient
   (``passes.bisimulation``), trim, the direct-simulation quotient with its little brothers
   pruned (``passes.simulation``, which only acts where Q_N is not empty), trim, and the
   verified merging of language-equivalent Q_D states (``passes.merge_equivalent``), to a
   fixpoint of the state count (6 rounds at most);
2. ``redirect jumps`` (``passes.redirect_jumps``, exact checks against the negation);
3. ``join jumps`` into union states (``passes.join_jumps``), only if smaller;
4. ``drop copies`` of a language in Q_D (``passes.drop_copies``);
5. ``split unions`` of the initial state (``passes.split_unions``), only if smaller;
6. ``complete`` (``passes.complete``): one rejecting sink, BFS numbering, the LDBA.

A raw LDBA whose initial state cannot reach an accepting cycle has the empty language: the
result is the one-state rejecting LDBA.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from ltlsynth.automata.analysis.graph import productive
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.passes.bisimulation import minimise
from ltlsynth.automata.gba_to_ldba.passes.complete import complete
from ltlsynth.automata.gba_to_ldba.passes.drop_copies import drop_copies
from ltlsynth.automata.gba_to_ldba.passes.join_jumps import join_jumps
from ltlsynth.automata.gba_to_ldba.passes.merge_equivalent import merge_equivalent
from ltlsynth.automata.gba_to_ldba.passes.redirect_jumps import redirect_jumps
from ltlsynth.automata.gba_to_ldba.passes.simulation import simulation_reduce
from ltlsynth.automata.gba_to_ldba.passes.split_unions import split_unions
from ltlsynth.automata.gba_to_ldba.passes.trim import trim
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA

__all__ = ["SHRINK_ROUNDS", "Pass", "finish", "passes", "shrink"]

SHRINK_ROUNDS = 6
"""``shrink`` stops after this many rounds even if the state count still falls."""


@dataclass(frozen=True)
class Pass:
    """One named step of the pipeline: ``apply`` returns its input itself when it does not
    apply; it is repeated up to ``rounds`` times while it changes something, and with
    ``only_if_smaller`` its (trimmed and shrunk) result is kept only when it has fewer states."""

    name: str
    apply: Callable[[PartialLDBA], PartialLDBA]
    rounds: int = 1
    only_if_smaller: bool = False


def passes(negation: Automaton | None) -> tuple[Pass, ...]:
    """The passes between the first shrink and ``complete``, in order (see the docstring)."""
    return (
        Pass("redirect jumps", partial(redirect_jumps, negation=negation), rounds=3),
        Pass("join jumps", join_jumps, only_if_smaller=True),
        Pass("drop copies", drop_copies, rounds=3),
        Pass("split unions", split_unions, only_if_smaller=True),
    )


def finish(
    raw: PartialLDBA, negation: Automaton | None, *, steps: tuple[Pass, ...] | None = None
) -> LDBA:
    """The complete LDBA of a raw one: every pass of the module docstring, in order.
    ``negation`` (a GBA of the complement language, or None) is the exact oracle of the
    jump redirection. ``steps`` replaces the passes between ``shrink`` and ``complete``
    (``()``: none, for an automaton with no jump and no redundant copy by construction)."""
    part = trim(raw)
    aut = part.automaton
    if not aut.initial <= productive(aut):
        empty = [[] for _ in aut.acceptance] or [[]]
        alphabet = aut.alphabet
        sink = Automaton.build(alphabet, 1, [0], [(0, 0, alphabet.true)], empty)
        return LDBA(sink, frozenset(), frozenset((0,)), frozenset((0,)))
    part = shrink(part)
    for step in passes(negation) if steps is None else steps:
        part = _run(step, part)
    return complete(part)


def _run(step: Pass, part: PartialLDBA) -> PartialLDBA:
    """``part`` after one pass (see ``Pass``), each change trimmed and shrunk; the rounds
    stop early when a change shrinks back to the same LDBA (another round would repeat it)."""
    for _ in range(step.rounds):
        changed = step.apply(part)
        if changed is part:
            break
        candidate = shrink(trim(changed))
        if step.only_if_smaller and candidate.num_states >= part.num_states:
            break
        part, before = candidate, part
        if part.shape == before.shape:
            break
    return part


def shrink(part: PartialLDBA) -> PartialLDBA:
    """Bisimulation and simulation quotients, trim and merging of language-equivalent Q_D
    states, repeated until the state count stops falling (``SHRINK_ROUNDS`` at most).
    ``part`` is trimmed."""
    for _ in range(SHRINK_ROUNDS):
        before = part.num_states
        part = trim(minimise(part))
        reduced = simulation_reduce(part)
        if reduced is not part:
            part = trim(reduced)
        merged = merge_equivalent(part)
        if merged is not part:
            part = trim(merged)
        if part.num_states == before:
            break
    return part
