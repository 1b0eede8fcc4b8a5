"""Hand-built automata for the interchange, picture and summary tests (no translation needed)."""

from __future__ import annotations

import random
from types import SimpleNamespace

from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.logic.formula import And, Atom, Finally, Globally, Implies
from ltlsynth.logic.semantics import Lasso

MELAS_FORMULA = And(
    And(
        Finally(And(Atom("t1"), Finally(Atom("t2")))),
        Globally(Implies(Atom("t2"), Globally(Atom("t2")))),
    ),
    Globally(Implies(Atom("u"), Globally(Atom("u")))),
)


def melas_ldba() -> LDBA:
    """Fig. 3, numbered as Spot's melas-exclusive-complete.hoa.

    1 waits for t1, 2 waits for t2, 0 is the accepting loop on t2, 3 the sink.
    """
    a = Alphabet(("t1", "t2", "u"), frozenset({"t1", "t2", "u"}))
    t1, t2, u = a.ap("t1"), a.ap("t2"), a.ap("u")
    none = a.negate(t1 | t2 | u)
    aut = Automaton.build(
        a,
        4,
        [1],
        [
            (0, 0, t2),
            (0, 3, a.negate(t2)),
            (1, 1, none),
            (1, 2, t1),
            (1, 3, t2 | u),
            (2, 0, t2),
            (2, 2, none | t1),
            (2, 3, u),
            (3, 3, a.true),
        ],
        [[0]],
    )
    return LDBA(aut, frozenset(), frozenset(range(4)), frozenset({3}))


def fg_ldba() -> LDBA:
    """F G a & G F b-ish LDBA with ε-jumps, two accepting sets, names, and an exclusive pair.

    State 0 (Q_N) waits on anything and may jump to 1 or 2; 1 accepts ``a`` forever
    (in F1 and F2), 2 loops on t1 and visits F1 on t2; 3 is the rejecting sink.
    """
    a = Alphabet(("a", "t1", "t2"), frozenset({"t1", "t2"}))
    ap, t1, t2 = a.ap("a"), a.ap("t1"), a.ap("t2")
    aut = Automaton.build(
        a,
        5,
        [0],
        [
            (0, 0, a.true),
            (1, 1, ap),
            (1, 3, a.negate(ap)),
            (2, 2, t1 | a.negate(t1 | t2)),
            (2, 4, t2),
            (4, 2, a.true),
            (3, 3, a.true),
        ],
        [[1, 4], [1, 2]],
        epsilon=[(0, 1), (0, 2)],
        names=["wait", "always a", "loop", "sink", "seen t2"],
    )
    return LDBA(aut, frozenset({0}), frozenset({1, 2, 3, 4}), frozenset({3}))


def plain_automaton() -> Automaton:
    """A non-deterministic, incomplete Büchi automaton over 2^{p,q} with two initial states."""
    a = Alphabet.of(["p", "q"])
    p, q = a.ap("p"), a.ap("q")
    return Automaton.build(
        a, 3, [0, 2], [(0, 0, a.true), (0, 1, p), (1, 1, p & a.negate(q)), (2, 1, q)], [[1]]
    )


def fake_translation(ldba: LDBA, formula=MELAS_FORMULA) -> SimpleNamespace:
    """Stands in for ``translate(...)``'s result where only the LDBA matters."""
    return SimpleNamespace(
        formula=formula,
        normalized=formula,
        alphabet=ldba.alphabet,
        gba=ldba.automaton,
        ldba=ldba,
        sinks=ldba.sinks,
        timings={"tableau": 0.001, "ldba": 0.002},
    )


def random_lassos(aps: list[str], count: int, seed: int, exclusive: bool = False) -> list[Lasso]:
    """Reproducible random lassos; with ``exclusive`` each letter holds at most one proposition."""
    rng = random.Random(seed)

    def letter() -> frozenset[str]:
        if exclusive:
            k = rng.randrange(len(aps) + 1)
            return frozenset() if k == len(aps) else frozenset({aps[k]})
        return frozenset(a for a in aps if rng.random() < 0.5)

    out = []
    for _ in range(count):
        prefix = [letter() for _ in range(rng.randrange(5))]
        loop = [letter() for _ in range(rng.randrange(1, 5))]
        out.append(Lasso.of(prefix, loop))
    return out
