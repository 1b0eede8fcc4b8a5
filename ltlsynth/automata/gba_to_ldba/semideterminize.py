"""Semi-determinisation: a (reduced) GBA to a raw LDBA with explicit ε-jumps (paper, Def. 4).

Let D be the largest set of GBA states that is closed under successors and deterministic
(``analysis.limit_determinism.is_limit_deterministic``). Three cases:

1. The GBA is deterministic (D = all states): the LDBA is the GBA itself, completed by one
   rejecting sink; Q_N is empty.
2. Every accepting SCC lies in D (the GBA is limit-deterministic): Q_N is the subset
   construction over the states outside D, and the non-deterministic moves into D become
   ε-jumps. A jump is taken *before* the letter is read: from a subset S the agent may jump
   to an *entry state* e_q (q ∈ S) that makes q's moves into D deterministically — and e_q is
   usually merged with an existing D state by the pipeline's minimisation, so for ``F G a`` the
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

``semi_determinize`` builds this raw LDBA (not trimmed or minimised: ``pipeline.finish``
does that) in one of three variants, of which ``to_ldba`` keeps the smallest result: a
letter on which a Q_N state's only move goes into D becomes a labelled edge (``direct``);
Q_N states may track their D members and jump to them without entry states (``full``), or
carry the D states their last letter reached for one step and jump to those (``lazy``).
Each state is named after its obligation.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from ltlsynth.automata.analysis.graph import accepting_sccs
from ltlsynth.automata.analysis.language import deterministic_inclusions
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.gba_to_ldba.subsets import (
    letter_classes,
    obligation,
    settle_round,
    subset_name,
)
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError, TooManyStatesError

__all__ = ["semi_determinize"]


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
                raise _too_many(self.gba, self.max_states)
            q = len(self.keys)
            self.index[key] = q
            self.keys.append(key)
            self.marks.append(marks)
            if in_n:
                self.part_n.add(q)
            self.todo.append(key)
        return q


def semi_determinize(
    gba: Automaton,
    max_states: int,
    *,
    direct: bool = True,
    full: bool = False,
    lazy: bool = False,
) -> PartialLDBA:
    """The raw LDBA of the module docstring (not trimmed or minimised), each state named
    after its construction key (see ``_name``). ``TooManyStatesError`` beyond ``max_states``.

    With ``direct``, a letter on which a Q_N state's only move goes into D becomes a labelled
    edge into that D state (there is nothing to choose); otherwise it is left to the jumps.
    With ``full``, a Q_N state tracks the D states it reached as well (the whole subset) and
    jumps to them directly, without entry states; a member whose language a D member
    includes is dropped, and a subset whose D member includes all the others *is* that D
    state (so ``F(b & X a)`` moves straight into ``true`` after ``b`` then ``a``).
    With ``lazy``, a Q_N state is a subset plus the D states its last letter reached; it
    jumps to those (after the letter, so no entry state checks it) and forgets them.
    """
    if len(gba.initial) != 1:
        raise AutomatonError("to_ldba expects a GBA with one initial state")
    if gba.epsilon:  # an LDBA already (the G F / F G fragment's): nothing to build from
        raise AutomatonError("semi_determinize expects a GBA without ε-edges")
    (q0,) = gba.initial
    det = is_limit_deterministic(gba).q_d
    if q0 in det:
        # case 1: only D states, each with its own moves: the GBA on the states reachable
        # from q0, numbered as the loop below would find them (no edge rebuilt)
        order = _found_order(gba, q0)
        if len(order) > max_states:
            raise _too_many(gba, max_states)
        aut = gba.restricted(order, names=())
        return PartialLDBA(aut, frozenset(), tuple(_Key(gba, ("d", q)) for q in order))
    f = len(gba.acceptance)
    b = _Builder(gba, max_states)
    gmarks = [
        frozenset(j for j, s in enumerate(gba.acceptance) if q in s) for q in range(gba.num_states)
    ]
    comps = [c for c in accepting_sccs(gba) if not c <= det]
    comp_of = {q: i for i, c in enumerate(comps) for q in c}
    all_f = frozenset().union(*gba.acceptance) if gba.acceptance else frozenset()

    def bp_normal(ci: int, r: frozenset[int], bset: frozenset[int], j: int) -> tuple:
        bset, j, flag = settle_round(gba.acceptance, r, bset, j)
        return ("bp", ci, r, bset, j, flag)

    def bp_state(key: tuple) -> int:
        return b.state(key, frozenset(range(f)) if key[5] else frozenset(), False)

    def det_state(q: int) -> int:
        return b.state(("d", q), gmarks[q], False)

    shapes: list[tuple[int, int, frozenset[tuple[int, Guard]]]] = []  # made when first needed
    entries: dict[int, list[int]] = {}  # q -> its entry states (every subset holding q asks)

    def entry_states(q: int) -> list[int]:
        """Entry states for q's moves into D: first whole copies of a D state's moves (these
        merge with that state), then the rest grouped greedily into deterministic groups."""
        hit = entries.get(q)
        if hit is None:
            hit = entries[q] = grouped_entries(q)
        return hit

    def grouped_entries(q: int) -> list[int]:
        """``entry_states``, computed."""
        into = frozenset((e.dst, e.guard) for e in gba.out(q) if e.dst in det)
        if not into:
            return []
        if not shapes:
            shapes.extend(
                sorted(
                    (
                        (-len(gba.out(d)), d, frozenset((e.dst, e.guard) for e in gba.out(d)))
                        for d in det
                        if gba.out(d)
                    ),
                    key=lambda x: x[:2],
                )
            )
        groups: list[list[tuple[int, Guard]]] = []
        remaining = set(into)
        for _, _, shape in shapes:
            if shape <= into and shape & remaining:
                groups.append(sorted(shape))
                remaining -= shape
        extra: list[list[tuple[int, Guard]]] = []
        for dst, g in sorted(remaining):
            for grp in extra:
                if not any(g.meets(h) for _, h in grp):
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
            for g, (targets,) in letter_classes(gba, [subset]):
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
            for g, (targets, from_b) in letter_classes(gba, [r, bset]):
                r2 = targets & comp
                if not r2:
                    continue
                b2 = (from_b & r2) | (r2 & gba.acceptance[j])
                b.edges.append((src, bp_state(bp_normal(ci, r2, b2, j)), g))
    acceptance = [[q for q in range(len(b.keys)) if j in b.marks[q]] for j in range(f)]
    aut = Automaton.build(gba.alphabet, len(b.keys), [0], b.edges, acceptance, b.eps)
    return PartialLDBA(aut, frozenset(b.part_n), tuple(_Key(gba, k) for k in b.keys))


def _too_many(gba: Automaton, max_states: int) -> TooManyStatesError:
    return TooManyStatesError(
        f"the LDBA needs more than {max_states:,} states "
        f"(from a GBA of {gba.num_states} states); raise --max-states"
    )


def _found_order(gba: Automaton, q0: int) -> list[int]:
    """The states reachable from q0 breadth-first, each state's moves by target."""
    order = [q0]
    seen = {q0}
    todo = deque(order)
    while todo:
        for e in gba.out(todo.popleft()):
            if e.dst not in seen:
                seen.add(e.dst)
                order.append(e.dst)
                todo.append(e.dst)
    return order


class _Key:
    """A construction key with the GBA it refers to, named lazily (most states merge away)."""

    def __init__(self, gba: Automaton, key: Hashable) -> None:
        self.gba = gba
        self.key = key

    def __str__(self) -> str:
        return _name(self.gba, self.key)


def _name(gba: Automaton, key: Hashable) -> str:
    """A readable name for an LDBA state from its construction key (see ``semi_determinize``)."""
    kind = key[0]
    if kind == "d":
        return obligation(gba, key[1])
    if kind == "n":
        return subset_name(gba, key[1] | key[2])
    if kind == "e":
        parts = sorted({obligation(gba, dst) for dst, _ in key[1]})
        return "commit: next " + " ; ".join(parts)
    _, _, r, _, j, flag = key
    parts = sorted({obligation(gba, q) for q in r})
    sets = len(gba.acceptance)
    text = "track: " + " ; ".join(parts)
    if sets > 1:
        text += f"  [round of F{j + 1}]"
    return text + ("  [round complete]" if flag else "")
