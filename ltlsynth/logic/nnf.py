"""Negation normal form: negations only on atomic propositions, no ``xor -> <->``.

The result uses only ``true false``, atoms, negated atoms, ``& |``, ``X``, ``F``, ``G``,
``U``, ``R``, ``W`` and ``M``: the weak until and strong release are kept (they are each
other's duals), so the NNF is never larger than the input except where ``xor``/``<->``
are expanded (each operand then occurs twice; hash-consing shares the copies).
The dualities used, each a language equivalence:

    !X a = X !a        !F a = G !a        !G a = F !a
    !(a U b) = !a R !b     !(a R b) = !a U !b     !(a W b) = !a M !b     !(a M b) = !a W !b
    a -> b = !a | b        a <-> b = (a & b) | (!a & !b)      a xor b = (a & !b) | (!a & b)
"""

from __future__ import annotations

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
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
    Until,
    WeakUntil,
    Xor,
)

__all__ = ["NNF_TYPES", "is_nnf", "to_nnf"]

NNF_TYPES: frozenset[type] = frozenset(
    {Const, Atom, Not, And, Or, Next, Finally, Globally, Until, Release, WeakUntil, StrongRelease}
)
"""Node types that may occur in negation normal form (``Not`` only directly above an atom)."""

_DUAL: dict[type, type] = {
    And: Or,
    Or: And,
    Next: Next,
    Finally: Globally,
    Globally: Finally,
    Until: Release,
    Release: Until,
    WeakUntil: StrongRelease,
    StrongRelease: WeakUntil,
}


def is_nnf(formula: Formula) -> bool:
    """Whether ``formula`` is in negation normal form (see the module docstring)."""
    for node in formula.subformulas():
        if type(node) not in NNF_TYPES:
            return False
        if isinstance(node, Not) and not isinstance(node.arg, Atom):
            return False
    return True


def to_nnf(formula: Formula) -> Formula:
    """An equivalent formula in negation normal form (bottom-up, no recursion)."""
    pos: dict[Formula, Formula] = {}
    neg: dict[Formula, Formula] = {}
    for node in formula.subformulas():
        pos[node], neg[node] = _both(node, pos, neg)
    return pos[formula]


def _both(
    node: Formula, pos: dict[Formula, Formula], neg: dict[Formula, Formula]
) -> tuple[Formula, Formula]:
    """The NNF of ``node`` and of ``!node``, given those of its children."""
    match node:
        case Const(value):
            return node, (FALSE if value else TRUE)
        case Atom():
            return node, Not(node)
        case Not(a):
            return neg[a], pos[a]
        case Implies(a, b):
            return Or(neg[a], pos[b]), And(pos[a], neg[b])
        case Equiv(a, b):
            same = Or(And(pos[a], pos[b]), And(neg[a], neg[b]))
            differ = Or(And(pos[a], neg[b]), And(neg[a], pos[b]))
            return same, differ
        case Xor(a, b):
            same = Or(And(pos[a], pos[b]), And(neg[a], neg[b]))
            differ = Or(And(pos[a], neg[b]), And(neg[a], pos[b]))
            return differ, same
        case Next(a) | Finally(a) | Globally(a):
            return type(node)(pos[a]), _DUAL[type(node)](neg[a])
        case (
            And(a, b)
            | Or(a, b)
            | Until(a, b)
            | Release(a, b)
            | WeakUntil(a, b)
            | StrongRelease(a, b)
        ):
            return type(node)(pos[a], pos[b]), _DUAL[type(node)](neg[a], neg[b])
    raise TypeError(f"not a formula node: {node!r}")
