"""Hand-built LDBAs for the env tests, Def. 7 written out independently as the test oracle, and a
generator that makes every rover step exactly D.

The oracle follows the project's reading of Def. 7 (``ltlsynth.env.frontier``): when a
visit empties the frontier it resets to all sets minus the visited ones, and to all sets
when that is empty too (a one-set automaton), so r_p is paid on every accepting visit.
"""

from __future__ import annotations

import numpy as np

from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA


def ref_initial(ldba: LDBA) -> frozenset[int]:
    """𝔸_0 = {F_1..F_f} as a set of indices."""
    return frozenset(range(len(ldba.acceptance)))


def ref_in_frontier(ldba: LDBA, q: int, front: frozenset[int]) -> bool:
    """q ∈ ∪𝔸."""
    return any(q in ldba.acceptance[j] for j in front)


def ref_acc(ldba: LDBA, q: int, front: frozenset[int]) -> frozenset[int]:
    """Def. 7: drop the frontier's sets q visits; if none is left, all sets minus q's (or all)."""
    visited = frozenset(j for j, f in enumerate(ldba.acceptance) if q in f)
    hit = visited & front
    if not hit:
        return front
    if front - hit:
        return front - hit
    return (ref_initial(ldba) - visited) or ref_initial(ldba)


def melas_ldba() -> LDBA:
    """Fig. 3 made exact and complete: 0 wait t1, 1 wait t2, 2 accepting t2 loop, 3 sink.

    Over the exclusive alphabet {t1, t2, u}. ``G(t2 -> G t2)`` sends t2-before-t1 to the
    sink as well (the figure's ¬t1 loop on q1 would allow it); u always leads to the sink.
    """
    al = Alphabet.of(["t1", "t2", "u"], exclusive=["t1", "t2", "u"])
    t1, t2, u = al.ap("t1"), al.ap("t2"), al.ap("u")
    none = al.negate(t1 | t2 | u)
    edges = [
        (0, 0, none),
        (0, 1, t1),
        (0, 3, t2 | u),
        (1, 1, none | t1),
        (1, 2, t2),
        (1, 3, u),
        (2, 2, t2),
        (2, 3, al.negate(t2)),
        (3, 3, al.true),
    ]
    aut = Automaton.build(al, 4, [0], edges, [[2]])
    return LDBA(aut, q_n=frozenset(), q_d=frozenset(range(4)), sinks=frozenset({3}))


def gfa_gfb_ldba() -> LDBA:
    """``G F a & G F b`` over exclusive {a, b}: 0 saw neither, 1 saw a, 2 saw b; F = {1}, {2}."""
    al = Alphabet.of(["a", "b"], exclusive=["a", "b"])
    a, b = al.ap("a"), al.ap("b")
    none = al.negate(a | b)
    edges = [(q, 0, none) for q in range(3)] + [(q, 1, a) for q in range(3)]
    edges += [(q, 2, b) for q in range(3)]
    aut = Automaton.build(al, 3, [0], edges, [[1], [2]])
    return LDBA(aut, q_n=frozenset(), q_d=frozenset(range(3)), sinks=frozenset())


def fga_ldba() -> LDBA:
    """``F G a``: 0 waits (Q_N, loops) with an ε-jump to 1 (G a, accepting); ¬a → sink 2."""
    al = Alphabet.of(["a"])
    a = al.ap("a")
    edges = [(0, 0, al.true), (1, 1, a), (1, 2, al.negate(a)), (2, 2, al.true)]
    aut = Automaton.build(al, 3, [0], edges, [[1]], epsilon=[(0, 1)])
    return LDBA(aut, q_n=frozenset({0}), q_d=frozenset({1, 2}), sinks=frozenset({2}))


class FullSteps:
    """A stand-in generator whose uniforms are 0, so every step covers exactly D."""

    def random(self, size: int | None = None) -> float | np.ndarray:
        return 0.0 if size is None else np.zeros(size)
