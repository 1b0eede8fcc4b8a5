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

from dataclasses import dataclass, field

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
    postorder,
)

__all__ = ["NNF_TYPES", "NnfMemo", "is_nnf", "to_nnf"]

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


@dataclass
class NnfMemo:
    """What ``to_nnf`` has computed (the NNF of each subformula met, of its negation, and
    each folded form), for a caller that converts many formulas sharing subformulas: the
    tableau negates one obligation per state, and in ``X(a & X(a & …))`` each is a
    subformula of the one before (1,000 deep: 14 s of conversions, each a walk over the
    rest)."""

    pos: dict[Formula, Formula] = field(default_factory=dict)
    neg: dict[Formula, Formula] = field(default_factory=dict)
    folded: dict[Formula, Formula] = field(default_factory=dict)


def to_nnf(
    formula: Formula, *, fold_constants: bool = False, memo: NnfMemo | None = None
) -> Formula:
    """An equivalent formula in negation normal form (bottom-up, no recursion).

    With ``fold_constants`` the constants below the root are folded away as well
    (``a & true = a``, ``a U false = false``, ``X true = true``, …), which the tableau needs;
    that form is idempotent, so the tableau accepts any input. With ``memo``, what an
    earlier call computed is not computed again (nor walked below).
    """
    memo = NnfMemo() if memo is None else memo
    pos, neg = memo.pos, memo.neg
    for node in postorder(formula, lambda n: () if n in pos else n.children):
        if node not in pos:
            pos[node], neg[node] = _both(node, pos, neg)
    return _fold(pos[formula], memo.folded) if fold_constants else pos[formula]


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


def _and(a: Formula, b: Formula) -> Formula:
    if a is FALSE or b is FALSE:
        return FALSE
    if a is TRUE:
        return b
    if b is TRUE or a is b:
        return a
    return And(a, b)


def _or(a: Formula, b: Formula) -> Formula:
    if a is TRUE or b is TRUE:
        return TRUE
    if a is FALSE:
        return b
    if b is FALSE or a is b:
        return a
    return Or(a, b)


def _next(a: Formula) -> Formula:
    return a if isinstance(a, Const) else Next(a)


def _finally(a: Formula) -> Formula:
    if isinstance(a, Const | Finally):
        return a
    return Finally(a)


def _globally(a: Formula) -> Formula:
    if isinstance(a, Const | Globally):
        return a
    return Globally(a)


def _until(a: Formula, b: Formula) -> Formula:
    if isinstance(b, Const) or a is FALSE or a is b:
        return b
    if a is TRUE:
        return _finally(b)
    return Until(a, b)


def _release(a: Formula, b: Formula) -> Formula:
    if isinstance(b, Const) or a is TRUE or a is b:
        return b
    if a is FALSE:
        return _globally(b)
    return Release(a, b)


def _weak_until(a: Formula, b: Formula) -> Formula:
    if b is TRUE or a is TRUE:
        return TRUE
    if a is FALSE or a is b:
        return b
    if b is FALSE:
        return _globally(a)
    return WeakUntil(a, b)


def _strong_release(a: Formula, b: Formula) -> Formula:
    if b is FALSE or a is FALSE:
        return FALSE
    if b is TRUE:
        return _finally(a)
    if a is TRUE or a is b:
        return b
    return StrongRelease(a, b)


_FOLD = {
    And: _and,
    Or: _or,
    Until: _until,
    Release: _release,
    WeakUntil: _weak_until,
    StrongRelease: _strong_release,
    Next: _next,
    Finally: _finally,
    Globally: _globally,
}


def _fold(root: Formula, folded: dict[Formula, Formula]) -> Formula:
    """``root`` (in NNF) with every constant below the root folded away, bottom-up
    (``folded``: the nodes folded so far, not walked below)."""
    for node in postorder(root, lambda n: () if n in folded else n.children):
        if node not in folded:
            build = _FOLD.get(type(node))
            folded[node] = node if build is None else build(*(folded[c] for c in node.children))
    return folded[root]
