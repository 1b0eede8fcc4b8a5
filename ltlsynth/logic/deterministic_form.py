"""Extra rewrites that give the tableau a more deterministic formula (an alternative form).

``automata.translate`` builds the automata of this form beside the normal forms of
``logic.simplify`` and keeps the smallest LDBA; the rules are language equivalences, so
every candidate has the formula's language. On the NNF formula, bottom-up:

* ``F(c ∧ ψ)`` → ``¬c U (c ∧ ψ)`` for propositional c and F-closed ψ (ψ at a position
  implies ψ at every earlier one: ``F χ``, ``G F χ``, conjunctions and disjunctions of such).
  Proof: take the first c at or before the witness j of ``c ∧ ψ``; ψ holds there too.
  The tableau then commits at the first c instead of guessing which c.
* ``G p ∨ (p U x)`` → ``p W x`` (the definition of W).
* ``φ U (b ∨ G φ)`` → ``φ W b``: a witness ``G φ`` at j makes φ hold from 0 on, and
  ``φ W b`` holds with b at j or with ``G φ``.

With the first two, ``G(p0 -> X(G !p1 | F(p1 & F p2)))`` becomes
``G(!p0 | X(!p1 W (p1 & F p2)))``, whose tableau is a 4-state DBA (Spot's rewriting does the
same; the unrewritten form needs 24 LDBA states). Propositional formulas are compared by
the caller's ``equivalent`` (``automata.model.guards.equivalent_over`` compares their letter
sets, so exclusive propositions are taken into account).
"""

from __future__ import annotations

from collections.abc import Callable

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Const,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    chain,
    is_propositional,
    operands,
    postorder,
)
from ltlsynth.logic.nnf import to_nnf

__all__ = ["Equivalence", "deterministic_form"]


def _closed(f: Formula) -> bool:
    """Is f F-closed: does f at position j imply f at every i ≤ j?"""
    todo = [f]
    while todo:
        match todo.pop():
            case Const() | Finally() | Globally(arg=Finally()):
                pass
            case And(left=a, right=b) | Or(left=a, right=b):
                todo += [b, a]
            case _:
                return False
    return True


def _operands(f: Formula) -> list[Formula] | tuple[Formula, ...]:
    """The formulas ``_Rewriter.step`` rewrites first: a disjunction's whole chain of
    operands, the children of any other temporal or & node."""
    if isinstance(f, Or):
        return operands(Or, f)
    if isinstance(f, _REWRITTEN):
        return f.children
    return ()


_REWRITTEN = (Next, Globally, Finally, Until, And, WeakUntil, Release, StrongRelease)


Equivalence = Callable[[Formula, Formula], bool]
"""Are two propositional formulas equivalent (under the caller's assumptions)?"""


class _Rewriter:
    def __init__(self, equivalent: Equivalence) -> None:
        self.equivalent = equivalent
        self.memo: dict[Formula, Formula] = {}

    def same(self, a: Formula, b: Formula) -> bool:
        """The same formula, or equivalent propositional ones."""
        if a is b:
            return True
        return is_propositional(a) and is_propositional(b) and self.equivalent(a, b)

    def go(self, f: Formula) -> Formula:
        """``f`` rewritten, its operands first (children before parents, no recursion)."""
        memo = self.memo
        done = memo.get(f)
        if done is None:
            for node in postorder(f, lambda n: () if n in memo else _operands(n)):
                if node not in memo:
                    memo[node] = self.step(node)
            done = memo[f]
        return done

    def step(self, f: Formula) -> Formula:
        """One node, its ``_operands`` already rewritten (in ``memo``)."""
        go = self.memo.__getitem__
        match f:
            case Const() | Atom() | Not():
                return f
            case Next(arg=a):
                return Next(go(a))
            case Globally(arg=a):
                return Globally(go(a))
            case Finally(arg=a):
                a = go(a)
                conj = operands(And, a)
                props = [c for c in conj if is_propositional(c)]
                rest = [c for c in conj if not is_propositional(c)]
                if props and rest and all(_closed(r) for r in rest):
                    return Until(to_nnf(Not(chain(And, props, TRUE)), fold_constants=True), a)
                return Finally(a)
            case Until(left=a, right=b):
                a, b = go(a), go(b)
                disj = operands(Or, b)
                for i, d in enumerate(disj):
                    if isinstance(d, Globally) and self.same(d.arg, a):
                        return WeakUntil(a, chain(Or, disj[:i] + disj[i + 1 :], FALSE))
                return Until(a, b)
            case Or(left=a, right=b):
                disj = [go(d) for d in operands(Or, f)]
                return chain(Or, self.merge_weak(disj), FALSE)
            case And(left=a, right=b):
                return And(go(a), go(b))
            case WeakUntil(left=a, right=b):
                return WeakUntil(go(a), go(b))
            case Release(left=a, right=b):
                return Release(go(a), go(b))
            case StrongRelease(left=a, right=b):
                return StrongRelease(go(a), go(b))
        return f

    def merge_weak(self, disj: list[Formula]) -> list[Formula]:
        """``G p ∨ (p U x)`` → ``p W x`` among the disjuncts."""
        out = list(disj)
        changed = True
        while changed:
            changed = False
            for i, g in enumerate(out):
                if not isinstance(g, Globally):
                    continue
                for j, u in enumerate(out):
                    if isinstance(u, Until) and self.same(g.arg, u.left):
                        merged = WeakUntil(u.left, u.right)
                        out = [d for k, d in enumerate(out) if k not in (i, j)] + [merged]
                        changed = True
                        break
                if changed:
                    break
        return out


def deterministic_form(formula: Formula, equivalent: Equivalence) -> Formula:
    """``formula`` (in NNF) after the rewrites of the module docstring, with ``equivalent``
    deciding propositional equivalence; the same object when none applies."""
    return _Rewriter(equivalent).go(formula)
