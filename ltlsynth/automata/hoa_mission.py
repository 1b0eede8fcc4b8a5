"""An automaton as a mission: an HOA file (Owl's ``ltl2ldba``, Spot's ``ltl2tgba``, Seminator, or
written by hand) made into the learner's LDBA, as ``translate`` makes one from a formula.

The automaton is read (state- or transition-based Büchi or generalized Büchi; other acceptance
conditions are refused by the reader), given one initial state (several ``Start:`` states
become one new state with all their moves), its acceptance marks outside accepting cycles are
dropped (they are moot), and it is checked for limit-determinism (paper, Def. 4: from an
accepting state on, one successor per letter); the reason says which states break it. Q_N is
then determinised by ``to_ldba``'s subset construction, the non-deterministic moves into Q_D
becoming the learner's ε-jumps, and the result is finished (minimised, completed with a
rejecting sink) by the same pipeline as a translated formula. A file ``ltlsynth compile``
wrote (with its ``ltlsynth-q_n:`` header) is taken as the LDBA it describes.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ltlsynth.automata.analysis.graph import accepting_sccs
from ltlsynth.automata.analysis.limit_determinism import is_limit_deterministic, sink_components
from ltlsynth.automata.gba_to_ldba.to_ldba import to_ldba
from ltlsynth.automata.io.hoa import HoaFile, read_hoa
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.translate import exclusive_aps
from ltlsynth.errors import AutomatonError

__all__ = ["HoaMission", "hoa_mission", "hoa_propositions"]


@dataclass(frozen=True)
class HoaMission:
    """An HOA mission's LDBA beside the automaton as read, in the shape of a ``Translation``
    (``summarize`` reads both): ``formula`` is the HOA ``name:`` or the file."""

    formula: str
    normalized: str
    gba: Automaton
    ldba: LDBA
    timings: Mapping[str, float]


def hoa_propositions(text: str, source: str) -> tuple[str, ...]:
    """The propositions of the HOA automaton in ``text`` (its ``AP:``), in their order."""
    return _automaton(read_hoa(text, source)).alphabet.aps


def hoa_mission(
    text: str,
    source: str,
    *,
    exclusive: str | Iterable[str] = (),
    max_states: int = 10_000,
) -> HoaMission:
    """The learner's LDBA of the HOA automaton in ``text`` (see the module docstring);
    ``exclusive`` as for ``translate``. AutomatonError naming ``source`` when it cannot be
    one: malformed, not (generalized) Büchi, not limit-deterministic (with the reason)."""
    clock = time.perf_counter()
    read = read_hoa(text, source)
    chosen = exclusive_aps(exclusive, _automaton(read).alphabet.aps)
    if chosen:
        read = read_hoa(text, source, exclusive=chosen)
    parsed = time.perf_counter()
    given = read.automaton
    if isinstance(given, LDBA):
        aut = given.automaton
        ldba = LDBA(aut, given.q_n, given.q_d, sink_components(aut))
    else:
        if given.epsilon:  # jumps are ours only, and only with the partition they leave
            raise AutomatonError(f"{source}: ltlsynth-epsilon: needs ltlsynth-q_n: as well")
        aut = _prepared(given, read.origin)
        describe = _describer(aut, read.origin)
        verdict = is_limit_deterministic(aut, describe)
        if not verdict:
            raise AutomatonError(
                f"{source}: the automaton is not limit-deterministic: {verdict.reason}; from "
                "an accepting state on it must have one successor per letter (make it "
                "semi-deterministic first, e.g. with Seminator or Owl's ltl2ldba)"
            )
        ldba = to_ldba(aut, max_states=max_states)
    done = time.perf_counter()
    name = read.name if read.name else source
    return HoaMission(
        formula=name,
        normalized=f"(an automaton: HOA {source})",
        gba=aut,
        ldba=ldba,
        timings=MappingProxyType({"read": parsed - clock, "ldba": done - parsed}),
    )


def _automaton(read: HoaFile) -> Automaton:
    given = read.automaton
    return given.automaton if isinstance(given, LDBA) else given


def _describer(aut: Automaton, origin: tuple[int, ...]) -> Callable[[int], str]:
    """How a reason names state q: by its HOA state (and the name there, if any)."""

    def describe(q: int) -> str:
        if q >= len(origin):
            return "the initial choice"
        name = aut.names[q] if aut.names else ""
        text = f"HOA state {origin[q]}"
        return text if name == text or not name else f'{text} "{name}"'

    return describe


def _prepared(aut: Automaton, origin: tuple[int, ...]) -> Automaton:
    """``aut`` (without ε-jumps) with one initial state, every state named, one accepting set
    at least, and no marks outside accepting cycles; the language is unchanged."""
    n = aut.num_states
    names = [
        (aut.names[q] if aut.names and aut.names[q] else f"HOA state {origin[q]}") for q in range(n)
    ]
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    initial = sorted(aut.initial)
    acceptance = list(aut.acceptance) or [frozenset(range(n))]  # "Acceptance: 0 t"
    if len(initial) > 1:  # the choice of the Start: states is the first move's choice
        edges += [(n, e.dst, e.guard) for q in initial for e in aut.out(q)]
        names.append("start: one of " + ", ".join(names[q] for q in initial))
        initial = [n]
        n += 1
    widened = Automaton.build(aut.alphabet, n, initial, edges, acceptance, names=names)
    cycles = frozenset().union(*accepting_sccs(widened))
    return Automaton.build(
        aut.alphabet, n, initial, edges, [f & cycles for f in acceptance], names=names
    )
