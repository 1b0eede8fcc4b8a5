"""From a (reduced) generalized Büchi automaton to a complete LDBA with explicit ε-jumps.

Let D be the largest set of GBA states that is closed under successors and deterministic
(``analysis.is_limit_deterministic``). Three cases:

1. The GBA is deterministic (D = all states): the LDBA is the GBA itself, completed by one
   rejecting sink; Q_N is empty.
2. Every accepting SCC lies in D (the GBA is limit-deterministic): Q_N is the subset
   construction over the states outside D, and the non-deterministic moves into D become
   ε-jumps. A jump is taken *before* the letter is read: from a subset S the agent may jump
   to an *entry state* e_q (q ∈ S) that makes q's moves into D deterministically — and e_q is
   usually merged with an existing D state by the minimisation below, so for ``F G a`` the
   agent jumps from the waiting state straight into the ``G a`` state.
3. Otherwise, for each accepting SCC C not inside D, Q_D gets a breakpoint component in the
   style of Courcoubetis & Yannakakis (JACM 1995), as used for LDBAs by Hahn, Li, Schewe,
   Turrini & Zhang ("Lazy probabilistic model checking without determinisation", CONCUR
   2015) and by Seminator (Blahoudek et al., 2017), generalized to several accepting sets:
   states (R, B, j, flag) with R ⊆ C the states the jumped run may be in, B ⊆ R those
   reached through F_j since the last breakpoint; R' = δ(R, a) ∩ C,
   B' = δ(B, a) ∩ C ∪ (R' ∩ F_j); when B' = R' the round for F_j is complete, j advances and
   B restarts as R' ∩ F_j'; ``flag`` marks the states where the last set completed, and
   those form the LDBA's accepting sets. Jumps go from a subset S to ({q}, …) for q ∈ S ∩ C
   that lies in some F_j. (Completeness: if the breakpoint started at the accepting run's
   state ρ_m never completes again, the states reachable from ρ_t after the run's next visit
   to the pending F_j are all inside B, so the component started at ρ_t tracks a strictly
   smaller set at every later step; after |C| such restarts a jump succeeds.)

Variants (the smallest result is kept, see ``docs/automata.md``): a letter on
which a Q_N state's only move goes into D becomes a labelled edge (``direct``); Q_N states
may track their D members and jump to them without entry states (``full``), or carry the
D states their last letter reached for one step and jump to those (``lazy``); for a
non-deterministic GBA, weak and Büchi DBAs by powerset or breakpoint are tried and kept only
after exact language checks (``powerset``); and the jumps are redirected and pruned under
exact checks against the negation (``jumps``). Each state is named after its obligation.

The result is trimmed (states that cannot reach an accepting cycle go to the sink),
minimised (bisimulation on the deterministic labelled part with ε-targets, plus merging of
transient states into states with the same moves — their marks are irrelevant as every run
meets them at most once — and the verified merging of language-equivalent Q_D states of
``dmerge``), then jumps to targets with disjoint first letters are joined into one union
state (``unions``) and redundant copies of a language in Q_D are dropped (``dcopies``),
completed with one sink and renumbered in BFS order (``finish_ldba``, also used by
``persistence``).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from ltlsynth.automata.analysis.graph import accepting_sccs, productive, reachable, transient_states
from ltlsynth.automata.analysis.language import deterministic_inclusions
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic, sink_components
from ltlsynth.automata.dcopies import drop_copies
from ltlsynth.automata.dmerge import merge_equivalent
from ltlsynth.automata.jumps import redirect_jumps
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.powerset import breakpoint_dba, buchi_dba, weak_dba
from ltlsynth.automata.splits import split_unions
from ltlsynth.automata.unions import join_jumps
from ltlsynth.errors import AutomatonError, TooManyStatesError

__all__ = ["complete_with_sink", "finish_ldba", "to_ldba"]


class _Builder:
    """Accumulates LDBA states (keyed by their construction meaning) and edges."""

    def __init__(self, gba: Automaton, max_states: int) -> None:
        self.gba = gba
        self.max_states = max_states
        self.keys: list[Hashable] = []
        self.index: dict[Hashable, int] = {}
        self.part_n: set[int] = set()
        self.marks: list[frozenset[int]] = []
        self.edges: list[tuple[int, int, Guard]] = []
        self.eps: list[tuple[int, int]] = []
        self.todo: deque[Hashable] = deque()

    def state(self, key: Hashable, marks: frozenset[int], in_n: bool) -> int:
        q = self.index.get(key)
        if q is None:
            if len(self.keys) >= self.max_states:
                raise TooManyStatesError(
                    f"the LDBA needs more than {self.max_states:,} states "
                    f"(from a GBA of {self.gba.num_states} states); raise --max-states"
                )
            q = len(self.keys)
            self.index[key] = q
            self.keys.append(key)
            self.marks.append(marks)
            if in_n:
                self.part_n.add(q)
            self.todo.append(key)
        return q


def _moves(
    gba: Automaton, *groups: frozenset[int]
) -> list[tuple[Guard, tuple[frozenset[int], ...]]]:
    """Letter classes of state sets: (guard, successor set of each group), guards disjoint."""
    parts: list[tuple[Guard, tuple[frozenset[int], ...]]] = [
        (gba.alphabet.true, tuple(frozenset() for _ in groups))
    ]
    for i, states in enumerate(groups):
        for q in sorted(states):
            for e in gba.out(q):
                nxt = []
                for g, targets in parts:
                    inside, outside = g & e.guard, g & ~e.guard
                    if inside:
                        grown = (*targets[:i], targets[i] | {e.dst}, *targets[i + 1 :])
                        nxt.append((inside, grown))
                    if outside:
                        nxt.append((outside, targets))
                parts = nxt
    merged: dict[tuple[frozenset[int], ...], Guard] = {}
    for g, targets in parts:
        merged[targets] = merged.get(targets, 0) | g
    return sorted(((g, t) for t, g in merged.items()), key=lambda x: [sorted(t) for t in x[1]])


def _construct(
    gba: Automaton,
    max_states: int,
    direct: bool = True,
    full: bool = False,
    lazy: bool = False,
) -> tuple[Automaton, frozenset[int], list[Hashable]]:
    """The raw LDBA (not trimmed or minimised), its Q_N and each state's construction key.

    With ``direct``, a letter on which a Q_N state's only move goes into D becomes a labelled
    edge into that D state (there is nothing to choose); otherwise it is left to the jumps.
    With ``full``, a Q_N state tracks the D states it reached as well (the whole subset) and
    jumps to them directly, without entry states; a member whose language a D member
    includes is dropped, and a subset whose D member includes all the others *is* that D
    state (so ``F(b & X a)`` moves straight into ``true`` after ``b`` then ``a``).
    With ``lazy``, a Q_N state is a subset plus the D states its last letter reached; it
    jumps to those (after the letter, so no entry state checks it) and forgets them.
    """
    info = is_limit_deterministic(gba)
    det = info.q_d
    f = len(gba.acceptance)
    b = _Builder(gba, max_states)
    gmarks = [
        frozenset(j for j, s in enumerate(gba.acceptance) if q in s) for q in range(gba.num_states)
    ]
    comps = [c for c in accepting_sccs(gba) if not c <= det]
    comp_of = {q: i for i, c in enumerate(comps) for q in c}
    all_f = frozenset().union(*gba.acceptance) if gba.acceptance else frozenset()

    def bp_normal(ci: int, r: frozenset[int], bset: frozenset[int], j: int) -> tuple:
        flag = False
        rounds = 0
        while bset == r and rounds < f:
            j += 1
            rounds += 1
            if j == f:
                j = 0
                flag = True
            bset = r & gba.acceptance[j]
        return ("bp", ci, r, bset, j, flag)

    def bp_state(key: tuple) -> int:
        return b.state(key, frozenset(range(f)) if key[5] else frozenset(), False)

    def det_state(q: int) -> int:
        return b.state(("d", q), gmarks[q], False)

    shapes = sorted(
        (
            (-len(gba.out(d)), d, frozenset((e.dst, e.guard) for e in gba.out(d)))
            for d in det
            if gba.out(d)
        ),
        key=lambda x: x[:2],
    )

    def entry_states(q: int) -> list[int]:
        """Entry states for q's moves into D: first whole copies of a D state's moves (these
        merge with that state), then the rest grouped greedily into deterministic groups."""
        into = frozenset((e.dst, e.guard) for e in gba.out(q) if e.dst in det)
        if not into:
            return []
        groups: list[list[tuple[int, Guard]]] = []
        remaining = set(into)
        for _, _, shape in shapes:
            if shape <= into and shape & remaining:
                groups.append(sorted(shape))
                remaining -= shape
        extra: list[list[tuple[int, Guard]]] = []
        for dst, g in sorted(remaining):
            for grp in extra:
                if all(not g & h for _, h in grp):
                    grp.append((dst, g))
                    break
            else:
                extra.append([(dst, g)])
        return [b.state(("e", tuple(sorted(grp))), frozenset(), False) for grp in groups + extra]

    incl = deterministic_inclusions(gba, det, range(gba.num_states)) if full or lazy else {}

    def full_state(targets: frozenset[int]) -> int | None:
        """The LDBA state for the subset ``targets`` in the ``full`` (or ``lazy``)
        construction: D members included in another are dropped, and so are the other
        members included in a remaining D member; one D member left is that D state."""
        ds = [d for d in targets if d in det]
        top = [
            d
            for d in ds
            if not any(o != d and o in incl[d] and (d not in incl[o] or o < d) for o in ds)
        ]
        rest = frozenset(q for q in targets if q not in det and not incl[q] & set(top))
        if not rest and not top:
            return None
        if not rest and len(top) == 1:
            return det_state(top[0])
        if lazy:
            return b.state(("n", rest, frozenset(top)), frozenset(), True)
        return b.state(("n", rest | frozenset(top), frozenset()), frozenset(), True)

    if len(gba.initial) != 1:
        raise AutomatonError("to_ldba expects a GBA with one initial state")
    (q0,) = gba.initial
    if q0 in det:
        det_state(q0)
    else:
        b.state(("n", frozenset((q0,)), frozenset()), frozenset(), True)

    while b.todo:
        key = b.todo.popleft()
        src = b.index[key]
        kind = key[0]
        if kind == "d":
            for e in gba.out(key[1]):
                b.edges.append((src, det_state(e.dst), e.guard))
        elif kind == "e":
            for dst, g in key[1]:
                b.edges.append((src, det_state(dst), g))
        elif kind == "n":
            subset = key[1]
            for q in sorted(key[2]):  # lazy: the D states reached by the last letter
                b.eps.append((src, det_state(q)))
            for q in sorted(subset):
                if full and q in det:
                    b.eps.append((src, det_state(q)))
                for t in [] if full or lazy else entry_states(q):
                    b.eps.append((src, t))
                ci = comp_of.get(q)
                if ci is not None and q in all_f:
                    start = bp_normal(ci, frozenset((q,)), frozenset((q,)) & gba.acceptance[0], 0)
                    b.eps.append((src, bp_state(start)))
            for g, (targets,) in _moves(gba, subset):
                if full or lazy:
                    dst = full_state(targets)
                    if dst is not None:
                        b.edges.append((src, dst, g))
                    continue
                rest = frozenset(t for t in targets if t not in det)
                if rest:
                    b.edges.append((src, b.state(("n", rest, frozenset()), frozenset(), True), g))
                elif direct and len(targets) == 1:  # one move, into D: nothing to choose
                    b.edges.append((src, det_state(next(iter(targets))), g))
        else:
            _, ci, r, bset, j, _flag = key
            comp = comps[ci]
            for g, (targets, from_b) in _moves(gba, r, bset):
                r2 = targets & comp
                if not r2:
                    continue
                b2 = (from_b & r2) | (r2 & gba.acceptance[j])
                b.edges.append((src, bp_state(bp_normal(ci, r2, b2, j)), g))
    acceptance = [[q for q in range(len(b.keys)) if j in b.marks[q]] for j in range(f)]
    aut = Automaton.build(gba.alphabet, len(b.keys), [0], b.edges, acceptance, b.eps)
    return aut, frozenset(b.part_n), list(b.keys)


def _minimise(
    aut: Automaton, q_n: frozenset[int], keys: list[Hashable]
) -> tuple[Automaton, frozenset[int], list[Hashable]]:
    """Bisimulation quotient (part, marks, per-letter successor classes, ε-target classes);
    each class keeps the key of its representative (all members have the same language)."""
    n = aut.num_states
    marks = [tuple(q in f for f in aut.acceptance) for q in range(n)]
    loose = transient_states(aut)
    eps: list[list[int]] = [[] for _ in range(n)]
    for s, d in aut.epsilon:
        eps[s].append(d)
    block = [0] * n
    for _ in range(2 * n + 2):
        init: dict[tuple, int] = {}
        new = [0] * n
        sigs = []
        for q in range(n):
            succ: dict[int, Guard] = {}
            for e in aut.out(q):
                succ[block[e.dst]] = succ.get(block[e.dst], 0) | e.guard
            moves = tuple(sorted(succ.items()))
            jumps = frozenset(block[d] for d in eps[q])
            sigs.append((q in q_n, moves, jumps))
        for q in range(n):
            key = (block[q], *sigs[q], marks[q])
            new[q] = init.setdefault(key, len(init))
        # a transient state joins a non-transient class with the same moves (marks moot)
        firm: dict[tuple, int] = {}
        for q in range(n):
            if q not in loose:
                firm.setdefault(sigs[q], new[q])
        for q in sorted(loose):
            target = firm.get(sigs[q])
            if target is not None:
                new[q] = target
        renum: dict[int, int] = {}
        new = [renum.setdefault(c, len(renum)) for c in new]
        if new == block or (len(set(new)) == len(set(block)) and _same_partition(new, block)):
            block = new
            break
        block = new
    m = max(block) + 1 if n else 0
    rep = [-1] * m
    for q in range(n):
        if rep[block[q]] == -1 or (rep[block[q]] in loose and q not in loose):
            rep[block[q]] = q
    edges = [(block[e.src], block[e.dst], e.guard) for e in aut.edges if e.src == rep[block[e.src]]]
    epsilon = [(block[s], block[d]) for s, d in aut.epsilon if s == rep[block[s]]]
    acceptance = [{block[q] for q in f if q == rep[block[q]]} for f in aut.acceptance]
    new_aut = Automaton.build(
        aut.alphabet, m, {block[q] for q in aut.initial}, edges, acceptance, epsilon
    )
    named = [keys[r] for r in rep]
    for q in aut.initial:  # the initial state's class is named after the whole task
        named[block[q]] = keys[q]
    return new_aut, frozenset(block[q] for q in q_n), named


def _same_partition(a: list[int], b: list[int]) -> bool:
    pairs = set(zip(a, b, strict=True))
    return len(pairs) == len(set(a)) == len(set(b))


def _trim(
    aut: Automaton, q_n: frozenset[int], keys: list[Hashable]
) -> tuple[Automaton, frozenset[int], list[Hashable]]:
    """Drop unreachable states and those that cannot reach an accepting cycle."""
    useful = productive(aut) & reachable(aut)
    keep = sorted(aut.initial) + sorted(useful - aut.initial)
    new = {q: i for i, q in enumerate(keep)}
    edges = [(new[e.src], new[e.dst], e.guard) for e in aut.edges if e.src in new and e.dst in new]
    epsilon = [(new[s], new[d]) for s, d in aut.epsilon if s in new and d in new]
    acceptance = [[new[q] for q in f if q in new] for f in aut.acceptance]
    trimmed = Automaton.build(aut.alphabet, len(keep), [0], edges, acceptance, epsilon)
    return trimmed, frozenset(new[q] for q in q_n if q in new), [keys[q] for q in keep]


def complete_with_sink(aut: Automaton) -> tuple[Automaton, int | None]:
    """Add one rejecting sink for the missing moves (reusing a state that already is one)."""
    full = aut.alphabet.true
    missing = {}
    for q in range(aut.num_states):
        g = 0
        for e in aut.out(q):
            g |= e.guard
        if g != full:
            missing[q] = full & ~g
    accepting = set().union(*aut.acceptance) if aut.acceptance else set()
    existing = [
        q
        for q in range(aut.num_states)
        if q not in accepting
        and not aut.epsilon_targets(q)
        and len(aut.out(q)) == 1
        and aut.out(q)[0].dst == q
        and aut.out(q)[0].guard == full
    ]
    if not missing:
        return aut, (existing[0] if existing else None)
    sink = existing[0] if existing else aut.num_states
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    edges += [(q, sink, g) for q, g in missing.items()]
    if not existing:
        edges.append((sink, sink, full))
    n = aut.num_states + (0 if existing else 1)
    completed = Automaton.build(aut.alphabet, n, aut.initial, edges, aut.acceptance, aut.epsilon)
    return completed, sink


def _bfs_order(aut: Automaton) -> list[int]:
    order = []
    seen = set(aut.initial)
    todo = deque(sorted(aut.initial))
    while todo:
        q = todo.popleft()
        order.append(q)
        nexts = [e.dst for e in sorted(aut.out(q), key=lambda e: ((e.guard & -e.guard), e.dst))]
        for d in nexts + sorted(aut.epsilon_targets(q)):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return order


def to_ldba(gba: Automaton, *, max_states: int = 10_000, negation: Automaton | None = None) -> LDBA:
    """A complete LDBA (Def. 4) with the same language as ``gba`` (see the module docstring).

    With ``negation`` (a GBA of the complement language) a non-deterministic GBA is also
    tried through ``powerset.weak_dba``; the smaller result is kept (ties: the one without ε).
    """
    if gba.epsilon:
        raise AutomatonError("to_ldba expects a GBA without ε-edges")
    if not gba.acceptance:  # every infinite run accepts: one set holding every state
        gba = Automaton.build(
            gba.alphabet,
            gba.num_states,
            gba.initial,
            [(e.src, e.dst, e.guard) for e in gba.edges],
            [range(gba.num_states)],
        )
    ldba = _to_ldba(gba, max_states, negation)
    if negation is not None and not gba.is_deterministic and len(gba.initial) == 1:
        limit = min(max_states, 4 * gba.num_states + 16)
        for make in (weak_dba, buchi_dba, breakpoint_dba):
            dba = make(gba, negation, limit)
            if dba is None:
                continue
            other = _to_ldba(dba, max_states)
            if (other.num_states, len(other.automaton.epsilon)) <= (
                ldba.num_states,
                len(ldba.automaton.epsilon),
            ):
                ldba = other
            break
    return ldba


def _to_ldba(gba: Automaton, max_states: int, negation: Automaton | None = None) -> LDBA:
    best = _to_ldba_variant(gba, max_states, negation, True)
    if best.q_n and best.num_states <= _VARIANT_LIMIT:
        for direct, full, lazy in ((False, False, False), (True, True, False), (True, False, True)):
            if (full or lazy) and gba.num_states > _VARIANT_LIMIT:
                continue
            try:
                other = _to_ldba_variant(gba, max_states, negation, direct, full, lazy)
            except TooManyStatesError:
                continue
            if other.num_states < best.num_states:
                best = other
    return best


_VARIANT_LIMIT = 64
"""LDBAs with Q_N up to this size are also built without direct edges; the smaller wins."""


def _to_ldba_variant(
    gba: Automaton,
    max_states: int,
    negation: Automaton | None,
    direct: bool,
    full: bool = False,
    lazy: bool = False,
) -> LDBA:
    raw, q_n, keys = _construct(gba, max_states, direct, full, lazy)
    return finish_ldba(raw, q_n, [_Key(gba, k) for k in keys], negation)


class _Key:
    """A construction key with the GBA it refers to, named lazily (most states merge away)."""

    def __init__(self, gba: Automaton, key: Hashable) -> None:
        self.gba = gba
        self.key = key

    def __str__(self) -> str:
        return _name(self.gba, self.key)


def finish_ldba(
    raw: Automaton, q_n: frozenset[int], names: list, negation: Automaton | None
) -> LDBA:
    """Trim, minimise (bisimulation, language-equivalent Q_D states), redirect the jumps
    (exact checks against ``negation``), join jumps into union states and drop redundant
    Q_D copies (each kept only when smaller), complete with a sink and renumber in BFS order.

    ``raw`` has ε-edges only from ``q_n`` into the deterministic rest; ``names[q]`` names
    state q (anything with ``str``)."""
    aut, q_n, keys = _trim(raw, q_n, list(names))
    if not aut.initial <= productive(aut):
        empty = [[] for _ in aut.acceptance] or [[]]
        sink = Automaton.build(raw.alphabet, 1, [0], [(0, 0, raw.alphabet.true)], empty)
        return LDBA(sink, frozenset(), frozenset((0,)), frozenset((0,)))
    aut, q_n, keys = _shrink(aut, q_n, keys)
    for _ in range(3):
        redirected = redirect_jumps(aut, q_n, negation)
        if redirected is None:
            break
        aut, q_n, keys = _trim(redirected, q_n, keys)
        aut, q_n, keys = _shrink(aut, q_n, keys)
    joined = join_jumps(aut, q_n, keys)
    if joined is not None:
        smaller = _shrink(*_trim(*joined))
        if smaller[0].num_states < aut.num_states:
            aut, q_n, keys = smaller
    for _ in range(3):
        dropped = drop_copies(aut, q_n, keys)
        if dropped is None:
            break
        aut, q_n, keys = _shrink(*_trim(*dropped))
    split = split_unions(aut, q_n, keys)
    if split is not None:
        smaller = _shrink(*_trim(*split))
        if smaller[0].num_states < aut.num_states:
            aut, q_n, keys = smaller
    names = [str(key) for key in keys]
    aut, _ = complete_with_sink(aut)
    names += ["sink: the task can no longer be satisfied"] * (aut.num_states - len(names))
    order = _bfs_order(aut)
    new = {q: i for i, q in enumerate(order)}
    aut = Automaton.build(
        aut.alphabet,
        len(order),
        [new[q] for q in aut.initial],
        [(new[e.src], new[e.dst], e.guard) for e in aut.edges if e.src in new],
        [[new[q] for q in f if q in new] for f in aut.acceptance],
        [(new[s], new[d]) for s, d in aut.epsilon if s in new],
        names=[names[q] for q in order],
    )
    q_n = frozenset(new[q] for q in q_n if q in new)
    q_d = frozenset(range(aut.num_states)) - q_n
    return LDBA(aut, q_n, q_d, sink_components(aut))


def _shrink(
    aut: Automaton, q_n: frozenset[int], keys: list[Hashable]
) -> tuple[Automaton, frozenset[int], list[Hashable]]:
    """Bisimulation quotient and merging of language-equivalent Q_D states, to a fixpoint."""
    for _ in range(6):
        before = aut.num_states
        aut, q_n, keys = _minimise(aut, q_n, keys)
        aut, q_n, keys = _trim(aut, q_n, keys)
        merged = merge_equivalent(aut, q_n, keys)
        if merged is not None:
            aut, q_n, keys = _trim(*merged)
        if aut.num_states == before:
            break
    return aut, q_n, keys


def _obligation(gba: Automaton, q: int) -> str:
    """What GBA state q still has to satisfy: its tableau name without the bookkeeping."""
    if not gba.names or not gba.names[q]:
        return f"q{q}"
    return gba.names[q].split("  [", 1)[0]


def _name(gba: Automaton, key: Hashable) -> str:
    """A readable name for an LDBA state from its construction key (see ``_construct``)."""
    kind = key[0]
    if kind == "d":
        return _obligation(gba, key[1])
    if kind == "n":
        parts = sorted({_obligation(gba, q) for q in key[1] | key[2]})
        return parts[0] if len(parts) == 1 else "one of: " + " ; ".join(parts)
    if kind == "e":
        parts = sorted({_obligation(gba, dst) for dst, _ in key[1]})
        return "commit: next " + " ; ".join(parts)
    _, _, r, _, j, flag = key
    parts = sorted({_obligation(gba, q) for q in r})
    sets = len(gba.acceptance)
    text = "track: " + " ; ".join(parts)
    if sets > 1:
        text += f"  [round of F{j + 1}]"
    return text + ("  [round complete]" if flag else "")
