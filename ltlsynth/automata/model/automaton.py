"""State-based generalized Büchi automata (paper, Def. 3) with guarded edges and ε-jumps.

One frozen class holds every automaton of the pipeline — tableau GBA, reduced GBA,
LDBA — so constructions are pure functions ``Automaton -> Automaton``. States are
0..n-1; edges carry guards (see ``alphabet``), at most one edge per (src, dst) pair.
ε-edges are the LDBA's explicit non-deterministic jumps from Q_N into Q_D (Def. 4):
they read no letter, and an agent following the automaton chooses whether to take one.
"""

from __future__ import annotations

import functools
import operator
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import NamedTuple

from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.errors import AutomatonError

__all__ = ["Edge", "Automaton"]

_pair = operator.itemgetter(0)  # the (source, target) of a merged edge: its sort key


class Edge(NamedTuple):
    """A labelled transition ``src --guard--> dst`` (ordered by source, target, then guard).

    A named tuple: the U chain ``p0 U … U p999`` has 500,000 edges, built several times
    over, and a tuple is made and compared several times faster than a frozen dataclass."""

    src: int
    dst: int
    guard: Guard


@dataclass(frozen=True)
class Automaton:
    """A (generalized) Büchi automaton with state-based acceptance sets F_1..F_f."""

    alphabet: Alphabet
    num_states: int
    initial: frozenset[int]
    edges: tuple[Edge, ...]
    acceptance: tuple[frozenset[int], ...]
    epsilon: tuple[tuple[int, int], ...] = ()
    names: tuple[str, ...] = ()
    _out: tuple[tuple[Edge, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = self.num_states
        if not self.initial:
            raise AutomatonError("an automaton needs at least one initial state")
        bad = [q for q in self.initial if not 0 <= q < n]
        late = [q for f in self.acceptance for q in f if not 0 <= q < n]
        late += [q for e in self.epsilon for q in e if not 0 <= q < n]
        out: list[list[Edge]] = [[] for _ in range(n)]
        pairs: set[tuple[int, int]] = set()
        space = self.alphabet.space
        twice = empty = foreign = False
        for e in sorted(self.edges):  # one pass: the checks, and the edges by source
            src, dst, guard = e
            if not (0 <= src < n and 0 <= dst < n):
                bad.append(src if not 0 <= src < n else dst)
                continue
            twice = twice or (src, dst) in pairs
            pairs.add((src, dst))
            empty = empty or not guard
            foreign = foreign or guard.space is not space
            out[src].append(e)
        bad += late
        if bad:
            raise AutomatonError(f"state {bad[0]} out of range 0..{n - 1}")
        if self.names and len(self.names) != n:
            raise AutomatonError(f"{len(self.names)} state names for {n} states")
        if twice:
            raise AutomatonError("two edges share a (source, target) pair; merge their guards")
        if empty:
            raise AutomatonError("an edge with an unsatisfiable guard")
        if foreign:
            raise AutomatonError("an edge guard over another alphabet")
        object.__setattr__(self, "_out", tuple(tuple(es) for es in out))

    @classmethod
    def build(
        cls,
        alphabet: Alphabet,
        num_states: int,
        initial: Iterable[int],
        edges: Iterable[tuple[int, int, Guard]],
        acceptance: Iterable[Iterable[int]],
        epsilon: Iterable[tuple[int, int]] = (),
        names: Iterable[str] = (),
    ) -> Automaton:
        """Make an automaton from raw triples, merging parallel edges and dropping empty ones."""
        merged: dict[tuple[int, int], Guard] = {}
        for src, dst, guard in edges:
            before = merged.get((src, dst))
            merged[src, dst] = guard if before is None else before | guard
        return cls(
            alphabet=alphabet,
            num_states=num_states,
            initial=frozenset(initial),
            edges=tuple(Edge(s, d, g) for (s, d), g in sorted(merged.items(), key=_pair) if g),
            acceptance=tuple(frozenset(f) for f in acceptance),
            epsilon=tuple(sorted(set(epsilon))),
            names=tuple(names),
        )

    def out(self, q: int) -> tuple[Edge, ...]:
        """Outgoing labelled edges of state q, sorted by target."""
        return self._out[q]

    def successors(self, q: int, letter: int) -> tuple[int, ...]:
        """Targets of the labelled edges of q that letter (an alphabet index) satisfies."""
        holds = self.alphabet.holds
        return tuple(e.dst for e in self._out[q] if holds(e.guard, letter))

    def domain(self, q: int) -> Guard:
        """The letters on which q has a labelled move."""
        return self.alphabet.union(e.guard for e in self._out[q])

    def epsilon_targets(self, q: int) -> tuple[int, ...]:
        """Targets of the ε-jumps leaving q."""
        return tuple(d for s, d in self.epsilon if s == q)

    @functools.cached_property
    def is_deterministic(self) -> bool:
        """One initial state, no ε-edges, and pairwise disjoint guards out of every state
        (remembered: the reductions ask it of one automaton several times)."""
        if len(self.initial) != 1 or self.epsilon:
            return False
        for es in self._out:
            seen = self.alphabet.false
            for e in es:
                if seen.meets(e.guard):
                    return False
                seen |= e.guard
        return True

    def known_deterministic(self) -> bool | None:
        """``is_deterministic`` if it is already known (computed or remembered), else None."""
        return self.__dict__.get("is_deterministic")

    def remember_deterministic(self, value: bool | None) -> Automaton:
        """This automaton, with ``is_deterministic`` set to ``value`` without the check (the
        union of each state's guards: quadratic in a state's edges over deep guards, 500
        a state on the 1,000-term U chain) by a construction that proved it; None: unknown."""
        if value is not None:
            object.__setattr__(self, "is_deterministic", value)
        return self

    @property
    def is_complete(self) -> bool:
        """Every state has a labelled move on every letter."""
        full = self.alphabet.true
        return all(self.domain(q) == full for q in range(self.num_states))
