"""A sort key that orders formulas as their ``repr`` texts would, without building them.

``repr`` of a deep formula is long (every key of a chain of n nodes together: n² text),
and comparing two texts only ever looks at the first place where they differ. The reprs
of distinct formulas are never prefixes of each other (each is ``Name(`` fields ``)``,
strings quoted), so that place lies in the first operand where the two formulas differ:
:func:`compare` walks down to it, in a loop.
"""

from __future__ import annotations

from functools import total_ordering

from ltlsynth.logic.formula import Atom, Binary, Const, Formula, Unary

__all__ = ["ReprKey", "compare"]


def compare(a: Formula, b: Formula) -> int:
    """-1, 0 or 1 as ``repr(a)`` is before, equal to or after ``repr(b)``."""
    while a is not b:
        if type(a) is not type(b):
            return _sign(type(a).__name__ + "(", type(b).__name__ + "(")
        if isinstance(a, Const | Atom):
            field = a._fields[0]
            return _sign(repr(getattr(a, field)), repr(getattr(b, field)))
        if isinstance(a, Unary):
            a, b = a.arg, b.arg
        elif isinstance(a, Binary):
            a, b = (a.left, b.left) if a.left is not b.left else (a.right, b.right)
        else:
            return _sign(repr(a), repr(b))
    return 0


def _sign(x: str, y: str) -> int:
    return (x > y) - (x < y)


@total_ordering
class ReprKey:
    """Sort key of a formula: ``sorted(fs, key=ReprKey)`` equals ``sorted(fs, key=repr)``."""

    __slots__ = ("formula",)

    def __init__(self, formula: Formula) -> None:
        self.formula = formula

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ReprKey) and self.formula is other.formula

    def __hash__(self) -> int:
        return hash(self.formula)

    def __lt__(self, other: ReprKey) -> bool:
        return compare(self.formula, other.formula) < 0

    def __repr__(self) -> str:
        return f"ReprKey({self.formula!r})"
