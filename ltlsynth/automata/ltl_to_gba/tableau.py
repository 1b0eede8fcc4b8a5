"""On-the-fly tableau: LTL (negation normal form) to a state-based generalized Büchi automaton.

The construction follows the "X-normal form" tableaux of Gerth, Peled, Vardi & Wolper
(PSTV 1995) and Couvreur (FM 1999), with the transition and state simplifications of
Gastin & Oddoux's LTL2BA (CAV 2001) and Babiak et al. (TACAS 2012):

* A state is a canonical set N of NNF formulas (its obligations: the word read from here
  on must satisfy ∧N) together with a set P of *postponed eventualities* (below).
* The state's outgoing edges come from expanding ∧N into a disjunction of *covers*
  ``(guard, next, postponed)``: a letter condition, the obligations for the next position,
  and the eventualities (U, F, M subformulas) whose fulfilment this step put off, using
  a U b ≡ b ∨ (a ∧ X(a U b)), a R b ≡ b ∧ (a ∨ X(a R b)), F b ≡ b ∨ X F b,
  G b ≡ b ∧ X G b, a W b ≡ b ∨ (a ∧ X(a W b)), a M b ≡ b ∧ (a ∨ X(a M b)).
  Guards are BDDs over the propositions within the alphabet's care set (``alphabet.ap``,
  ``&``, ``|``, ``negate``), so exclusive propositions prune covers at once.
* Acceptance is state-based: one set F_u per eventuality u that is ever postponed,
  F_u = {(N, P) | u ∉ P} — the edge into the state did not put u off (Couvreur's
  transition marks, moved onto the target state). With no eventualities at all there is
  one accepting set holding every state (every infinite run accepts).
* Simplifications (language-preserving): a cover is dropped on the letters where another
  cover is at least as good — its next obligations are implied by ours and it postpones
  no more (LTL2BA's transition simplification); a state's obligation set drops every
  formula without eventualities that is implied by another member (dropping an
  eventuality would also drop the marks that track it, e.g. in G(¬a U (F a ∨ a)) ∧ F a).
  Implication is the syntactic check of Somenzi & Bloem (CAV 2000), made exact for
  purely propositional formulas by comparing guards, so
  it knows the exclusivity of the alphabet (e.g. G t2 ⇒ G(¬u ∨ G u) when t2, u exclude
  each other).
* ``degeneralize=True`` replaces P by a level counter over the eventualities (the standard
  degeneralization of the transition marks): one Büchi set; ``translate`` keeps it when it
  is clearly smaller (GF a & GF b & GF c ...). ``cyclic=True`` counts k levels instead of
  k + 1, advancing by one (mod k) when the level's eventuality is not postponed, with k
  sets (level j + 1 in F_j): the "round complete" level goes (GF a & GF b: 2 states).

The result is not reduced; see ``reduce``. The construction is pure and deterministic.
"""

from __future__ import annotations

import bisect
import itertools
from collections import deque
from collections.abc import Iterable, Sequence

from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError, TooManyStatesError
from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Const,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    operands,
    postorder,
)
from ltlsynth.logic.nnf import NnfMemo, to_nnf
from ltlsynth.logic.order import ReprKey
from ltlsynth.logic.printer import Abbreviator
from ltlsynth.logic.stackless import Step, run

__all__ = ["EVENTUALITIES", "Expander", "Implication", "tableau"]

Cover = tuple[Guard, frozenset[Formula], frozenset[Formula]]


_TEMPORAL = (Next, Finally, Globally, Until, Release, WeakUntil, StrongRelease)
EVENTUALITIES = (Until, Finally, StrongRelease)
_COMBINED = (And, Or, Finally, Globally, Until, WeakUntil, Release, StrongRelease)  # expand


class Implication:
    """Syntactic implication f ⇒ g (Somenzi & Bloem 2000), exact on propositional formulas."""

    def __init__(self, alphabet: Alphabet, *, next_eventual: bool = False) -> None:
        self.alphabet = alphabet
        self.next_eventual = next_eventual
        self._guards: dict[Formula, Guard | None] = {}
        self._memo: dict[tuple[Formula, Formula], bool] = {}

    def guard(self, f: Formula) -> Guard | None:
        """The letters satisfying a propositional NNF formula, or None if f is temporal."""
        guards = self._guards
        if f in guards:
            return guards[f]
        for node in postorder(f, self._guard_children):
            if node in guards:
                continue
            g: Guard | None
            match node:
                case Const(value):
                    g = self.alphabet.true if value else self.alphabet.false
                case Atom(name):
                    g = self.alphabet.ap(name)
                case Not(Atom(name)):
                    g = self.alphabet.negate(self.alphabet.ap(name))
                case And() | Or():
                    nest = operands(type(node), node)
                    parts = [p for p in map(guards.__getitem__, nest) if p is not None]
                    if len(parts) < len(nest):  # a temporal operand
                        g = None
                    elif isinstance(node, And):
                        g = self.alphabet.intersection(parts)
                    else:
                        g = self.alphabet.union(parts)
                case _:
                    g = None
            guards[node] = g
        return guards[f]

    def _guard_children(self, f: Formula) -> list[Formula]:
        """The operands ``guard`` combines: those of a nest of & or of | not yet known, all
        at once (``p0 | … | p2999``: one union of 3,000, not 2,999 of growing ones)."""
        return operands(type(f), f) if isinstance(f, And | Or) and f not in self._guards else []

    def __call__(self, f: Formula, g: Formula) -> bool:
        """Is f ⇒ g provable by the syntactic rules? (A known answer without the stackless
        machinery: the cover subsumption asks millions of them, nearly all known.)"""
        if f is g or g is TRUE or f is FALSE:
            return True
        hit = self._memo.get((f, g))
        return hit if hit is not None else run(self._call(f, g))

    def _call(self, f: Formula, g: Formula) -> Step[bool]:
        """``self(f, g)`` as a stackless step (``logic.stackless``): formulas of any depth."""
        if f is g or g is TRUE or f is FALSE:
            return True
        key = (f, g)
        hit = self._memo.get(key)
        if hit is None:
            hit = yield self._implies(f, g)
            self._memo[key] = hit
        return hit

    def _implies(self, f: Formula, g: Formula) -> Step[bool]:
        """The rules; each ``yield imp(x, y)`` is a sub-question, answered by ``run``."""
        gg = self.guard(g)  # f's only when g has one: ``p0 & … & p2999 ⇒ F …`` asks no guard
        gf = self.guard(f) if gg is not None else None
        if gf is not None and gg is not None:
            return not gf - gg
        imp = self._call
        if isinstance(g, And):
            return (yield imp(f, g.left)) and (yield imp(f, g.right))
        if isinstance(f, Or):
            return (yield imp(f.left, g)) and (yield imp(f.right, g))
        if isinstance(f, And) and ((yield imp(f.left, g)) or (yield imp(f.right, g))):
            return True
        if isinstance(g, Or) and ((yield imp(f, g.left)) or (yield imp(f, g.right))):
            return True
        if isinstance(f, Next) and isinstance(g, Next) and (yield imp(f.arg, g.arg)):
            return True
        match g:
            case Finally(b):
                if (yield imp(f, b)):
                    return True
                if self.next_eventual and isinstance(f, Next) and (yield imp(f.arg, g)):
                    return True
                match f:
                    case Finally(a) | Until(_, a) | StrongRelease(_, a):
                        if (yield imp(a, g)):
                            return True
                    case Globally(a):
                        if (yield imp(a, g)):
                            return True
            case Globally(b):
                if isinstance(f, Globally) and (yield imp(f, b)):
                    return True
                if isinstance(f, Release) and f.left is FALSE and (yield imp(f.right, b)):
                    return True
            case Until(a, b) | WeakUntil(a, b):
                if (yield imp(f, b)):
                    return True
                same = (
                    isinstance(f, Until | WeakUntil)
                    and (yield imp(f.left, a))
                    and (yield imp(f.right, b))
                )
                if same and (isinstance(g, WeakUntil) or isinstance(f, Until)):
                    return True
                if isinstance(g, WeakUntil) and isinstance(f, Globally) and (yield imp(f.arg, a)):
                    return True
            case Release(a, b) | StrongRelease(a, b):
                if (yield imp(f, a)) and (yield imp(f, b)):
                    return True
                same = (
                    isinstance(f, Release | StrongRelease)
                    and (yield imp(f.left, a))
                    and (yield imp(f.right, b))
                )
                if same and (isinstance(g, Release) or isinstance(f, StrongRelease)):
                    return True
                if isinstance(g, Release) and isinstance(f, Globally) and (yield imp(f.arg, b)):
                    return True
        match f:
            case Globally(a):
                return (yield imp(a, g))
            case Until(a, b) | WeakUntil(a, b):
                return (yield imp(a, g)) and (yield imp(b, g))
            case Release(_, b) | StrongRelease(_, b):
                return (yield imp(b, g))
        return False


class Expander:
    """Covers of formulas and obligation sets, memoized for one tableau run."""

    def __init__(self, alphabet: Alphabet) -> None:
        self.alphabet = alphabet
        self.implies = Implication(alphabet)
        # cover subsumption may also use X a ⇒ F b (where a ⇒ F b): it only compares the
        # next obligations of two covers, it never drops an obligation from a state
        self.covering = Implication(alphabet, next_eventual=True)
        self._memo: dict[Formula, list[Cover]] = {}
        self._order: dict[Formula, tuple[int, ReprKey]] = {}
        self._simple: dict[frozenset[Formula], frozenset[Formula]] = {}
        self._eventual: dict[Formula, bool] = {}
        self._negation: dict[Formula, Formula] = {}
        self._nnf = NnfMemo()  # the conversions below those negations, shared by them
        self._covers: dict[frozenset[Formula], list[Cover]] = {}
        self._set_keys: dict[frozenset[Formula], tuple] = {}
        self.names: dict[frozenset[Formula], str] = {}  # printed obligation sets
        self.text = Abbreviator()  # state names, cut at NAME_LIMIT characters

    def order(self, f: Formula) -> tuple[int, ReprKey]:
        """A total, deterministic order on formulas (size, then ``repr`` order)."""
        key = self._order.get(f)
        if key is None:
            key = (f.size, ReprKey(f))
            self._order[f] = key
        return key

    def expand(self, f: Formula) -> list[Cover]:
        """Covers of one formula: letter condition, next obligations, postponed eventualities."""
        hit = self._memo.get(f)
        if hit is not None:
            return hit
        # the operands first, children before parents: no recursion, any depth
        for node in postorder(f, self._unexpanded_operands):
            if node not in self._memo:
                self._memo[node] = self._expand_node(node)
        return self._memo[f]

    def _unexpanded_operands(self, f: Formula) -> tuple[Formula, ...]:
        """The operands whose covers ``_expand_node`` combines (none for a guard)."""
        if f in self._memo or not isinstance(f, _COMBINED) or self.implies.guard(f) is not None:
            return ()
        return f.children

    def _expand_node(self, f: Formula) -> list[Cover]:
        """Covers of ``f`` from the covers of its operands (already in the memo)."""
        full = self.alphabet.true
        none: frozenset[Formula] = frozenset()
        g = self.implies.guard(f)
        covers: list[Cover]
        settled: tuple[list[Cover], ...] = ()  # operands' covers, each subsumed already
        if g is not None:
            covers = [(g, none, none)] if g else []
        else:
            match f:
                case And(a, b):
                    covers = self.product(self._memo[a], self._memo[b])
                case Or(a, b):
                    covers = self.merge(self._memo[a] + self._memo[b])
                    settled = (self._memo[a], self._memo[b])
                case Next(a):
                    covers = [(full, frozenset((a,)), none)]
                case Finally(b):
                    covers = self.merge([*self._memo[b], (full, frozenset((f,)), frozenset((f,)))])
                    settled = (self._memo[b],)
                case Globally(b):
                    covers = self.later(self._memo[b], f, False)
                case Until(a, b):
                    covers = self.merge(self._memo[b] + self.later(self._memo[a], f, True))
                    settled = (self._memo[b],)
                case WeakUntil(a, b):
                    covers = self.merge(self._memo[b] + self.later(self._memo[a], f, False))
                    settled = (self._memo[b],)
                case Release(a, b):
                    eb = self._memo[b]
                    covers = self.merge(self.product(eb, self._memo[a]) + self.later(eb, f, False))
                case StrongRelease(a, b):
                    eb = self._memo[b]
                    covers = self.merge(self.product(eb, self._memo[a]) + self.later(eb, f, True))
                case _:
                    raise AutomatonError(f"formula not in negation normal form: {f!r}")
        return self.subsume(covers, settled)

    @staticmethod
    def later(covers: list[Cover], f: Formula, postpone: bool) -> list[Cover]:
        """Each cover with f added to the next obligations (and to the postponed set)."""
        one = frozenset((f,))
        return [(g, n | one, p | one if postpone else p) for g, n, p in covers]

    def product(self, xs: list[Cover], ys: list[Cover]) -> list[Cover]:
        """Covers of a conjunction: pairwise intersections, empty ones dropped."""
        out = []
        for gx, nx_, px in xs:
            for gy, ny, py in ys:
                g = gx & gy
                if g:
                    out.append((g, nx_ | ny, px | py))
        return self.merge(out)

    def merge(self, covers: Iterable[Cover]) -> list[Cover]:
        """Join covers with equal obligations and postponements (or of guards), sorted."""
        joined: dict[tuple[frozenset[Formula], frozenset[Formula]], Guard] = {}
        for g, n, p in covers:
            n = self.simplify(n)
            if FALSE in n:
                continue
            before = joined.get((n, p))
            joined[n, p] = g if before is None else before | g
        return sorted(
            ((g, n, p) for (n, p), g in joined.items() if g),
            key=lambda c: (self.set_key(c[1]), self.set_key(c[2])),
        )

    def set_key(self, s: frozenset[Formula]) -> tuple:
        """The sort key of a set of formulas (its members in ``order``), remembered: every
        merge sorts its covers by it, and a chain's states share most of their covers."""
        key = self._set_keys.get(s)
        if key is None:
            key = self._set_keys[s] = tuple(sorted(self.order(f) for f in s))
        return key

    def simplify(self, n: frozenset[Formula]) -> frozenset[Formula]:
        """Drop every obligation implied by another one (ties: keep the least in ``order``)."""
        hit = self._simple.get(n)
        if hit is not None:
            return hit
        flat: set[Formula] = set()
        todo = list(n)
        while todo:
            f = todo.pop()
            if isinstance(f, And):
                todo += [f.left, f.right]
            elif f is not TRUE:
                flat.add(f)
        items = sorted(flat, key=self.order)
        keep: list[Formula] = []
        for i, f in enumerate(items):
            implied = False
            if self.has_eventuality(f):
                keep.append(f)
                continue
            for j, h in enumerate(items):
                if i != j and self.implies(h, f) and (j < i or not self.implies(f, h)):
                    implied = True
                    break
            if not implied:
                keep.append(f)
        contradictory = FALSE in flat or self.contradictory(keep)
        result = frozenset((FALSE,)) if contradictory else frozenset(keep)
        self._simple[n] = result
        return result

    def contradictory(self, members: list[Formula]) -> bool:
        """Does one member imply the negation of another (``G t4`` and ``F(t1 & …)`` with
        t1, t4 exclusive)? Such a state could only be trimmed later: no cover leads there."""
        for i, f in enumerate(members):
            for g in members[i + 1 :]:
                if self.implies(f, self.negation(g)):
                    return True
        return False

    def negation(self, f: Formula) -> Formula:
        """The NNF of ¬f, memoized."""
        hit = self._negation.get(f)
        if hit is None:
            hit = self._negation[f] = to_nnf(Not(f), fold_constants=True, memo=self._nnf)
        return hit

    def has_eventuality(self, f: Formula) -> bool:
        """Does f contain a U, F or M subformula? Such formulas are never dropped from a state:
        their acceptance marks must come from their own expansion."""
        eventual = self._eventual
        hit = eventual.get(f)
        if hit is None:
            for node in postorder(f, lambda n: () if n in eventual else n.children):
                if node not in eventual:
                    eventual[node] = isinstance(node, EVENTUALITIES) or any(
                        eventual[c] for c in node.children
                    )
            hit = eventual[f]
        return hit

    def subsume(self, covers: list[Cover], settled: Sequence[list[Cover]] = ()) -> list[Cover]:
        """Remove from each cover the letters on which a better cover exists (LTL2BA).

        A better cover postpones no more, so only the covers whose postponed set is a subset
        of ours are candidates (``_postponing_within``): a chain ``p0 U (p1 U …)`` has a
        cover per term, each postponing its own term, and no pair to compare. Each list of
        ``settled`` was subsumed already (an operand's covers): two of its covers that
        ``covers`` holds unchanged are not compared again, as a better one's letters are
        gone from the other (the chain's ``U`` adds one cover to its operand's n)."""
        if len(covers) < 2:
            return covers
        guards = [c[0] for c in covers]
        by_postponed: dict[frozenset[Formula], list[int]] = {}
        for j, (_, _, pj) in enumerate(covers):
            by_postponed.setdefault(pj, []).append(j)
        group: dict[Cover, int] = {}  # an unchanged cover -> its settled list
        for k, known in enumerate(settled):
            for c in known:
                group.setdefault(c, k)
        groups = [group.get(c, -1) for c in covers]
        outside = {  # a settled list -> the covers (ascending) it must still be compared with
            k: [j for j, gj in enumerate(groups) if gj != k] for k in set(groups) if k >= 0
        }
        # whether a cover's obligations imply a formula, asked once per pair: the 2^7 covers
        # of gh-r=7 asked the same 11 million implications of their members again and again
        implied: dict[tuple[Formula, frozenset[Formula]], bool] = {}

        def implies(stronger: frozenset[Formula], weaker: frozenset[Formula]) -> bool:
            """∧stronger ⇒ ∧weaker, member by member."""
            for f in weaker:
                if f in stronger:
                    continue
                hit = implied.get((f, stronger))
                if hit is None:
                    hit = implied[f, stronger] = any(self.covering(h, f) for h in stronger)
                if not hit:
                    return False
            return True

        for i, (_, ni, pi) in enumerate(covers):
            k = groups[i]
            if k < 0:
                candidates = _postponing_within(by_postponed, pi)
            elif len(outside[k]) < min(1 << len(pi), len(by_postponed)):
                candidates = [j for j in outside[k] if covers[j][2] <= pi]  # the fewer to test
            else:
                candidates = [j for j in _postponing_within(by_postponed, pi) if groups[j] != k]
            for j in candidates:
                gj, nj, pj = covers[j]
                if i == j or not guards[i].meets(gj):
                    continue
                if not implies(ni, nj):
                    continue
                if pj == pi and implies(nj, ni) and j > i:
                    continue
                guards[i] -= gj
                if not guards[i]:
                    break
        return [(g, n, p) for g, (_, n, p) in zip(guards, covers, strict=True) if g]

    def covers_of(self, state: frozenset[Formula]) -> list[Cover]:
        """Covers of a whole obligation set (conjunction of its members)."""
        hit = self._covers.get(state)
        if hit is not None:
            return hit
        if len(state) == 1:
            (f,) = state
            if not isinstance(f, Next | Globally):
                # the product below would merge and subsume one formula's covers again,
                # which ends in those covers: all but X and G end with a merge and a
                # subsumption
                covers = self._covers[state] = self.expand(f)
                return covers
        covers: list[Cover] = [(self.alphabet.true, frozenset(), frozenset())]
        for f in sorted(state, key=self.order):
            covers = self.product(covers, self.expand(f))
            if not covers:
                break
        covers = self.subsume(covers)
        self._covers[state] = covers
        return covers


_NOTHING: frozenset[Formula] = frozenset()


def _postponing_within(
    by_postponed: dict[frozenset[Formula], list[int]], postponed: frozenset[Formula]
) -> list[int]:
    """The covers (indices, ascending) whose postponed set is a subset of ``postponed``: its
    subsets looked up when they are fewer than the distinct sets, else every set tested."""
    if 1 << len(postponed) < len(by_postponed):
        members = tuple(postponed)
        found = [by_postponed.get(postponed, ())]  # then the empty set and the proper subsets
        if members:
            found.append(by_postponed.get(_NOTHING, ()))
        for size in range(1, len(members)):
            found += [
                by_postponed.get(frozenset(p), ()) for p in itertools.combinations(members, size)
            ]
    else:
        found = [js for p, js in by_postponed.items() if p <= postponed]
    found = [js for js in found if js]
    # ascending: the better covers come first, so a guard is used up sooner
    return list(found[0]) if len(found) == 1 else sorted(j for js in found for j in js)


def tableau(
    formula: Formula,
    alphabet: Alphabet,
    *,
    max_states: int = 10_000,
    degeneralize: bool = False,
    cyclic: bool = False,
    expander: Expander | None = None,
) -> Automaton:
    """Translate ``formula`` (any LTL; put in NNF here) into a state-based GBA over ``alphabet``.

    With ``degeneralize`` the states are (N, level) instead of (N, P): the standard counter
    degeneralization of the transition marks (one Büchi set, the states where the level
    wrapped), which is much smaller for conjunctions of recurrences like GF a & GF b & GF c.
    With ``cyclic`` (and at least two eventualities) the level instead counts k states,
    advancing by one from level l when the edge does not postpone the l-th eventuality, and
    F_j is the states at level j + 1 (mod k): k sets and k levels (``GF a & GF b & GF c``:
    3 states, where one Büchi set needs 4).
    Raises ``TooManyStatesError`` naming the formula size when more than ``max_states``
    states are needed. The loop only does pure work, so Ctrl-C (KeyboardInterrupt)
    propagates at once and leaves nothing behind. ``expander`` (over the same alphabet)
    shares its memo between several tableaux of one formula.
    """
    missing = formula.atoms - set(alphabet.aps)
    if missing:
        raise AutomatonError(f"propositions {sorted(missing)} are not in the alphabet")
    phi = to_nnf(formula, fold_constants=True)
    ex = expander if expander is not None and expander.alphabet is alphabet else Expander(alphabet)
    start = (ex.simplify(frozenset() if phi is TRUE else frozenset((phi,))), frozenset())
    if phi is FALSE:
        return Automaton.build(alphabet, 1, [0], [], [[]], names=["false"])
    events = sorted({u for u in phi.subformulas() if isinstance(u, EVENTUALITIES)}, key=ex.order)
    k = len(events)
    cyclic = cyclic and k > 1
    degeneralize = degeneralize or cyclic
    if degeneralize:
        start = (start[0], 0)
    where = {u: i for i, u in enumerate(events)}
    positions: dict[frozenset[Formula], list[int]] = {}  # postponed set -> its levels, sorted
    index = {start: 0}
    states = [start]
    edges: list[tuple[int, int, Guard]] = []
    todo = deque([start])
    while todo:
        state = todo.popleft()
        src = index[state]
        for guard, nxt, postponed in ex.covers_of(state[0]):
            if cyclic:
                level = state[1]
                if events[level] not in postponed:
                    level = (level + 1) % k
                target = (nxt, level)
            elif degeneralize:
                # the first level from here whose eventuality this edge postpones, else k
                level = 0 if state[1] == k else state[1]
                found = positions.get(postponed)
                if found is None:
                    found = positions[postponed] = sorted(where[u] for u in postponed if u in where)
                at = bisect.bisect_left(found, level)
                target = (nxt, found[at] if at < len(found) else k)
            else:
                target = (nxt, postponed)
            dst = index.get(target)
            if dst is None:
                if len(states) >= max_states:
                    raise TooManyStatesError(
                        f"the tableau of the formula ({formula.size} nodes, "
                        f"{len(formula.atoms)} propositions) needs more than {max_states:,} "
                        "states; raise --max-states or simplify the formula"
                    )
                dst = len(states)
                index[target] = dst
                states.append(target)
                todo.append(target)
            edges.append((src, dst, guard))
    if degeneralize:
        names = [_state_name(n, frozenset(), ex) + f"  [level {lv}]" for n, lv in states]
        if cyclic:
            acceptance = [
                [q for q, (_, level) in enumerate(states) if level == (j + 1) % k] for j in range(k)
            ]
        else:
            acceptance = [[q for q, (_, level) in enumerate(states) if level == k]]
        return Automaton.build(alphabet, len(states), [0], edges, acceptance, names=names)
    postponing: dict[Formula, list[int]] = {}  # an eventuality -> the states postponing it
    for q, (_, p) in enumerate(states):
        for u in p:
            postponing.setdefault(u, []).append(q)
    eventualities = sorted(postponing, key=ex.order)
    if eventualities:
        every = frozenset(range(len(states)))
        acceptance = [every.difference(postponing[u]) for u in eventualities]
    else:
        acceptance = [list(range(len(states)))]
    names = [_state_name(n, p, ex) for n, p in states]
    return Automaton.build(alphabet, len(states), [0], edges, acceptance, names=names)


def _state_name(n: frozenset[Formula], p: frozenset[Formula], ex: Expander) -> str:
    body = ex.names.get(n)
    if body is None:
        members = sorted(n, key=ex.order)
        conj = members[0] if members else TRUE
        for f in members[1:]:
            conj = And(conj, f)
        body = ex.names[n] = ex.text(conj)
    if p:
        body += "  [postponed: " + ", ".join(ex.text(f) for f in sorted(p, key=ex.order)) + "]"
    return body
