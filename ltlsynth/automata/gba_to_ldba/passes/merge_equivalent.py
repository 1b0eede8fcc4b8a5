"""Merge equivalent: language-equivalent states of the deterministic part Q_D merge, verified.

Pass contract: the input must be trimmed (every state has a non-empty language); the result
has the same language, or is the input itself when nothing merges.

Q_D is deterministic and closed under successors, and language equivalence on it is a
congruence: y ≡ z implies δ(y, a) ≡ δ(z, a). Collapsing a congruence P coarser than
bisimulation does not by itself keep the language of a Büchi automaton — for ``G F a`` the
two states "just saw a" (accepting) and "did not" have the same language, but one state
cannot say both. What it does keep is the *run shape*: the quotient's run from the block
[x] on any word is the block sequence of the original run from x. So the quotient with
marks M' (one set of marks per block, free to choose) has L'([x]) = L(x) for every x iff
every strongly connected set S of Q_D's graph (the possible sets of states visited
infinitely often) is accepting under the old marks exactly when it is under M'. That is
checked per accepting set: no non-trivial SCC of Q_D minus the states with F_j under M' may
meet every old set, and symmetrically. Runs through Q_N only see the languages of the Q_D
states they enter, so the whole LDBA keeps its language.

The check needs no language computation: it passing proves the merged states equivalent
(each has the language of its block). Candidates are the classes of the coarsest
congruence that keeps each state's letter domain (a bisimulation ignoring the marks, which
language equivalence refines). Blocks are grown greedily: first each whole class, then
pairs of its members (the congruence closure of a pair merges their successors too); a
merged block's marks are, per accepting set, the union or the intersection of its parts'
marks, whichever passes the check. This is the classic "merge, then verify" heuristic for
DBAs; exact DBA minimisation is NP-hard for Büchi acceptance (Schewe, FSTTCS 2010).
"""

from __future__ import annotations

import itertools
from collections.abc import Hashable

from ltlsynth.automata.analysis.language import meeting_pairs
from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["MERGE_LIMIT", "candidate_classes", "det_candidates", "merge_equivalent"]

MERGE_LIMIT = 160
"""Above this many Q_D states nothing is tried (the inclusion pair graph grows as |Q_D|²)."""


_ATTEMPTS = 60
"""At most this many merges (each with its congruence closure) are tried per call."""


_REMEMBERED = 1024
"""At most this many Q_D parts that merge nothing are remembered (then forgotten at once)."""

_UNMERGEABLE: set[tuple] = set()


class _Blocks:
    """Union-find over Q_D with one set of accepting marks per block."""

    def __init__(self, states: list[int], marks: dict[int, frozenset[int]]) -> None:
        self.parent = {q: q for q in states}
        self.marks = dict(marks)

    def find(self, q: int) -> int:
        while self.parent[q] != q:
            self.parent[q] = self.parent[self.parent[q]]
            q = self.parent[q]
        return q

    def copy(self) -> _Blocks:
        other = _Blocks([], {})
        other.parent = dict(self.parent)
        other.marks = dict(self.marks)
        return other


def _choices(f: int) -> list[frozenset[int]]:
    """The sets of accepting sets that take the union of the merged marks (the others take
    the intersection): all of them, none, then the mixed ones (at most 8 in all)."""
    full = frozenset(range(f))
    mixed = (frozenset(j for j in range(f) if k >> j & 1) for k in range(1, (1 << f) - 1))
    return [full, frozenset(), *itertools.islice(mixed, 6)]  # not all 2^f: 20 sets are 10^6


def _close(aut: Automaton, blocks: _Blocks, y: int, z: int) -> list[list[int]] | None:
    """Merge y and z and everything the congruence then forces; the groups of old roots that
    were joined, or None when two merged states move on different letters."""
    joined: dict[int, list[int]] = {}
    todo = [(y, z)]
    while todo:
        a, b = todo.pop()
        ra, rb = blocks.find(a), blocks.find(b)
        if ra == rb:
            continue
        if aut.domain(a) != aut.domain(b):
            return None
        group = joined.pop(ra, [ra]) + joined.pop(rb, [rb])
        low = min(ra, rb)
        blocks.parent[ra] = blocks.parent[rb] = low
        joined[low] = group
        xs, ys = aut.out(a), aut.out(b)
        pairs = meeting_pairs(tuple(e.guard for e in xs), tuple(h.guard for h in ys))
        todo += [(xs[i].dst, ys[j].dst) for i, j in pairs]
    return list(joined.values())


def _sound(
    succ: dict[int, list[int]],
    f: int,
    old: dict[int, frozenset[int]],
    new: dict[int, frozenset[int]],
) -> bool:
    """Does every strongly connected set of Q_D accept under ``new`` iff under ``old``?
    (A set whose verdict flips contains a state whose marks changed: the search starts there.)"""
    changed = [q for q in succ if old[q] != new[q]]
    if not changed:
        return True
    for have, lack in ((old, new), (new, old)):
        for j in range(f):
            keep = [q for q in succ if j not in lack[q]]
            for comp in cyclic_sccs(keep, succ.__getitem__, changed):
                if all(any(i in have[q] for q in comp) for i in range(f)):
                    return False
    return True


def candidate_classes(aut: Automaton, det: list[int]) -> list[list[int]]:
    """Classes of the coarsest congruence of Q_D that keeps each state's letter domain (a
    bisimulation that ignores the marks): language equivalence refines it, so only states
    in one class can merge; whether they may is for ``_sound`` to say."""
    block = {q: aut.domain(q) for q in det}
    for _ in range(len(det) + 1):
        sigs: dict[int, tuple] = {}
        for q in det:
            moves: dict[Hashable, int] = {}
            for e in aut.out(q):
                b = block[e.dst]
                moves[b] = moves[b] | e.guard if b in moves else e.guard
            sigs[q] = (block[q], tuple(sorted(moves.items())))
        ids: dict[tuple, int] = {}
        new = {q: ids.setdefault(sigs[q], len(ids)) for q in det}
        stable = len(ids) == len(set(block.values()))
        block = new
        if stable:
            break
    classes: dict[int, list[int]] = {}
    for q in det:
        classes.setdefault(block[q], []).append(q)
    return sorted(sorted(c) for c in classes.values() if len(c) > 1)


def det_candidates(
    aut: Automaton, q_n: frozenset[int], limit: int
) -> tuple[list[int], list[list[int]], dict[int, frozenset[int]]] | None:
    """Q_D's states, their candidate classes and each one's accepting marks, or None when Q_D
    has fewer than two states or more than ``limit``, or nothing could merge."""
    det = [q for q in range(aut.num_states) if q not in q_n]
    if len(det) < 2 or len(det) > limit or not aut.acceptance:
        return None
    groups = candidate_classes(aut, det)
    if not groups:
        return None
    marks = {q: frozenset(j for j, s in enumerate(aut.acceptance) if q in s) for q in det}
    return det, groups, marks


def merge_equivalent(part: PartialLDBA) -> PartialLDBA:
    """``part`` with language-equivalent Q_D states merged (see the module docstring), or
    ``part`` itself when nothing merges. ``part`` must be trimmed."""
    aut, q_n, keys = part.automaton, part.q_n, part.names
    found = det_candidates(aut, q_n, MERGE_LIMIT)
    if found is None:
        return part
    det, groups, old = found
    # the pass reads only Q_D (its moves and marks), which the other passes often leave as
    # it was: a Q_D found to merge nothing is remembered (dac-nest: 35 of 57 calls repeat)
    q_d = (len(aut.acceptance), tuple((q, aut.out(q), old[q]) for q in det))
    if q_d in _UNMERGEABLE:
        return part
    blocks = _Blocks(det, old)
    succ = {q: sorted({e.dst for e in aut.out(q)}) for q in det}
    f = len(aut.acceptance)

    budget = [_ATTEMPTS]

    def attempt(y: int, z: int) -> bool:
        nonlocal blocks
        if budget[0] <= 0:
            return False
        budget[0] -= 1
        trial = blocks.copy()
        joined = _close(aut, trial, y, z)
        if joined is None:
            return False
        for wide in _choices(f):  # per accepting set: union (in wide) or intersection
            for group in joined:
                parts = [blocks.marks[r] for r in group]
                trial.marks[min(group)] = frozenset(
                    j for j in range(f) if (any if j in wide else all)(j in m for m in parts)
                )
            new = {q: trial.marks[trial.find(q)] for q in det}
            if _sound(succ, f, old, new):
                blocks = trial
                return True
        return False

    for members in sorted(groups):
        if attempt(members[0], members[-1]) and all(
            blocks.find(q) == blocks.find(members[0]) for q in members
        ):
            continue
        for i, y in enumerate(members):
            for z in members[i + 1 :]:
                if blocks.find(y) != blocks.find(z):
                    attempt(y, z)
    roots = sorted({blocks.find(q) for q in det})
    if len(roots) == len(det):
        if len(_UNMERGEABLE) >= _REMEMBERED:
            _UNMERGEABLE.clear()
        _UNMERGEABLE.add(q_d)
        return part
    root = {q: (q if q in q_n else blocks.find(q)) for q in range(aut.num_states)}
    alive = sorted(set(root.values()))
    new = {q: i for i, q in enumerate(alive)}
    edges = [
        (new[root[e.src]], new[root[e.dst]], e.guard)
        for e in aut.edges
        if root[e.src] == e.src  # a block's moves are its root's (the congruence agrees)
    ]
    eps = sorted({(new[s], new[root[d]]) for s, d in aut.epsilon})
    acceptance = [
        [new[q] for q in alive if q not in q_n and j in blocks.marks[q]]
        for j in range(len(aut.acceptance))
    ]
    initial = [new[root[q]] for q in aut.initial]
    merged = Automaton.build(aut.alphabet, len(alive), initial, edges, acceptance, eps)
    return PartialLDBA(merged, frozenset(new[q] for q in q_n), tuple(keys[q] for q in alive))
