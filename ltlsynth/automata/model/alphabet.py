"""The alphabet 2^AP (optionally restricted to exclusive propositions) and edge guards.

A *letter* is the set of propositions true at one step, held as an AP bitmask
(bit i set when ``aps[i]`` is true). The alphabet enumerates the letters that can
occur: all of 2^AP, or — with ``exclusive`` propositions — only those in which at
most one exclusive proposition is true (mutually exclusive map labels), so 40
exclusive targets give 41 letters instead of 2^40.

A *guard* is a set of letters stored as a Python int with bit k set when letter k
(in this alphabet's order) satisfies it. Guards are canonical, so equality of guards
is language equality, and ``&``, ``|``, ``~`` are the Boolean connectives. This is a
truth-table (explicit) representation, which is exact and fast up to ``MAX_LETTERS``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from ltlsynth.errors import AutomatonError

__all__ = ["Alphabet", "Guard", "MAX_LETTERS", "natural_key"]

Guard = int
MAX_LETTERS = 1 << 20


def natural_key(name: str) -> tuple:
    """Sort key that orders digit runs by value, so t2 comes before t10, as users number targets."""
    return tuple(int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name))


@dataclass(frozen=True)
class Alphabet:
    """Ordered propositions, the exclusive ones among them, and the letters that can occur."""

    aps: tuple[str, ...]
    exclusive: frozenset[str] = frozenset()
    letters: tuple[int, ...] = field(init=False, repr=False, compare=False)
    _index: dict[int, int] = field(init=False, repr=False, compare=False)
    _ap_guards: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(set(self.aps)) != len(self.aps):
            raise AutomatonError(f"duplicate propositions in alphabet {list(self.aps)}")
        unknown = self.exclusive - set(self.aps)
        if unknown:
            raise AutomatonError(f"exclusive propositions not in the alphabet: {sorted(unknown)}")
        free = [i for i, a in enumerate(self.aps) if a not in self.exclusive]
        excl = [i for i, a in enumerate(self.aps) if a in self.exclusive]
        count = (1 << len(free)) * (len(excl) + 1)
        if count > MAX_LETTERS:
            raise AutomatonError(
                f"{len(self.aps)} propositions ({len(free)} not exclusive) give {count:,} letters, "
                f"more than the {MAX_LETTERS:,} this tool enumerates; declare mutually exclusive "
                "propositions with --exclusive"
            )
        letters: list[int] = []
        for choice in [None, *excl]:
            base = 0 if choice is None else 1 << choice
            for bits in range(1 << len(free)):
                mask = base
                for j, i in enumerate(free):
                    if bits >> j & 1:
                        mask |= 1 << i
                letters.append(mask)
        object.__setattr__(self, "letters", tuple(letters))
        object.__setattr__(self, "_index", {m: k for k, m in enumerate(letters)})
        ap_guards = []
        for i in range(len(self.aps)):
            g = 0
            for k, m in enumerate(letters):
                if m >> i & 1:
                    g |= 1 << k
            ap_guards.append(g)
        object.__setattr__(self, "_ap_guards", tuple(ap_guards))

    @classmethod
    def of(cls, aps: Iterable[str], exclusive: Iterable[str] = ()) -> Alphabet:
        """Alphabet over the given propositions in natural order (t1, t2, …, t10), deterministic."""
        return cls(tuple(sorted(set(aps), key=natural_key)), frozenset(exclusive))

    @property
    def size(self) -> int:
        """Number of letters."""
        return len(self.letters)

    @property
    def true(self) -> Guard:
        """The guard every letter satisfies."""
        return (1 << len(self.letters)) - 1

    @property
    def false(self) -> Guard:
        """The guard no letter satisfies."""
        return 0

    def ap(self, name: str) -> Guard:
        """Letters in which proposition ``name`` is true."""
        try:
            return self._ap_guards[self.aps.index(name)]
        except ValueError:
            raise AutomatonError(f"proposition {name!r} is not in the alphabet") from None

    def negate(self, guard: Guard) -> Guard:
        """Complement of a guard within this alphabet."""
        return self.true & ~guard

    def index(self, true_aps: Iterable[str]) -> int:
        """Letter index of the letter in which exactly ``true_aps`` hold."""
        mask = 0
        for name in true_aps:
            try:
                mask |= 1 << self.aps.index(name)
            except ValueError:
                raise AutomatonError(f"proposition {name!r} is not in the alphabet") from None
        try:
            return self._index[mask]
        except KeyError:
            raise AutomatonError(
                f"letter {sorted(true_aps)} breaks the exclusivity of {sorted(self.exclusive)}"
            ) from None

    def index_of_mask(self, mask: int) -> int | None:
        """Letter index of an AP bitmask, or None when the alphabet excludes it."""
        return self._index.get(mask)

    def letter_aps(self, k: int) -> frozenset[str]:
        """The propositions true in letter k."""
        m = self.letters[k]
        return frozenset(a for i, a in enumerate(self.aps) if m >> i & 1)

    def holds(self, guard: Guard, k: int) -> bool:
        """Does letter k satisfy the guard?"""
        return bool(guard >> k & 1)

    def letters_in(self, guard: Guard) -> Iterator[int]:
        """Indices of the letters that satisfy the guard, ascending."""
        bits = bin(guard)[:1:-1]  # least significant first; linear time for wide guards
        k = bits.find("1")
        while k != -1:
            yield k
            k = bits.find("1", k + 1)

    def restrict(self, exclusive: Iterable[str]) -> Alphabet:
        """Same propositions with (more) exclusive ones."""
        return Alphabet(self.aps, self.exclusive | frozenset(exclusive))
