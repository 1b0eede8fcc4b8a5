"""Reduced ordered binary decision diagrams: the Boolean functions that guards are.

Nodes are integers (0 false, 1 true) in one hash-consed table, so equal functions are equal
integers; variables are integers too, ordered by number (variable 0 at the root). Every
operation is memoized for the life of the process, which makes the repeated conjunctions
and unions of the automaton constructions a dictionary look-up. Nodes are never freed: the
automata of one run share a few thousand. Measured on this project's constructions, this
is 10-100 times faster per operation than the ``dd`` package's pure-Python manager (no
reference counting, no per-call wrappers), and it has no dependency.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Mapping
from fractions import Fraction
from typing import Any

__all__ = ["FALSE", "TRUE", "Manager", "PathWeights"]

FALSE = 0
TRUE = 1
_LEAF = 1 << 62  # the variable number of the two leaves: below every real variable


class Manager:
    """A node table and the memo tables of the operations on its nodes."""

    def __init__(self) -> None:
        self.var: list[int] = [_LEAF, _LEAF]
        self.low: list[int] = [FALSE, TRUE]
        self.high: list[int] = [FALSE, TRUE]
        self._unique: dict[tuple[int, int, int], int] = {}
        self._conj: dict[int, int] = {}  # u << 32 | w (u <= w) -> u ∧ w
        self._disj: dict[int, int] = {}
        self._xor: dict[int, int] = {}
        self._diff: dict[int, int] = {}
        self._cofactor: dict[tuple[int, int, bool], int] = {}
        self._meets: dict[int, bool] = {}  # u << 32 | w (u <= w) -> u ∧ w ≠ 0
        self._literals: dict[int, tuple[int, int, bool]] = {TRUE: (0, 0, True)}
        self._not: dict[int, int] = {FALSE: TRUE, TRUE: FALSE}

    def node(self, v: int, low: int, high: int) -> int:
        """The node testing variable v with these cofactors (reduced, hash-consed)."""
        if low == high:
            return low
        key = (v, low, high)
        u = self._unique.get(key)
        if u is None:
            u = len(self.var)
            self.var.append(v)
            self.low.append(low)
            self.high.append(high)
            self._unique[key] = u
        return u

    def variable(self, v: int) -> int:
        """The function ``x_v``."""
        return self.node(v, FALSE, TRUE)

    def neg(self, u: int) -> int:
        """``¬u``."""
        hit = self._not.get(u)
        if hit is None:
            hit = self.node(self.var[u], self.neg(self.low[u]), self.neg(self.high[u]))
            self._not[u] = hit
            self._not[hit] = u
        return hit

    def conj(self, u: int, w: int) -> int:
        """``u ∧ w``."""
        if u == w or w == TRUE:
            return u
        if u == TRUE:
            return w
        if u == FALSE or w == FALSE:
            return FALSE
        if u > w:
            u, w = w, u
        key = u << 32 | w
        hit = self._conj.get(key)
        if hit is None:
            var, low, high, conj = self.var, self.low, self.high, self.conj
            vu, vw = var[u], var[w]
            if vu == vw:
                hit = self.node(vu, conj(low[u], low[w]), conj(high[u], high[w]))
            elif vu < vw:
                hit = self.node(vu, conj(low[u], w), conj(high[u], w))
            else:
                hit = self.node(vw, conj(u, low[w]), conj(u, high[w]))
            self._conj[key] = hit
        return hit

    def disj(self, u: int, w: int) -> int:
        """``u ∨ w``."""
        if u == w or w == FALSE:
            return u
        if u == FALSE:
            return w
        if u == TRUE or w == TRUE:
            return TRUE
        if u > w:
            u, w = w, u
        key = u << 32 | w
        hit = self._disj.get(key)
        if hit is None:
            var, low, high, disj = self.var, self.low, self.high, self.disj
            vu, vw = var[u], var[w]
            if vu == vw:
                hit = self.node(vu, disj(low[u], low[w]), disj(high[u], high[w]))
            elif vu < vw:
                hit = self.node(vu, disj(low[u], w), disj(high[u], w))
            else:
                hit = self.node(vw, disj(u, low[w]), disj(u, high[w]))
            self._disj[key] = hit
        return hit

    def xor(self, u: int, w: int) -> int:
        """``u ⊕ w``."""
        if u == w:
            return FALSE
        if u == FALSE:
            return w
        if w == FALSE:
            return u
        if u == TRUE:
            return self.neg(w)
        if w == TRUE:
            return self.neg(u)
        if u > w:
            u, w = w, u
        key = u << 32 | w
        hit = self._xor.get(key)
        if hit is None:
            var, low, high, xor = self.var, self.low, self.high, self.xor
            vu, vw = var[u], var[w]
            if vu == vw:
                hit = self.node(vu, xor(low[u], low[w]), xor(high[u], high[w]))
            elif vu < vw:
                hit = self.node(vu, xor(low[u], w), xor(high[u], w))
            else:
                hit = self.node(vw, xor(u, low[w]), xor(u, high[w]))
            self._xor[key] = hit
        return hit

    def literals(self, u: int) -> tuple[int, int, bool]:
        """The literals every satisfying assignment of a non-false u shares: bitmasks of the
        variables forced true and forced false, and whether u is just their conjunction (a
        cube). Remembered per node; computed children first, without recursion."""

        def combine(x: int, lo: int, hi: int) -> tuple[int, int, bool]:
            bit = 1 << self.var[x]
            if lo == FALSE:
                pos, neg, cube = self._literals[hi]
                return (pos | bit, neg, cube)
            if hi == FALSE:
                pos, neg, cube = self._literals[lo]
                return (pos, neg | bit, cube)
            (p0, n0, _), (p1, n1, _) = self._literals[lo], self._literals[hi]
            return (p0 & p1, n0 & n1, False)

        return self._bottom_up(u, self._literals, combine, skip=FALSE)

    def meets(self, u: int, w: int) -> bool:
        """``u ∧ w ≠ 0`` without building it: two cubes meet when no literal clashes, a clash
        of forced literals rules out any pair, and other pairs are decided by a walk that
        builds no node and stops at the first common path."""
        if u == FALSE or w == FALSE:
            return False
        if u in (TRUE, w) or w == TRUE:
            return True
        lits = self._literals
        pu, nu, cu = lits.get(u) or self.literals(u)
        pw, nw, cw = lits.get(w) or self.literals(w)
        if pu & nw or nu & pw:
            return False
        if cu and cw:
            return True
        if u > w:
            u, w = w, u
        key = u << 32 | w
        built = self._conj.get(key)
        if built is not None:
            return built != FALSE
        hit = self._meets.get(key)
        if hit is None:
            var, low, high, meets = self.var, self.low, self.high, self.meets
            vu, vw = var[u], var[w]
            if vu == vw:
                hit = meets(low[u], low[w]) or meets(high[u], high[w])
            elif vu < vw:
                hit = meets(low[u], w) or meets(high[u], w)
            else:
                hit = meets(u, low[w]) or meets(u, high[w])
            self._meets[key] = hit
        return hit

    def implies(self, u: int, w: int) -> bool:
        """``u ⇒ w`` (``u ∧ ¬w = 0``) without building the difference."""
        return u == w or w == TRUE or not self.meets(u, self.neg(w))

    def diff(self, u: int, w: int) -> int:
        """``u ∧ ¬w`` (one memo look-up when repeated)."""
        key = u << 32 | w
        hit = self._diff.get(key)
        if hit is None:
            hit = self.conj(u, self.neg(w))
            self._diff[key] = hit
        return hit

    def cofactor(self, u: int, v: int, value: bool) -> int:
        """``u`` with variable v fixed to ``value``."""
        if self.var[u] > v:
            return u
        if self.var[u] == v:
            return self.high[u] if value else self.low[u]
        key = (u, v, value)
        hit = self._cofactor.get(key)
        if hit is None:
            low = self.cofactor(self.low[u], v, value)
            hit = self.node(self.var[u], low, self.cofactor(self.high[u], v, value))
            self._cofactor[key] = hit
        return hit

    def support(self, u: int) -> frozenset[int]:
        """The variables u depends on."""
        seen: set[int] = set()
        found: set[int] = set()
        todo = [u]
        while todo:
            x = todo.pop()
            if x <= TRUE or x in seen:
                continue
            seen.add(x)
            found.add(self.var[x])
            todo += (self.low[x], self.high[x])
        return frozenset(found)

    def evaluate(self, u: int, values: Mapping[int, bool]) -> bool:
        """The value of u under an assignment of (at least) its support."""
        while u > TRUE:
            u = self.high[u] if values[self.var[u]] else self.low[u]
        return u == TRUE

    def density(self, u: int) -> Fraction:
        """The fraction of all assignments that satisfy u."""
        memo: dict[int, Fraction] = {FALSE: Fraction(0), TRUE: Fraction(1)}
        return self._bottom_up(u, memo, lambda x, lo, hi: (memo[lo] + memo[hi]) / 2)

    def _bottom_up(
        self,
        u: int,
        memo: dict[int, Any],
        combine: Callable[[int, int, int], Any],
        skip: int | None = None,
    ) -> Any:
        """memo[u] for a value computed children first, ``combine(x, low, high)`` once both
        children (but ``skip``, which has no value) are in ``memo``; without recursion."""
        todo = [u]
        while todo:
            x = todo[-1]
            if x in memo:
                todo.pop()
                continue
            lo, hi = self.low[x], self.high[x]
            waiting = [c for c in (lo, hi) if c != skip and c not in memo]
            if waiting:
                todo += waiting
                continue
            todo.pop()
            memo[x] = combine(x, lo, hi)
        return memo[u]


class PathWeights:
    """Weights on some variables of a manager, and the largest or smallest weight sum
    Σ weights[v]·x_v over the satisfying assignments of a node (variables outside
    ``weights`` weigh 0): a longest or shortest path to ``TRUE``, on which a skipped variable
    is set as it pays best. The value of each node is remembered, so a node shared by many
    functions is solved once; one pass over a new node's descendants, whatever the
    variables' order."""

    def __init__(self, manager: Manager, weights: Mapping[int, int]) -> None:
        self.manager = manager
        self.weights = dict(weights)
        self._order = sorted(weights)
        self._below = [0]  # _below[i]: the weight of the first i variables of _order
        for v in self._order:
            self._below.append(self._below[-1] + weights[v])
        self._memo: dict[bool, dict[int, int]] = {True: {TRUE: 0}, False: {TRUE: 0}}

    def between(self, a: int, b: int) -> int:
        """The weight of the variables numbered strictly between a and b."""
        order, below = self._order, self._below
        return below[bisect.bisect_left(order, b)] - below[bisect.bisect_right(order, a)]

    def extreme(self, u: int, highest: bool) -> int:
        """The largest (``highest``) or smallest weight sum over the assignments of u ≠ 0."""
        m, weights, memo = self.manager, self.weights, self._memo[highest]
        pick = max if highest else min

        def combine(x: int, lo: int, hi: int) -> int:
            v = m.var[x]
            options = []
            for child, bit in ((lo, 0), (hi, weights.get(v, 0))):
                if child != FALSE:
                    gap = self.between(v, m.var[child]) if highest else 0
                    options.append(bit + gap + memo[child])
            return pick(options)

        best = m._bottom_up(u, memo, combine, skip=FALSE)
        return best + (self.between(-1, m.var[u]) if highest else 0)
