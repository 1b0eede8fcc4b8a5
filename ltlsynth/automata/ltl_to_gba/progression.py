"""Deterministic automata by formula progression, for the fragment where it is exact.

Progression (the "after" function af(φ, a) of Esparza, Křetínský & Sickert, "From LTL to
deterministic automata", FMSD 2016) rewrites a formula into what the rest of the word must
satisfy after one letter. Residuals are positive Boolean combinations of non-Boolean
subformulas, kept as an antichain DNF and simplified with syntactic implication, so each
residual is one state and the automaton is deterministic by construction. Acceptance is
exact for three kinds of formulas, and for ∧ / ∨ of them (a product):

* **safety** (no ``U F M``): every state but the empty residual accepts;
* **co-safety** (no ``G R W``): the residual ``true`` accepts (it is reached in finitely many
  letters exactly on the words that satisfy the formula);
* **G ψ with ψ co-safety** (``G(p -> F q)``, ``G F q``, ``G(p1 -> p1 U (p2 & p2 U p3))``): the
  obligations ψ starts at each position are kept in two generations, the older one and the
  one started since; when the older one is fulfilled (its residual is ``true``), the newer
  one becomes the older, and the state is accepting. Every obligation is fulfilled iff this
  happens infinitely often (each generation is a finite conjunction of co-safety residuals).

The letters are never enumerated: a residual's moves are a partition of the alphabet into
guards (BDDs), each with the residual it leads to. A formula outside the fragment, or one
whose construction passes ``limit`` states or ``PIECES`` letter classes per state, gives None:
this is an extra candidate beside the tableau's (``translate``), never a reason to fail.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass

from ltlsynth.automata.analysis.graph import explore
from ltlsynth.automata.ltl_to_gba.tableau import Implication
from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.logic.formula import (
    TRUE,
    And,
    Binary,
    Const,
    Finally,
    Formula,
    Globally,
    Next,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    chain,
    is_propositional,
    operands,
    postorder,
)
from ltlsynth.logic.printer import to_string

__all__ = [
    "FF",
    "MU",
    "NU",
    "NESTING",
    "NODES",
    "PIECES",
    "TT",
    "WORK",
    "Progression",
    "Residual",
    "TooBig",
    "progression_dba",
    "refine",
    "residual_text",
]

PIECES = 256
"""At most this many letter classes per state, and as many terms per residual: beyond, the
residuals are blowing up (without the implications between them, ``p0 U (p1 U … U pn)``
has one per set of propositions), and the construction gives up."""

WORK = 2_000_000
"""At most this many pairs of letter classes joined and implications asked in one
construction (about 2 s; ``G(p1 -> p1 U (p2 & p2 U (… p5 U p6)))`` asks 574,000):
the candidate is tried beside the tableau's on every formula in the fragment, and must not
cost more than the translation it may improve."""

NODES = 2_000
"""Formulas of more nodes are not tried: each syntactic implication may walk the formula,
and the residuals ask for many (a chain 10,000 deep took minutes, for no automaton)."""

NESTING = 50
"""At most this many levels of ∨ under ∧ between the parts: the product is built by one call
per level, and a formula within ``NODES`` could otherwise pass Python's recursion limit."""

Term = frozenset[Formula]  # a conjunction of non-Boolean subformulas
Residual = frozenset[Term]  # a disjunction of terms, none implying another
TT: Residual = frozenset((frozenset(),))
FF: Residual = frozenset()
Moves = list[tuple[Guard, Hashable]]


class TooBig(Exception):
    """The residuals or their letter classes passed ``PIECES``, or the work ``WORK``."""


def refine(
    pieces: list[tuple[Guard, tuple]], moves: list[tuple[Guard, Hashable]]
) -> list[tuple[Guard, tuple]]:
    """Each piece split by the moves it meets, the move's target appended to its tuple."""
    out = [(g & h, (*ks, k)) for g, ks in pieces for h, k in moves if g.meets(h)]
    if len(out) > PIECES:
        raise TooBig
    return out


def _splits(f: Formula) -> bool:
    """Is f an ∧ / ∨ that a residual splits (a propositional one is one guard instead)?"""
    return isinstance(f, And | Or) and not is_propositional(f)


class Progression:
    """af over residuals, with each atom's moves computed once (a partition of the letters)."""

    def __init__(self, alphabet: Alphabet, *, syntactic: bool = False) -> None:
        self.alphabet = alphabet
        self.implies = Implication(alphabet)
        self.syntactic = syntactic  # terms compared as sets only: af up to propositional ≡
        self._atom_moves: dict[Formula, list[tuple[Guard, Residual]]] = {}
        self._moves: dict[Residual, list[tuple[Guard, Residual]]] = {}
        self.work = 0  # letter classes joined and implications asked so far, against WORK

    # -- residuals ------------------------------------------------------------------------

    def lift(self, f: Formula) -> Residual:
        """``f`` as a residual: its top-level ∧ / ∨ split into a DNF of subformulas, a
        propositional one kept whole (bottom-up, so a conjunction of any length is no deeper)."""
        done: dict[Formula, Residual] = {}
        for node in postorder(f, lambda g: g.children if _splits(g) else ()):
            match node:
                case Const(value):
                    done[node] = TT if value else FF
                case And(a, b) if _splits(node):
                    done[node] = self.conj(done[a], done[b])
                case Or(a, b) if _splits(node):
                    done[node] = self.disj(done[a], done[b])
                case _:
                    done[node] = frozenset((frozenset((node,)),))
        return done[f]

    def _implies(self, a: Formula, b: Formula) -> bool:
        """``Implication``, counted against WORK (on deep formulas one answer walks far);
        identity only when ``syntactic``."""
        if self.syntactic:
            return a is b
        self.work += 1
        if self.work > WORK:
            raise TooBig
        return self.implies(a, b)

    def _term_implies(self, t: Term, u: Term) -> bool:
        """Does the conjunction t imply the conjunction u (each member of u by one of t)?"""
        return all(any(self._implies(a, b) for a in t) for b in u)

    def _antichain(self, terms: Iterable[Term]) -> Residual:
        """The terms with each one's redundant members dropped, and without the terms that
        imply another (a disjunction keeps only its weakest terms)."""
        if self.syntactic:
            return self._syntactic_antichain(terms)
        cleaned: set[Term] = set()
        for t in terms:
            members = list(t)
            if len(members) > PIECES:  # the pairs would cost more than the members
                cleaned.add(t)
                continue
            kept = [
                b
                for i, b in enumerate(members)
                if not any(
                    self._implies(a, b) and (not self._implies(b, a) or j < i)
                    for j, a in enumerate(members)
                    if j != i
                )
            ]
            cleaned.add(frozenset(kept))
        if len(cleaned) > PIECES:
            raise TooBig
        ordered = sorted(cleaned, key=len)
        result: list[Term] = []
        for t in ordered:
            if not any(self._term_implies(t, u) for u in result):
                result = [u for u in result if not self._term_implies(u, t)]
                result.append(t)
        return frozenset(result)

    def _syntactic_antichain(self, terms: Iterable[Term]) -> Residual:
        """``_antichain`` where implication is identity (formulas are hash-consed): no member
        of a term implies another, and t implies u exactly when u ⊆ t, so the weakest terms
        are the minimal sets, each found by set inclusion (the Master construction of a
        random size-50 formula: 20 s of pairwise identity tests in generators)."""
        cleaned = set(terms)
        if len(cleaned) > PIECES:
            raise TooBig
        result: list[Term] = []
        for t in sorted(cleaned, key=len):  # a subset of t is no longer than t
            if not any(u <= t for u in result):
                result.append(t)
        return frozenset(result)

    def conj(self, r: Residual, s: Residual) -> Residual:
        if r == TT or s == FF:
            return s
        if s == TT or r == FF:
            return r
        return self._antichain(t | u for t in r for u in s)

    def disj(self, r: Residual, s: Residual) -> Residual:
        if r == FF or s == TT:
            return s
        if s == FF or r == TT:
            return r
        return self._antichain((*r, *s))

    # -- moves ----------------------------------------------------------------------------

    def combine(
        self,
        xs: list[tuple[Guard, Residual]],
        ys: list[tuple[Guard, Residual]],
        op: Callable[[Residual, Residual], Residual],
    ) -> list[tuple[Guard, Residual]]:
        """The common refinement of two partitions, each piece's residuals joined by op."""
        self.work += len(xs) * len(ys)
        if self.work > WORK:
            raise TooBig
        found: dict[Residual, Guard] = {}
        for g, r in xs:
            for h, s in ys:
                both = g & h
                if not both:
                    continue
                joined = op(r, s)
                found[joined] = found[joined] | both if joined in found else both
        if len(found) > PIECES:
            raise TooBig
        return [(g, r) for r, g in found.items()]

    def moves(self, r: Residual) -> list[tuple[Guard, Residual]]:
        """The partition of the letters by the residual each leads ``r`` to."""
        hit = self._moves.get(r)
        if hit is not None:
            return hit
        result = [(self.alphabet.true, FF)]
        for term in r:
            part = [(self.alphabet.true, TT)]
            for atom in term:
                part = self.combine(part, self.atom_moves(atom), self.conj)
            result = self.combine(result, part, self.disj)
        result = [(g, s) for g, s in result if g]
        self._moves[r] = result
        return result

    def atom_moves(self, f: Formula) -> list[tuple[Guard, Residual]]:
        """af(f, a) for every letter a, as a partition: the one-step unfolding of f.
        Subformulas first (post-order), so no call nests deeper than one level."""
        known = self._atom_moves
        if f not in known:
            for node in postorder(f, lambda g: () if g in known else g.children):
                if node not in known and not _splits(node):  # ∧ / ∨ are split by lift
                    known[node] = self._unfold(node)
        return known[f]

    def _unfold(self, f: Formula) -> list[tuple[Guard, Residual]]:
        """One step of f, its subformulas' moves known."""
        guard = self.implies.guard(f)
        if guard is not None:
            return [(g, r) for g, r in ((guard, TT), (~guard, FF)) if g]
        true = self.alphabet.true
        me = [(true, frozenset((frozenset((f,)),)))]
        match f:
            case Next(a):
                return [(true, self.lift(a))]
            case Finally(a):
                return self.combine(self.moves(self.lift(a)), me, self.disj)
            case Globally(a):
                return self.combine(self.moves(self.lift(a)), me, self.conj)
            case Until(a, b) | WeakUntil(a, b):
                now = self.combine(self.moves(self.lift(a)), me, self.conj)
                return self.combine(self.moves(self.lift(b)), now, self.disj)
            case Release(a, b) | StrongRelease(a, b):
                now = self.combine(self.moves(self.lift(a)), me, self.disj)
                return self.combine(self.moves(self.lift(b)), now, self.conj)
        raise ValueError(f"not a formula in negation normal form: {f!r}")


# -- the fragment ---------------------------------------------------------------------------

MU = (Until, StrongRelease, Finally)
"""The least-fixpoint operators: what they promise must happen within finite time."""
NU = (WeakUntil, Release, Globally)
"""The greatest-fixpoint operators: what they forbid must never happen."""


def _without(f: Formula, kinds: tuple[type, ...]) -> bool:
    return not any(isinstance(node, kinds) for node in postorder(f))


@dataclass(frozen=True)
class _Component:
    """A deterministic automaton over keys: a start, the moves of a key (letters not in any
    guard kill the run), and its accepting sets as tests on keys (none: every run that
    lives forever accepts)."""

    start: Hashable
    moves: Callable[[Hashable], Moves]
    sets: tuple[Callable[[Hashable], bool], ...]
    name: Callable[[Hashable], str]


def residual_text(r: Residual) -> str:
    """A residual as text, for state names: its terms joined by | and their members by &."""
    if r == TT:
        return "true"
    if r == FF:
        return "false"

    def member(f: Formula, alone: bool) -> str:
        text = to_string(f)
        return text if alone or not isinstance(f, Binary) else f"({text})"

    terms = []
    for t in r:
        text = " & ".join(sorted(member(f, len(t) == 1 and len(r) == 1) for f in t))
        terms.append(f"({text})" if len(t) > 1 and len(r) > 1 else text)
    return " | ".join(sorted(terms))


def _plain(p: Progression, f: Formula, *, cosafe: bool) -> _Component:
    """A safety formula (every living run accepts) or a co-safety one (``true`` accepts)."""

    def moves(r: Hashable) -> Moves:
        return [(g, s) for g, s in p.moves(r) if s != FF]  # type: ignore[arg-type]

    sets = ((lambda r: r == TT),) if cosafe else ()
    return _Component(p.lift(f), moves, sets, residual_text)  # type: ignore[arg-type]


def _generations(p: Progression, body: Formula) -> _Component:
    """G body, body co-safety: (older generation, newer generation, round complete)."""
    fresh = p.lift(body)

    def moves(key: Hashable) -> Moves:
        old, new, _ = key  # type: ignore[misc]
        newer = [(h, n) for h, n in p.combine(p.moves(new), p.moves(fresh), p.conj) if n != FF]
        out: Moves = []
        for g, o in p.moves(old):
            if o == FF:
                continue
            for h, n in newer:
                both = g & h
                if both:
                    out.append((both, (n, TT, True) if o == TT else (o, n, False)))
        return out

    def name(key: Hashable) -> str:
        old, new, done = key  # type: ignore[misc]
        text = f"{to_string(Globally(body))}; pending: {residual_text(old)}; "
        text += f"since: {residual_text(new)}"
        return text + ("  [round complete]" if done else "")

    return _Component((TT, TT, False), moves, ((lambda key: key[2]),), name)  # type: ignore[index]


def _product(parts: Sequence[_Component], true: Guard, *, union: bool) -> _Component:
    """All parts at once (∧: every part lives, one set per part's set) or one of them (∨:
    a dead part is None, one set met when some part meets its own; each part has ≤ 1, see
    ``_degeneralized``)."""

    def moves(key: Hashable) -> Moves:
        pieces: list[tuple[Guard, tuple]] = [(true, ())]
        for part, k in zip(parts, key, strict=True):  # type: ignore[call-overload]
            own = part.moves(k) if k is not None else []
            if union:
                rest = true
                for g, _ in own:
                    rest = rest - g
                own = [*own, (rest, None)] if rest else own
            pieces = refine(pieces, own)
        if union:
            pieces = [(g, ks) for g, ks in pieces if any(k is not None for k in ks)]
        return pieces  # type: ignore[return-value]

    if union:

        def accepting(key: Hashable) -> bool:
            return any(
                k is not None and (not part.sets or part.sets[0](k))
                for part, k in zip(parts, key, strict=True)  # type: ignore[call-overload]
            )

        sets: tuple[Callable[[Hashable], bool], ...] = (accepting,)
    else:
        sets = tuple(
            (lambda key, i=i, test=test: test(key[i]))  # type: ignore[index]
            for i, part in enumerate(parts)
            for test in part.sets
        )

    def name(key: Hashable) -> str:
        texts = [
            part.name(k) if k is not None else "false"
            for part, k in zip(parts, key, strict=True)  # type: ignore[call-overload]
        ]
        return (" ∨ " if union else " ∧ ").join(f"[{t}]" for t in texts)

    return _Component(tuple(part.start for part in parts), moves, sets, name)


def _degeneralized(part: _Component) -> _Component:
    """One accepting set for several (a counter: the level is the set awaited next; a state
    that completes the last level accepts), the part itself when it has at most one."""
    if len(part.sets) <= 1:
        return part
    tests = part.sets

    def settle(k: Hashable, level: int) -> tuple[Hashable, int, bool]:
        while level < len(tests) and tests[level](k):
            level += 1
        return (k, 0, True) if level == len(tests) else (k, level, False)

    def moves(key: Hashable) -> Moves:
        k, level, done = key  # type: ignore[misc]
        return [(g, settle(k2, 0 if done else level)) for g, k2 in part.moves(k)]

    def name(key: Hashable) -> str:
        k, level, done = key  # type: ignore[misc]
        return part.name(k) + ("  [round complete]" if done else f"  [waiting for {level}]")

    return _Component(settle(part.start, 0), moves, ((lambda key: key[2]),), name)  # type: ignore[index]


def _component(p: Progression, f: Formula, depth: int = 0) -> _Component | None:
    """The deterministic automaton of f, or None when f is outside the fragment or nests
    ∨ under ∧ more than ``NESTING`` times (each level is a call)."""
    if depth > NESTING:
        return None
    if _without(f, NU):
        return _plain(p, f, cosafe=True)
    if _without(f, MU):
        return _plain(p, f, cosafe=False)
    safety: list[Formula] = []
    cosafety: list[Formula] = []
    bodies: list[Formula] = []
    others: list[Formula] = []
    for c in operands(And, f):
        if isinstance(c, Globally):
            for b in operands(And, c.arg):
                if _without(b, MU):
                    safety.append(Globally(b))
                elif _without(b, NU):
                    bodies.append(b)
                else:
                    others.append(Globally(b))
        elif _without(c, NU):
            cosafety.append(c)
        elif _without(c, MU):
            safety.append(c)
        else:
            others.append(c)
    parts = [_plain(p, chain(And, safety, TRUE), cosafe=False)] if safety else []
    if cosafety:
        parts.append(_plain(p, chain(And, cosafety, TRUE), cosafe=True))
    if bodies:
        parts.append(_generations(p, chain(And, bodies, TRUE)))
    for c in others:
        if not isinstance(c, Or):
            return None
        alternatives = [_component(p, d, depth + 1) for d in operands(Or, c)]
        if any(a is None for a in alternatives):
            return None
        alternatives = [_degeneralized(a) for a in alternatives]  # type: ignore[arg-type]
        parts.append(_product(alternatives, p.alphabet.true, union=True))  # type: ignore[arg-type]
    return parts[0] if len(parts) == 1 else _product(parts, p.alphabet.true, union=False)


def progression_dba(formula: Formula, alphabet: Alphabet, limit: int) -> Automaton | None:
    """A deterministic (generalized) Büchi automaton of the NNF ``formula`` by progression,
    or None: outside the fragment, larger than ``NODES``, or past ``limit`` states, ``PIECES``
    or ``WORK``."""
    if formula is TRUE or formula.size > NODES:
        return None
    p = Progression(alphabet)
    try:
        comp = _component(p, formula)
        if comp is None:
            return None
        built = explore(comp.start, comp.moves, limit)
    except TooBig:
        return None
    if built is None:
        return None
    order, edges, _ = built
    acceptance = [[i for i, key in enumerate(order) if test(key)] for test in comp.sets]
    acceptance = [f for f in acceptance if len(f) < len(order)] or [range(len(order))]
    if any(not f for f in acceptance):
        return None  # no accepting run: the tableau's candidate says so just as well
    names = [comp.name(key) for key in order]
    dba = Automaton.build(alphabet, len(order), [0], edges, acceptance, names=names)
    return dba.remember_deterministic(True)
