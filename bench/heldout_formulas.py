"""Held-out LTL formulas: random and pattern formulas the project was not tuned on.

``heldout()`` is deterministic (fixed seeds) and gives (family, formula) pairs:

* ``randltl-aK-sN``: random formulas over K = 3, 4, 5 propositions, tree sizes 15–25, drawn
  the way Spot's ``randltl`` draws them (each node's operator by priority among the ones that
  fit the remaining size: a proposition has priority K, true, false and every operator 1;
  a binary node splits its size uniformly), without Spot's simplification: our own rewriting
  runs in the translation, and formulas that normalise to a constant are dropped.
* ``hkrss``: the 55 patterns of Holeček, Kratochvíla, Řehák, Šafránek, Šimeček (2004), as in
  Spot's ``genltl --hkrss-patterns``, a pattern set ``../shared/ref`` does not hold.
* ``dac-nest``, ``eh-nest``, ``sb-nest``, ``p-nest``: the Dwyer et al. (1999),
  Etessami–Holzmann, Somenzi–Bloem and Pelánek patterns of ``../shared/ref`` with each
  proposition replaced by a small formula over fresh names (Boolean or temporal), i.e. the
  same shapes nested in ways the reference set does not have.
* genltl-style scalable families at parameters ``../shared/ref`` lacks (gh-r, go-theta,
  ms-phi-*, and-gf, or-fg, ccj-alpha, u-left, r-left, gf-equiv, tv-uu, fxg-or, gxf-and,
  sejk-j, sejk-k, eil-gsi, rv-counter-carry) and families it lacks altogether (and-f, or-g,
  and-fg, or-gf, u-right, r-right, tv-f1, tv-f2, tv-g1, tv-g2, ccj-beta, ccj-beta-prime).

Everything equal to a formula of ``../shared/ref/formulas.txt`` up to a renaming of the
propositions (as written, or after our ``normalize``) is removed, and so is every repeat.
"""

from __future__ import annotations

import csv
import random
from collections.abc import Callable, Iterator
from pathlib import Path

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Binary,
    Const,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Unary,
    Until,
    WeakUntil,
    Xor,
    postorder,
)
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import to_string
from ltlsynth.logic.simplify import normalize

__all__ = ["canonical", "heldout", "randltl"]

RANDOM_SEEDS = {3: 3003, 4: 4004, 5: 5005}
RANDOM_PER_SIZE = 100
NEST_SEED = 1616

_UNARY = (Not, Finally, Globally, Next)
_BINARY = (Equiv, Implies, Xor, Release, Until, WeakUntil, StrongRelease, And, Or)


def randltl(rng: random.Random, aps: list[str], size: int) -> Formula:
    """One random formula of tree size ``size`` over ``aps``, drawn as Spot's randltl does
    with its default priorities (leaves: a proposition with priority len(aps), true, false;
    inner nodes: each operator with priority 1)."""
    if size == 1:
        pick = rng.randrange(len(aps) + 2)
        if pick < len(aps):
            return Atom(aps[pick])
        return TRUE if pick == len(aps) else FALSE
    ops = _UNARY if size == 2 else _UNARY + _BINARY
    op = ops[rng.randrange(len(ops))]
    if op in _UNARY:
        return op(randltl(rng, aps, size - 1))
    left = rng.randint(1, size - 2)
    right = randltl(rng, aps, size - 1 - left)
    return op(randltl(rng, aps, left), right)


def rename(formula: Formula, mapping: dict[str, Formula]) -> Formula:
    """``formula`` with each proposition replaced by ``mapping[name]`` (or kept)."""
    built: dict[Formula, Formula] = {}
    for node in postorder(formula):
        if isinstance(node, Atom):
            built[node] = mapping.get(node.name, node)
        elif isinstance(node, Const):
            built[node] = node
        elif isinstance(node, Unary):
            built[node] = type(node)(built[node.arg])
        elif isinstance(node, Binary):
            built[node] = type(node)(built[node.left], built[node.right])
    return built[formula]


def canonical(formula: Formula) -> str:
    """The text of ``formula`` with its propositions renamed v0, v1, … in order of first
    occurrence: equal for formulas equal up to renaming."""
    order: dict[str, Formula] = {}
    for node in postorder(formula):
        if isinstance(node, Atom) and node.name not in order:
            order[node.name] = Atom(f"v{len(order)}")
    return to_string(rename(formula, order))


def _keys(formula: Formula) -> set[str]:
    return {canonical(formula), canonical(normalize(formula))}


def _random_formulas() -> Iterator[tuple[str, Formula]]:
    for k, seed in RANDOM_SEEDS.items():
        rng = random.Random(seed)
        aps = [f"p{i}" for i in range(k)]
        for _ in range(RANDOM_PER_SIZE):
            size = rng.randint(15, 25)
            yield f"randltl-a{k}-s{size}", randltl(rng, aps, size)


_FILLERS = (
    "a",
    "!a",
    "a & b",
    "a | b",
    "a & !b",
    "a -> b",
    "a xor b",
    "X a",
    "F a",
    "G a",
    "a U b",
    "X(a & b)",
    "G F a",
    "F G a",
    "a W b",
)
"""Replacements for a pattern's propositions; a and b stand for fresh names."""


def _nested(text: str, rng: random.Random) -> Formula:
    f = parse(text)
    fresh = iter("abcdefghjkmnrsuvwyz")
    mapping = {}
    for name in sorted(f.atoms):
        filler = parse(_FILLERS[rng.randrange(len(_FILLERS))])
        a, b = next(fresh), next(fresh)
        mapping[name] = rename(filler, {"a": Atom(a), "b": Atom(b)})
    return rename(f, mapping)


def _pattern_nestings(ref_families: list[tuple[str, str]]) -> Iterator[tuple[str, Formula]]:
    rng = random.Random(NEST_SEED)
    prefixes = {"dac-patterns": "dac-nest", "eh-patterns": "eh-nest", "sb-patterns": "sb-nest"}
    prefixes["p-patterns"] = "p-nest"
    for family, text in ref_families:
        name = prefixes.get(family.split("=")[0])
        if name is None:
            continue
        for _ in range(2 if name == "dac-nest" else 1):
            yield name, _nested(text, rng)


_HKRSS = (
    "G(Fp0 & F!p0)",
    "GFp0 & GF!p0",
    "GF(!(p1 <-> Xp1) | !(p0 <-> Xp0))",
    "GF(!(p1 <-> Xp1) | !(p0 <-> Xp0) | !(p2 <-> Xp2) | !(p3 <-> Xp3))",
    "G!p0",
    "G((p0 -> F!p0) & (!p0 -> Fp0))",
    "G(p0 -> F(p0 & p1))",
    "G(p0 -> F((!p0 & p1 & p2 & p3) -> Fp4))",
    "G(p0 -> F!p1)",
    "G(p0 -> Fp1)",
    "G(p0 -> F(p1 -> Fp2))",
    "G(p0 -> F((p1 & p2) -> Fp3))",
    "G((p0 -> Fp1) & (p2 -> Fp3) & (p4 -> Fp5) & (p6 -> Fp7))",
    "G(!p0 & !p1)",
    "G!(p0 & p1)",
    "G(p0 -> p1)",
    "G((p0 -> !p1) & (p1 -> !p0))",
    "G(!p0 -> (p1 <-> !p2))",
    "G((!p0 & (p1 | p2 | p3)) -> p4)",
    "G((p0 & p1) -> (p2 | !(p3 & p4)))",
    "G((!p0 & p1 & !p2 & !p3 & !p4) -> F(!p5 & !p6 & !p7 & !p8))",
    "G((p0 & p1 & !p2 & !p3 & !p4) -> F(p5 & !p6 & !p7 & !p8))",
    "G(!p0 -> !(p1 & p2 & p3 & p4 & p5))",
    "G(!p0 -> ((p1 & p2 & p3 & p4) -> !p5))",
    "G((p0 & p1) -> (p2 | p3 | !(p4 & p5)))",
    "G((!p0 & (p1 | p2 | p3 | p4)) -> (!p5 <-> p6))",
    "G((p0 & p1) -> (p2 | p3 | p4 | !(p5 & p6)))",
    "G((p0 & p1) -> (p2 | p3 | p4 | p5 | !(p6 & p7)))",
    "G((p0 & p1 & !p2 & Xp2) -> X(p3 | X(!p1 | p3)))",
    "G((p0 & p1 & !p2 & Xp2) -> X(X!p1 | (p2 U (!p2 U (p2 U (!p1 | p3))))))",
    "G(p0 & p1 & !p2 & Xp2) -> X(X!p1 | (p2 U (!p2 U (p2 U (!p1 | p3)))))",
    "G(p0 -> (p1 U (!p1 U (!p2 | p3))))",
    "G(p0 -> (p1 U (!p1 U (p2 | p3))))",
    "G((!p0 & p1) -> Xp2)",
    "G(p0 -> X(p0 | p1))",
    "G((!(p1 <-> Xp1) | !(p0 <-> Xp0) | !(p2 <-> Xp2) | !(p3 <-> Xp3)) -> (X!p4 & "
    "X(!(!(p1 <-> Xp1) | !(p0 <-> Xp0) | !(p2 <-> Xp2) | !(p3 <-> Xp3)) U p4)))",
    "G((p0 & !p1 & Xp1 & Xp0) -> (p2 -> Xp3))",
    "G(p0 -> X(!p0 U p1))",
    "G((!p0 & Xp0) -> X((p0 U p1) | Gp0))",
    "G((!p0 & Xp0) -> X(p0 U (p0 & !p1 & X(p0 & p1))))",
    "G((!p0 & Xp0) -> X(p0 U (p0 & !p1 & X(p0 & p1 & (p0 U (p0 & !p1 & X(p0 & p1)))))))",
    "G((p0 & X!p0) -> X(!p0 U (!p0 & !p1 & X(!p0 & p1 & (!p0 U (!p0 & !p1 & X(!p0 & p1)))))))",
    "G((p0 & X!p0) -> X(!p0 U (!p0 & !p1 & X(!p0 & p1 & (!p0 U (!p0 & !p1 & X(!p0 & p1 & "
    "(!p0 U (!p0 & !p1 & X(!p0 & p1))))))))))",
    "G((!p0 & Xp0) -> X(!(!p0 & Xp0) U (!p1 & Xp1)))",
    "G(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | X(!p0 | "
    "X(!p0 | X!p0)))))))))))",
    "G((Xp0 -> p0) -> (p1 <-> Xp1))",
    "G((Xp0 -> p0) -> ((p1 -> Xp1) & (!p1 -> X!p1)))",
    "!p0 U G!((p1 & p2) | (p3 & p4) | (p2 & p3) | (p2 & p4) | (p1 & p4) | (p1 & p3))",
    "!p0 U p1",
    "(p0 U p1) | Gp0",
    "p0 & XG!p0",
    "XG(p0 -> (G!p1 | (!Xp1 U p2)))",
    "XG((p0 & !p1) -> (G!p1 | (!p1 U p2)))",
    "XG((p0 & p1) -> ((p1 U p2) | Gp1))",
    "Xp0 & G((!p0 & Xp0) -> XXp0)",
)


def _chain(op: Callable[[Formula, Formula], Formula], parts: list[Formula]) -> Formula:
    out = parts[0]
    for p in parts[1:]:
        out = op(out, p)
    return out


def _p(i: int, name: str = "p") -> Formula:
    return Atom(f"{name}{i}")


def _xn(f: Formula, n: int) -> Formula:
    for _ in range(n):
        f = Next(f)
    return f


def _nested_f(names: list[Formula]) -> Formula:
    """F(n1 & F(n2 & … F nk))."""
    f = Finally(names[-1])
    for a in reversed(names[:-1]):
        f = Finally(And(a, f))
    return f


def _ms_phi(n: int, outer_or: bool) -> Formula:
    """Müller-Sickert's ms-phi-r (outer_or) / ms-phi-s families, as in the reference set."""
    f: Formula | None = None
    for i in range(n + 1):
        fg, gf = Finally(Globally(_p(i, "a"))), Globally(Finally(_p(i, "b")))
        use_or = (n - i) % 2 == (0 if outer_or else 1)
        if f is None:
            f = And(fg, gf) if use_or else Or(fg, gf)
        else:
            f = Or(And(fg, gf), f) if use_or else And(Or(fg, gf), f)
    assert f is not None
    return f


def _families() -> Iterator[tuple[str, Formula]]:
    """genltl-style scalable families, at parameters the reference set does not hold."""
    for n in (6, 7):
        yield (
            f"gh-r={n}",
            _chain(
                And,
                [
                    Or(Globally(Finally(_p(i))), Finally(Globally(_p(i + 1))))
                    for i in range(1, n + 1)
                ],
            ),
        )
    for n in (5, 6, 7):
        gf = _chain(And, [Globally(Finally(_p(i))) for i in range(1, n + 1)])
        yield f"go-theta={n}", Not(Implies(gf, Globally(Implies(Atom("q"), Finally(Atom("r"))))))
    for n in (4, 5):
        parts = [
            Finally(Globally(Or(Atom("a") if i % 2 == 0 else Not(Atom("a")), _xn(Atom("b"), i))))
            for i in range(n + 1)
        ]
        yield f"ms-phi-h={n}", _chain(Or, parts)
    for n in (4, 5):
        yield f"ms-phi-r={n}", _ms_phi(n, outer_or=True)
        yield f"ms-phi-s={n}", _ms_phi(n, outer_or=False)
    for n in (5, 6, 7):
        yield f"and-gf={n}", _chain(And, [Globally(Finally(_p(i))) for i in range(1, n + 1)])
        yield f"or-fg={n}", _chain(Or, [Finally(Globally(_p(i))) for i in range(1, n + 1)])
    for n in (2, 3, 4, 5):
        yield f"and-f={n}", _chain(And, [Finally(_p(i)) for i in range(1, n + 1)])
        yield f"or-g={n}", _chain(Or, [Globally(_p(i)) for i in range(1, n + 1)])
        yield f"and-fg={n}", _chain(And, [Finally(Globally(_p(i))) for i in range(1, n + 1)])
        yield f"or-gf={n}", _chain(Or, [Globally(Finally(_p(i))) for i in range(1, n + 1)])
    yield (
        "ccj-alpha=5",
        And(_nested_f([_p(i) for i in range(1, 6)]), _nested_f([_p(i, "q") for i in range(1, 6)])),
    )
    for n in (6, 7):
        yield f"u-left={n}", _chain(Until, [_p(i) for i in range(1, n + 1)])
    for n in (6, 7):
        yield f"r-left={n}", _chain(Release, [_p(i) for i in range(1, n + 1)])
    for n in (3, 4, 5, 6):
        atoms = [_p(i) for i in range(1, n + 1)]
        u, r = atoms[-1], atoms[-1]
        for a in reversed(atoms[:-1]):
            u, r = Until(a, u), Release(a, r)
        yield f"u-right={n}", u
        yield f"r-right={n}", r
    for n in (4, 5):
        yield (
            f"gf-equiv={n}",
            Equiv(
                _chain(And, [Globally(Finally(_p(i, "a"))) for i in range(1, n + 1)]),
                Globally(Finally(Atom("z"))),
            ),
        )
    for n in (4, 5):
        f: Formula = _p(n + 1)
        for i in range(n, 0, -1):
            f = Until(_p(i), f)
            if i > 1:
                f = And(_p(i), f)
        yield f"tv-uu={n}", Globally(Implies(_p(1), f))
    for n in (5, 6):
        f = Next(FALSE)
        for i in range(n, 0, -1):
            f = Next(Globally(Or(_p(i), f)))
        yield f"fxg-or={n}", Finally(Or(_p(0), f))
    for n in (3, 5, 6):
        f = Finally(_p(n))
        for i in range(n - 1, 0, -1):
            f = Finally(And(_p(i), Next(f)))
        yield f"gxf-and={n}", Globally(And(_p(0), Next(f)))
    for n in (4, 5):
        yield (
            f"sejk-j={n}",
            Implies(
                _chain(And, [Globally(Finally(_p(i, "a"))) for i in range(1, n + 1)]),
                _chain(And, [Globally(Finally(_p(i, "b"))) for i in range(1, n + 1)]),
            ),
        )
    yield (
        "sejk-k=4",
        _chain(
            And,
            [Or(Globally(Finally(_p(i, "a"))), Finally(Globally(_p(i, "b")))) for i in range(1, 5)],
        ),
    )
    for n in (2, 3, 4, 5, 6):
        p, q = Atom("p"), Atom("q")
        yield f"tv-f1={n}", Globally(Implies(p, _chain(Or, [_xn(q, i) for i in range(n + 1)])))
        yield f"tv-g1={n}", Globally(Implies(p, _chain(And, [_xn(q, i) for i in range(n + 1)])))
        f_or, f_and = q, q
        for _ in range(n):
            f_or, f_and = Or(q, Next(f_or)), And(q, Next(f_and))
        yield f"tv-f2={n}", Globally(Implies(p, f_or))
        yield f"tv-g2={n}", Globally(Implies(p, f_and))
    for n in (2, 3, 4, 5):
        p, q = Atom("p"), Atom("q")
        yield (
            f"ccj-beta={n}",
            And(
                Finally(_chain(And, [_xn(p, i) for i in range(n)])),
                Finally(_chain(And, [_xn(q, i) for i in range(n)])),
            ),
        )
        chain_p, chain_q = p, q
        for _ in range(n - 1):
            chain_p, chain_q = And(p, Next(chain_p)), And(q, Next(chain_q))
        yield f"ccj-beta-prime={n}", And(Finally(chain_p), Finally(chain_q))


def heldout(ref: Path) -> list[tuple[str, Formula]]:
    """The held-out set: (family, formula) pairs, none equal (up to renaming of propositions,
    as written or normalised) to a formula of ``ref/formulas.txt`` or to an earlier pair."""
    seen: set[str] = set()
    for line in (ref / "index.tsv").read_text().splitlines():
        text = line.split("\t", 3)[3]
        seen |= _keys(parse(text))
    with (ref / "sizes.csv").open(newline="") as fh:
        ref_families = [(row["family"], row["formula"]) for row in csv.DictReader(fh)]
    out = []
    sources = (
        _random_formulas(),
        (("hkrss", parse(t)) for t in _HKRSS),
        _pattern_nestings(ref_families),
        _families(),
    )
    for source in sources:
        for family, f in source:
            norm = normalize(f)
            if isinstance(norm, Const):
                continue
            keys = _keys(f)
            if keys & seen:
                continue
            seen |= keys
            out.append((family, f))
    return out
