"""State-based generalized Büchi automata (paper, Def. 3) with guarded edges and ε-jumps.

One frozen class holds every automaton of the pipeline — tableau GBA, reduced GBA,
LDBA — so constructions are pure functions ``Automaton -> Automaton``. States are
0..n-1; edges carry guards (see ``alphabet``), at most one edge per (src, dst) pair.
ε-edges are the LDBA's explicit non-deterministic jumps from Q_N into Q_D (Def. 4):
they read no letter, and an agent following the automaton chooses whether to take one.
"""

from __future__ import annotations

import functools
import itertools
import operator
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple, TypeVar

from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.bdd import FALSE
from ltlsynth.errors import AutomatonError

__all__ = ["Edge", "Automaton"]

T = TypeVar("T")

_target = operator.itemgetter(1)  # the target of an edge: the order of a state's edges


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
    _memo: dict[str, object] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = self.num_states
        if not self.initial:
            raise AutomatonError("an automaton needs at least one initial state")
        edges = self.edges
        srcs = [e[0] for e in edges]
        dsts = [e[1] for e in edges]
        states = [*self.initial, *srcs, *dsts]
        states += [q for f in self.acceptance for q in f]
        states += [q for e in self.epsilon for q in e]
        if min(states) < 0 or max(states) >= n:
            bad = next(q for q in states if not 0 <= q < n)
            raise AutomatonError(f"state {bad} out of range 0..{n - 1}")
        if self.names and len(self.names) != n:
            raise AutomatonError(f"{len(self.names)} state names for {n} states")
        if len({s * n + d for s, d in zip(srcs, dsts, strict=True)}) != len(edges):
            raise AutomatonError("two edges share a (source, target) pair; merge their guards")
        guards = [e[2] for e in edges]
        if FALSE in {g.node for g in guards}:
            raise AutomatonError("an edge with an unsatisfiable guard")
        if any(space is not self.alphabet.space for space in {g.space for g in guards}):
            raise AutomatonError("an edge guard over another alphabet")
        out: list[list[Edge]] = [[] for _ in range(n)]
        for e in edges:  # the edges by source, each source's by target
            out[e[0]].append(e)
        for es in out:
            es.sort(key=_target)
        object.__setattr__(self, "_out", tuple(map(tuple, out)))
        object.__setattr__(self, "edges", tuple(itertools.chain.from_iterable(out)))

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
        by_src: dict[int, dict[int, Guard]] = {}
        for src, dst, guard in edges:
            outs = by_src.get(src)
            if outs is None:
                outs = by_src[src] = {}
            before = outs.get(dst)
            outs[dst] = guard if before is None else before | guard
        return cls(
            alphabet=alphabet,
            num_states=num_states,
            initial=frozenset(initial),
            edges=tuple(
                Edge(s, d, g)
                for s, outs in by_src.items()
                for d, g in outs.items()
                if g.node != FALSE
            ),
            acceptance=tuple(frozenset(f) for f in acceptance),
            epsilon=tuple(sorted(set(epsilon))),
            names=tuple(names),
        )

    def restricted(self, keep: Sequence[int], names: Sequence[str] | None = None) -> Automaton:
        """The automaton on the distinct states ``keep``, numbered in that order: what touches
        another state goes; nothing needs merging, so nothing is rebuilt but the numbers.
        ``names`` (one per old state; empty: none) replaces the automaton's own names. A
        deterministic automaton stays so."""
        names = self.names if names is None else names
        new = {q: i for i, q in enumerate(keep)}
        get = new.get
        edges = []
        for src, dst, guard in self.edges:
            a, b = get(src), get(dst)
            if a is not None and b is not None:
                edges.append(Edge(a, b, guard))
        jumps = [(new[s], new[d]) for s, d in self.epsilon if s in new and d in new]
        sub = Automaton(
            alphabet=self.alphabet,
            num_states=len(keep),
            initial=frozenset(new[q] for q in self.initial if q in new),
            edges=tuple(edges),
            acceptance=tuple(frozenset(new[q] for q in f if q in new) for f in self.acceptance),
            epsilon=tuple(sorted(jumps)),
            names=tuple(names[q] for q in keep) if names else (),
        )
        # a state's edges are a subset of its old ones: disjoint guards stay disjoint
        deterministic = self.known_deterministic() and len(sub.initial) == 1
        if len(keep) == self.num_states:  # renumbered only: every state keeps its letters
            known = self._domains()
            sub._domains().update((new[q], g) for q, g in known.items())
        return sub.remember_deterministic(True if deterministic else None)

    def with_acceptance(self, acceptance: Iterable[Iterable[int]]) -> Automaton:
        """The same automaton with other accepting sets: its edges, their order by source and
        its remembered determinism kept, nothing rebuilt (only the new sets are checked)."""
        sets = tuple(frozenset(f) for f in acceptance)
        late = [q for f in sets for q in f if not 0 <= q < self.num_states]
        if late:
            raise AutomatonError(f"state {late[0]} out of range 0..{self.num_states - 1}")
        other = object.__new__(Automaton)
        other.__dict__.update(self.__dict__, acceptance=sets, _memo={})
        return other

    def remembered(self, key: str, compute: Callable[[Automaton], T]) -> T:
        """``compute(self)``, computed once per automaton under ``key``: an automaton never
        changes, so neither do its analyses (trimming asks them again of an unchanged one)."""
        if key not in self._memo:
            self._memo[key] = compute(self)
        return self._memo[key]  # type: ignore[return-value]

    def out(self, q: int) -> tuple[Edge, ...]:
        """Outgoing labelled edges of state q, sorted by target."""
        return self._out[q]

    def successors(self, q: int, letter: int) -> tuple[int, ...]:
        """Targets of the labelled edges of q that letter (an alphabet index) satisfies."""
        holds = self.alphabet.holds
        return tuple(e.dst for e in self._out[q] if holds(e.guard, letter))

    def domain(self, q: int) -> Guard:
        """The letters on which q has a labelled move (remembered per state: merging,
        joining and completing ask it of the same states again and again)."""
        known = self._domains()
        hit = known.get(q)
        if hit is None:
            hit = known[q] = self.alphabet.union(e.guard for e in self._out[q])
        return hit

    def remember_domains(self, domains: Iterable[tuple[int, Guard]]) -> Automaton:
        """This automaton, with the letters of these states' moves (``domain``) given by a
        construction that knows them (a quotient or a completion keeps each state's)."""
        self._domains().update(domains)
        return self

    def _domains(self) -> dict[int, Guard]:
        """The ``domain`` of each state asked so far."""
        return self._memo.setdefault("domain", {})  # type: ignore[return-value]

    def loops_on_everything(self, q: int) -> bool:
        """Is q's only move a ``true`` self-loop (whatever follows, q stays q)?"""
        out = self._out[q]
        return len(out) == 1 and out[0].dst == q and out[0].guard == self.alphabet.true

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
    def shape(self) -> tuple:
        """The automaton names aside: equal shapes are the same automaton under other names."""
        return (self.num_states, self.initial, self.edges, self.acceptance, self.epsilon)

    @property
    def is_complete(self) -> bool:
        """Every state has a labelled move on every letter."""
        full = self.alphabet.true
        return all(self.domain(q) == full for q in range(self.num_states))
