"""LTL formula AST: immutable, hash-consed nodes (equal formulas are one object).

Every node is built through its class constructor, which returns the one shared
instance for that structure, so ``==`` is identity and hashing is O(1). Binary
operators stay binary (``a & b & c`` is ``And(And(a, b), c)``) so that printing and
re-parsing give back exactly the same tree. Nothing here recurses: :func:`postorder`
is the one traversal (children before parents, explicit stack), so formulas of any
depth can be built, compared, printed with ``repr``, pickled and inspected.
"""

from __future__ import annotations

import weakref
import zlib
from collections.abc import Callable, Iterable, Iterator
from typing import ClassVar

__all__ = [
    "Formula",
    "postorder",
    "is_propositional",
    "operands",
    "chain",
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


def _stable_hash(cls: type, values: tuple) -> int:
    """A node's hash from its class's name and its fields, the same in every process: no
    ``id`` of the class and no salted string hash, so sets of formulas iterate in one order
    and a construction that walks them builds the same automaton every run."""
    code = _CLASS_CODES.get(cls)
    if code is None:
        code = _CLASS_CODES[cls] = zlib.crc32(cls.__name__.encode())
    parts = [code]
    for v in values:
        if isinstance(v, Formula):
            parts.append(v._hash)
        elif isinstance(v, str):
            parts.append(zlib.crc32(v.encode()))
        else:
            parts.append(hash(v))
    return hash(tuple(parts))


_CLASS_CODES: dict[type, int] = {}


class Formula:
    """Base class of all formula nodes; never instantiated directly."""

    __slots__ = ("_hash", "_size", "_atoms", "_propositional", "__weakref__")
    _table: ClassVar[weakref.WeakValueDictionary] = weakref.WeakValueDictionary()
    _fields: ClassVar[tuple[str, ...]] = ()
    _connective: ClassVar[bool] = False  # a node a propositional formula may hold (! & |)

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
        object.__setattr__(node, "_hash", _stable_hash(cls, values))
        children = node.children
        object.__setattr__(node, "_size", 1 + sum(c._size for c in children))
        object.__setattr__(node, "_atoms", None)
        propositional = cls._connective and all(c._propositional for c in children)
        object.__setattr__(node, "_propositional", propositional)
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
        # one flat post-order table, so pickling does not recurse into the children
        index: dict[Formula, int] = {}
        rows: list[tuple] = []
        for node in postorder(self):
            index[node] = len(rows)
            values = (getattr(node, f) for f in node._fields)
            rows.append((type(node), *(index[v] if isinstance(v, Formula) else v for v in values)))
        return (_unpickle, (tuple(rows),))

    def __copy__(self) -> Formula:
        return self

    def __deepcopy__(self, memo: dict) -> Formula:
        return self

    def __repr__(self) -> str:
        # pre-order with an explicit stack: text pieces (str) and nodes still to write
        pieces: list[str] = []
        stack: list[Formula | str] = [self]
        while stack:
            item = stack.pop()
            if isinstance(item, str):
                pieces.append(item)
                continue
            pieces.append(type(item).__name__ + "(")
            stack.append(")")
            for i, field in enumerate(reversed(item._fields)):
                value = getattr(item, field)
                stack.append(value if isinstance(value, Formula) else repr(value))
                if i < len(item._fields) - 1:
                    stack.append(", ")
        return "".join(pieces)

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
            # cached on this node only (a cache on every node of a chain of n distinct
            # atoms would hold n²/2 names); subtrees already asked for are reused
            found: set[str] = set()
            for node in postorder(self, _uncached_children):
                if node._atoms is not None:
                    found |= node._atoms
                elif isinstance(node, Atom):
                    found.add(node.name)
            object.__setattr__(self, "_atoms", frozenset(found))
        return self._atoms

    def subformulas(self) -> Iterator[Formula]:
        """Each distinct subformula once, children before parents (post-order)."""
        return postorder(self)


class Const(Formula):
    """The constants ``true`` and ``false``."""

    __slots__ = ("value",)
    _fields = ("value",)
    _connective = True
    __match_args__ = ("value",)
    value: bool

    def __new__(cls, value: bool) -> Const:
        return cls._intern(bool(value))  # type: ignore[return-value]


class Atom(Formula):
    """An atomic proposition, by name (any string; quoting is the printer's job)."""

    __slots__ = ("name",)
    _fields = ("name",)
    _connective = True
    __match_args__ = ("name",)
    name: str

    def __new__(cls, name: str) -> Atom:
        if not isinstance(name, str) or not name:
            raise ValueError("an atomic proposition needs a non-empty name")
        return cls._intern(name)  # type: ignore[return-value]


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
    _connective = True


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
    _connective = True


class Or(Binary):
    """Disjunction ``a | b``."""

    __slots__ = ()
    _connective = True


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
    on one letter, no temporal operator (a flag set when the node is built: O(1))."""
    return f._propositional


def postorder(
    root: Formula, children: Callable[[Formula], Iterable[Formula]] | None = None
) -> Iterator[Formula]:
    """Each distinct node reachable from ``root`` once, children before parents, left to right.

    ``children`` (default: the syntactic children) picks which nodes to descend into, e.g.
    none below a node already computed. An explicit stack: any depth, linear time.
    """
    seen: set[Formula] = set()
    stack: list[tuple[Formula, bool]] = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if node in seen:
            continue
        if expanded:
            seen.add(node)
            yield node
        else:
            stack.append((node, True))
            below = node.children if children is None else tuple(children(node))
            stack.extend((c, False) for c in reversed(below) if c not in seen)


def operands(cls: type[Binary], f: Formula) -> list[Formula]:
    """The operands of a nest of ``cls`` nodes (``And`` or ``Or``, any nesting), left to
    right: ``a & (b & c)`` and ``(a & b) & c`` both give ``[a, b, c]``."""
    out: list[Formula] = []
    stack = [f]
    while stack:
        node = stack.pop()
        if type(node) is cls:
            stack.append(node.right)  # type: ignore[attr-defined]
            stack.append(node.left)  # type: ignore[attr-defined]
        else:
            out.append(node)
    return out


def chain(cls: type[Binary], parts: Iterable[Formula], empty: Formula) -> Formula:
    """The left-nested ``cls`` chain of ``parts`` (``empty`` when there are none)."""
    out: Formula | None = None
    for part in parts:
        out = part if out is None else cls(out, part)
    return empty if out is None else out


def _uncached_children(node: Formula) -> tuple[Formula, ...]:
    return () if node._atoms is not None else node.children


def _unpickle(rows: tuple[tuple, ...]) -> Formula:
    """The formula of a ``__reduce__`` table: each row a class and its fields, children by row."""
    built: list[Formula] = []
    for cls, *values in rows:
        operands = values if cls in (Const, Atom) else [built[i] for i in values]
        built.append(cls(*operands))
    return built[-1]
