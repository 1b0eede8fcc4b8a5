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
import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from fractions import Fraction
from typing import Any, TypeVar

__all__ = ["FALSE", "TRUE", "Manager", "PathWeights", "bits"]

FALSE = 0
TRUE = 1
_LEAF = 1 << 62  # the variable number of the two leaves: below every real variable
_R = TypeVar("_R")  # what a binary operation builds: a node, or a pair of nodes (``claims``)
_FEW_PAIRS = 64  # ``meeting`` tests this many pairs one by one rather than split further


def bits(mask: int) -> Iterator[int]:
    """The positions of the set bits of ``mask``, ascending (bitsets of states, variables
    and propositions: a cube tests few of many)."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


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
        self._claims: dict[int, tuple[int, int]] = {}  # u << 32 | w -> (u ∧ ¬w, u ∨ w)
        self._cofactor: dict[tuple[int, int, bool], int] = {}
        self._meets: dict[int, bool] = {}  # u << 32 | w (u <= w) -> u ∧ w ≠ 0
        self._literals: dict[int, tuple[int, int, bool]] = {TRUE: (0, 0, True)}
        self._not: dict[int, int] = {FALSE: TRUE, TRUE: FALSE}
        self._density: dict[int, Fraction] = {FALSE: Fraction(0), TRUE: Fraction(1)}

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
        """``¬u`` (children first on an explicit stack: no recursion limit on the depth)."""
        memo = self._not
        hit = memo.get(u)
        if hit is not None:
            return hit
        var, low, high = self.var, self.low, self.high
        todo = [u]
        while todo:
            x = todo[-1]
            if x in memo:
                todo.pop()
                continue
            lo, hi = low[x], high[x]
            waiting = [c for c in (hi, lo) if c not in memo]
            if waiting:
                todo += waiting
                continue
            todo.pop()
            y = self.node(var[x], memo[lo], memo[hi])
            memo[x] = y
            memo[y] = x
        return memo[u]

    def conj(self, u: int, w: int) -> int:
        """``u ∧ w`` (the cases of ``_conj_known`` inline: this is the hot path)."""
        if u == w or w == TRUE:
            return u
        if u == TRUE:
            return w
        if u == FALSE or w == FALSE:
            return FALSE
        hit = self._conj.get(u << 32 | w if u < w else w << 32 | u)
        return hit if hit is not None else self._apply(u, w, self._conj_known, self._conj)

    def _conj_known(self, u: int, w: int) -> int | None:
        """``u ∧ w`` when a terminal case or the memo gives it at once, else None."""
        if u == w or w == TRUE:
            return u
        if u == TRUE:
            return w
        if u == FALSE or w == FALSE:
            return FALSE
        return self._conj.get(u << 32 | w if u < w else w << 32 | u)

    def disj(self, u: int, w: int) -> int:
        """``u ∨ w`` (the cases of ``_disj_known`` inline: this is the hot path)."""
        if u == w or w == FALSE:
            return u
        if u == FALSE:
            return w
        if u == TRUE or w == TRUE:
            return TRUE
        hit = self._disj.get(u << 32 | w if u < w else w << 32 | u)
        return hit if hit is not None else self._apply(u, w, self._disj_known, self._disj)

    def disj_all(self, nodes: Iterable[int]) -> int:
        """The union of the nodes (``_deepest_first``)."""
        return self._deepest_first(self.disj, FALSE, nodes)

    def conj_all(self, nodes: Iterable[int]) -> int:
        """The intersection of the nodes (``_deepest_first``)."""
        return self._deepest_first(self.conj, TRUE, nodes)

    def _deepest_first(self, op: Callable[[int, int], int], acc: int, nodes: Iterable[int]) -> int:
        """``op`` over the nodes from ``acc``, the deepest-rooted first: each step then meets
        the accumulated function only above its own root (``p0 | … | p2999`` nested to the
        left, pairwise, walks what it has built at every step: 4.5M nodes where this makes
        3,000)."""
        for u in sorted(nodes, key=self.var.__getitem__, reverse=True):
            acc = op(acc, u)
        return acc

    def _disj_known(self, u: int, w: int) -> int | None:
        """``u ∨ w`` when a terminal case or the memo gives it at once, else None."""
        if u == w or w == FALSE:
            return u
        if u == FALSE:
            return w
        if u == TRUE or w == TRUE:
            return TRUE
        return self._disj.get(u << 32 | w if u < w else w << 32 | u)

    def claims(self, nodes: Sequence[int]) -> list[int]:
        """Each node less the union of the nodes before it: the letters on which it is the
        first of the list to hold (moves in order of preference). The difference and the
        growing union come from one walk per node (the little brothers of the 1,000-term
        U chain: 1,000 targets a state, in one chain)."""
        claimed = []
        letters = FALSE
        for u in nodes:
            hit = self._claim_known(u, letters)
            if hit is None:
                hit = self._apply(u, letters, self._claim_known, self._claims, False, self._pair)
            first, letters = hit
            claimed.append(first)
        return claimed

    def _claim_known(self, u: int, w: int) -> tuple[int, int] | None:
        """``(u ∧ ¬w, u ∨ w)`` when a terminal case or the memo gives it at once, else None."""
        if w == FALSE:
            return u, u
        if u in (FALSE, w):
            return FALSE, w
        if w == TRUE:
            return FALSE, TRUE
        if u == TRUE:
            return self.neg(w), TRUE
        return self._claims.get(u << 32 | w)

    def _pair(self, v: int, low: tuple[int, int], high: tuple[int, int]) -> tuple[int, int]:
        """The nodes testing v for each of two results at once (``claims``)."""
        return self.node(v, low[0], high[0]), self.node(v, low[1], high[1])

    def _apply(
        self,
        u: int,
        w: int,
        known: Callable[[int, int], _R | None],
        memo: dict[int, _R],
        commutative: bool = True,
        join: Callable[[int, _R, _R], _R] | None = None,
    ) -> _R:
        """A binary operation by Shannon expansion on an explicit stack (a BDD over 1,000
        propositions is deeper than Python's recursion limit); ``known`` gives the terminal
        cases and memo hits, ``memo`` (keyed ``u << 32 | w``, u ≤ w when ``commutative``) is
        filled, ``join`` (default ``node``) builds a result from its variable and cofactor
        results. A pair whose two cofactor pairs are known is joined at once, and only the
        unknown cofactor pairs are pushed (the chains of the U chain's little brothers:
        one of each two is a leaf or a memo hit)."""
        join = join or self.node
        var, low, high = self.var, self.low, self.high
        # (a, b, v, low result, high result): a pair to expand (v < 0) or to join, where
        # a result still None is waiting on ``done``
        todo: list[tuple[int, int, int, _R | None, _R | None]] = [(u, w, -1, None, None)]
        done: list[_R] = []
        while todo:
            a, b, v, lo, hi = todo.pop()
            if v < 0:
                if commutative and a > b:
                    a, b = b, a
                va, vb = var[a], var[b]
                if va == vb:
                    v, la, lb, ha, hb = va, low[a], low[b], high[a], high[b]
                elif va < vb:
                    v, la, lb, ha, hb = va, low[a], b, high[a], b
                else:
                    v, la, lb, ha, hb = vb, a, low[b], a, high[b]
                lo, hi = known(la, lb), known(ha, hb)
                if lo is None or hi is None:
                    todo.append((a, b, v, lo, hi))
                    if hi is None:
                        todo.append((ha, hb, -1, None, None))
                    if lo is None:
                        todo.append((la, lb, -1, None, None))
                    continue
            else:
                if hi is None:
                    hi = done.pop()
                if lo is None:
                    lo = done.pop()
            r = join(v, lo, hi)
            memo[a << 32 | b] = r
            done.append(r)
        return done[0]

    def xor(self, u: int, w: int) -> int:
        """``u ⊕ w``."""
        hit = self._xor_known(u, w)
        return hit if hit is not None else self._apply(u, w, self._xor_known, self._xor)

    def _xor_known(self, u: int, w: int) -> int | None:
        """``u ⊕ w`` when a terminal case or the memo gives it at once, else None."""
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
        return self._xor.get(u << 32 | w if u < w else w << 32 | u)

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

        return self.bottom_up(u, self._literals, combine, skip=FALSE)

    def cube(self, u: int) -> tuple[int, int] | None:
        """u as one conjunction of literals, read on its one path from the root: bitmasks of
        the variables it forces true and false; None when u is not a cube (or is
        false). Nothing is remembered, so a guard printed once costs one walk of its path,
        where ``literals`` would fill its memo for every node (the 1,000-term U chain's
        printed guards are 500,000 nodes)."""
        var, low, high = self.var, self.low, self.high
        pos = neg = 0
        while u > TRUE:
            lo, hi = low[u], high[u]
            if lo == FALSE:
                pos |= 1 << var[u]
                u = hi
            elif hi == FALSE:
                neg |= 1 << var[u]
                u = lo
            else:
                return None
        return (pos, neg) if u == TRUE else None

    def meets(self, u: int, w: int) -> bool:
        """``u ∧ w ≠ 0`` without building it: two cubes meet when no literal clashes, a clash
        of forced literals rules out any pair, and other pairs are decided by a walk that
        builds no node and stops at the first common path. The walk keeps its own stack:
        a BDD over 1,000 propositions is deeper than Python's recursion limit."""
        hit = self._meets_known(u, w)
        if hit is not None:
            return hit
        memo = self._meets
        stack = [(min(u, w) << 32 | max(u, w), iter(self._meets_pairs(u, w)))]
        while stack:
            key, pending = stack[-1]
            for a, b in pending:
                hit = self._meets_known(a, b)
                if hit is None:
                    stack.append((min(a, b) << 32 | max(a, b), iter(self._meets_pairs(a, b))))
                    break
                if hit:
                    for k, _ in stack:  # a common path runs through every pair on the stack
                        memo[k] = True
                    return True
            else:
                memo[key] = False
                stack.pop()
        return False

    def meeting(self, xs: Sequence[int], ys: Sequence[int]) -> set[tuple[int, int]]:
        """The index pairs (i, j) with ``xs[i] ∧ ys[j] ≠ 0``. Both lists are split on their
        top variable together until few pairs are left, which are tested by their forced
        literals (a clash rules a pair out, two cubes without one meet) and else by
        ``meets``. Two deterministic states of the arbiter ``G(r0 -> F g0) & … & G(r5 -> F
        g5)`` with mutual exclusion have 64 moves each and some 100 pairs that meet, where a
        test of every pair asks 4,096. A sub-problem met twice (the same functions under
        two paths) is solved once."""
        var, low, high = self.var, self.low, self.high
        known, literals = self._literals, self.literals
        found: set[tuple[int, int]] = set()
        seen: set[tuple[tuple[tuple[int, int], ...], tuple[tuple[int, int], ...]]] = set()
        start = (
            tuple((i, u) for i, u in enumerate(xs) if u != FALSE),
            tuple((j, w) for j, w in enumerate(ys) if w != FALSE),
        )
        todo = [start]
        while todo:
            key = todo.pop()
            left, right = key
            if not left or not right or key in seen:
                continue
            seen.add(key)
            if len(left) * len(right) <= _FEW_PAIRS:
                lits = [(j, w, known.get(w) or literals(w)) for j, w in right]
                for i, u in left:
                    pu, nu, cu = known.get(u) or literals(u)
                    for j, w, (pw, nw, cw) in lits:
                        if not (pu & nw or nu & pw) and ((cu and cw) or self.meets(u, w)):
                            found.add((i, j))
                continue
            v = min(var[u] for _, u in itertools.chain(left, right))
            if v == _LEAF:  # all true
                found.update((i, j) for i, _ in left for j, _ in right)
                continue
            for side in (low, high):
                todo.append(
                    (
                        tuple((i, u2) for i, u in left if (u2 := side[u] if var[u] == v else u)),
                        tuple((j, w2) for j, w in right if (w2 := side[w] if var[w] == v else w)),
                    )
                )
        return found

    def partition(self, start: int, nodes: Sequence[int]) -> dict[int, int]:
        """The assignments of ``start`` split by which of ``nodes`` they satisfy: a bitset
        of node positions -> the function of the assignments satisfying exactly those
        (empty parts left out). One Shannon expansion of all the functions together,
        children first on an explicit stack; a sub-problem met under two paths (the same
        cofactors) is solved once. Splitting part by part, one function after another,
        asked a conjunction of every part with every function: 9.6 million on a Master
        LDBA of 172 states."""
        var, low, high = self.var, self.low, self.high
        Key = tuple[int, tuple[tuple[int, int], ...]]  # start, its live (index, function)s
        solved: dict[Key, dict[int, int]] = {}
        # a key's two cofactor keys (None: no assignment there) and their forced bitsets
        plans: dict[Key, tuple[int, tuple[Key | None, int], tuple[Key | None, int]]] = {}

        def cofactor(key: Key, v: int, side: list[int]) -> tuple[Key | None, int]:
            s, items = key
            s2 = side[s] if var[s] == v else s
            if s2 == FALSE:
                return None, 0
            forced, live = 0, []
            for i, u in items:
                u2 = side[u] if var[u] == v else u
                if u2 == TRUE:
                    forced |= 1 << i
                elif u2 != FALSE:
                    live.append((i, u2))
            return (s2, tuple(live)), forced

        if start == FALSE:
            return {}
        root: Key = (start, tuple((i, u) for i, u in enumerate(nodes) if u > TRUE))
        forced_root = sum(1 << i for i, u in enumerate(nodes) if u == TRUE)
        todo = [root]
        while todo:
            key = todo[-1]
            if key in solved:
                todo.pop()
                continue
            s, items = key
            if not items:
                solved[key] = {0: s}
                todo.pop()
                continue
            plan = plans.get(key)
            if plan is None:
                v = min(var[s], *(var[u] for _, u in items))
                plan = plans[key] = (v, cofactor(key, v, low), cofactor(key, v, high))
                waiting = [k for k, _ in plan[1:] if k is not None and k not in solved]
                if waiting:
                    todo += waiting
                    continue
            todo.pop()
            v, (lo_key, lo_forced), (hi_key, hi_forced) = plan
            halves: dict[int, list[int]] = {}
            for child, forced, at in ((lo_key, lo_forced, 0), (hi_key, hi_forced, 1)):
                if child is not None:
                    for mask, u in solved[child].items():
                        halves.setdefault(mask | forced, [FALSE, FALSE])[at] = u
            solved[key] = {m: self.node(v, lo, hi) for m, (lo, hi) in halves.items()}
            del plans[key]
        return {mask | forced_root: u for mask, u in solved[root].items()}

    def _meets_known(self, u: int, w: int) -> bool | None:
        """Whether u and w meet when a test or a memo says it at once, else None."""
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
        key = min(u, w) << 32 | max(u, w)
        built = self._conj.get(key)
        if built is not None:
            return built != FALSE
        return self._meets.get(key)

    def _meets_pairs(self, u: int, w: int) -> tuple[tuple[int, int], tuple[int, int]]:
        """The two pairs of cofactors that u ∧ w ≠ 0 is the disjunction of (low first)."""
        if u > w:
            u, w = w, u
        var, low, high = self.var, self.low, self.high
        vu, vw = var[u], var[w]
        if vu == vw:
            return (low[u], low[w]), (high[u], high[w])
        if vu < vw:
            return (low[u], w), (high[u], w)
        return (u, low[w]), (u, high[w])

    def implies(self, u: int, w: int) -> bool:
        """``u ⇒ w`` (``u ∧ ¬w = 0``) without building the difference."""
        return u == w or w == TRUE or not self.meets(u, self.neg(w))

    def diff(self, u: int, w: int) -> int:
        """``u ∧ ¬w``, by its own Shannon expansion: ``¬w`` is never built (the little
        brothers of the 1,000-term U chain take 500,000 differences of deep unions)."""
        hit = self._diff_known(u, w)
        return hit if hit is not None else self._apply(u, w, self._diff_known, self._diff, False)

    def _diff_known(self, u: int, w: int) -> int | None:
        """``u ∧ ¬w`` when a terminal case or the memo gives it at once, else None."""
        if u in (FALSE, w) or w == TRUE:
            return FALSE
        if w == FALSE:
            return u
        if u == TRUE:
            return self.neg(w)
        return self._diff.get(u << 32 | w)

    def cofactor(self, u: int, v: int, value: bool) -> int:
        """``u`` with variable v fixed to ``value`` (children first on an explicit stack)."""
        var, low, high, memo = self.var, self.low, self.high, self._cofactor

        def known(x: int) -> int | None:
            if var[x] > v:
                return x
            if var[x] == v:
                return high[x] if value else low[x]
            return memo.get((x, v, value))

        hit = known(u)
        if hit is not None:
            return hit
        todo = [u]
        while todo:
            x = todo[-1]
            if known(x) is not None:
                todo.pop()
                continue
            waiting = [c for c in (high[x], low[x]) if known(c) is None]
            if waiting:
                todo += waiting
                continue
            todo.pop()
            lo, hi = known(low[x]), known(high[x])
            assert lo is not None and hi is not None
            memo[x, v, value] = self.node(var[x], lo, hi)
        return memo[u, v, value]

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
        """The fraction of all assignments that satisfy u (exact, remembered per node): a
        cheap necessary condition for ``implies``, u ⇒ w only if density(u) ≤ density(w)."""
        memo = self._density
        hit = memo.get(u)
        if hit is not None:
            return hit
        return self.bottom_up(u, memo, lambda x, lo, hi: (memo[lo] + memo[hi]) / 2)

    def bottom_up(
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
        hit = memo.get(u)
        if hit is not None and not highest:
            return hit
        cube = None if highest else m.cube(u)
        if cube is not None:  # its one path: the positive literals set, the rest 0
            return sum(weights.get(v, 0) for v in bits(cube[0]))

        def combine(x: int, lo: int, hi: int) -> int:
            v = m.var[x]
            options = []
            for child, bit in ((lo, 0), (hi, weights.get(v, 0))):
                if child != FALSE:
                    options.append(bit + self.between(v, m.var[child]) + memo[child])
            return max(options)

        def lowest(x: int, lo: int, hi: int) -> int:  # skipped variables are set to 0
            if lo == FALSE:
                return weights.get(m.var[x], 0) + memo[hi]
            if hi == FALSE:
                return memo[lo]
            return min(memo[lo], weights.get(m.var[x], 0) + memo[hi])

        best = m.bottom_up(u, memo, combine if highest else lowest, skip=FALSE)
        return best + (self.between(-1, m.var[u]) if highest else 0)
