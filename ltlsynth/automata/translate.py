"""The translation pipeline: formula → simplified NNF → tableau GBA → reduced GBA → LDBA.

This is what ``ltlsynth compile``, the environment and the learner call. The alphabet is
built over the formula's propositions (sorted) before anything else, so exclusive
propositions prune the tableau itself, ahead of every reduction.
"""

from __future__ import annotations

import contextlib
import gc
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ltlsynth.automata.gba_to_ldba.gf_fg import (
    gf_fg_ldba,
    gf_fg_terms,
    recurrence_counter,
    recurrences,
)
from ltlsynth.automata.gba_to_ldba.to_ldba import to_ldba
from ltlsynth.automata.ltl_to_gba.master import master_gba
from ltlsynth.automata.ltl_to_gba.product import product
from ltlsynth.automata.ltl_to_gba.progression import progression_dba
from ltlsynth.automata.ltl_to_gba.reduce import reduce, renumber, settled_states
from ltlsynth.automata.ltl_to_gba.tableau import Expander, tableau
from ltlsynth.automata.model.alphabet import Alphabet, natural_key
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.guards import equivalent_over
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.errors import AutomatonError, TooManyStatesError
from ltlsynth.logic.deterministic_form import deterministic_form
from ltlsynth.logic.formula import Formula, Not
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.simplify import ALTERNATIVE, normalize

__all__ = ["MAX_STATES", "Translation", "exclusive_aps", "state_bound", "translate"]

MAX_STATES = 10_000
"""The default bound on a construction's states *beyond one per node of the formula*: a
formula of n nodes may need about n states without any blow-up (``X`` 10,000 times ``p``
is a chain of 10,003), while a small formula that blows up is refused after 10,000."""


@dataclass(frozen=True)
class Translation:
    """Everything one translation produced, with the seconds each phase took."""

    formula: Formula
    normalized: Formula
    alphabet: Alphabet
    gba: Automaton  # the reduced GBA; the fragment's automaton when no tableau was built
    ldba: LDBA
    sinks: frozenset[int]
    timings: Mapping[str, float]

    @property
    def total_seconds(self) -> float:
        """Time of all phases together."""
        return sum(self.timings.values())


def exclusive_aps(exclusive: str | Iterable[str], aps: Iterable[str]) -> frozenset[str]:
    """The exclusive propositions asked for (``"all"``, names separated by commas, or names)
    among the formula's ``aps``; the one check of ``--exclusive``, AutomatonError naming what
    is wrong."""
    names = frozenset(aps)
    if isinstance(exclusive, str):
        if exclusive.strip() == "all":
            return names
        chosen = [x.strip() for x in exclusive.split(",") if x.strip()]
        if not chosen:
            raise AutomatonError(
                "--exclusive needs proposition names separated by commas, or 'all'"
            )
    else:
        chosen = list(exclusive)
    unknown = [x for x in dict.fromkeys(chosen) if x not in names]
    if unknown:
        known = ", ".join(sorted(names, key=natural_key)) or "none"
        raise AutomatonError(
            f"--exclusive names {', '.join(unknown)}, not a proposition of the formula "
            f"(its propositions: {known})"
        )
    return frozenset(chosen)


RAW_FACTOR = 8
"""Once one candidate's LDBA is known, another's raw LDBA (before the pipeline's passes) is
built only up to this many times its states (plus 16): on the 863 benchmark formulas such
a raw LDBA never ended smaller (once it tied), and one of 1,391 states took 2 s to lose."""


def state_bound(formula: Formula, max_states: int | None) -> int:
    """The bound on any construction's states: ``max_states`` when given, else
    ``MAX_STATES`` plus the formula's size (its number of nodes)."""
    return MAX_STATES + formula.size if max_states is None else max_states


def translate(
    formula: Formula,
    *,
    exclusive: str | Iterable[str] = (),
    max_states: int | None = None,
    simplify: bool = True,
) -> Translation:
    """Translate ``formula`` into a reduced GBA and a complete LDBA (see ``docs/automata.md``).

    ``exclusive`` lists propositions of which at most one holds at a time (or ``"all"``);
    ``simplify=False`` skips the formula rewriting and the automaton reductions (the
    LDBA is still trimmed and completed). Raises ``TooManyStatesError`` beyond
    ``state_bound(formula, max_states)`` states.
    """
    with _cyclic_gc_paused():
        return _translate(formula, exclusive, max_states, simplify)


@contextlib.contextmanager
def _cyclic_gc_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector (reference counting still frees everything).
    A translation holds millions of edges, guards and tuples, and the collector walks all of
    them again and again while it builds more: 14 of the 35 s of the 1,000-term U chain.
    What it leaves goes to the oldest generation at once (``freeze`` then ``unfreeze``, no
    walk), so the next young collections do not walk it either (0.23 s after the chain);
    not where the caller froze objects of its own, which ``unfreeze`` would release."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            if not gc.get_freeze_count():
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def _translate(
    formula: Formula, exclusive: str | Iterable[str], max_states: int | None, simplify: bool
) -> Translation:
    """``translate`` with the collector paused."""
    max_states = state_bound(formula, max_states)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = timings.get(name, 0.0) + now - clock
        clock = now

    alphabet = Alphabet.of(formula.atoms, exclusive_aps(exclusive, formula.atoms))
    normalized = normalize(formula) if simplify else to_nnf(formula, fold_constants=True)
    forms = [normalized]
    if simplify:
        # some rewrites help the tableau on some formulas and hurt it on others: both forms
        other = normalize(formula, skip=ALTERNATIVE)
        if other is not normalized:
            forms.append(other)
        equivalent = equivalent_over(alphabet)
        for form in list(forms):
            rewritten = deterministic_form(form, equivalent)
            if rewritten not in forms:
                forms.append(rewritten)
    lap("normalize")
    negation: Automaton | None = None

    def complement() -> Automaton:
        nonlocal negation
        if negation is None:
            if simplify:
                negated = normalize(Not(formula))
            else:
                negated = to_nnf(Not(formula), fold_constants=True)
            negation = reduce(
                tableau(negated, alphabet, max_states=max_states), simulation=simplify
            )
            lap("negation")
        return negation

    bound = max_states  # a reduced GBA above this will not give the smallest LDBA

    def hopeless(raw: Automaton) -> bool:
        """A raw tableau too big to reduce below ``bound`` (they reduce a lot, not that much)."""
        return raw.num_states > 8 * bound

    gf_fg = gf_fg_terms(normalized, alphabet) if simplify else None
    fragment = None
    if gf_fg is not None:
        fragment = gf_fg_ldba(normalized, gf_fg, alphabet, complement(), max_states)
        if fragment is not None:
            bound = fragment.num_states + 2
        lap("ldba")
    candidates: list[tuple[Formula, Automaton]] = []

    def far_bigger(states: int) -> bool:
        """A GBA of this many states whose LDBA will not win: not translated, the work is
        skipped. Candidates only lower the smallest, so what is far bigger stays so."""
        smallest = min((c.num_states for _, c in candidates), default=0)
        return states > smallest + max(3, smallest // 4) or states > bound

    too_big: TooManyStatesError | None = None  # raised only if no form gives a candidate
    # each G F g of a term is fulfilled now or postponed, so the tableau's first state alone
    # has 2^k covers for k of them (GF p0 & … & GF p19: 2^20): hopeless beside the fragment
    skip = fragment is not None and sum(1 << len(gs) for _, gs in gf_fg.terms) > 8 * bound
    # G F conjuncts beside others (a patrol with a response to serve): the product of the
    # others' GBA with the recurrences' counter, and where it is deterministic and far
    # smaller than those 2^k covers, the tableaux of the whole formula are not built
    recurrent = None
    if fragment is None and simplify:
        recurrent = _recurrent(normalized, alphabet, max_states)
        lap("tableau")
    if recurrent is not None and recurrent[1].is_deterministic:
        bound = min(bound, recurrent[1].num_states + 2)
        skip = 1 << recurrent[0] > 8 * bound
    # beside the fragment's LDBA a tableau is built only as far as it could still win
    # (gh-r=7: 145 states, against 11 s for a tableau past the 10,000-state limit)
    cap = max_states if fragment is None else min(max_states, 8 * bound)
    for form in [] if skip else forms:
        expander = Expander(alphabet)  # the covers, shared by the tableaux of one form
        try:
            raw = tableau(form, alphabet, max_states=cap, expander=expander)
        except TooManyStatesError as exc:
            too_big = too_big or exc
            lap("tableau")
            continue
        lap("tableau")
        if hopeless(raw):
            if not candidates:  # the GBA to report: without the costly simulation
                candidates.append((form, reduce(raw, simulation=False)))
                lap("reduce")
            continue
        reduced = reduce(raw, simulation=simplify)
        candidates.append((form, reduced))
        lap("reduce")
        if _accepts_by_reaching_true(reduced):
            # a DBA that accepts once it reaches ``true``: a degeneralized tableau can only
            # give another such DBA, with no more sets worth rewarding (on the 863 benchmark
            # formulas never a smaller one; the 1,000-term U chain's took a second)
            continue
        if len(raw.acceptance) > 1:
            # the counter-degeneralized tableau (one Büchi set) is often far smaller for
            # GF a & GF b & GF c ...; `_choose` keeps the several-set LDBA on ties
            raw = _optional_tableau(form, alphabet, max_states, expander, cyclic=False)
            lap("tableau")
            if raw is None or hopeless(raw):
                continue
            counter_states = settled_states(raw, simulation=simplify)
            if counter_states is None or not far_bigger(counter_states):
                counter = reduce(raw, simulation=simplify)
                candidates.append((form, counter))
                counter_states = counter.num_states
            lap("reduce")
            # the cyclic counter (k levels, k sets) may save its wrap-around level; not
            # built past twice the counter's states (nested F chains: 531 states for 91,
            # k² for k checkpoints), where it would not be reduced anyway
            cap = min(max_states, 2 * raw.num_states)
            cyclic = _optional_tableau(form, alphabet, cap, expander, cyclic=True)
            lap("tableau")
            if cyclic is not None and not hopeless(cyclic):
                cyclic_states = settled_states(cyclic, simulation=simplify)
                if cyclic_states is not None and far_bigger(cyclic_states):
                    continue
                cyclic = reduce(cyclic, simulation=simplify)
                lap("reduce")
                if cyclic.num_states <= counter_states:
                    candidates.append((form, cyclic))

    if recurrent is not None:  # after the tableaux: ties go to them (and their names)
        candidates.append((normalized, recurrent[1]))
    # only a non-deterministic GBA's LDBA uses the complement (jumps, the DBAs of to_ldba):
    # the 1,000-term U chain's counter tableau (2,000 states, not simulation-reduced) is
    # far bigger, and its complement's tableau alone took minutes
    if not all(c.is_deterministic for _, c in candidates if not far_bigger(c.num_states)):
        complement()
    failure: TooManyStatesError | None = None
    built: dict[tuple, int] = {}  # the GBAs turned into LDBAs so far, names aside
    made: dict[int, tuple[Formula, Automaton | None, LDBA]] = {}  # by candidate, in order
    best: int | None = None  # the smallest LDBA so far
    # the smaller GBAs first: their LDBA bounds the raw LDBAs of the others
    for i in sorted(range(len(candidates)), key=lambda i: candidates[i][1].num_states):
        form, cand = candidates[i]
        if far_bigger(cand.num_states):
            continue
        if built.setdefault(cand.shape, i) != i:  # one hash of the shape: 500,000 edges
            continue  # forms often reduce to one GBA: its LDBA again, which loses the tie
        limit = max_states if best is None else min(max_states, RAW_FACTOR * best + 16)
        try:
            ldba = to_ldba(cand, max_states=limit, negation=negation)
        except TooManyStatesError as exc:
            failure = failure or (exc if limit == max_states else None)
            continue
        made[i] = (form, cand, ldba)
        best = ldba.num_states if best is None else min(best, ldba.num_states)
    results = [made[i] for i in sorted(made)]  # ties go to the earlier form, as they did
    if fragment is not None:  # last: the tableau's LDBA (better names) wins ties
        results.append((normalized, None, fragment))
    lap("ldba")
    # where the best LDBA still guesses (has Q_N), the constructions by progression may do
    # better; a deterministic LDBA from the tableau went through the same minimisation and
    # on the 863 formulas of the benchmarks was never beaten. Each is kept only where
    # strictly smaller (elsewhere the tableau's LDBA and its names stay).
    # each: its name, the construction, its states beside an LDBA of s, and whether it is
    # tried beside the G F / F G fragment's LDBA (the Master LDBA never beat that one)
    constructions: list[tuple[str, Callable[[int], list], Callable[[int], int], bool]] = [
        ("progression", lambda n: _progressed(forms, alphabet, n, max_states), _limit, True),
        (
            "master",
            lambda n: _guessed(normalized, alphabet, n, max_states, complement),
            _master_limit,
            False,
        ),
    ]
    for name, construct, limit, beside_fragment in constructions if simplify else []:
        leader = _choose(results) if results else None
        if leader is not None and not leader[2].q_n:
            break
        if leader is not None and leader[1] is None and not beside_fragment:
            continue
        smallest = max_states if leader is None else leader[2].num_states
        built = construct(min(max_states, limit(smallest)))
        results.extend(r for r in built if r[2].num_states < smallest)
        lap(name)
    if not results:  # every tableau passed its limit, and no progression DBA was built
        error = failure or too_big
        assert error is not None
        raise error
    normalized, chosen, ldba = _choose(results)
    if chosen is not None:
        gba = chosen
    elif candidates:
        gba = candidates[0][1]
    else:  # no tableau was built: the fragment's automaton is the only GBA there is
        gba = ldba.automaton
    return Translation(
        formula=formula,
        normalized=normalized,
        alphabet=alphabet,
        gba=gba,
        ldba=ldba,
        sinks=ldba.sinks,
        timings=MappingProxyType(timings),
    )


MASTER_WIDE_BELOW = 64
"""Beside an LDBA of at most this many states the Master GBA may have 8s + 16 states."""


def _limit(smallest: int) -> int:
    """The states a construction by progression may build beside an LDBA of ``smallest``."""
    return 4 * smallest + 16


def _master_limit(smallest: int) -> int:
    """``_limit``, and 8s + 16 beside a small LDBA (0048: its Master GBA has 267 states for
    an LDBA of 40, and gives 33); wider beside large LDBAs it cost seconds per formula (a
    247-state one: 8 s more, for nothing)."""
    return 8 * smallest + 16 if smallest <= MASTER_WIDE_BELOW else _limit(smallest)


def _accepts_by_reaching_true(aut: Automaton) -> bool:
    """Is ``aut`` deterministic with every accepting state a ``true`` self-loop (one that
    accepts whatever follows), so that its language is co-safety?"""
    if not aut.is_deterministic or not aut.acceptance:
        return False
    return all(aut.loops_on_everything(q) for f in aut.acceptance for q in f)


def _progressed(
    forms: list[Formula], alphabet: Alphabet, limit: int, max_states: int
) -> list[tuple[Formula, Automaton | None, LDBA]]:
    """The LDBAs of the progression DBAs of the forms in its fragment (none past ``limit``
    states): deterministic by construction, often far smaller than a breakpoint LDBA."""
    out: list[tuple[Formula, Automaton | None, LDBA]] = []
    for form in forms:
        dba = progression_dba(form, alphabet, limit)
        if dba is not None:
            dba = renumber(dba)  # numbered as a reduced GBA is, not in the order of its sets
            with contextlib.suppress(TooManyStatesError):
                out.append((form, dba, to_ldba(dba, max_states=max_states)))
    return out


def _guessed(
    form: Formula,
    alphabet: Alphabet,
    limit: int,
    max_states: int,
    complement: Callable[[], Automaton],
) -> list[tuple[Formula, Automaton | None, LDBA]]:
    """The LDBAs of the Master Theorem's GBA of ``form``, reduced and as built: it guesses
    which subformulas hold infinitely often or from some time on, which on nested patterns
    is far smaller than a breakpoint construction. Both are limit-deterministic, and either
    may give the smaller LDBA (five nested response patterns of the held-out set are 5-10 %
    smaller from the GBA as built, for 4 % more time over the 863 benchmark formulas). Only
    the direct construction: the variants and DBAs of ``to_ldba`` cost seconds on its
    hundreds of states."""
    gba = master_gba(form, alphabet, limit)
    if gba is None:
        return []
    reduced = reduce(gba, simulation=True)
    # the GBA as built only where the reduction changed it (else its LDBA again, a tie)
    cands = [reduced] if reduced.shape == gba.shape else [reduced, gba]
    out: list[tuple[Formula, Automaton | None, LDBA]] = []
    for cand in cands:
        with contextlib.suppress(TooManyStatesError):
            ldba = to_ldba(cand, max_states=max_states, negation=complement(), quick=True)
            out.append((form, cand, ldba))
    return out


def _recurrent(
    formula: Formula, alphabet: Alphabet, max_states: int
) -> tuple[int, Automaton] | None:
    """For ``G s ∧ G F g_1 ∧ … ∧ G F g_k ∧ χ`` (k ≥ 2): k and the reduced product of χ's
    reduced tableau GBA with the cyclic counter of the recurrences under S; None for other
    formulas, or where χ's tableau or the product passes ``max_states``."""
    split = recurrences(formula, alphabet)
    if split is None:
        return None
    counter = recurrence_counter(split.always, split.levels, alphabet)
    try:
        rest = reduce(tableau(split.rest, alphabet, max_states=max_states))
        return len(split.levels), reduce(product(rest, counter, max_states))
    except AutomatonError:  # too big, or a GBA with several initial states
        return None


def _optional_tableau(
    form: Formula, alphabet: Alphabet, max_states: int, expander: Expander, *, cyclic: bool
) -> Automaton | None:
    """The counter-degeneralized tableau (``cyclic``: k levels), or None above ``max_states``:
    an extra candidate, never a reason to fail."""
    try:
        return tableau(
            form,
            alphabet,
            max_states=max_states,
            degeneralize=True,
            cyclic=cyclic,
            expander=expander,
        )
    except TooManyStatesError:
        return None


def _choose(
    results: list[tuple[Formula, Automaton | None, LDBA]],
) -> tuple[Formula, Automaton | None, LDBA]:
    """The smallest LDBA; on ties the one with more accepting sets (the accepting frontier
    of Def. 7 then rewards each set separately), then the first."""
    return min(results, key=lambda r: (r[2].num_states, -len(r[2].acceptance)))
