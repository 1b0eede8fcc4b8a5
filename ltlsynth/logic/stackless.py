"""Run a recursive algorithm without Python recursion: the call stack becomes a list.

A recursive function is written as a generator that, where it would call itself,
yields the generator of the sub-call and receives its result back:
``x = yield step(child)``. :func:`run` drives the generators with an explicit stack, so
the depth of the recursion is limited by memory, not by ``sys.getrecursionlimit()``,
while the order of evaluation (and of any memo writes) stays that of the recursion.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any, TypeVar

__all__ = ["Step", "run"]

T = TypeVar("T")
Step = Generator["Step[Any]", Any, T]
"""A suspended call: yields the sub-calls it needs, returns its result."""


def run(call: Step[T]) -> T:
    """The result of ``call``, running every sub-call it yields on an explicit stack."""
    stack: list[Step[Any]] = [call]
    value: Any = None
    while True:
        try:
            sub = stack[-1].send(value)
        except StopIteration as stop:
            stack.pop()
            if not stack:
                return stop.value
            value = stop.value
            continue
        stack.append(sub)
        value = None
