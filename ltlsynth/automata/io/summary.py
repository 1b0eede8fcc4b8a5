"""What ``ltlsynth compile`` reports about a translation: sizes, parts, sub-tasks, times.

``summarize`` turns a ``Translation`` (see ``translate``) into a frozen ``Summary``
that renders as a plain-text table (``to_text``) or one JSON object (``to_json``).
Each non-sink LDBA state is a *sub-task*: the module the learner trains there, with
the guard that keeps the automaton in the state and the guards (or ε-jumps) that
leave it, toward which state.
"""

from __future__ import annotations

import json
import sys
import textwrap
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

from ltlsynth.automata.model.guards import format_guard
from ltlsynth.automata.model.ldba import LDBA

__all__ = [
    "EXCLUSIVE_NOTE",
    "FORMULA_CHARS",
    "LISTED_EXITS",
    "Exit",
    "SubTask",
    "Summary",
    "summarize",
]

LISTED_EXITS = 1000
"""The text summary lists sub-tasks until this many exits are listed and counts the rest:
the 1,000-term U chain has 500,500 edges, whose guards would print as 1.3 GB of text (the
paper's Victoria mission without exclusive labels, the largest of specs/, has 691)."""

LISTED_CHARS = 200_000
"""... or until their guards fill this many characters: the U chain's first 1,000 exits
alone, each guard one literal longer than the last, would print as 3.9 MB."""

FORMULA_CHARS = 100_000
"""The formula and its normalized form are printed up to this many characters: the
normalized form of ``p0 <-> (p1 <-> …)`` repeats each operand twice per level (30 levels:
2^30 copies of the innermost), where the formula itself is as long as its input."""

EXCLUSIVE_NOTE = (
    "without --exclusive every combination of the {n} propositions is a letter; when they "
    "are map labels (at most one holds at a time), '--exclusive all' typically shrinks the "
    "automaton: Spot needs 8 states for Melas and 48 for the 12-target Victoria mission "
    "without the assumption, 4 and 14 with it"
)
"""The note shown when exclusive labels were not used (``{n}``: the number of propositions)."""


@dataclass(frozen=True)
class Exit:
    """One way out of a sub-task: a guard (or an ε-jump) toward another state."""

    guard: str
    target: int
    epsilon: bool = False
    sink: bool = False


@dataclass(frozen=True)
class SubTask:
    """The module trained in one non-sink state: where it stays and how it leaves."""

    state: int
    name: str
    part: str  # "Q_N" or "Q_D"
    initial: bool
    accepting: tuple[int, ...]  # 1-based indices j of the sets F_j holding the state
    stay: str | None  # guard of the self-loop, None when the state cannot stay
    exits: tuple[Exit, ...]
    unlisted: int = 0  # exits beyond the listing (``summarize``'s ``listed``)


@dataclass(frozen=True)
class Summary:
    """Sizes and structure of a translation, for people (``to_text``) and scripts (``to_json``)."""

    formula: str
    normalized: str
    propositions: tuple[str, ...]
    exclusive: tuple[str, ...]
    letters: int
    gba_states: int
    states: int
    edges: int
    initial: int
    accepting_sets: int
    accepting_states: tuple[tuple[int, ...], ...]
    q_n: tuple[int, ...]
    q_d: tuple[int, ...]
    epsilon: tuple[tuple[int, int], ...]
    sink_states: tuple[int, ...]
    deterministic: bool
    subtasks: tuple[SubTask, ...]  # the listed ones, in state order
    modules: int  # sub-tasks in all, listed or not
    unlisted_exits: int  # exits of the sub-tasks not listed, or not wholly
    timings: tuple[tuple[str, float], ...]
    total_seconds: float
    notes: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary (counts beside the state lists)."""
        d = asdict(self)
        d["accepting_states"] = [list(f) for f in self.accepting_states]
        d["q_n_size"], d["q_d_size"] = len(self.q_n), len(self.q_d)
        d["epsilon_edges"] = len(self.epsilon)
        d["epsilon"] = [list(p) for p in self.epsilon]
        d["timings"] = dict(self.timings)
        return d

    def to_json(self, indent: int | None = 2) -> str:
        """The summary as one JSON object."""
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False)

    def to_text(self, *, times: bool = True, unicode: bool = False) -> str:
        """A plain-text table; ``times=False`` leaves out the (machine-dependent) timings."""
        arrow = "→" if unicode else "->"

        def st(q: int) -> str:
            return f"q{q}"

        rows: list[tuple[str, str]] = [
            ("formula", self.formula),
            ("normalized", self.normalized),
            ("propositions", " ".join(self.propositions) or "(none)"),
            ("exclusive", " ".join(self.exclusive) or "(none)"),
            ("letters", _count(self.letters)),
            ("GBA states", str(self.gba_states)),
            ("LDBA states", f"{self.states} (|Q_N| = {len(self.q_n)}, |Q_D| = {len(self.q_d)})"),
            ("edges", str(self.edges)),
            ("initial state", st(self.initial)),
        ]
        acc = "; ".join(
            f"F{j + 1} = {{{', '.join(map(st, f))}}}" for j, f in enumerate(self.accepting_states)
        )
        rows.append(("accepting sets", f"{self.accepting_sets}" + (f": {acc}" if acc else "")))
        eps = ", ".join(f"{st(s)} {arrow} {st(d)}" for s, d in self.epsilon)
        rows.append(("ε-edges", f"{len(self.epsilon)}" + (f": {eps}" if eps else "")))
        sinks = ", ".join(map(st, self.sink_states))
        rows.append(("sink states", f"{len(self.sink_states)}" + (f": {sinks}" if sinks else "")))
        rows.append(("deterministic", "yes" if self.deterministic else "no (ε-jumps)"))
        if times:
            phases = ", ".join(f"{k} {v:.3f} s" for k, v in self.timings)
            rows.append(
                ("time", f"{self.total_seconds:.3f} s" + (f" ({phases})" if phases else ""))
            )
        width = max(len(k) for k, _ in rows)
        out = [f"{k.ljust(width)}  {v}" for k, v in rows]
        out.append("")
        out.append(f"sub-tasks: {self.modules} modules, one per non-sink state")
        for t in self.subtasks:
            tags = [t.part]
            if t.initial:
                tags.insert(0, "initial")
            if t.accepting:
                tags.append("accepting " + ",".join(f"F{j}" for j in t.accepting))
            named = (
                t.name
                if t.name == st(t.state)
                else f"{st(t.state)} {json.dumps(t.name, ensure_ascii=False)}"
            )
            head = f"  {named} ({', '.join(tags)})"
            head += f": stays on {t.stay}" if t.stay is not None else ": cannot stay"
            out.append(head)
            for e in t.exits:
                target = st(e.target) + (" (sink)" if e.sink else "")
                out.append(f"      {'ε' if e.epsilon else e.guard} {arrow} {target}")
            if t.unlisted:
                out.append(f"      … {t.unlisted:,} more exits")
        unlisted_tasks = self.modules - len(self.subtasks)
        if unlisted_tasks or self.unlisted_exits:
            parts = [f"{unlisted_tasks:,} more sub-tasks"] if unlisted_tasks else []
            parts += [f"{self.unlisted_exits:,} exits in all"] if self.unlisted_exits else []
            out.append(
                f"  … {' and '.join(parts)} not listed "
                "(-o FILE.hoa, -o FILE.json or --json: the whole automaton)"
            )
        for note in self.notes:
            out.append("")
            out += textwrap.wrap(f"note: {note}", width=96, subsequent_indent="      ")
        return "\n".join(out) + "\n"


def _text(x: Any, unicode: bool) -> str:
    """A formula's text, cut at ``FORMULA_CHARS`` characters with its whole length told."""
    if isinstance(x, str):
        return x
    from ltlsynth.logic.printer import printed_length, to_string

    length = printed_length(x, unicode=unicode)
    if length <= FORMULA_CHARS:
        return to_string(x, unicode=unicode)
    return to_string(x, unicode=unicode, limit=FORMULA_CHARS) + f" ({length:,} characters)"


def _timings(raw: Any) -> tuple[tuple[tuple[str, float], ...], float]:
    items = list(raw.items()) if isinstance(raw, Mapping) else list(raw or ())
    phases = tuple((str(k), float(v)) for k, v in items if str(k) != "total")
    total = dict(items).get("total")
    return phases, float(total) if total is not None else sum(v for _, v in phases)


def _count(letters: int) -> str:
    """A letter count as text: the number, or past a billion its power of two (``2^1000``,
    ``41 × 2^60``: 30 digits say less than the exponent)."""
    if letters < 10**9:
        return str(letters)
    twos = (letters & -letters).bit_length() - 1
    odd = letters >> twos
    return f"2^{twos}" if odd == 1 else f"{odd} × 2^{twos}"


def summarize(
    translation: Any, *, style: str = "spot", listed: int | None = None, advise: bool = True
) -> Summary:
    """The summary of a ``Translation`` (its LDBA, GBA, formula, times); guards in ``style``.
    With ``listed``, sub-tasks are listed in state order until that many exits are, or their
    guards fill ``LISTED_CHARS``, and the rest only counted: their guards are never printed.
    ``advise=False`` leaves out ``EXCLUSIVE_NOTE`` (a map decided which labels are exclusive)."""
    ldba: LDBA = translation.ldba
    aut = ldba.automaton
    alph = aut.alphabet
    unicode = style == "unicode"
    sinks = frozenset(ldba.sinks)
    budget = sys.maxsize if listed is None else listed  # exits still to list
    chars = sys.maxsize if listed is None else LISTED_CHARS  # guard text still to print
    subtasks = []
    modules = unlisted = 0
    for q in range(aut.num_states):
        if q in sinks:
            continue
        modules += 1
        moves = [(e.dst in sinks, False, e.dst, e.guard) for e in aut.out(q) if e.dst != q]
        moves += [(d in sinks, True, d, None) for d in aut.epsilon_targets(q)]
        if budget <= 0 or chars <= 0:  # past the listing: counted only
            unlisted += len(moves)
            continue
        moves.sort(key=lambda m: m[:3])  # progress first, failure last
        exits: list[Exit] = []
        for sink, epsilon, d, g in moves:
            if budget <= 0 or chars <= 0:
                break
            text = "ε" if epsilon else format_guard(g, alph, style)
            exits.append(Exit(text, d, epsilon=epsilon, sink=sink))
            budget -= 1
            chars -= len(text)
        unlisted += len(moves) - len(exits)
        loop = [e.guard for e in aut.out(q) if e.dst == q]
        subtasks.append(
            SubTask(
                state=q,
                name=aut.names[q] if aut.names and aut.names[q] else f"q{q}",
                part="Q_N" if q in ldba.q_n else "Q_D",
                initial=q == ldba.initial,
                accepting=tuple(j + 1 for j, f in enumerate(aut.acceptance) if q in f),
                stay=format_guard(loop[0], alph, style) if loop else None,
                exits=tuple(exits),
                unlisted=len(moves) - len(exits),
            )
        )
    notes = []
    if advise and not alph.exclusive and len(alph.aps) >= 2:
        notes.append(EXCLUSIVE_NOTE.format(n=len(alph.aps)))
    phases, total = _timings(getattr(translation, "timings", ()))
    gba = getattr(translation, "gba", None)
    return Summary(
        formula=_text(translation.formula, unicode),
        normalized=_text(getattr(translation, "normalized", translation.formula), unicode),
        propositions=alph.aps,
        exclusive=tuple(a for a in alph.aps if a in alph.exclusive),
        letters=alph.size,
        gba_states=gba.num_states if gba is not None else aut.num_states,
        states=aut.num_states,
        edges=len(aut.edges),
        initial=ldba.initial,
        accepting_sets=len(aut.acceptance),
        accepting_states=tuple(tuple(sorted(f)) for f in aut.acceptance),
        q_n=tuple(sorted(ldba.q_n)),
        q_d=tuple(sorted(ldba.q_d)),
        epsilon=aut.epsilon,
        sink_states=tuple(sorted(sinks)),
        deterministic=not aut.epsilon,
        subtasks=tuple(subtasks),
        modules=modules,
        unlisted_exits=unlisted,
        timings=phases,
        total_seconds=total,
        notes=tuple(notes),
    )
