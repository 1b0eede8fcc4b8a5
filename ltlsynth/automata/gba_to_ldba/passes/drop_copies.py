"""Drop copies: redundant copies of a language in the deterministic part Q_D go, verified.

Pass contract: the input must be trimmed; the result has the same language, or is the
input itself when no copy goes.

``merge_equivalent`` merges language-equivalent Q_D states by collapsing a congruence: the merged
state keeps the moves of its members, so their successors merge too. That fails where a
state-based automaton needs two copies of one language to carry its marks (an accepting
copy entered when an obligation is fulfilled, a waiting copy otherwise) but the pipeline
made more copies than needed, spread over several languages: in the 9-state DBA of
``G(p1 -> (p1 U (p2 & (p2 U p3))))`` four languages have two copies each, and merging any
pair forces the others to merge, which breaks the marks. The minimal automaton keeps two
copies of one language only (6 states with the sink).

This pass removes one copy z of a language at a time: every move into z goes to another
copy y of the same language, and y's own moves and marks are chosen again — per piece of
the letters, any copy of the target's language, and y's marks, z's, their union or their
intersection. A choice is kept only when an exact check passes: in the product of the new
Q_D with the old one, restricted to pairs of states with the same language (the language
classes of the old Q_D, computed exactly first), no strongly connected set of pairs is
accepting on one side and not on the other (asked first of the part of that product where
one side stays in a self-loop, which refuses most failures cheaply). That proves every
remaining state to have the language of its class (the run of the new automaton from s
and the old one's from a state of s's class read the same words, and agree on acceptance
for every word), so runs from Q_N, which only see the languages of the Q_D states they
enter, keep their language.
This is a restricted form of searching for a smaller DBA with the same language classes,
as in the SAT-based exact minimisation of Ehlers (SAT 2010), done greedily with a budget.
"""

from __future__ import annotations

import functools
import itertools

from ltlsynth.automata.analysis.language import meeting_pairs
from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.passes.merge_equivalent import det_candidates
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["COPIES_LIMIT", "drop_copies"]

COPIES_LIMIT = 80
"""Above this many Q_D states nothing is tried (each check is a product of Q_D with itself)."""

_CHECKS = 30
"""At most this many exact checks per call."""

_COMBOS = 8
"""At most this many choices of moves are tried for one pair (y, z)."""

Moves = dict[int, list[tuple[Guard, int]]]


def _joint(xs: list[tuple[Guard, int]], ys: list[tuple[Guard, int]]) -> list[tuple[int, int]]:
    """The target pairs of two move lists on the letters they share."""
    pairs = meeting_pairs(tuple(g for g, _ in xs), tuple(g for g, _ in ys))
    return sorted({(xs[i][1], ys[j][1]) for i, j in pairs})


def _pair_graph(
    roots: list[tuple[int, int]], left: Moves, right: Moves
) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """The pairs reachable from ``roots`` in the synchronous product of two move tables."""
    succ: dict[tuple[int, int], list[tuple[int, int]]] = {}
    todo = list(roots)
    while todo:
        p = todo.pop()
        if p in succ:
            continue
        nexts = _joint(left[p[0]], right[p[1]])
        succ[p] = nexts
        todo.extend(n for n in nexts if n not in succ)
    return succ


def _bad_sccs(
    succ: dict[tuple[int, int], list[tuple[int, int]]],
    f: int,
    left: dict[int, frozenset[int]],
    right: dict[int, frozenset[int]],
) -> list[list[tuple[int, int]]]:
    """Strongly connected sets of pairs accepting on one side and not on the other."""
    found = []
    for have, lack, side in ((left, right, 0), (right, left, 1)):
        for j in range(f):
            keep = [p for p in succ if j not in lack[p[1 - side]]]
            for comp in cyclic_sccs(keep, succ.__getitem__):
                if all(any(i in have[p[side]] for p in comp) for i in range(f)):
                    found.append(comp)
    return found


def _flips(
    stay: Guard,
    start: list[int],
    moves: Moves,
    marks: dict[int, frozenset[int]],
    held: frozenset[int],
    f: int,
) -> bool:
    """A part of the exact check's product, sound to refuse on: while the letters read lie in
    ``stay`` (the self-loop of a state h of one side, marks ``held``), that side stays in h,
    and the pairs with h are the other side's Q_D (``moves``, ``marks``) on those letters,
    from ``start``. True when a strongly connected set there is accepting on one side only."""
    succ: dict[int, list[int]] = {}
    todo = list(start)
    while todo:
        o = todo.pop()
        if o not in succ:
            succ[o] = [d for g, d in moves[o] if g.meets(stay)]
            todo.extend(succ[o])
    if len(held) == f:  # h accepts: a cycle of the other side avoiding a set is bad
        return any(
            cyclic_sccs([o for o in succ if j not in marks[o]], succ.__getitem__) for j in range(f)
        )
    return any(
        all(any(i in marks[o] for o in comp) for i in range(f))
        for comp in cyclic_sccs(succ, succ.__getitem__)
    )


def _self_loop(moves: list[tuple[Guard, int]], q: int) -> Guard | None:
    """The letters on which q moves to itself, or None."""
    stay = None
    for g, d in moves:
        if d == q:
            stay = g if stay is None else stay | g
    return stay


def _classes(det: list[int], moves: Moves, marks: dict[int, frozenset[int]], f: int, groups):
    """The language classes of Q_D (exact), as a map state → representative."""
    roots = [(y, z) for g in groups for y in g for z in g if y != z]
    succ = _pair_graph(roots, moves, moves)
    bad = {p for comp in _bad_sccs(succ, f, marks, marks) for p in comp}
    pred: dict[tuple[int, int], list[tuple[int, int]]] = {p: [] for p in succ}
    for p, nexts in succ.items():
        for n in nexts:
            pred[n].append(p)
    todo = list(bad)
    while todo:
        p = todo.pop()
        for q in pred[p]:
            if q not in bad:
                bad.add(q)
                todo.append(q)
    rep = {q: q for q in det}
    for g in groups:
        for y in g:
            if rep[y] != y:
                continue
            for z in g:
                if z > y and rep[z] == z and (y, z) not in bad:
                    rep[z] = y
    return rep


def drop_copies(part: PartialLDBA) -> PartialLDBA:
    """``part`` with redundant copies of a language in Q_D removed (see the module
    docstring), or ``part`` itself when none goes. ``part`` must be trimmed."""
    found = _drop(part.automaton, part.q_n)
    if found is None:
        return part
    built, new_q_n, order = found
    names = [part.names[q] for q in order]
    (first,) = part.automaton.initial
    names[0] = part.names[first]  # the initial state keeps the task's name (same language)
    return PartialLDBA(built, new_q_n, tuple(names))


@functools.lru_cache(maxsize=256)
def _drop(
    aut: Automaton, q_n: frozenset[int]
) -> tuple[Automaton, frozenset[int], tuple[int, ...]] | None:
    """The work of ``drop_copies``, memoized: the LDBA variants of one translation often
    reach the same automaton. Returns the new automaton, its Q_N and, per new state, the
    old state it stands for."""
    found = det_candidates(aut, q_n, COPIES_LIMIT)
    if found is None:
        return None
    det, groups, old_marks = found
    f = len(aut.acceptance)
    old_moves: Moves = {q: [(e.guard, e.dst) for e in aut.out(q)] for q in det}
    rep = _classes(det, old_moves, old_marks, f, groups)
    if all(rep[q] == q for q in det):
        return None
    members: dict[int, list[int]] = {}
    for q in det:
        members.setdefault(rep[q], []).append(q)
    if all(len({old_marks[q] for q in c}) == len(c) <= 2 for c in members.values()):
        return None  # pairs told apart by their marks (G F a's two states): nothing goes
    entries = set(aut.initial) - q_n
    for q in q_n:
        entries.update(e.dst for e in aut.out(q) if e.dst not in q_n)
        entries.update(d for d in aut.epsilon_targets(q))
    moves = {q: list(m) for q, m in old_moves.items()}
    old_loops = {q: _self_loop(m, q) for q, m in old_moves.items()}
    marks = dict(old_marks)
    forward: dict[int, int] = {}
    budget = [_CHECKS]

    def alive(table: Moves, start: set[int]) -> set[int]:
        seen = set(start)
        todo = list(start)
        while todo:
            q = todo.pop()
            for _, d in table[q]:
                if d not in seen:
                    seen.add(d)
                    todo.append(d)
        return seen

    def sound(table: Moves, new_marks: dict[int, frozenset[int]], changed: set[int]) -> bool:
        """The exact check. Before the change every state had its class's language, so a
        cycle of pairs whose side in the new automaton avoids the changed states is not
        bad: the search starts from the pairs of a changed state with its class."""
        budget[0] -= 1
        if _loops_flip(table, new_marks, changed):  # most failures, at a fraction of the cost
            return False
        quick = _pair_graph([(c, c) for c in changed], table, old_moves)  # most failures
        if _bad_sccs(quick, f, new_marks, old_marks):
            return False
        roots = [(c, o) for c in changed for o in members[rep[c]]]
        succ = _pair_graph(roots, table, old_moves)
        return not _bad_sccs(succ, f, new_marks, old_marks)

    def _loops_flip(table: Moves, new_marks: dict[int, frozenset[int]], changed: set[int]) -> bool:
        """The pairs of the check that hold one side in a self-loop (``_flips``): a changed
        state's new loop against its class in the old Q_D, and an old loop of its class
        against the new Q_D from the changed states of that class. ``G F p0 & … & G F p19``:
        every removal of a level of the counter fails here."""
        for c in sorted(changed):
            stay = _self_loop(table[c], c)
            if stay is not None and _flips(
                stay, members[rep[c]], old_moves, old_marks, new_marks[c], f
            ):
                return True
        starts: dict[int, list[int]] = {}
        for c in sorted(changed):
            starts.setdefault(rep[c], []).append(c)
        for r, start in starts.items():
            for o in members[r]:
                stay = old_loops[o]
                if stay is not None and _flips(stay, start, table, new_marks, old_marks[o], f):
                    return True
        return False

    def attempt(z: int, y: int, states: set[int], combos: int) -> bool:
        """Remove z into y, choosing y's moves (y's or z's; with ``combos``, up to that many
        other mixtures instead) and marks; True when a choice passes."""

        def fw(d: int) -> int:
            d = forward.get(d, d)
            return y if d == z else d

        kept = states - {z}
        pieces = []
        for g1, d1 in moves[y]:
            for g2, d2 in moves[z]:
                g = g1 & g2
                if not g:
                    continue
                first = [fw(d1), fw(d2)]
                others = sorted(c for c in members[rep[d1]] if c in kept)
                options = list(dict.fromkeys(first + others))
                pieces.append((g, options))
        mark_options = list(
            dict.fromkeys((marks[y], marks[z], marks[y] | marks[z], marks[y] & marks[z]))
        )
        base = {q: [(g, fw(d)) for g, d in moves[q]] for q in kept}
        changed = {q for q in kept if any(d == z for _, d in moves[q])} | {y}
        natural = [tuple(o[0] for _, o in pieces), tuple(o[min(1, len(o) - 1)] for _, o in pieces)]
        if combos:
            mixed = itertools.product(*(o for _, o in pieces))
            choices = list(itertools.islice((c for c in mixed if c not in natural), combos))
        else:
            choices = list(dict.fromkeys(natural))
        for choice in choices:
            table = dict(base)
            table[y] = [(g, d) for (g, _), d in zip(pieces, choice, strict=True)]
            reach = alive(table, {fw(q) for q in entries})
            for m in mark_options:
                if budget[0] <= 0:
                    return False
                new_marks = dict(marks)
                new_marks[y] = m
                if sound(table, new_marks, changed & reach):
                    moves.clear()
                    moves.update({q: table[q] for q in reach})
                    marks[y] = m
                    for q, t in list(forward.items()):
                        forward[q] = fw(t)
                    forward[z] = y
                    return True
        return False

    def step(combos: int) -> bool:
        """One copy removed (the first that passes), or False."""
        states = set(moves)
        for cls in members.values():
            copies = [q for q in cls if q in states]
            for z in reversed(copies if len(copies) > 1 else []):
                for y in copies:
                    if y != z and attempt(z, y, states, combos):
                        return True
                    if budget[0] <= 0:
                        return False
        return False

    while budget[0] > 0 and (step(0) or step(_COMBOS)):
        pass
    if not forward and len(moves) == len(det):
        return None
    return _rebuild(aut, q_n, moves, marks, forward)


def _rebuild(
    aut: Automaton,
    q_n: frozenset[int],
    moves: Moves,
    marks: dict[int, frozenset[int]],
    forward: dict[int, int],
) -> tuple[Automaton, frozenset[int], tuple[int, ...]]:
    """The LDBA with Q_D replaced by ``moves``/``marks`` (Q_N's moves into removed states
    forwarded), renumbered with the initial state first; with its Q_N and old states."""

    def fw(d: int) -> int:
        return forward.get(d, d)

    keep = sorted(q_n | set(moves))
    init = sorted(fw(q) for q in aut.initial)
    order = init + [q for q in keep if q not in init]
    new = {q: i for i, q in enumerate(order)}
    edges = [(new[e.src], new[fw(e.dst)], e.guard) for q in q_n for e in aut.out(q)]
    edges += [(new[q], new[d], g) for q, m in moves.items() for g, d in m]
    eps = sorted({(new[s], new[fw(d)]) for s, d in aut.epsilon})
    acceptance = [[new[q] for q in moves if j in marks[q]] for j in range(len(aut.acceptance))]
    built = Automaton.build(
        aut.alphabet, len(order), [new[q] for q in init], edges, acceptance, eps
    )
    return built, frozenset(new[q] for q in q_n), tuple(order)
