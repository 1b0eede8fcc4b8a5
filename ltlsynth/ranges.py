"""Declarative ranges of numeric settings, checked field by field (finite, in range, or auto).

A config dataclass keeps a table ``{field name: Range}``; ``check_fields`` checks every int and
float field of an instance against it. A numeric field missing from the table still has to be
finite (and an int to fit in 63 bits), so a new field is never unchecked, and the tests insist
that every numeric field has an entry.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ltlsynth.errors import ConfigError

__all__ = ["INT_LIMIT", "Range", "check_fields", "numeric_fields"]

INT_LIMIT = 2**62
"""Largest magnitude of an integer setting without a table entry (numpy and torch use int64)."""


@dataclass(frozen=True)
class Range:
    """Allowed values ``lo ≤ v ≤ hi`` (``open_lo``/``open_hi``: strict), plus ``auto`` values
    (e.g. -1 = worked out from the map) that are accepted as they are."""

    lo: float = -math.inf
    hi: float = math.inf
    open_lo: bool = False
    open_hi: bool = False
    auto: tuple[float, ...] = ()
    words: str = ""
    """How messages say it, where plainer than the interval (e.g. "negative")."""

    def describe(self) -> str:
        """The range in words, e.g. 'in (0, 1]' or 'at least 1', with the automatic values."""
        if self.words:
            text = self.words
        elif self.hi == math.inf:
            text = f"{'greater than' if self.open_lo else 'at least'} {_num(self.lo)}"
        elif self.lo == -math.inf:
            text = f"{'less than' if self.open_hi else 'at most'} {_num(self.hi)}"
        else:
            text = (
                f"in {'(' if self.open_lo else '['}{_num(self.lo)}, "
                f"{_num(self.hi)}{')' if self.open_hi else ']'}"
            )
        if self.auto:
            text += " or " + " or ".join(f"{_num(a)} (auto)" for a in self.auto)
        return text

    def contains(self, value: float) -> bool:
        """Whether ``value`` is finite and in range, or one of the automatic values."""
        if value in self.auto:
            return True
        if not math.isfinite(value):
            return False
        above = value > self.lo if self.open_lo else value >= self.lo
        below = value < self.hi if self.open_hi else value <= self.hi
        return above and below


def _num(v: float) -> str:
    if float(v).is_integer() and abs(v) >= 2**20 and math.log2(abs(v)).is_integer():
        return f"2**{int(math.log2(abs(v)))}" if v > 0 else f"-2**{int(math.log2(-v))}"
    return f"{v:g}" if isinstance(v, float) and not float(v).is_integer() else str(int(v))


def numeric_fields(obj: Any) -> list[str]:
    """Names of the int and float fields of dataclass ``obj`` (bools excluded)."""
    names = []
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, int | float) and not isinstance(v, bool):
            names.append(f.name)
    return names


def check_fields(obj: Any, table: Mapping[str, Range]) -> None:
    """ConfigError naming the first numeric field of ``obj`` outside its range (or not finite)."""
    for name in numeric_fields(obj):
        value = getattr(obj, name)
        rng = table.get(name)
        if rng is None:
            rng = Range(-INT_LIMIT, INT_LIMIT) if isinstance(value, int) else Range()
        if not rng.contains(value):
            if isinstance(value, float) and not math.isfinite(value):
                raise ConfigError(f"{name} must be finite and {rng.describe()}, got {value}")
            raise ConfigError(f"{name} must be {rng.describe()}, got {value!r}")
