"""LTL formula AST: immutable, hash-consed nodes (equal formulas are one object).

Every node is built through its class constructor, which returns the one shared
instance for that structure, so ``==`` is identity and hashing is O(1). Binary
operators stay binary (``a & b & c`` is ``And(And(a, b), c)``) so that printing and
re-parsing give back exactly the same tree.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterator
from typing import ClassVar

__all__ = [
    "Formula",
    "is_propositional",
    "Const",
    "Atom",
    "Unary",
    "Binary",
    "Not",
    "Next",
    "Finally",
    "Globally",
    "And",
    "Or",
    "Xor",
    "Implies",
    "Equiv",
    "Until",
    "Release",
    "WeakUntil",
    "StrongRelease",
    "TRUE",
    "FALSE",
]


class Formula:
    """Base class of all formula nodes; never instantiated directly."""

    __slots__ = ("_hash", "_size", "_atoms", "__weakref__")
    _table: ClassVar[weakref.WeakValueDictionary] = weakref.WeakValueDictionary()
    _fields: ClassVar[tuple[str, ...]] = ()

    def _key(self) -> tuple:
        return (type(self), *(getattr(self, f) for f in self._fields))

    @classmethod
    def _intern(cls, *values: object) -> Formula:
        key = (cls, *values)
        node = Formula._table.get(key)
        if node is not None:
            return node
        node = object.__new__(cls)
        for field, value in zip(cls._fields, values, strict=True):
            object.__setattr__(node, field, value)
        object.__setattr__(node, "_hash", hash(key))
        object.__setattr__(node, "_size", 1 + sum(c.size for c in node.children))
        object.__setattr__(node, "_atoms", None)
        Formula._table[key] = node
        return node

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return self is other

    def __reduce__(self) -> tuple:
        return (type(self), tuple(getattr(self, f) for f in self._fields))

    def __copy__(self) -> Formula:
        return self

    def __deepcopy__(self, memo: dict) -> Formula:
        return self

    def __repr__(self) -> str:
        args = ", ".join(repr(getattr(self, f)) for f in self._fields)
        return f"{type(self).__name__}({args})"

    @property
    def children(self) -> tuple[Formula, ...]:
        """The direct subformulas, left to right."""
        return ()

    @property
    def size(self) -> int:
        """Number of nodes of the syntax tree (shared subtrees counted each time)."""
        return self._size

    @property
    def atoms(self) -> frozenset[str]:
        """The atomic propositions that occur in the formula."""
        if self._atoms is None:
            # Post-order fills every child before its parent: no recursion, any depth.
            for sub in self.subformulas():
                if sub._atoms is None:
                    found = sub._own_atoms().union(*(c._atoms for c in sub.children))
                    object.__setattr__(sub, "_atoms", found)
        return self._atoms

    def _own_atoms(self) -> frozenset[str]:
        return frozenset()

    def subformulas(self) -> Iterator[Formula]:
        """Each distinct subformula once, children before parents (post-order)."""
        seen: set[Formula] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            node, expanded = stack.pop()
            if node in seen:
                continue
            if expanded:
                seen.add(node)
                yield node
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in reversed(node.children) if c not in seen)


class Const(Formula):
    """The constants ``true`` and ``false``."""

    __slots__ = ("value",)
    _fields = ("value",)
    __match_args__ = ("value",)
    value: bool

    def __new__(cls, value: bool) -> Const:
        return cls._intern(bool(value))  # type: ignore[return-value]


class Atom(Formula):
    """An atomic proposition, by name (any string; quoting is the printer's job)."""

    __slots__ = ("name",)
    _fields = ("name",)
    __match_args__ = ("name",)
    name: str

    def __new__(cls, name: str) -> Atom:
        if not isinstance(name, str) or not name:
            raise ValueError("an atomic proposition needs a non-empty name")
        return cls._intern(name)  # type: ignore[return-value]

    def _own_atoms(self) -> frozenset[str]:
        return frozenset((self.name,))


class Unary(Formula):
    """A node with one operand."""

    __slots__ = ("arg",)
    _fields = ("arg",)
    __match_args__ = ("arg",)
    arg: Formula

    def __new__(cls, arg: Formula) -> Unary:
        if cls in (Unary,):
            raise TypeError("Unary is abstract")
        if not isinstance(arg, Formula):
            raise TypeError(f"operand must be a Formula, not {type(arg).__name__}")
        return cls._intern(arg)  # type: ignore[return-value]

    @property
    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


class Binary(Formula):
    """A node with two operands."""

    __slots__ = ("left", "right")
    _fields = ("left", "right")
    __match_args__ = ("left", "right")
    left: Formula
    right: Formula

    def __new__(cls, left: Formula, right: Formula) -> Binary:
        if cls in (Binary,):
            raise TypeError("Binary is abstract")
        if not isinstance(left, Formula) or not isinstance(right, Formula):
            raise TypeError("operands must be Formulas")
        return cls._intern(left, right)  # type: ignore[return-value]

    @property
    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)


class Not(Unary):
    """Negation ``! a``."""

    __slots__ = ()


class Next(Unary):
    """Next ``X a``."""

    __slots__ = ()


class Finally(Unary):
    """Eventually ``F a`` (= ``true U a``)."""

    __slots__ = ()


class Globally(Unary):
    """Always ``G a`` (= ``! F ! a``)."""

    __slots__ = ()


class And(Binary):
    """Conjunction ``a & b``."""

    __slots__ = ()


class Or(Binary):
    """Disjunction ``a | b``."""

    __slots__ = ()


class Xor(Binary):
    """Exclusive or ``a xor b``."""

    __slots__ = ()


class Implies(Binary):
    """Implication ``a -> b``."""

    __slots__ = ()


class Equiv(Binary):
    """Equivalence ``a <-> b``."""

    __slots__ = ()


class Until(Binary):
    """Strong until ``a U b``: b eventually holds, a holds until then."""

    __slots__ = ()


class Release(Binary):
    """Weak release ``a R b``: b holds until and including when a holds (or forever)."""

    __slots__ = ()


class WeakUntil(Binary):
    """Weak until ``a W b`` (= ``a U b | G a``)."""

    __slots__ = ()


class StrongRelease(Binary):
    """Strong release ``a M b`` (= ``a R b & F a``)."""

    __slots__ = ()


TRUE: Const = Const(True)
FALSE: Const = Const(False)


def is_propositional(f: Formula) -> bool:
    """Whether f is a Boolean combination (!, &, |) of propositions and constants: a condition
    on one letter, no temporal operator."""
    match f:
        case Const() | Atom():
            return True
        case Not(arg=a):
            return is_propositional(a)
        case And(left=a, right=b) | Or(left=a, right=b):
            return is_propositional(a) and is_propositional(b)
    return False
