"""The LDBA under construction: the one type every pass of the pipeline reads and returns.

A ``PartialLDBA`` is an automaton with its part Q_N and a name per state. Contract (what
the constructions produce and every pass keeps): ε-edges lead only from Q_N into the rest,
Q_D, which is deterministic and closed under labelled successors, and every accepting set
lies in Q_D (paper, Def. 4); moves may be missing (each is a move into the rejecting sink
that ``passes.complete`` adds at the end); the language is the one the pipeline started
with. ``names[q]`` names state q: anything with ``str`` (a construction key, a union of
keys), turned into text only at the end because most states merge away before then.
"""

from __future__ import annotations

from dataclasses import dataclass

from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError

__all__ = ["PartialLDBA"]


@dataclass(frozen=True)
class PartialLDBA:
    """An automaton, its Q_N (Q_D is the rest) and each state's name (see the module docstring)."""

    automaton: Automaton
    q_n: frozenset[int]
    names: tuple[object, ...]

    def __post_init__(self) -> None:
        if len(self.names) != self.automaton.num_states:
            raise AutomatonError(
                f"{len(self.names)} state names for {self.automaton.num_states} states"
            )

    @property
    def shape(self) -> tuple:
        """The LDBA under construction names aside (``Automaton.shape`` and Q_N): passes
        read no names, so equal shapes give equal results."""
        return (self.automaton.shape, self.q_n)

    @property
    def num_states(self) -> int:
        """Number of states (no sink yet, unless a construction made one)."""
        return self.automaton.num_states
