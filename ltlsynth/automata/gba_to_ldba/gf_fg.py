"""LDBAs for Boolean combinations of ``G F p`` and ``F G p`` (p propositional), under a safety
conjunct ``G s`` (s propositional: "never enter u", "never a and b together"), by guessing.

Such a formula φ is suffix-invariant, and its disjunctive normal form (``logic.dnf``) is a
disjunction of terms ``F G A ∧ G F g_1 ∧ … ∧ G F g_k`` (A the conjunction of the term's ``F G``
propositions). A word satisfies φ iff some suffix satisfies ``G A ∧ G F g_1 ∧ … ∧ G F g_k``
for some term. So the LDBA has one waiting state in Q_N (a ``true`` self-loop) with an
ε-jump to one deterministic component per term: levels 0 … k-1 ("waiting for g_i",
advancing through as many levels as the letter satisfies) plus one accepting level
"round complete" (the usual counter degeneralization, one Büchi set), every letter outside
A going to the sink. This is the LDBA that semi-determinization builds for this fragment
(the guess of the term is the only non-determinism; cf. Sickert, Esparza, Jaax & Křetínský,
CAV 2016, for the G F / F G case of LTL → LDBA); a single term of ``G F`` only needs no
guess, and its counter alone is the (deterministic) result. Terms implied by another are
dropped, ``G F g`` under ``G A`` becomes ``G F (g ∧ A)``, and the result goes through the
usual minimisation and exact jump redirection (``pipeline.finish``). ``translate`` keeps it
only when it is the smallest candidate: it wins on conjunctions of ``G F a | F G b``, where
the generalized breakpoint construction of ``to_ldba`` grows large.

The top-level conjuncts ``G s`` make one guard S (their conjunction), which holds of every
letter of every accepted word: each term's A becomes A ∧ S, and every move of the LDBA,
the waiting state's included, is restricted to S, so a letter outside S goes to the sink.
A patrol ``G F t0 & … & G F t9 & G !u`` is then the cyclic counter (below: 10 levels) and
the sink, where the tableau's first state alone has 2^10 covers (each ``G F`` fulfilled or
postponed).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import NamedTuple

from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.pipeline import finish
from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.guards import format_guard, guard_of_formula
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.logic.dnf import dnf
from ltlsynth.logic.formula import (
    TRUE,
    And,
    Const,
    Finally,
    Formula,
    Globally,
    chain,
    is_propositional,
    operands,
)
from ltlsynth.logic.printer import NAME_LIMIT, to_string

__all__ = [
    "TERM_LIMIT",
    "Fragment",
    "Recurrences",
    "gf_fg_ldba",
    "gf_fg_terms",
    "recurrence_counter",
    "recurrences",
]

TERM_LIMIT = 64
"""More DNF terms than this (after dropping implied ones): the construction is not tried."""

_Term = tuple[Guard, frozenset[Guard]]  # (A, {g_1 … g_k}) for F G A ∧ G F g_1 ∧ … ∧ G F g_k


def _normal(term: _Term) -> _Term | None:
    """Drop ``G F g`` implied by ``G A`` (A ⊆ g) or by another ``G F h`` (``_strongest``);
    None if unsatisfiable (A or g ∧ A empty). Under ``G A``, ``G F g`` means ``G F (g ∧
    A)``: the checks below use g ∧ A."""
    a, gs = term
    if not a or any(not g & a for g in gs):
        return None
    return a, _strongest(a, (g for g in gs if a & ~g))


def _strongest(a: Guard, gs: Iterable[Guard]) -> frozenset[Guard]:
    """The g whose ``G F g`` no other ``G F h`` implies under ``G A`` (h ∧ A ⊆ g): of two
    equal under A, the first. A counter level for an implied one would be a level too many."""
    ordered = sorted(gs)
    within = [h & a for h in ordered]
    return frozenset(
        g
        for i, g in enumerate(ordered)
        if not any(
            j != i and h.implies(g) and (h != within[i] or j < i) for j, h in enumerate(within)
        )
    )


def _conjoin(t: _Term, o: _Term) -> _Term | None:
    """The term of ``t ∧ o`` (None if unsatisfiable)."""
    (a, gs), (b, hs) = t, o
    return _normal((a & b, gs | hs))


def _implies(t: _Term, o: _Term) -> bool:
    """Sufficient: every word satisfying term t satisfies term o."""
    (a, gs), (b, hs) = t, o
    if a & ~b:
        return False
    return all(not (a & ~h) or any(not (g & a & ~h) for g in gs) for h in hs)


def _absorb(terms: set[_Term]) -> set[_Term]:
    """The terms that no other term implies."""
    out: set[_Term] = set()
    ordered = sorted(terms, key=lambda t: (-t[0].count(), len(t[1]), t[0], sorted(t[1])))
    for t in ordered:
        if not any(_implies(t, o) for o in out):
            out = {o for o in out if not _implies(o, t)} | {t}
    return out


def _leaf(f: Formula, alphabet: Alphabet) -> set[_Term] | None:
    """The terms of a constant, ``G F p`` or ``F G p``; None for anything else."""
    true = alphabet.true
    match f:
        case Const(value=v):
            return {(true, frozenset())} if v else set()
        case Globally(arg=Finally(arg=p)) if is_propositional(p):
            return {(true, frozenset((guard_of_formula(p, alphabet),)))}
        case Finally(arg=Globally(arg=p)) if is_propositional(p):
            return {(guard_of_formula(p, alphabet), frozenset())}
    return None


class Fragment(NamedTuple):
    """A formula ``G s ∧ ψ`` of the fragment: the guard S of its safety conjuncts (true
    without any) and the DNF terms (A, {g_1 … g_k}) of ψ, each A within S."""

    always: Guard
    terms: frozenset[_Term]


def _safety(formula: Formula, alphabet: Alphabet) -> tuple[Guard, list[Formula]]:
    """The conjunction S of ``formula``'s top-level conjuncts ``G s`` (s propositional) and
    its other top-level conjuncts."""
    always = alphabet.true
    rest: list[Formula] = []
    for f in operands(And, formula):
        if isinstance(f, Globally) and is_propositional(f.arg):
            always &= guard_of_formula(f.arg, alphabet)
        else:
            rest.append(f)
    return always, rest


def gf_fg_terms(formula: Formula, alphabet: Alphabet) -> Fragment | None:
    """``formula`` (in NNF) as a ``Fragment``, or None when it is not a conjunction of ``G s``
    (s propositional) with a Boolean combination of ``G F p`` / ``F G p``, is unsatisfiable
    or has too many terms."""
    always, rest = _safety(formula, alphabet)
    psi = chain(And, rest, TRUE)
    terms = dnf(psi, lambda f: _leaf(f, alphabet), _conjoin, _absorb, TERM_LIMIT)
    if terms is None:
        return None
    safe = {t for t in (_conjoin(t, (always, frozenset())) for t in terms) if t is not None}
    return Fragment(always, frozenset(_absorb(safe))) if safe else None


def gf_fg_ldba(
    formula: Formula,
    fragment: Fragment,
    alphabet: Alphabet,
    negation: Automaton | None,
    max_states: int = 10_000,
) -> LDBA | None:
    """The LDBA of the module docstring for ``formula``, whose ``gf_fg_terms`` are
    ``fragment``; None when it would have more than ``max_states`` states before
    minimisation."""
    always, terms = fragment
    if 2 + sum(len(gs) + 1 for _, gs in terms) > max_states:
        return None
    true = alphabet.true
    edges: list[tuple[int, int, Guard]] = [(0, 0, always)]
    eps: list[tuple[int, int]] = []
    accepting: list[int] = []
    names: list[str] = [to_string(formula, limit=NAME_LIMIT)]

    def text(g: Guard) -> str:
        t = format_guard(g, alphabet)
        return t if t.lstrip("!").isidentifier() else f"({t})"

    for a, gs in sorted(terms, key=lambda t: (t[0], sorted(t[1]))):
        levels = sorted(gs)
        k = len(levels)
        base = len(names)
        what = (
            " & ".join(([f"G{text(a)}"] if a != true else []) + [f"GF{text(g)}" for g in levels])
            or "true"
        )
        names += [what if k == 1 else f"{what}  [waiting for {text(g)}]" for g in levels]
        done = base + k  # "round complete": the accepting level
        names.append(f"{what}  [round complete]")
        accepting.append(done)
        eps.append((0, base if k else done))
        for i in range(k + 1):
            src = base + i if i < k else done
            start = i if i < k else 0
            if k == 0:
                edges.append((src, done, a))
                continue
            passed = a
            for j in range(start, k):
                stop = passed & ~levels[j]
                if stop:
                    edges.append((src, base + j, stop))
                passed &= levels[j]
            if passed:
                edges.append((src, done, passed))
    if len(terms) == 1 and next(iter(terms))[0] == always:
        # one term of G F only (under the safety conjuncts, which hold from the start):
        # nothing to guess, a counter alone is a DBA
        ((a, gs),) = terms
        if len(gs) >= 2:
            return _cyclic_counter(formula, a, sorted(gs), alphabet)
        names[1] = names[0]
        edges = [e for e in edges if e[0] != 0]
        raw = Automaton.build(alphabet, len(names), [1], edges, [accepting])
        return finish(PartialLDBA(raw, frozenset(), tuple(names)), negation)
    raw = Automaton.build(alphabet, len(names), [0], edges, [accepting], eps)
    return finish(PartialLDBA(raw, frozenset((0,)), tuple(names)), negation)


def _cyclic_counter(formula: Formula, a: Guard, levels: list[Guard], alphabet: Alphabet) -> LDBA:
    """The DBA of ``G A ∧ G F g_0 ∧ … ∧ G F g_{k-1}`` (k ≥ 2): ``recurrence_counter``."""
    waiting = [format_guard(g, alphabet) for g in levels]
    names = [to_string(formula, limit=NAME_LIMIT)]
    names += [f"{names[0][: NAME_LIMIT // 2]}  [waiting for {w}]" for w in waiting[1:]]
    part = PartialLDBA(recurrence_counter(a, levels, alphabet), frozenset(), tuple(names))
    # no level is implied by another (``_strongest``): the jump passes have no jump to work
    # on, and dropping copies would spend its 30 exact checks on k copies of one language,
    # each over k sets (0.5 s at k = 20), so the quotients and the completion only
    return finish(part, None, steps=())


def recurrence_counter(a: Guard, levels: Sequence[Guard], alphabet: Alphabet) -> Automaton:
    """The deterministic GBA of ``G A ∧ G F g_0 ∧ … ∧ G F g_{k-1}`` (k ≥ 2) with k states
    and k accepting sets: state i waits for g_i and moves on to i + 1 (mod k) when it holds,
    one level per letter, and F_i = {i + 1 mod k}. Every state is visited infinitely often
    exactly when the run passes each i → i + 1 infinitely often, that is, when each g_i
    holds infinitely often (one state fewer than the counter with a "round complete" level;
    one state could not tell a letter of g_0 from the others)."""
    k = len(levels)
    edges: list[tuple[int, int, Guard]] = []
    for i, g in enumerate(levels):
        edges += [(i, i, a & ~g), (i, (i + 1) % k, a & g)]
    return Automaton.build(alphabet, k, [0], edges, [[(i + 1) % k] for i in range(k)])


class Recurrences(NamedTuple):
    """A conjunction ``G s ∧ G F g_1 ∧ … ∧ G F g_k ∧ χ`` split: the safety guard S, the
    recurrence guards g_i (sorted) and the rest χ (a conjunction of the other conjuncts)."""

    always: Guard
    levels: tuple[Guard, ...]
    rest: Formula


def recurrences(formula: Formula, alphabet: Alphabet) -> Recurrences | None:
    """``formula``'s top-level conjuncts split as ``Recurrences``; None with fewer than two
    ``G F p`` conjuncts (p propositional) or none of anything else."""
    always, conjuncts = _safety(formula, alphabet)
    levels: set[Guard] = set()
    rest: list[Formula] = []
    for f in conjuncts:
        match f:
            case Globally(arg=Finally(arg=p)) if is_propositional(p):
                levels.add(guard_of_formula(p, alphabet))
            case _:
                rest.append(f)
    strongest = _strongest(always, levels)
    if len(strongest) < 2 or not rest:
        return None
    return Recurrences(always, tuple(sorted(strongest)), chain(And, rest, TRUE))
