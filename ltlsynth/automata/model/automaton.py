"""State-based generalized Büchi automata (paper, Def. 3) with guarded edges and ε-jumps.

One frozen class holds every automaton of the pipeline — tableau GBA, reduced GBA,
LDBA — so constructions are pure functions ``Automaton -> Automaton``. States are
0..n-1; edges carry guards (see ``alphabet``), at most one edge per (src, dst) pair.
ε-edges are the LDBA's explicit non-deterministic jumps from Q_N into Q_D (Def. 4):
they read no letter, and an agent following the automaton chooses whether to take one.
"""

from __future__ import annotations

import collections
import functools
import itertools
import operator
from collections.abc import Callable, Iterable, Sequence
from dataclasses import InitVar, dataclass, field
from typing import NamedTuple, TypeVar

from ltlsynth.automata.model.alphabet import BDD, Alphabet, Guard
from ltlsynth.automata.model.bdd import FALSE
from ltlsynth.errors import AutomatonError

__all__ = ["Edge", "Automaton"]

T = TypeVar("T")

# the parts of an edge, and of its guard, taken by ``map`` over every edge at once: an
# automaton's edges are checked, sorted and renumbered without a Python loop per edge
# (the 1,000-term U chain has 500,000 edges, and is built several times over)
_source = operator.itemgetter(0)
_target = operator.itemgetter(1)
_guard = operator.itemgetter(2)
_node = operator.attrgetter("node")
_space = operator.attrgetter("space")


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
    checks: InitVar[str] = "all"
    """What to check: ``"all"``; ``"merged"``: not the distinct pairs and satisfiable guards
    (``build`` made them so); ``"none"``: only that there is an initial state (a renumbering
    of a valid automaton)."""

    def __post_init__(self, checks: str) -> None:
        if not self.initial:
            raise AutomatonError("an automaton needs at least one initial state")
        edges = sorted(self.edges)  # by source, each source's by target (pairs are unique)
        if checks != "none":
            self._check(edges, merged=checks == "merged")
        out: list[tuple[Edge, ...]] = [()] * self.num_states
        for q, es in itertools.groupby(edges, _source):
            out[q] = tuple(es)
        object.__setattr__(self, "_out", tuple(out))
        object.__setattr__(self, "edges", tuple(edges))

    def _check(self, edges: list[Edge], merged: bool) -> None:
        """Raise ``AutomatonError`` unless every state is in range, there are names for all
        or none, every guard is over this alphabet and (unless ``merged``) the edges have
        distinct (source, target) pairs (``edges`` sorted by them) and satisfiable guards."""
        n = self.num_states
        srcs = list(map(_source, edges))
        dsts = list(map(_target, edges))
        states = [*self.initial, *(q for f in self.acceptance for q in f)]
        states += [q for e in self.epsilon for q in e]
        if edges:
            states += [srcs[0], srcs[-1], min(dsts), max(dsts)]
        if min(states) < 0 or max(states) >= n:
            bad = next(q for q in itertools.chain(states, dsts) if not 0 <= q < n)
            raise AutomatonError(f"state {bad} out of range 0..{n - 1}")
        if self.names and len(self.names) != n:
            raise AutomatonError(f"{len(self.names)} state names for {n} states")
        guards = list(map(_guard, edges))
        space = self.alphabet.space
        if not all(map(operator.is_, map(_space, guards), itertools.repeat(space))):
            raise AutomatonError("an edge guard over another alphabet")
        if merged:
            return
        keys = _pair_keys(srcs, dsts, n)  # ascending, unless two edges share a pair
        if not all(map(operator.lt, keys, itertools.islice(keys, 1, None))):
            raise AutomatonError("two edges share a (source, target) pair; merge their guards")
        if FALSE in map(_node, guards):
            raise AutomatonError("an edge with an unsatisfiable guard")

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
        triples = list(edges)
        keys = _pair_keys(map(_source, triples), map(_target, triples), num_states)
        if len(set(keys)) < len(triples):
            merged: dict[tuple[int, int], Guard] = {}
            for src, dst, guard in triples:
                before = merged.get((src, dst))
                merged[src, dst] = guard if before is None else before | guard
            triples = [(s, d, g) for (s, d), g in merged.items()]
        if FALSE in map(_node, map(_guard, triples)):
            triples = [t for t in triples if t[2].node != FALSE]
        return cls(
            alphabet=alphabet,
            num_states=num_states,
            initial=frozenset(initial),
            edges=_as_edges(triples),
            acceptance=tuple(frozenset(f) for f in acceptance),
            epsilon=tuple(sorted(set(epsilon))),
            names=tuple(names),
            checks="merged",
        )

    def restricted(self, keep: Sequence[int], names: Sequence[str] | None = None) -> Automaton:
        """The automaton on the distinct states ``keep``, numbered in that order: what touches
        another state goes; nothing needs merging, so nothing is rebuilt but the numbers.
        ``names`` (one per old state; empty: none) replaces the automaton's own names. A
        deterministic automaton stays so."""
        names = self.names if names is None else names
        if len(keep) == self.num_states and all(map(operator.eq, keep, itertools.count())):
            return self._renamed(tuple(names))
        number = [-1] * self.num_states  # number[q]: q's new number, -1 if it goes
        for i, q in enumerate(keep):
            number[q] = i
        edges = self.edges
        srcs = list(map(number.__getitem__, map(_source, edges)))
        dsts = list(map(number.__getitem__, map(_target, edges)))
        if len(keep) < self.num_states:
            kept = list(map(operator.and_, map((-1).__ne__, srcs), map((-1).__ne__, dsts)))
            srcs, dsts = list(itertools.compress(srcs, kept)), list(itertools.compress(dsts, kept))
            edges = tuple(itertools.compress(edges, kept))
        jumps = [(number[s], number[d]) for s, d in self.epsilon if min(number[s], number[d]) >= 0]
        sub = Automaton(
            alphabet=self.alphabet,
            num_states=len(keep),
            initial=frozenset(number[q] for q in self.initial if number[q] >= 0),
            edges=_as_edges(zip(srcs, dsts, map(_guard, edges), strict=True)),
            acceptance=tuple(
                frozenset(number[q] for q in f if number[q] >= 0) for f in self.acceptance
            ),
            epsilon=tuple(sorted(jumps)),
            names=tuple(names[q] for q in keep) if names else (),
            checks="none",  # distinct states of a valid automaton, its own edges renumbered
        )
        # a state's edges are a subset of its old ones: disjoint guards stay disjoint
        deterministic = self.known_deterministic() and len(sub.initial) == 1
        if len(keep) == self.num_states:  # renumbered only: every state keeps its letters
            known = self._domains()
            sub._domains().update((number[q], g) for q, g in known.items())
        return sub.remember_deterministic(True if deterministic else None)

    def _renamed(self, names: tuple[str, ...]) -> Automaton:
        """The same automaton under other state names, nothing rebuilt; what is remembered
        of it (determinism, domains, analyses) holds for the copy too."""
        if names and len(names) != self.num_states:
            raise AutomatonError(f"{len(names)} state names for {self.num_states} states")
        other = object.__new__(Automaton)
        memo = dict(self._memo)
        memo["domain"] = dict(self._domains())
        other.__dict__.update(self.__dict__, names=names, _memo=memo)
        return other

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

    def letters_into(self, q: int, block: Sequence[int]) -> dict[int, int]:
        """The letters (a BDD node) on which q moves into each class of a partition
        (``block[d]``: the class of d), the signature of bisimulation. On a deterministic
        automaton the class with the most moves, if three or more, gets q's domain less the
        other classes' letters: one difference instead of a union per move (the 1,000-term
        U chain's states move on 500 guards each into one class)."""
        out = self._out[q]
        disj = BDD.disj
        big = -1  # the class taken from the domain, if any
        if len(out) >= 3 and self.known_deterministic():
            big, most = collections.Counter(block[e[1]] for e in out).most_common(1)[0]
            if most < 3:
                big = -1
        into: dict[int, int] = {}
        for _, dst, guard in out:
            b = block[dst]
            if b != big:
                into[b] = disj(into[b], guard.node) if b in into else guard.node
        if big >= 0:
            into[big] = BDD.diff(self.domain(q).node, functools.reduce(disj, into.values(), FALSE))
        return into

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
        """Targets of the ε-jumps leaving q, in the order of ``epsilon`` (found once per
        automaton: completing and renumbering ask every state, and a Master LDBA has
        thousands of jumps)."""
        return self.remembered("epsilon_targets", _epsilon_targets)[q]

    @functools.cached_property
    def is_deterministic(self) -> bool:
        """One initial state, no ε-edges, and pairwise disjoint guards out of every state
        (remembered: the reductions ask it of one automaton several times). Guards are
        disjoint exactly when their densities (``BDD.density``, exact) add up to that of
        their union, the state's remembered domain: no union grown edge by edge, no test per
        edge (the counter tableau of a 7-client arbiter: 672 states, 38,556 edges)."""
        if len(self.initial) != 1 or self.epsilon:
            return False
        density = BDD.density
        for q, es in enumerate(self._out):
            if len(es) > 1 and sum(density(e.guard.node) for e in es) != density(
                self.domain(q).node
            ):
                return False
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


def _epsilon_targets(aut: Automaton) -> tuple[tuple[int, ...], ...]:
    """Each state's ε-targets, in the order of ``epsilon``."""
    targets: list[list[int]] = [[] for _ in range(aut.num_states)]
    for s, d in aut.epsilon:
        targets[s].append(d)
    return tuple(map(tuple, targets))


def _as_edges(triples: Iterable[tuple[int, int, Guard]]) -> tuple[Edge, ...]:
    """The triples as ``Edge`` tuples, made without a Python call per edge (and not made
    again where they are ``Edge`` already: a completion keeps its automaton's edges)."""
    triples = tuple(triples)
    if all(map(isinstance, triples, itertools.repeat(Edge))):
        return triples
    return tuple(map(tuple.__new__, itertools.repeat(Edge), triples))


def _pair_keys(srcs: Iterable[int], dsts: Iterable[int], n: int) -> list[int]:
    """``src · n + dst`` of each edge: one integer per (source, target) pair."""
    return list(map(operator.add, map(operator.mul, srcs, itertools.repeat(n)), dsts))
