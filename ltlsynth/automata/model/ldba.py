"""Limit-deterministic Büchi automata (paper, Def. 4) in the form the learner needs.

The labelled part is deterministic and complete — every state has exactly one
successor per letter, ``delta(q, letter)`` (checked on the guards, never letter by
letter) — and the only non-determinism left is explicit ε-jumps from Q_N into Q_D, which
the agent chooses to take. The set N of non-accepting sink components (Def. 5) is stored
with it, because the reward (eq. 6) and episode termination read it on every step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ltlsynth.automata.model.alphabet import BDD, Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.bdd import FALSE
from ltlsynth.errors import AutomatonError

__all__ = ["LDBA"]


@dataclass(frozen=True)
class LDBA:
    """An automaton with its Q_N / Q_D partition and its sink set N, validated on construction."""

    automaton: Automaton
    q_n: frozenset[int]
    q_d: frozenset[int]
    sinks: frozenset[int]
    _delta: dict[tuple[int, int], int] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        aut = self.automaton
        if len(aut.initial) != 1:
            raise AutomatonError("an LDBA has exactly one initial state")
        if self.q_n & self.q_d or (self.q_n | self.q_d) != frozenset(range(aut.num_states)):
            raise AutomatonError("Q_N and Q_D must partition the states")
        for j, f in enumerate(aut.acceptance):
            if not f <= self.q_d:
                raise AutomatonError(f"accepting set F{j + 1} has states outside Q_D")
        for src, dst in aut.epsilon:
            if src not in self.q_n or dst not in self.q_d:
                raise AutomatonError(f"ε-edge {src} -> {dst} does not jump from Q_N into Q_D")
        alphabet, space = aut.alphabet, aut.alphabet.space
        conj, disj = BDD.conj, BDD.disj  # on the guards' nodes: 500,000 edges, no wrappers
        disjoint = aut.known_deterministic() is True  # proved by the construction
        sinks = self.sinks
        for q in range(aut.num_states):
            if disjoint:  # no clash to look for: the letters are the state's domain
                seen = aut.domain(q).node
            else:
                seen = FALSE
                # the moves into the sink last: the other moves' union is then the one that
                # ``complete`` took to find them (remembered), not a new one
                outs = aut.out(q)
                moves = [e for e in outs if e.dst not in sinks]
                moves += [e for e in outs if e.dst in sinks]
                for e in moves:
                    clash = conj(seen, e.guard.node)
                    if clash != FALSE:
                        letter = _letter(alphabet, space.lowest(clash))
                        raise AutomatonError(f"state {q} has two moves on the letter {letter}")
                    seen = disj(seen, e.guard.node)
            if q in self.q_d and not self.q_d.issuperset(e.dst for e in aut.out(q)):
                dst = next(e.dst for e in aut.out(q) if e.dst not in self.q_d)
                raise AutomatonError(f"edge {q} -> {dst} leaves Q_D")
            missing = BDD.diff(space.care, seen)
            if missing != FALSE:
                letter = _letter(alphabet, space.lowest(missing))
                raise AutomatonError(f"state {q} has no move on the letter {letter}")

    @property
    def alphabet(self) -> Alphabet:
        """The letters the automaton reads."""
        return self.automaton.alphabet

    @property
    def num_states(self) -> int:
        """Number of states, sink included."""
        return self.automaton.num_states

    @property
    def initial(self) -> int:
        """The initial state q_0."""
        return next(iter(self.automaton.initial))

    @property
    def acceptance(self) -> tuple[frozenset[int], ...]:
        """The accepting sets F_1..F_f (state-based, all inside Q_D)."""
        return self.automaton.acceptance

    def delta(self, q: int, letter: int) -> int:
        """The unique labelled successor of q on letter (an alphabet index)."""
        hit = self._delta.get((q, letter))
        if hit is None:
            (hit,) = self.automaton.successors(q, letter)
            self._delta[q, letter] = hit
        return hit

    def targets(self, q: int) -> frozenset[int]:
        """The labelled successors of q over all letters (its edges' targets)."""
        return frozenset(e.dst for e in self.automaton.out(q))

    def epsilon_targets(self, q: int) -> tuple[int, ...]:
        """States that q may jump to without reading a letter, ascending."""
        return self.automaton.epsilon_targets(q)


def _letter(alphabet: Alphabet, index: int) -> str:
    """A letter for an error message: its true propositions, ``{a, b}``, or ``{}`` named."""
    aps = sorted(alphabet.letter_aps(index))
    return "{" + ", ".join(aps) + "}" if aps else "{} (no proposition true)"
