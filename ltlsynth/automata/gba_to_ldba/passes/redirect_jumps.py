"""Redirect jumps: the ε-jumps are redirected, added and pruned, guessing and verifying exactly.

Pass contract: with ``negation``, a GBA of the complement language, the result has the same
language (every change is checked against it); the states, Q_N and names stay, only the
jumps change; without ``negation``, or when nothing changes, it is the input itself.

Two moves only ever *grow* the language of an LDBA:

* replacing a jump S → t by S → d where L(t) ⊆ L(d), both in Q_D (decided exactly on the
  deterministic part, ``analysis.language.deterministic_inclusions``);
* adding a jump S → d out of a Q_N state S.

So after such a change L(new) ⊇ L(old) = L(φ), and L(new) = L(φ) holds iff
L(new) ∩ L(¬φ) = ∅, one product-emptiness check against the tableau GBA of ¬φ
(``analysis.language.Product``). Each change is kept only when that check passes, so the
result is always exact. The point: the construction's entry states (which make one GBA
state's moves into Q_D deterministic) are often strictly included in a Q_D state that the
automaton needs anyway, and Q_N states that differ only in the jumps they offer become
bisimilar once each offers every jump that is safe for it, so the minimisation merges them.
For ``F G a & G F b`` the waiting state jumps straight into the ``G a & G F b`` state;
for ``F G a | G F b`` the two waiting states merge (5 states with the sink instead of 6).
"""

from __future__ import annotations

from ltlsynth.automata.analysis.graph import productive
from ltlsynth.automata.analysis.language import Product, deterministic_inclusions
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["JUMP_LIMIT", "redirect_jumps"]

JUMP_LIMIT = 64
"""Above this many Q_D states, or this many Q_N states, nothing is tried."""


def _with_jumps(aut: Automaton, eps: dict[int, set[int]]) -> Automaton:
    return Automaton.build(
        aut.alphabet,
        aut.num_states,
        aut.initial,
        [(e.src, e.dst, e.guard) for e in aut.edges],
        aut.acceptance,
        [(s, d) for s, ds in eps.items() for d in ds],
    )


def redirect_jumps(part: PartialLDBA, negation: Automaton | None) -> PartialLDBA:
    """``part`` with its ε-jumps redirected to larger Q_D states, extended where that keeps the
    language (checked against ``negation``, a GBA of the complement) and pruned where the
    rest of the automaton covers them; ``part`` itself if nothing changed."""
    aut, q_n = part.automaton, part.q_n
    if not aut.epsilon or negation is None or len(negation.initial) != 1:
        return part
    det = frozenset(range(aut.num_states)) - q_n
    if len(det) > JUMP_LIMIT or len(q_n) > JUMP_LIMIT:
        return part
    incl = deterministic_inclusions(aut, det)
    indegree = dict.fromkeys(det, 0)
    for e in aut.edges:
        if e.dst in indegree and e.src != e.dst:
            indegree[e.dst] += 1
    useful = productive(aut)

    def rank(d: int) -> tuple:
        return (sum(1 for t in det if d in incl[t]), indegree[d], -d)

    old: dict[int, set[int]] = {s: set() for s in q_n}
    for s, d in aut.epsilon:
        old[s].add(d)

    def prune(ds: set[int]) -> set[int]:
        return {
            d
            for d in ds
            if not any(o != d and o in incl[d] and (d not in incl[o] or o < d) for o in ds)
        }

    up = {t: max(sorted(incl[t]), key=rank) for ts in old.values() for t in ts}
    current = {s: prune({up[t] for t in ts}) for s, ts in old.items()}
    pool = sorted((d for d in det if d in useful), key=rank, reverse=True)
    budget = [_CHECKS]
    product = Product(aut, negation)  # the jumps change from trial to trial, not the moves

    def safe(trial: dict[int, set[int]]) -> bool:
        budget[0] -= 1
        return product.empty((s, d) for s, ds in trial.items() for d in ds)

    if current != old and not safe(current):
        current = {s: set(ds) for s, ds in old.items()}
    # the largest jumps each Q_N state can take (all at once first, then one by one)
    maximal = [
        d for d in pool if not any(o != d and o in incl[d] and d not in incl[o] for o in pool)
    ]
    wide = {s: prune(ds | set(maximal)) for s, ds in current.items()}
    if wide != current and safe(wide):
        current = wide
    else:
        for s in sorted(q_n):
            for d in pool:
                if budget[0] <= 0:
                    break
                if d in current[s] or any(d in incl[j] and j in incl[d] for j in current[s]):
                    continue
                trial = dict(current)
                trial[s] = current[s] | {d}
                if safe(trial):
                    current = trial
    # drop a jump S -> t whose moves S's own moves already cover: on each letter of t's move
    # to d, S moves to a Q_D state including d, or to a Q_N state with a jump including d
    # (only where that frees t itself: merging Q_N states needs equal jumps, not fewer)
    kept = {s: prune(ds) for s, ds in current.items()}  # what will be left after pruning
    for s in sorted(q_n):
        for t in sorted(current[s]):
            used = indegree[t] or any(t in ds for o, ds in kept.items() if o != s)
            if not used and _covered(aut, s, t, current, incl, q_n):
                current[s] = current[s] - {t}
    current = {s: prune(ds) for s, ds in current.items()}
    if current == old:
        return part
    return PartialLDBA(_with_jumps(aut, current), q_n, part.names)


_CHECKS = 40
"""At most this many product-emptiness checks per call."""


def _covered(
    aut: Automaton,
    s: int,
    t: int,
    jumps: dict[int, set[int]],
    incl: dict[int, frozenset[int]],
    q_n: frozenset[int],
) -> bool:
    """Is every word accepted through the jump s -> t accepted through s's moves instead?"""
    for e in aut.out(t):
        for h in aut.out(s):
            if not e.guard.meets(h.guard):
                continue
            x = h.dst
            if x in q_n:
                # x's jumps one letter later (never the jump being removed itself)
                if not any(j in incl[e.dst] for j in jumps[x] if (x, j) != (s, t)):
                    return False
            elif x not in incl[e.dst]:
                return False
        missing = e.guard
        for h in aut.out(s):
            missing &= ~h.guard
        if missing:
            return False
    return True
