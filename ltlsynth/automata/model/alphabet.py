"""The alphabet 2^AP (optionally restricted to exclusive propositions) and edge guards.

A *letter* is the set of propositions true at one step. The alphabet numbers the letters
that can occur without listing them: all of 2^AP, or — with ``exclusive`` propositions —
only those in which at most one exclusive proposition is true (mutually exclusive map
labels). Letter k is ``choice * 2^f + bits``: ``bits`` the f non-exclusive ("free")
propositions in alphabet order (bit j for the j-th), ``choice`` 0 when no exclusive
proposition holds and c when only the c-th does.

A *guard* is a set of letters held as a BDD (``model.bdd``) over the propositions,
conjoined with the alphabet's *care set* (true everywhere, or "at most one exclusive
proposition" when there are exclusive ones). Guards are canonical, so equality of guards is
language equality; ``&``, ``|``, ``^`` and ``~`` (complement within the alphabet) are the
Boolean connectives, ``bool(g)`` says whether any letter satisfies g, and ``<`` orders
guards as the integers whose bit k is letter k (the order of a truth table), so that
constructions that sort guards number their states as before. Nothing here enumerates the
letters: 30 or 100 propositions are as cheap as 3 when the guards are small.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from ltlsynth.automata.model.bdd import FALSE, TRUE, Manager, PathWeights
from ltlsynth.errors import AutomatonError

__all__ = ["BDD", "Alphabet", "Guard", "bdd_variable", "natural_key", "one_hot"]

BDD = Manager()
"""The one BDD node table of the process: guards of equal alphabets are the same nodes."""

_VARIABLES: dict[str, int] = {}  # proposition name -> BDD variable


def bdd_variable(name: str) -> int:
    """The BDD variable of proposition ``name`` (numbered on first use)."""
    var = _VARIABLES.get(name)
    if var is None:
        var = len(_VARIABLES)
        _VARIABLES[name] = var
    return var


def natural_key(name: str) -> tuple:
    """Sort key that orders digit runs by value, so t2 comes before t10, as users number targets."""
    return tuple(int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name))


@dataclass(frozen=True, eq=False)
class Space:
    """The BDD view of one alphabet (shared by all equal alphabets): one variable per free
    proposition, and the exclusive group as one multi-valued *choice* (0: none holds, c: the
    c-th holds) encoded in binary, so "at most one of 40 targets" costs 6 variables, not a
    40-node constraint inside every guard."""

    free: tuple[int, ...]  # BDD variable of free proposition j
    bits: tuple[int, ...]  # BDD variables of the choice, least significant first
    care: int  # the choices that exist (0 … number of exclusive propositions)
    choices: tuple[int, ...]  # choice c as a BDD over ``bits``
    lowest_of: dict[int, int] = field(default_factory=dict, repr=False)  # node -> lowest letter
    letter_bits: PathWeights = field(init=False, repr=False)  # free proposition j: bit j

    def __post_init__(self) -> None:
        weights = {v: 1 << j for j, v in enumerate(self.free)}
        object.__setattr__(self, "letter_bits", PathWeights(BDD, weights))

    def assignment(self, k: int) -> dict[int, bool]:
        """The values of every variable in letter k."""
        nfree = len(self.free)
        values = {v: bool(k >> j & 1) for j, v in enumerate(self.free)}
        choice = k >> nfree
        values.update((v, bool(choice >> b & 1)) for b, v in enumerate(self.bits))
        return values

    def lowest(self, node: int) -> int:
        """Index of the lowest letter in a non-empty node, remembered: the canonical numbering
        of every reduction round asks it of each edge again."""
        hit = self.lowest_of.get(node)
        if hit is None:
            hit = self.lowest_of[node] = self.extreme(node, highest=False)
        return hit

    def extreme(self, node: int, highest: bool) -> int:
        """Index of the highest (or lowest) letter in a non-empty node."""
        order = range(len(self.choices) - 1, -1, -1) if highest else range(len(self.choices))
        for c in order:
            rest = BDD.conj(node, self.choices[c])
            if rest != FALSE:
                break
        else:
            raise ValueError("no letter in an empty guard")
        return c << len(self.free) | self.letter_bits.extreme(rest, highest)


_SPACES: dict[tuple[tuple[str, ...], frozenset[str]], Space] = {}


def _space(aps: tuple[str, ...], exclusive: frozenset[str]) -> Space:
    key = (aps, exclusive)
    hit = _SPACES.get(key)
    if hit is not None:
        return hit
    free = tuple(bdd_variable(a) for a in aps if a not in exclusive)
    count = len(exclusive) + 1
    width = (count - 1).bit_length() if count > 1 else 0
    bits = tuple(bdd_variable(f"\0choice bit {b}") for b in range(width))
    choices = []
    for c in range(count):
        node = TRUE
        for b, v in enumerate(bits):
            var = BDD.variable(v)
            node = BDD.conj(node, var if c >> b & 1 else BDD.neg(var))
        choices.append(node)
    care = FALSE
    for node in choices:
        care = BDD.disj(care, node)
    hit = Space(free, bits, care, tuple(choices))
    _SPACES[key] = hit
    return hit


def one_hot(node: int, alphabet: Alphabet) -> int:
    """The guard node as a function of one variable per proposition (exclusive ones too):
    the form exact over all of 2^AP that HOA labels spell out."""
    space = alphabet.space
    if not space.bits:
        return node
    excl = [BDD.variable(bdd_variable(alphabet.aps[i])) for i in alphabet.excl]
    out = FALSE
    for c in range(len(space.choices)):
        part = node
        for b, v in enumerate(space.bits):
            part = BDD.cofactor(part, v, bool(c >> b & 1))
        for i, var in enumerate(excl):
            part = BDD.conj(part, var if i + 1 == c else BDD.neg(var))
        out = BDD.disj(out, part)
    return out


class Guard:
    """A set of letters of one alphabet: a BDD node inside the alphabet's care set."""

    __slots__ = ("node", "space")

    def __init__(self, node: int, space: Space) -> None:
        self.node = node
        self.space = space

    def __and__(self, other: Guard) -> Guard:
        return Guard(BDD.conj(self.node, other.node), self.space)

    def __or__(self, other: Guard) -> Guard:
        return Guard(BDD.disj(self.node, other.node), self.space)

    def __xor__(self, other: Guard) -> Guard:
        return Guard(BDD.xor(self.node, other.node), self.space)

    def __invert__(self) -> Guard:
        return Guard(BDD.diff(self.space.care, self.node), self.space)

    def __sub__(self, other: Guard) -> Guard:
        """The letters of self that are not in other (``self & ~other``)."""
        return Guard(BDD.diff(self.node, other.node), self.space)

    def __bool__(self) -> bool:
        return self.node != FALSE

    def meets(self, other: Guard) -> bool:
        """Do the guards share a letter? (``bool(self & other)``, without building it.)"""
        return BDD.meets(self.node, other.node)

    def implies(self, other: Guard) -> bool:
        """Is every letter of self in other? (``not self - other``, without building it.)"""
        return BDD.implies(self.node, other.node)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Guard):
            raise TypeError(f"a guard compared with {type(other).__name__}")
        return self.node == other.node

    def __hash__(self) -> int:
        return self.node

    def __lt__(self, other: Guard) -> bool:
        diff = BDD.xor(self.node, other.node)
        if diff == FALSE:
            return False
        top = self.space.extreme(diff, highest=True)
        return not BDD.evaluate(self.node, self.space.assignment(top))

    def __le__(self, other: Guard) -> bool:
        return self == other or self < other

    def __gt__(self, other: Guard) -> bool:
        return other < self

    def __ge__(self, other: Guard) -> bool:
        return other <= self

    def count(self) -> int:
        """Number of letters that satisfy the guard (counted on the BDD)."""
        nvars = len(self.space.free) + len(self.space.bits)
        return int(BDD.density(self.node) * (1 << nvars))

    def lowest(self) -> int:
        """Index of the lowest letter of a non-empty guard (a canonical representative)."""
        return self.space.lowest(self.node)

    def __repr__(self) -> str:
        return f"Guard({self.node})"


@dataclass(frozen=True)
class Alphabet:
    """Ordered propositions, the exclusive ones among them, and the letters that can occur."""

    aps: tuple[str, ...]
    exclusive: frozenset[str] = frozenset()
    space: Space = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(set(self.aps)) != len(self.aps):
            raise AutomatonError(f"duplicate propositions in alphabet {list(self.aps)}")
        unknown = self.exclusive - set(self.aps)
        if unknown:
            raise AutomatonError(f"exclusive propositions not in the alphabet: {sorted(unknown)}")
        object.__setattr__(self, "space", _space(self.aps, self.exclusive))

    @classmethod
    def of(cls, aps: Iterable[str], exclusive: Iterable[str] = ()) -> Alphabet:
        """Alphabet over the given propositions in natural order (t1, t2, …, t10), deterministic."""
        return cls(tuple(sorted(set(aps), key=natural_key)), frozenset(exclusive))

    @functools.cached_property
    def free(self) -> tuple[int, ...]:
        """AP indices of the non-exclusive propositions (free variable j is ``aps[free[j]]``;
        remembered: every guard printed asks it)."""
        return tuple(i for i, a in enumerate(self.aps) if a not in self.exclusive)

    @functools.cached_property
    def excl(self) -> tuple[int, ...]:
        """AP indices of the exclusive propositions (choice c + 1 is ``aps[excl[c]]``)."""
        return tuple(i for i, a in enumerate(self.aps) if a in self.exclusive)

    @property
    def size(self) -> int:
        """Number of letters (counted, never listed)."""
        return (1 << len(self.space.free)) * len(self.space.choices)

    @property
    def true(self) -> Guard:
        """The guard every letter satisfies (the care set)."""
        return Guard(self.space.care, self.space)

    @property
    def false(self) -> Guard:
        """The guard no letter satisfies."""
        return Guard(FALSE, self.space)

    def ap(self, name: str) -> Guard:
        """Letters in which proposition ``name`` is true."""
        if name not in self.aps:
            raise AutomatonError(f"proposition {name!r} is not in the alphabet")
        if name in self.exclusive:
            c = 1 + [self.aps[i] for i in self.excl].index(name)
            return Guard(self.space.choices[c], self.space)
        return Guard(BDD.conj(self.space.care, BDD.variable(bdd_variable(name))), self.space)

    def minterm(self, mask: int) -> Guard:
        """The guard of the one letter with AP bitmask ``mask`` (false when excluded)."""
        k = self.index_of_mask(mask)
        return self.false if k is None else self.letter(k)

    def letter(self, k: int) -> Guard:
        """The guard of letter k alone."""
        node = self.space.choices[k >> len(self.space.free)]
        for j, v in enumerate(self.space.free):
            var = BDD.variable(v)
            node = BDD.conj(node, var if k >> j & 1 else BDD.neg(var))
        return Guard(node, self.space)

    def from_table(self, bits: int) -> Guard:
        """The guard of a truth table (bit k: letter k), for tests and small alphabets."""
        return self.union(self.letter(k) for k in range(bits.bit_length()) if bits >> k & 1)

    def letters_in(self, guard: Guard) -> Iterator[int]:
        """The letters of a guard, ascending, found by walking its BDD (never all letters)."""
        free = self.space.free
        for c, pick in enumerate(self.space.choices):
            todo = [(BDD.conj(guard.node, pick), len(free), c << len(free))]
            while todo:
                node, j, k = todo.pop()
                if node == FALSE:
                    continue
                if j == 0:
                    yield k
                    continue
                v = free[j - 1]
                todo.append((BDD.cofactor(node, v, True), j - 1, k | 1 << (j - 1)))
                todo.append((BDD.cofactor(node, v, False), j - 1, k))

    def union(self, guards: Iterable[Guard]) -> Guard:
        """The letters satisfying at least one of the guards (``BDD.disj_all``)."""
        return Guard(BDD.disj_all(g.node for g in guards), self.space)

    def intersection(self, guards: Iterable[Guard]) -> Guard:
        """The letters satisfying every one of the guards (``BDD.conj_all``; none: all)."""
        return Guard(BDD.conj_all([self.true.node, *(g.node for g in guards)]), self.space)

    def negate(self, guard: Guard) -> Guard:
        """Complement of a guard within this alphabet."""
        return ~guard

    def index(self, true_aps: Iterable[str]) -> int:
        """Letter index of the letter in which exactly ``true_aps`` hold."""
        mask = 0
        for name in true_aps:
            try:
                mask |= 1 << self.aps.index(name)
            except ValueError:
                raise AutomatonError(f"proposition {name!r} is not in the alphabet") from None
        k = self.index_of_mask(mask)
        if k is None:
            raise AutomatonError(
                f"letter {sorted(true_aps)} breaks the exclusivity of {sorted(self.exclusive)}"
            )
        return k

    def index_of_mask(self, mask: int) -> int | None:
        """Letter index of an AP bitmask (bit i: ``aps[i]``), or None when the alphabet
        excludes it."""
        k = 0
        for j, i in enumerate(self.free):
            if mask >> i & 1:
                k |= 1 << j
        chosen = [c for c, i in enumerate(self.excl) if mask >> i & 1]
        if len(chosen) > 1:
            return None
        choice = chosen[0] + 1 if chosen else 0
        return choice << len(self.free) | k

    def letter_aps(self, k: int) -> frozenset[str]:
        """The propositions true in letter k."""
        nfree = len(self.space.free)
        true = [self.aps[i] for j, i in enumerate(self.free) if k >> j & 1]
        choice = k >> nfree
        if choice:
            true.append(self.aps[self.excl[choice - 1]])
        return frozenset(true)

    def holds(self, guard: Guard, k: int) -> bool:
        """Does letter k satisfy the guard?"""
        return BDD.evaluate(guard.node, self.space.assignment(k))

    def lowest(self, guard: Guard) -> int:
        """Index of the lowest letter of a non-empty guard (a canonical representative)."""
        return guard.lowest()

    def count(self, guard: Guard) -> int:
        """Number of letters that satisfy the guard (counted on the BDD)."""
        return guard.count()

    def restrict(self, exclusive: Iterable[str]) -> Alphabet:
        """Same propositions with (more) exclusive ones."""
        return Alphabet(self.aps, self.exclusive | frozenset(exclusive))
