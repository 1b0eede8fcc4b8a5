"""Split unions: a union successor of the initial state becomes a move and a jump, exactly.

Pass contract: the result has the same language (unreachable states are left for the
pipeline's trim), or is the input itself when nothing splits; the pipeline keeps it only
when it ends up smaller.

When the initial state p of a deterministic part has no incoming edge, it is met once, so
it may become a Q_N state. Let p move on the letters g to a state s whose language is a
union: L(s) ⊆ L(t) ∪ L(δ(d, a)) for every letter a of g, where t is a state with
L(t) ⊆ L(s) (or none) and d a state with L(d) ⊆ L(p). Then p may move on g to t instead,
and jump to d: the jump adds L(d) ⊆ L(p), and on a letter a of g it accepts a·L(δ(d, a)),
which with a·L(t) covers a·L(s). So L(p) is unchanged, and s goes when nothing else
enters it. In ``G(!a <-> Fb) W !FXa`` the successor of ``a & !b`` is
``G !a | G(a & !b)``: the initial state moves to ``G !a`` and jumps to ``G(a & !b)``
(7 states → 6); in ``(!b W Gc) xor (c xor Gc)`` the successor of ``!b & c`` is
``G c | (F !c & b M F !c)`` (8 → 7).

Every inclusion is decided exactly on the deterministic part: ``L(s) ⊆ L(t) ∪ L(u)`` (and
``L(x) ⊆ L(y)``, with u the rejecting ⊥) by the product of the three deterministic runs (a
missing move going to ⊥): it fails iff a strongly connected set of triples meets every
accepting set on s's side while avoiding some set on t's side and some set on u's side.
p leaves every accepting set (it is on no cycle, so its marks are moot).
"""

from __future__ import annotations

from ltlsynth.automata.analysis.language import BOTTOM, deterministic_moves
from ltlsynth.automata.analysis.scc import cyclic_sccs
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["SPLIT_LIMIT", "split_unions"]

SPLIT_LIMIT = 40
"""Above this many states nothing is tried (the inclusion pair graph grows as |Q_D|²)."""


def _covered(aut: Automaton, s: int, t: int, u: int) -> bool:
    """L(s) ⊆ L(t) ∪ L(u) for deterministic states (t or u may be ⊥)."""
    succ: dict[tuple[int, int, int], list[tuple[int, int, int]]] = {}
    todo = [(s, t, u)]
    while todo:
        node = todo.pop()
        if node in succ:
            continue
        x, y, z = node
        nexts = set()
        for e in aut.out(x):
            for gy, dy in deterministic_moves(aut, y, e.guard):
                for _, dz in deterministic_moves(aut, z, gy):
                    nexts.add((e.dst, dy, dz))
        succ[node] = sorted(nexts)
        todo.extend(n for n in nexts if n not in succ)
    sets = aut.acceptance
    for fi in sets:
        for fk in sets:
            keep = [v for v in succ if v[1] not in fi and v[2] not in fk]
            for comp in cyclic_sccs(keep, succ.__getitem__):
                if all(any(v[0] in f for v in comp) for f in sets):
                    return False
    return True


def split_unions(part: PartialLDBA) -> PartialLDBA:
    """``part`` with union successors of its initial state split (see the module docstring),
    or ``part`` itself when none is."""
    aut, q_n = part.automaton, part.q_n
    (p,) = aut.initial
    n = aut.num_states
    if p in q_n or n > SPLIT_LIMIT or not aut.acceptance:
        return part
    if any(e.dst == p for e in aut.edges) or any(d == p for _, d in aut.epsilon):
        return part
    preds: dict[int, set[int]] = {q: set() for q in range(n)}
    for e in aut.edges:
        preds[e.dst].add(e.src)
    det = frozenset(range(n)) - q_n
    targets = [e for e in aut.out(p) if e.dst != p and preds[e.dst] <= {p, e.dst}]
    if not targets:
        return part
    inside_p = [d for d in sorted(det) if d != p and _covered(aut, d, p, BOTTOM)]
    if not inside_p:
        return part
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    jumps: list[int] = []
    gone: set[int] = set()
    used: set[int] = set()
    for edge in targets:
        s, g = edge.dst, edge.guard
        if s in used:
            continue
        smaller = [t for t in sorted(det) if t not in (s, p) and _covered(aut, t, s, BOTTOM)]
        found = None
        for d in inside_p:
            if d == s or d in gone:
                continue
            after = {dst for _, dst in deterministic_moves(aut, d, g)}
            if s in after:
                continue
            for t in [BOTTOM, *smaller]:
                if t in gone:
                    continue
                if all(_covered(aut, s, t, u) for u in after):
                    found = (d, t)
                    break
            if found:
                break
        if found is None:
            continue
        d, t = found
        edges.remove((p, s, g))
        if t != BOTTOM:
            edges.append((p, t, g))
        jumps.append(d)
        gone.add(s)
        used.update((d, t, *after))
    if not jumps:
        return part
    acceptance = [sorted(f - {p}) for f in aut.acceptance]
    eps = sorted(set(aut.epsilon) | {(p, d) for d in jumps})
    split = Automaton.build(aut.alphabet, n, aut.initial, edges, acceptance, eps)
    return PartialLDBA(split, q_n | {p}, part.names)
