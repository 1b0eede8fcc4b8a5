"""A rewrite system of standard LTL equivalences; every rule preserves the language exactly.

Rules are small named functions registered per node type in :data:`RULES`; each states
its equivalence in its docstring and is tested against the lasso semantics. They are
applied bottom-up, each node rewritten to a fixpoint once its children are simplified.
Every rule makes the formula smaller, except ``F X a = X F a`` and ``G X a = X G a``,
which move X towards the root where no rule moves it back, so rewriting terminates.
Equivalences that hold both ways are applied in the direction that leaves fewer
eventualities for the tableau (as Spot does): ``F a | F b`` becomes ``F(a | b)``,
``G a & G b`` becomes ``G(a & b)``, ``X a & X b`` becomes ``X(a & b)``. Some rules use
:func:`implies`, a sound syntactic implication check (``a & b = a`` where ``a ⇒ b``).

Rules never introduce a negation above a non-atom or an ``xor -> <->``, so the result
of a formula in negation normal form is again in NNF; :func:`normalize` is the entry
point for the automata layer.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from contextvars import ContextVar

from ltlsynth.logic.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Binary,
    Const,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Unary,
    Until,
    WeakUntil,
    Xor,
    operands,
    postorder,
)
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.stackless import Step, run

__all__ = ["ALTERNATIVE", "RULES", "Rule", "implies", "normalize", "simplify"]

Rule = Callable[[Formula], "Formula | None"]
"""A rewrite rule: the equivalent, simpler formula, or ``None`` where it does not apply."""

RULES: dict[type, list[Rule]] = {}
"""The rules of each node type, in the order they are tried."""

_MAX_REWRITES = 64  # per node; every rule shrinks the formula, this only guards the loop


def _rule(*types: type) -> Callable[[Rule], Rule]:
    def register(fn: Rule) -> Rule:
        for t in types:
            RULES.setdefault(t, []).append(fn)
        return fn

    return register


def simplify(formula: Formula) -> Formula:
    """An equivalent formula rewritten with every rule of :data:`RULES` to a fixpoint."""
    token = _MASKS.set(_AtomMasks())  # shared by every implies() of this simplification
    try:
        return _simplify(formula)
    finally:
        _MASKS.reset(token)


def _simplify(formula: Formula) -> Formula:
    """Each node bottom-up, rewritten once its children are (the work of ``simplify``)."""
    nodes = list(formula.subformulas())
    interior = _chain_interior(formula, nodes)
    done: dict[Formula, Formula] = {}
    for node in nodes:
        if isinstance(node, Unary):
            done[node] = _make(type(node), done[node.arg])
        elif node in interior:  # rewritten with its whole chain, once, at the chain's top
            done[node] = type(node)(done[node.left], done[node.right])
        elif isinstance(node, Binary):
            done[node] = _make(type(node), done[node.left], done[node.right])
        else:
            done[node] = node
    return done[formula]


def _chain_interior(formula: Formula, nodes: list[Formula]) -> set[Formula]:
    """The & / | nodes that occur only as operands of the same operator (inside a chain).

    Rewriting a chain of n operands at each of its n nodes would cost O(n²) or worse;
    the chain rules see the whole chain from its top node anyway.
    """
    inside: set[Formula] = set()
    elsewhere: set[Formula] = {formula}
    for node in nodes:
        for child in node.children:
            if type(child) is type(node) and type(child) in (And, Or):
                inside.add(child)
            else:
                elsewhere.add(child)
    return inside - elsewhere


def normalize(formula: Formula, *, skip: Iterable[str] = ()) -> Formula:
    """The simplified negation normal form the tableau starts from: ``simplify(to_nnf(f))``.

    It holds only ``true false``, atoms, negated atoms, ``& | X F G U R W M``. ``skip`` names
    rules not to use (the translator tries a second normal form without ``ALTERNATIVE``).
    """
    token = _SKIPPED.set(frozenset(skip))
    try:
        return simplify(to_nnf(formula))
    finally:
        _SKIPPED.reset(token)


ALTERNATIVE = ("finally_persistent",)
"""Rules that help the tableau on some formulas and hurt it on others (``F(a | X G b)`` is
smaller than ``F a | F G b``, but not inside ``G F``): ``translate`` tries both forms."""

_SKIPPED: ContextVar[frozenset[str]] = ContextVar("skipped_rules", default=frozenset())


def _make(cls: type, *args: Formula) -> Formula:
    """Build ``cls(*args)`` from simplified operands and rewrite it to a fixpoint."""
    return _rewrite(cls(*args))


def _rewrite(node: Formula) -> Formula:
    skipped = _SKIPPED.get()
    for _ in range(_MAX_REWRITES):
        for rule in RULES.get(type(node), ()):
            if skipped and rule.__name__ in skipped:
                continue
            out = rule(node)
            if out is not None and out is not node:
                node = out
                break
        else:
            return node
    return node


def _is_eventual_suffix(f: Formula) -> bool:
    """``F f = f`` syntactically: ``F a``, or ``G F a`` (true on a word iff on every suffix)."""
    return isinstance(f, Finally) or (isinstance(f, Globally) and isinstance(f.arg, Finally))


def _is_universal_suffix(f: Formula) -> bool:
    """``G f = f`` syntactically: ``G a``, or ``F G a``."""
    return isinstance(f, Globally) or (isinstance(f, Finally) and isinstance(f.arg, Globally))


def _is_suffix_invariant(f: Formula) -> bool:
    """``G F a`` or ``F G a``: true on a word iff true on each of its suffixes (``X f = f``)."""
    return (isinstance(f, Globally) and isinstance(f.arg, Finally)) or (
        isinstance(f, Finally) and isinstance(f.arg, Globally)
    )


def _pull_next_out(f: Formula, cls: type) -> Formula | None:
    """``cls X…X a`` (k times X) to ``X…X cls a``, peeling every X at once (no recursion)."""
    inner, k = f.arg, 0
    while isinstance(inner, Next):
        inner, k = inner.arg, k + 1
    if k == 0:
        return None
    out = _make(cls, inner)
    for _ in range(k):
        out = _make(Next, out)
    return out


_IMPLY_DEPTH = 12  # how deep implies() looks; beyond it answers "not known" (False)
_IMPLY_CHAIN = 48  # longest & / | chain whose parts are compared pairwise with implies()


class _AtomMasks:
    """The atoms below each node as a bit mask (bit i: the i-th proposition met), cached.

    Masks of a chain of n distinct atoms take n²/16 bytes, where frozensets on every node
    would take some 40 n² bytes; ``implies`` only asks whether two of them intersect.
    """

    def __init__(self) -> None:
        self.bits: dict[str, int] = {}
        self.masks: dict[Formula, int] = {}

    def __call__(self, f: Formula) -> int:
        """The mask of the atoms of ``f`` (0: none)."""
        masks = self.masks
        mask = masks.get(f)
        if mask is not None:
            return mask
        for node in postorder(f, lambda n: () if n in masks else n.children):
            if node in masks:
                continue
            mask = 0
            if isinstance(node, Atom):
                mask = 1 << self.bits.setdefault(node.name, len(self.bits))
            for child in node.children:
                mask |= masks[child]
            masks[node] = mask
        return masks[f]


_MASKS: ContextVar[_AtomMasks | None] = ContextVar("atom_masks", default=None)


def _is_literal(f: Formula) -> bool:
    """An atom, a negated atom or a constant (distinct literals never imply each other)."""
    return isinstance(f, (Atom, Const)) or (isinstance(f, Not) and isinstance(f.arg, Atom))


def implies(x: Formula, y: Formula) -> bool:
    """Syntactic implication: True only if every word satisfying ``x`` satisfies ``y``.

    Sound but incomplete (False means "not shown"), after Somenzi and Bloem's rules:
    structural on & | and monotone through X F G U R W M, plus ``G a ⇒ a``, ``a ⇒ F a``,
    ``a U b ⇒ a | b``, ``a R b ⇒ b``, ``a & b ⇒ a R b``, ``G b ⇒ a R b``.
    """
    return _implies(x, y, 0, {}, _MASKS.get() or _AtomMasks())


def _implies(x: Formula, y: Formula, depth: int, memo: dict, atoms: _AtomMasks) -> bool:
    # recursion at most _IMPLY_DEPTH deep, whatever the depth of x and y
    if x is y or y is TRUE or x is FALSE:
        return True
    if depth >= _IMPLY_DEPTH or (_is_literal(x) and _is_literal(y)):
        return False
    ax, ay = atoms(x), atoms(y)
    if ax and ay and not (ax & ay):  # no shared atom: only inner constants could help
        return False
    key = (x, y)
    if key in memo:
        return memo[key]
    memo[key] = False  # while computing: never assume what is being shown

    def imp(p: Formula, q: Formula) -> bool:
        return _implies(p, q, depth + 1, memo, atoms)

    tx, ty = type(x), type(y)
    result = (
        # structure: (p | q) ⇒ y iff both do; x ⇒ (p & q) iff it implies both
        (tx is Or and imp(x.left, y) and imp(x.right, y))
        or (ty is And and imp(x, y.left) and imp(x, y.right))
        or (ty is Or and (imp(x, y.left) or imp(x, y.right)))
        or (tx is And and (imp(x.left, y) or imp(x.right, y)))
        # the right side weakens: p ⇒ F p, p ⇒ p U q ... (the goal already holds)
        or (ty in (Until, WeakUntil) and imp(x, y.right))
        or (ty is Finally and imp(x, y.arg))
        or (ty is WeakUntil and tx is Globally and imp(x.arg, y.left))
        or (ty in (Release, StrongRelease) and imp(x, y.left) and imp(x, y.right))
        or (ty is Release and tx is Globally and imp(x.arg, y.right))
        # the left side strengthens: G p ⇒ p, p U q ⇒ p | q, p R q ⇒ q
        or (tx is Globally and imp(x.arg, y))
        or (tx in (Until, WeakUntil) and imp(x.left, y) and imp(x.right, y))
        or (tx in (Release, StrongRelease) and imp(x.right, y))
        # monotone operators: same operator, operands implying each other
        or (tx is ty and tx in (Next, Finally, Globally) and imp(x.arg, y.arg))
        or (
            tx is ty
            and tx in (Until, Release, WeakUntil, StrongRelease)
            and imp(x.left, y.left)
            and imp(x.right, y.right)
        )
        or (tx is Until and ty is WeakUntil and imp(x.left, y.left) and imp(x.right, y.right))
        or (tx is StrongRelease and ty is Release and imp(x.left, y.left) and imp(x.right, y.right))
    )
    memo[key] = result
    return result


# --- negation (only met before NNF) -----------------------------------------------------


@_rule(Not)
def not_constant(f: Formula) -> Formula | None:
    """!true = false,  !false = true."""
    if isinstance(f.arg, Const):
        return FALSE if f.arg.value else TRUE
    return None


@_rule(Not)
def double_negation(f: Formula) -> Formula | None:
    """!!a = a."""
    return f.arg.arg if isinstance(f.arg, Not) else None


# --- next ---------------------------------------------------------------------------------


@_rule(Next)
def next_constant(f: Formula) -> Formula | None:
    """X true = true,  X false = false."""
    return f.arg if isinstance(f.arg, Const) else None


@_rule(Next)
def next_suffix_invariant(f: Formula) -> Formula | None:
    """X F G a = F G a,  X G F a = G F a (both hold on a word iff on its suffixes)."""
    return f.arg if _is_suffix_invariant(f.arg) else None


# --- eventually -----------------------------------------------------------------------------


@_rule(Finally)
def finally_constant(f: Formula) -> Formula | None:
    """F true = true,  F false = false."""
    return f.arg if isinstance(f.arg, Const) else None


@_rule(Finally)
def finally_idempotent(f: Formula) -> Formula | None:
    """F F a = F a (and F G F a = G F a: G F a is already eventual)."""
    return f.arg if _is_eventual_suffix(f.arg) else None


@_rule(Finally)
def finally_globally_finally(f: Formula) -> Formula | None:
    """F G F a = G F a (absorption)."""
    match f.arg:
        case Globally(Finally() as inner):
            return _make(Globally, inner)
    return None


@_rule(Finally)
def finally_until(f: Formula) -> Formula | None:
    """F (a U b) = F b."""
    if not isinstance(f.arg, Until):
        return None
    goal = f.arg.right
    while isinstance(goal, Until):  # F (a U (b U c)) = F (b U c) = F c, without recursion
        goal = goal.right
    return _make(Finally, goal)


@_rule(Finally)
def finally_strong_release(f: Formula) -> Formula | None:
    """F (a M b) = F (a & b)."""
    match f.arg:
        case StrongRelease(a, b):
            return _make(Finally, _make(And, a, b))
    return None


@_rule(Finally)
def finally_next(f: Formula) -> Formula | None:
    """F X a = X F a (moves X outward, where it merges with other X)."""
    return _pull_next_out(f, Finally)


@_rule(Finally)
def finally_absorbs_inner(f: Formula) -> Formula | None:
    """F (F a | b) = F (a | b)  (F distributes over |, and F F a = F a)."""
    if not isinstance(f.arg, Or):
        return None
    parts = operands(Or, f.arg)
    if not any(isinstance(p, Finally) for p in parts):
        return None
    return _make(Finally, _make_chain(Or, [p.arg if isinstance(p, Finally) else p for p in parts]))


# --- always -------------------------------------------------------------------------------------


@_rule(Globally)
def globally_constant(f: Formula) -> Formula | None:
    """G true = true,  G false = false."""
    return f.arg if isinstance(f.arg, Const) else None


@_rule(Globally)
def globally_idempotent(f: Formula) -> Formula | None:
    """G G a = G a (and G F G a = F G a: F G a is already universal)."""
    return f.arg if _is_universal_suffix(f.arg) else None


@_rule(Globally)
def globally_finally_globally(f: Formula) -> Formula | None:
    """G F G a = F G a (absorption)."""
    match f.arg:
        case Finally(Globally() as inner):
            return _make(Finally, inner)
    return None


@_rule(Globally)
def globally_release(f: Formula) -> Formula | None:
    """G (a R b) = G b."""
    if not isinstance(f.arg, Release):
        return None
    kept = f.arg.right
    while isinstance(kept, Release):  # G (a R (b R c)) = G (b R c) = G c, without recursion
        kept = kept.right
    return _make(Globally, kept)


@_rule(Globally)
def globally_weak_until(f: Formula) -> Formula | None:
    """G (a W b) = G (a | b)."""
    match f.arg:
        case WeakUntil(a, b):
            return _make(Globally, _make(Or, a, b))
    return None


@_rule(Globally)
def globally_next(f: Formula) -> Formula | None:
    """G X a = X G a (moves X outward, where it merges with other X)."""
    return _pull_next_out(f, Globally)


@_rule(Globally)
def globally_absorbs_inner(f: Formula) -> Formula | None:
    """G (G a & b) = G (a & b)  (G distributes over &, and G G a = G a)."""
    if not isinstance(f.arg, And):
        return None
    parts = operands(And, f.arg)
    if not any(isinstance(p, Globally) for p in parts):
        return None
    return _make(
        Globally, _make_chain(And, [p.arg if isinstance(p, Globally) else p for p in parts])
    )


# --- suffix invariance (Spot's rules for eventual and universal formulas) ---------------


def _split_recurring(f: Formula, cls: type, inner: type) -> tuple[Formula | None, list[Formula]]:
    """Split ``f`` into a rest and the goals ``b`` of its ``X…X inner b`` parts, looking through
    ``X`` and chains of ``cls`` (``&`` with ``F`` inside ``G``, dually ``|`` with ``G`` inside
    ``F``): under ``G``, ``X…X (c & F b)`` contributes ``X…X c`` and ``G F b``."""
    return run(_split_step(f, cls, inner))


def _split_step(f: Formula, cls: type, inner: type) -> Step[tuple[Formula | None, list[Formula]]]:
    """``_split_recurring`` as a stackless step: parts nested at any depth."""
    k = 0
    while isinstance(f, Next):
        f, k = f.arg, k + 1
    goals: list[Formula] = []
    if isinstance(f, inner):
        rest: Formula | None = None
        goals.append(f.arg)
    elif type(f) is cls:
        kept = []
        for part in operands(cls, f):
            r, gs = yield _split_step(part, cls, inner)
            goals += gs
            if r is not None:
                kept.append(r)
        rest = _make_chain(cls, kept) if kept else None
        if not goals:
            rest = f
    else:
        rest = f
    if rest is not None:
        for _ in range(k):
            rest = _make(Next, rest)
    return rest, goals


def _pull_recurring(arg: Formula, cls: type, inner: type, wrap) -> Formula | None:
    """Shared by the four rules below: ``wrap(rest)`` joined (with ``cls``) with one
    ``wrap(inner b)`` per goal, or None when ``arg`` is no ``cls`` chain with such a part."""
    if type(arg) is not cls:
        return None
    rest, goals = _split_recurring(arg, cls, inner)
    if not goals:
        return None
    parts = [] if rest is None else [wrap(rest)]
    parts += [wrap(_make(inner, b)) for b in goals]
    return _make_chain(cls, parts)


@_rule(Globally)
def globally_recurring(f: Formula) -> Formula | None:
    """G (a & X…X F b) = G a & G F b  (F b at every position iff infinitely often b)."""
    return _pull_recurring(f.arg, And, Finally, lambda x: _make(Globally, x))


@_rule(Finally)
def finally_persistent(f: Formula) -> Formula | None:
    """F (a | X…X G b) = F a | F G b  (the dual of globally_recurring)."""
    return _pull_recurring(f.arg, Or, Globally, lambda x: _make(Finally, x))


@_rule(Globally)
def globally_finally_recurring(f: Formula) -> Formula | None:
    """G F (a & X…X F b) = G F a & G F b  (infinitely often a, each followed by a b)."""
    if not isinstance(f.arg, Finally):
        return None
    return _pull_recurring(f.arg.arg, And, Finally, lambda x: _make(Globally, _make(Finally, x)))


@_rule(Finally)
def finally_globally_persistent(f: Formula) -> Formula | None:
    """F G (a | X…X G b) = F G a | F G b  (the dual of globally_finally_recurring)."""
    if not isinstance(f.arg, Globally):
        return None
    return _pull_recurring(f.arg.arg, Or, Globally, lambda x: _make(Finally, _make(Globally, x)))


@_rule(Finally)
def finally_suffix_invariant(f: Formula) -> Formula | None:
    """F (a & q) = F a & q  for q = G F c or F G c (q holds on a word iff on its suffixes)."""
    if not isinstance(f.arg, And):
        return None
    parts = operands(And, f.arg)
    fixed = [p for p in parts if _is_suffix_invariant(p)]
    if not fixed:
        return None
    rest = [p for p in parts if not _is_suffix_invariant(p)]
    head = [_make(Finally, _make_chain(And, rest))] if rest else []
    return _make_chain(And, head + fixed)


@_rule(Globally)
def globally_suffix_invariant(f: Formula) -> Formula | None:
    """G (a | q) = G a | q  for q = G F c or F G c (q holds on a word iff on its suffixes)."""
    if not isinstance(f.arg, Or):
        return None
    parts = operands(Or, f.arg)
    fixed = [p for p in parts if _is_suffix_invariant(p)]
    if not fixed:
        return None
    rest = [p for p in parts if not _is_suffix_invariant(p)]
    head = [_make(Globally, _make_chain(Or, rest))] if rest else []
    return _make_chain(Or, head + fixed)


# --- conjunction and disjunction (n-ary view of the left-nested chains) ------------------


def _chain(cls: type, parts: Iterable[Formula]) -> Formula:
    """``p1 op p2 op ...`` nested to the left (the parser's shape); parts must be non-empty."""
    it = iter(parts)
    acc = next(it)
    for p in it:
        acc = cls(acc, p)
    return acc


def _merge(parts: list[Formula], pick: Callable[[Formula], Formula | None], build) -> list[Formula]:
    """Replace the parts ``pick`` recognises by one ``build([...picked])``, at the first's place."""
    picked = [(i, x) for i, p in enumerate(parts) if (x := pick(p)) is not None]
    if len(picked) < 2:
        return parts
    first = picked[0][0]
    drop = {i for i, _ in picked}
    merged = build([x for _, x in picked])
    return [merged if i == first else p for i, p in enumerate(parts) if i == first or i not in drop]


def _gf_arg(f: Formula) -> Formula | None:
    return f.arg.arg if isinstance(f, Globally) and isinstance(f.arg, Finally) else None


def _fg_arg(f: Formula) -> Formula | None:
    return f.arg.arg if isinstance(f, Finally) and isinstance(f.arg, Globally) else None


def _arg_of(cls: type) -> Callable[[Formula], Formula | None]:
    return lambda f: f.arg if type(f) is cls else None


def _normal_junction(f: Formula, cls: type, unit: Const, zero: Const) -> Formula | None:
    """Shared by & (unit true, zero false) and | (unit false, zero true)."""
    dual = Or if cls is And else And
    parts = operands(cls, f)
    # constant folding:   a & true = a, a & false = false  (dually for |)
    if zero in parts:
        return zero
    kept: list[Formula] = []
    seen: set[Formula] = set()
    for p in parts:
        # idempotence: a & a = a
        if p is not unit and p not in seen:
            seen.add(p)
            kept.append(p)

    def covered(x: Formula) -> bool:  # x is one of the parts, or a sub-chain of them
        return x in seen or (type(x) is cls and all(r in seen for r in operands(cls, x)))

    # complement: a & !a = false, a | !a = true
    if any(isinstance(p, Not) and covered(p.arg) for p in kept):
        return zero

    # absorption: a & (a | b) = a, a | (a & b) = a  (also (a | b) & (a | b | c) = a | b)
    kept = _absorb(kept, covered, dual)
    # a & F a = a,  G a & a = G a   (dually  a | G a = a,  F a | a = F a)
    weak, strong = (Finally, Globally) if cls is And else (Globally, Finally)
    kept = [p for p in kept if not (type(p) is weak and covered(p.arg))]
    implied = {r for p in kept if type(p) is strong for r in operands(cls, p.arg)}
    kept = [p for p in kept if p not in implied]
    # G a & G b = G (a & b),  X a & X b = X (a & b),  F G a & F G b = F G (a & b)
    # (dually  F a | F b = F (a | b),  X a | X b = X (a | b),  G F a | G F b = G F (a | b))
    # (G F a and F G a are left alone: globally_recurring would split them off again)
    kept = _merge(
        kept,
        lambda p: None if _is_suffix_invariant(p) else _arg_of(strong)(p),
        lambda xs: _make(strong, _make_chain(cls, xs)),
    )
    kept = _merge(kept, _arg_of(Next), lambda xs: _make(Next, _make_chain(cls, xs)))
    kept = _merge(
        kept,
        _fg_arg if cls is And else _gf_arg,
        lambda xs: _make(weak, _make(strong, _make_chain(cls, xs))),
    )
    # syntactic implication (short chains only): a & b = a and a | b = b where a ⇒ b
    if 1 < len(kept) <= _IMPLY_CHAIN:
        kept = _drop_implied(kept, cls)
    if not kept:
        return unit
    out = _chain(cls, kept)
    return None if out is f else out


def _absorb(parts: list[Formula], covered: Callable[[Formula], bool], dual: type) -> list[Formula]:
    """Drop each dual-chain part with an operand the other parts already imply."""
    duals = {p: frozenset(operands(dual, p)) for p in parts if type(p) is dual}
    if not duals:
        return parts
    kept: list[Formula] = []
    for p in parts:
        ops = duals.get(p)
        if ops is not None and (
            any(covered(q) for q in ops)
            or any(q is not p and qs <= ops and (qs < ops or q in kept) for q, qs in duals.items())
        ):
            continue
        kept.append(p)
    return kept


def _drop_implied(parts: list[Formula], cls: type) -> list[Formula]:
    """In a & chain drop each part some other remaining part implies; in a | chain drop each
    part that implies some other remaining part (the survivors imply/are implied by all)."""
    literal = [_is_literal(p) for p in parts]
    if all(literal):
        return parts
    alive = [True] * len(parts)
    for i, p in enumerate(parts):
        for j, q in enumerate(parts):
            if i == j or not alive[j] or (literal[i] and literal[j]):
                continue
            if implies(q, p) if cls is And else implies(p, q):
                alive[i] = False
                break
    return [p for p, keep in zip(parts, alive, strict=True) if keep]


def _make_chain(cls: type, parts: list[Formula]) -> Formula:
    return _rewrite(_chain(cls, parts))


@_rule(And)
def conjunction(f: Formula) -> Formula | None:
    """Over the whole chain a1 & ... & an: a & true = a, a & false = false, a & a = a,
    a & !a = false, a & (a | b) = a, a & F a = a, G a & a = G a, G a & G b = G (a & b),
    X a & X b = X (a & b), F G a & F G b = F G (a & b)."""
    return _normal_junction(f, And, TRUE, FALSE)


@_rule(Or)
def disjunction(f: Formula) -> Formula | None:
    """Over the whole chain a1 | ... | an: a | false = a, a | true = true, a | a = a,
    a | !a = true, a | (a & b) = a, a | G a = a, F a | a = F a, F a | F b = F (a | b),
    X a | X b = X (a | b), G F a | G F b = G F (a | b)."""
    return _normal_junction(f, Or, FALSE, TRUE)


# --- xor, implication, equivalence (only met before NNF) ----------------------------------


@_rule(Implies)
def implies_constant(f: Formula) -> Formula | None:
    """true -> a = a, false -> a = true, a -> true = true, a -> false = !a, a -> a = true."""
    a, b = f.left, f.right
    if a is b or a is FALSE or b is TRUE:
        return TRUE
    if a is TRUE:
        return b
    if b is FALSE:
        return _make(Not, a)
    return None


@_rule(Equiv)
def equiv_constant(f: Formula) -> Formula | None:
    """a <-> a = true, a <-> true = a, a <-> false = !a (either side)."""
    a, b = f.left, f.right
    if a is b:
        return TRUE
    for x, y in ((a, b), (b, a)):
        if x is TRUE:
            return y
        if x is FALSE:
            return _make(Not, y)
    return None


@_rule(Xor)
def xor_constant(f: Formula) -> Formula | None:
    """a xor a = false, a xor false = a, a xor true = !a (either side)."""
    a, b = f.left, f.right
    if a is b:
        return FALSE
    for x, y in ((a, b), (b, a)):
        if x is FALSE:
            return y
        if x is TRUE:
            return _make(Not, y)
    return None


# --- until and release ----------------------------------------------------------------------


@_rule(Until)
def until_constant(f: Formula) -> Formula | None:
    """a U true = true, a U false = false, false U a = a, true U a = F a."""
    a, b = f.left, f.right
    if isinstance(b, Const):
        return b
    if a is FALSE:
        return b
    if a is TRUE:
        return _make(Finally, b)
    return None


@_rule(Until)
def until_idempotent(f: Formula) -> Formula | None:
    """a U a = a."""
    return f.left if f.left is f.right else None


@_rule(Until)
def until_nested(f: Formula) -> Formula | None:
    """a U (a U b) = a U b,  (a U b) U b = a U b."""
    a, b = f.left, f.right
    if isinstance(b, Until) and b.left is a:
        return b
    if isinstance(a, Until) and a.right is b:
        return a
    return None


@_rule(Until)
def until_eventual(f: Formula) -> Formula | None:
    """a U F b = F b,  a U G F b = G F b  (the goal already holds iff it holds later)."""
    return f.right if _is_eventual_suffix(f.right) else None


@_rule(Until)
def until_implied(f: Formula) -> Formula | None:
    """a U b = b where a ⇒ b."""
    return f.right if implies(f.left, f.right) else None


@_rule(Release)
def release_constant(f: Formula) -> Formula | None:
    """a R true = true, a R false = false, true R a = a, false R a = G a."""
    a, b = f.left, f.right
    if isinstance(b, Const):
        return b
    if a is TRUE:
        return b
    if a is FALSE:
        return _make(Globally, b)
    return None


@_rule(Release)
def release_idempotent(f: Formula) -> Formula | None:
    """a R a = a."""
    return f.left if f.left is f.right else None


@_rule(Release)
def release_nested(f: Formula) -> Formula | None:
    """a R (a R b) = a R b,  (a R b) R b = a R b."""
    a, b = f.left, f.right
    if isinstance(b, Release) and b.left is a:
        return b
    if isinstance(a, Release) and a.right is b:
        return a
    return None


@_rule(Release)
def release_universal(f: Formula) -> Formula | None:
    """a R G b = G b,  a R F G b = F G b."""
    return f.right if _is_universal_suffix(f.right) else None


@_rule(Release)
def release_implied(f: Formula) -> Formula | None:
    """a R b = b where b ⇒ a."""
    return f.right if implies(f.right, f.left) else None


@_rule(WeakUntil)
def weak_until_constant(f: Formula) -> Formula | None:
    """a W true = true, a W false = G a, false W a = a, true W a = true."""
    a, b = f.left, f.right
    if b is TRUE or a is TRUE:
        return TRUE
    if b is FALSE:
        return _make(Globally, a)
    if a is FALSE:
        return b
    return None


@_rule(WeakUntil)
def weak_until_idempotent(f: Formula) -> Formula | None:
    """a W a = a."""
    return f.left if f.left is f.right else None


@_rule(WeakUntil)
def weak_until_nested(f: Formula) -> Formula | None:
    """a W (a W b) = a W b,  (a W b) W b = a W b."""
    a, b = f.left, f.right
    if isinstance(b, WeakUntil) and b.left is a:
        return b
    if isinstance(a, WeakUntil) and a.right is b:
        return a
    return None


@_rule(WeakUntil)
def weak_until_universal(f: Formula) -> Formula | None:
    """a W G a = G a."""
    a, b = f.left, f.right
    if isinstance(b, Globally) and b.arg is a:
        return b
    return None


@_rule(WeakUntil)
def weak_until_implied(f: Formula) -> Formula | None:
    """a W b = b where a ⇒ b."""
    return f.right if implies(f.left, f.right) else None


@_rule(StrongRelease)
def strong_release_constant(f: Formula) -> Formula | None:
    """a M true = F a, a M false = false, false M a = false, true M a = a."""
    a, b = f.left, f.right
    if b is FALSE or a is FALSE:
        return FALSE
    if b is TRUE:
        return _make(Finally, a)
    if a is TRUE:
        return b
    return None


@_rule(StrongRelease)
def strong_release_idempotent(f: Formula) -> Formula | None:
    """a M a = a."""
    return f.left if f.left is f.right else None


@_rule(StrongRelease)
def strong_release_nested(f: Formula) -> Formula | None:
    """a M (a M b) = a M b,  (a M b) M b = a M b."""
    a, b = f.left, f.right
    if isinstance(b, StrongRelease) and b.left is a:
        return b
    if isinstance(a, StrongRelease) and a.right is b:
        return a
    return None


@_rule(StrongRelease)
def strong_release_implied(f: Formula) -> Formula | None:
    """a M b = b where b ⇒ a."""
    return f.right if implies(f.right, f.left) else None
