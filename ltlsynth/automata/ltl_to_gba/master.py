"""A limit-deterministic GBA for any formula, by progression and one guess (the Master
Theorem of Esparza, Křetínský & Sickert, "One theorem to rule them all", LICS 2018).

A word w satisfies the NNF formula φ iff for some set X of its least-fixpoint subformulas
(``U M F``), some set Y of its greatest-fixpoint ones (``W R G``) and some time i:

1. the suffix from i satisfies af(φ, w[0:i])[X]_ν, a safety formula;
2. w satisfies G F (ψ[Y]_μ) for every ψ in X (a co-safety formula, infinitely often);
3. w satisfies F G (ψ[X]_ν) for every ψ in Y (a safety formula, from some time on).

Here af is progression (``progression.Progression``); ψ[X]_ν assumes the members of X hold
infinitely often — ``a U b`` in X becomes ``a W b``, ``a M b`` becomes ``a R b``, ``F a``
becomes true, any other ``U M F`` false — and ψ[Y]_μ assumes the members of Y hold from
some time on: a member is true, any other ``W R`` becomes its strong ``U M``, ``G a`` false.
Only a ``U M F`` in the scope of a ``W R G`` needs guessing (any other is fulfilled or
not within finitely many steps, and af shows it), and only a ``W R G`` in the scope of a
``U M F``; a guess is (X, Y) over those.

The automaton: a deterministic initial part, the residuals af(φ, w[0:i]), in no accepting
set; from each, on every letter, also a move into the deterministic accepting part of each
guess, whose state is the progression of 1 and 3 together (a safety residual, dead at
false) and one tracker per member of X, F (ψ[Y]_μ), which restarts when it reaches true
and then marks that member's accepting set. Every accepting SCC lies in the deterministic
part, so ``to_ldba`` semi-determinizes it as a limit-deterministic GBA (the moves into a
guess become its ε-jumps). None when the formula has more than ``GUESSED`` guessable
subformulas, or past the limits of ``progression``.
"""

from __future__ import annotations

import itertools

from ltlsynth.automata.analysis.graph import explore
from ltlsynth.automata.ltl_to_gba.progression import (
    FF,
    MU,
    NODES,
    NU,
    TT,
    Progression,
    Residual,
    TooBig,
    refine,
    residual_text,
)
from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Finally,
    Formula,
    Globally,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    chain,
    postorder,
)
from ltlsynth.logic.nnf import NnfMemo, to_nnf
from ltlsynth.logic.printer import to_string

__all__ = ["GUESSED", "master_gba"]

GUESSED = 8
"""At most this many guessable subformulas: each residual has a move into each of the 2^n
guesses, and beyond 2^8 = 256 these moves alone cost more than the tableau's construction."""


def _guessable(f: Formula) -> tuple[list[Formula], list[Formula]]:
    """The ``U M F`` subformulas in the scope of a ``W R G``, and the ``W R G`` ones in the
    scope of a ``U M F``, each in post-order (a fixed order)."""
    seen: set[tuple[Formula, bool, bool]] = set()
    mus: set[Formula] = set()
    nus: set[Formula] = set()
    stack = [(f, False, False)]
    while stack:
        node, under_nu, under_mu = item = stack.pop()
        if item in seen:
            continue
        seen.add(item)
        if isinstance(node, MU) and under_nu:
            mus.add(node)
        if isinstance(node, NU) and under_mu:
            nus.add(node)
        nu = under_nu or isinstance(node, NU)
        mu = under_mu or isinstance(node, MU)
        stack.extend((c, nu, mu) for c in node.children)
    order = list(postorder(f))
    return [g for g in order if g in mus], [g for g in order if g in nus]


def _assume(
    f: Formula,
    chosen: frozenset[Formula],
    *,
    nu: bool,
    done: dict[Formula, Formula] | None = None,
) -> Formula:
    """f[X]_ν (``nu``: the ``U M F`` in X hold infinitely often) or f[Y]_μ (the ``W R G``
    in Y hold from some time on), bottom-up; constants are folded afterwards. ``done``
    (for one ``chosen`` and ``nu``) keeps the subformulas' results for later calls: the
    residuals a guess is entered from share most of theirs."""
    done = {} if done is None else done
    for node in postorder(f, lambda n: () if n in done else n.children):
        if node in done:
            continue
        kids = [done[c] for c in node.children]
        out: Formula
        match node:
            case Until() | StrongRelease() | Finally() if nu:
                if node not in chosen:
                    out = FALSE
                elif isinstance(node, Finally):
                    out = TRUE
                else:
                    out = (WeakUntil if isinstance(node, Until) else Release)(*kids)
            case WeakUntil() | Release() | Globally() if not nu:
                if node in chosen:
                    out = TRUE
                elif isinstance(node, Globally):
                    out = FALSE
                else:
                    out = (Until if isinstance(node, WeakUntil) else StrongRelease)(*kids)
            case _:
                out = type(node)(*kids) if kids else node
        done[node] = out
    return done[f]


def _formula(r: Residual) -> Formula:
    """A residual as a formula (a disjunction of conjunctions), in a fixed order."""
    terms = sorted((sorted(t, key=str) for t in r), key=lambda t: [str(a) for a in t])
    return chain(Or, (chain(And, t, TRUE) for t in terms), FALSE)


class _Guess:
    """One (X, Y): the safety conjunct of 3, the trackers' fresh residuals, its names."""

    def __init__(self, p: Progression, xs: tuple[Formula, ...], ys: tuple[Formula, ...]) -> None:
        x, y = frozenset(xs), frozenset(ys)
        self.x = x
        safety: Formula = TRUE
        for psi in ys:
            safety = And(safety, Globally(_assume(psi, x, nu=True)))
        self.safety = safety
        self.fresh = tuple(
            p.lift(to_nnf(Finally(_assume(psi, y, nu=False)), fold_constants=True)) for psi in xs
        )
        assumed = [*(f"G F ({to_string(a)})" for a in xs), *(f"F G ({to_string(a)})" for a in ys)]
        self.label = ", ".join(assumed)


def master_gba(formula: Formula, alphabet: Alphabet, limit: int) -> Automaton | None:
    """The limit-deterministic GBA of the module docstring for the NNF ``formula``, or None
    (no guess to make, more than ``GUESSED`` guessable subformulas, or past ``limit``)."""
    if formula.size > NODES:
        return None
    mus, nus = _guessable(formula)
    if not (mus or nus) or len(mus) + len(nus) > GUESSED:
        return None
    p = Progression(alphabet, syntactic=True)  # [X]_ν needs af itself, not an equivalent
    try:
        guesses = [
            guess
            for i in range(len(mus) + 1)
            for xs in itertools.combinations(mus, i)
            for j in range(len(nus) + 1)
            for ys in itertools.combinations(nus, j)
            # a tracker of F false never completes: that guess accepts nothing
            if FF not in (guess := _Guess(p, xs, ys)).fresh
        ]
        sets = max(1, max(len(g.fresh) for g in guesses))
        entries: dict[tuple[Residual, int], Residual] = {}
        as_formula: dict[Residual, Formula] = {}  # each residual's, for all its guesses
        assumed: list[dict[Formula, Formula]] = [{} for _ in guesses]  # _assume's, per guess
        nnf = NnfMemo()  # the entries' conversions share their subformulas

        def entry(rho: Residual, k: int) -> Residual:
            """The safety residual a jump from rho into guess k starts with (1 and 3)."""
            hit = entries.get((rho, k))
            if hit is None:
                g = guesses[k]
                f = as_formula.get(rho)
                if f is None:
                    f = as_formula[rho] = _formula(rho)
                start = And(_assume(f, g.x, nu=True, done=assumed[k]), g.safety)
                hit = entries[(rho, k)] = p.lift(to_nnf(start, fold_constants=True, memo=nnf))
            return hit

        def inside(safe: Residual, k: int, cur: tuple[Residual, ...]) -> list[tuple[Guard, tuple]]:
            """The moves of a guess's state: the safety residual and each tracker."""
            pieces = [(g, (s,)) for g, s in p.moves(safe) if s != FF]
            for r in cur:
                pieces = refine(pieces, p.moves(r))
            out = []
            fresh = guesses[k].fresh
            for g, (s, *ts) in pieces:
                done = tuple(t == TT for t in ts)
                ts2 = tuple(fresh[j] if t == TT else t for j, t in enumerate(ts))
                out.append((g, ("in", s, k, ts2, done)))
            return out

        def moves(key: tuple) -> list[tuple[Guard, tuple]]:
            if key[0] == "in":
                _, safe, k, cur, _ = key
                return inside(safe, k, cur)
            rho = key[1]
            out: list[tuple[Guard, tuple]] = [(g, ("wait", r)) for g, r in p.moves(rho) if r != FF]
            for k, guess in enumerate(guesses):
                safe = entry(rho, k)
                if safe != FF:
                    out.extend(inside(safe, k, guess.fresh))
            return out

        built = explore(("wait", p.lift(formula)), moves, limit)
    except TooBig:
        return None
    if built is None:
        return None
    order, edges, _ = built
    acceptance = [
        [i for i, key in enumerate(order) if key[0] == "in" and (j >= len(key[3]) or key[4][j])]
        for j in range(sets)
    ]
    if any(not f for f in acceptance):
        return None

    def name(key: tuple) -> str:
        if key[0] == "wait":
            return residual_text(key[1])
        _, safe, k, cur, done = key
        text = f"assume {guesses[k].label or 'nothing'}; safety: {residual_text(safe)}"
        if cur:
            text += "; waiting for: " + ", ".join(residual_text(t) for t in cur)
        return text + ("  [round complete]" if any(done) else "")

    names = [name(key) for key in order]
    return Automaton.build(alphabet, len(order), [0], edges, acceptance, names=names)
