"""HOA v1 (Hanoi Omega-Automata format) export and import.

``to_hoa`` writes state-based (generalized) Büchi automata with labels exact over
2^AP, so Spot and Owl read them. HOA has no ε-edges, so each jump q →ε p is folded
into labelled edges q --g--> r for every p --g--> r (language-preserving). Our own
optional lower-case headers let ``from_hoa`` restore the exact automaton or LDBA:

- ``ltlsynth-exclusive: "t1" "t2"`` — the mutually exclusive propositions;
- ``ltlsynth-q_n: …`` and ``ltlsynth-sinks: …`` — an LDBA's Q_N and sink set N;
- ``ltlsynth-epsilon: q p …`` — the ε-jumps, as (source, target) pairs;
- ``ltlsynth-own-edges: c_0 c_1 …`` — per state, how many of its edge lines are its own
  (the rest are folded copies of its ε-targets' edges and are skipped on reading).

``from_hoa`` also reads other tools' output: transition- or state-based acceptance,
generalized Büchi ``Inf(0)&Inf(1)``, ``t``/``f``, aliases, implicit labels, state labels,
several ``Start:`` lines, comments. Transition-based acceptance is made state-based by
splitting each state by the marks of the edge that enters it; ``read_hoa`` also says which
HOA state each state comes from, and the ``name:`` header.
"""

from __future__ import annotations

import re
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

import networkx as nx

from ltlsynth.automata.io.hoa_labels import (
    LabelError,
    LabelParser,
    Token,
    excluded_label,
    hoa_label,
)
from ltlsynth.automata.model.alphabet import Alphabet, Guard
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.errors import AutomatonError

__all__ = [
    "MAX_STATES",
    "HoaFile",
    "from_hoa",
    "looks_like_hoa",
    "parse_hoa_label",
    "read_hoa",
    "rejecting_sink",
    "to_hoa",
]

MAX_STATES = 1_000_000
"""``from_hoa`` refuses more states than this (a typo in ``States:`` must not exhaust memory)."""


# ---------------------------------------------------------------------------------------
# Writing


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def rejecting_sink(aut: Automaton, candidates: Iterable[int] | None = None) -> int | None:
    """The first state with a lone ``true`` self-loop outside some accepting set, if any."""
    pool = sorted(candidates) if candidates is not None else range(aut.num_states)
    for q in pool:
        if aut.loops_on_everything(q) and any(q not in f for f in aut.acceptance):
            return q
    return None


def _disjoint(guards: list[Guard]) -> bool:
    if not guards:
        return True
    seen = guards[0]
    for g in guards[1:]:
        if seen & g:
            return False
        seen |= g
    return True


def _semi_deterministic(aut: Automaton, lines: list[list[tuple[int, Guard]]]) -> bool:
    """Deterministic from every accepting SCC on (HOA's reading of semi-determinism)."""
    graph = nx.DiGraph()
    graph.add_nodes_from(range(aut.num_states))
    graph.add_edges_from((q, d) for q, es in enumerate(lines) for d, _ in es)
    accepting: set[int] = set()
    for scc in nx.strongly_connected_components(graph):
        q = next(iter(scc))
        cyclic = len(scc) > 1 or graph.has_edge(q, q)
        if cyclic and all(scc & f for f in aut.acceptance):
            accepting |= scc
    reach = set(accepting)
    for q in accepting:
        reach |= nx.descendants(graph, q)
    return all(_disjoint([g for _, g in lines[q]]) for q in reach)


def to_hoa(aut_or_ldba: Automaton | LDBA, name: str | None = None) -> str:
    """HOA v1 text of an automaton or LDBA, exact over 2^AP, with our restoring headers."""
    ldba = aut_or_ldba if isinstance(aut_or_ldba, LDBA) else None
    aut = ldba.automaton if ldba is not None else aut_or_ldba
    alph = aut.alphabet
    n = aut.num_states
    has_excluded = len(alph.exclusive) >= 2
    sink = None
    if has_excluded:
        sink = rejecting_sink(aut, ldba.sinks if ldba is not None else None)

    # Edge lines: own edges (plus the excluded letters to the sink), then folded ε copies.
    own: list[list[tuple[int, Guard, str]]] = []
    folded: list[list[tuple[int, Guard, str]]] = []
    for q in range(n):
        lines = [
            (e.dst, e.guard, hoa_label(e.guard, alph, with_excluded=e.dst == sink))
            for e in aut.out(q)
        ]
        if sink is not None and all(e.dst != sink for e in aut.out(q)):
            lines.append((sink, alph.false, excluded_label(alph)))
        own.append(lines)
        folded.append(
            [(e.dst, e.guard, hoa_label(e.guard, alph)) for p in _jumps(aut, q) for e in aut.out(p)]
        )
    every = [[(d, g) for d, g, _ in own[q] + folded[q]] for q in range(n)]
    deterministic = len(aut.initial) == 1 and all(_disjoint([g for _, g in es]) for es in every)
    complete = (not has_excluded or sink is not None) and all(
        alph.union(g for _, g in es) == alph.true for es in every
    )
    props = ["trans-labels", "explicit-labels", "state-acc"]
    if deterministic:
        props.append("deterministic")
    elif _semi_deterministic(aut, every):
        props.append("semi-deterministic")
    if complete:
        props.append("complete")

    f = len(aut.acceptance)
    out = ["HOA: v1"]
    if name is not None:
        out.append(f"name: {_quote(name)}")
    out.append(f"States: {n}")
    out += [f"Start: {q}" for q in sorted(aut.initial)]
    out.append(" ".join([f"AP: {len(alph.aps)}", *map(_quote, alph.aps)]).rstrip())
    if f == 0:
        out += ["acc-name: all", "Acceptance: 0 t"]
    elif f == 1:
        out += ["acc-name: Buchi", "Acceptance: 1 Inf(0)"]
    else:
        cond = "&".join(f"Inf({j})" for j in range(f))
        out += [f"acc-name: generalized-Buchi {f}", f"Acceptance: {f} {cond}"]
    out.append("properties: " + " ".join(props))
    out.append('tool: "ltlsynth"')
    if alph.exclusive:
        excl = [a for a in alph.aps if a in alph.exclusive]
        out.append(" ".join(["ltlsynth-exclusive:", *map(_quote, excl)]))
    if ldba is not None:
        out.append(" ".join(["ltlsynth-q_n:", *map(str, sorted(ldba.q_n))]))
        out.append(" ".join(["ltlsynth-sinks:", *map(str, sorted(ldba.sinks))]))
    if aut.epsilon:
        out.append(" ".join(["ltlsynth-epsilon:", *(f"{s} {d}" for s, d in aut.epsilon)]))
        out.append(" ".join(["ltlsynth-own-edges:", *(str(len(own[q])) for q in range(n))]))
    out.append("--BODY--")
    for q in range(n):
        head = f"State: {q}"
        if aut.names:
            head += f" {_quote(aut.names[q])}"
        sets = [str(j) for j, fj in enumerate(aut.acceptance) if q in fj]
        if sets:
            head += " {" + " ".join(sets) + "}"
        out.append(head)
        out += [f"[{label}] {d}" for d, _, label in own[q] + folded[q]]
    out.append("--END--")
    return "\n".join(out) + "\n"


def _jumps(aut: Automaton, q: int) -> list[int]:
    """States reachable from q by one or more ε-jumps (its ε-closure without q), ascending."""
    seen: set[int] = set()
    todo = list(aut.epsilon_targets(q))
    while todo:
        p = todo.pop()
        if p not in seen:
            seen.add(p)
            todo.extend(aut.epsilon_targets(p))
    seen.discard(q)
    return sorted(seen)


# ---------------------------------------------------------------------------------------
# Reading: tokens

_TOKEN = re.compile(
    r"""
    (?P<ws>[ \t\r\f\v]+)
  | (?P<nl>\n)
  | (?P<comment>/\*)
  | (?P<string>")
  | (?P<marker>--(?:BODY|END|ABORT)--)
  | (?P<header>[A-Za-z_][A-Za-z0-9_.-]*:)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_.-]*)
  | (?P<int>[0-9]+)
  | (?P<alias>@[A-Za-z0-9_-]+)
  | (?P<punct>[\[\]{}()!&|])
    """,
    re.VERBOSE,
)


_KINDS = {
    "marker": "",
    "header": "HEADER",
    "ident": "IDENT",
    "int": "INT",
    "alias": "ALIAS",
    "punct": "PUNCT",
}
"""The token kind of each group of ``_TOKEN`` that is a token (a marker is named by its word)."""


class _HoaError(Exception):
    def __init__(self, line: int, col: int, message: str) -> None:
        super().__init__(message)
        self.line, self.col, self.message = line, col, message


def _tokenize(text: str) -> list[Token]:
    tokens: list[Token] = []
    pos, line, line_start = 0, 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        col = pos - line_start + 1
        if not m:
            raise _HoaError(line, col, f"unexpected character {text[pos]!r}")
        kind = m.lastgroup
        if kind == "int" and len(m.group()) > 1 and m.group()[0] == "0":
            raise _HoaError(line, col, f"number {m.group()} has a leading zero (not HOA v1)")
        if kind == "ws":
            pos = m.end()
        elif kind == "nl":
            pos, line, line_start = m.end(), line + 1, m.end()
        elif kind == "comment":
            depth, i, start_line = 1, m.end(), line
            while depth:
                if i >= len(text):
                    raise _HoaError(start_line, col, "comment '/*' is never closed")
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    if text[i] == "\n":
                        line, line_start = line + 1, i + 1
                    i += 1
            pos = i
        elif kind == "string":
            i, chars, start_line = m.end(), [], line
            while True:
                if i >= len(text):
                    raise _HoaError(start_line, col, "string is never closed")
                c = text[i]
                if c == '"':
                    break
                if c == "\\" and i + 1 < len(text):
                    i += 1
                    c = text[i]
                if c == "\n":
                    line, line_start = line + 1, i + 1
                chars.append(c)
                i += 1
            tokens.append(Token("STRING", "".join(chars), start_line, col))
            pos = i + 1
        else:
            word = m.group()
            k = _KINDS[kind] or word.strip("-")  # BODY, END, ABORT
            tokens.append(Token(k, word[:-1] if k == "HEADER" else word, line, col))
            pos = m.end()
    tokens.append(Token("EOF", "", line, pos - line_start + 1))
    return tokens


# ---------------------------------------------------------------------------------------
# Reading: parser


@dataclass
class _Edge:
    dst: int
    label: tuple[int, int] | None  # token range of the label, None when implicit
    marks: frozenset[int]
    token: Token


@dataclass
class _State:
    token: Token
    label: tuple[int, int] | None = None
    name: str | None = None
    marks: frozenset[int] = frozenset()
    edges: list[_Edge] = field(default_factory=list)


@dataclass
class _Header:
    states: int | None = None
    starts: list[tuple[int, Token]] = field(default_factory=list)
    aps: list[str] | None = None
    ap_token: Token | None = None
    aliases: dict[str, tuple[int, int]] = field(default_factory=dict)
    acceptance: list[int] | None = None  # set index of each F_j; [-1] for "f"
    name: str | None = None
    ours: dict[str, tuple[Token, list[Token]]] = field(default_factory=dict)
    seen: set[str] = field(default_factory=set)  # the items of ``_ONCE`` met so far


_ONCE = {"States", "AP", "Acceptance", "acc-name", "tool", "name"}
"""Header items HOA v1 allows at most once (``Start:``, ``Alias:``, ``properties:`` repeat)."""

_OURS = {"ltlsynth-exclusive", "ltlsynth-q_n", "ltlsynth-sinks", "ltlsynth-epsilon"}
_OURS |= {"ltlsynth-own-edges"}


class _Parser:
    def __init__(self, tokens: list[Token]) -> None:
        self.t = tokens
        self.i = 0
        self.sets = 0  # the acceptance sets the header declared: marks must lie below

    def peek(self) -> Token:
        return self.t[self.i]

    def next(self) -> Token:
        tok = self.t[self.i]
        if tok.kind != "EOF":
            self.i += 1
        return tok

    def fail(self, tok: Token, message: str) -> _HoaError:
        return _HoaError(tok.line, tok.col, message)

    def expect(self, kind: str, what: str, text: str | None = None) -> Token:
        tok = self.next()
        if tok.kind != kind or (text is not None and tok.text != text):
            raise self.fail(tok, f"expected {what}, got {_show(tok)}")
        return tok

    def integer(self, what: str) -> int:
        return int(self.expect("INT", what).text)

    # -- header ---------------------------------------------------------------------
    def header(self) -> _Header:
        first = self.peek()
        if first.kind != "HEADER" or first.text != "HOA":
            raise self.fail(first, f"expected 'HOA: v1' at the start, got {_show(first)}")
        self.next()
        version = self.expect("IDENT", "a format version such as v1")
        if not version.text.startswith("v1"):
            raise self.fail(version, f"unsupported HOA version {version.text!r} (expected v1)")
        h = _Header()
        while True:
            tok = self.next()
            if tok.kind == "BODY":
                return h
            if tok.kind != "HEADER":
                raise self.fail(tok, f"expected a header item or --BODY--, got {_show(tok)}")
            name = tok.text
            if name in _ONCE:
                if name in h.seen:
                    raise self.fail(tok, f"header {name}: given twice (HOA v1 allows it once)")
                h.seen.add(name)
            if name == "States":
                h.states = self.integer("a number of states")
            elif name == "Start":
                h.starts.append((self.integer("an initial state"), tok))
                if self.peek().text == "&" and self.peek().kind == "PUNCT":
                    raise self.fail(
                        self.peek(), "alternating automata (Start: with '&') are not supported"
                    )
            elif name == "AP":
                count_tok = self.peek()
                count = self.integer("the number of propositions")
                aps = []
                while self.peek().kind == "STRING":
                    aps.append(self.next().text)
                if len(aps) != count:
                    raise self.fail(
                        count_tok, f"AP: declares {count} propositions, lists {len(aps)}"
                    )
                h.aps, h.ap_token = aps, tok
            elif name == "Alias":
                alias = self.expect("ALIAS", "an alias name such as @a")
                if alias.text in h.aliases:
                    raise self.fail(alias, f"alias {alias.text} is defined twice")
                start = self.i
                self._skip_values()
                h.aliases[alias.text] = (start, self.i)
            elif name == "Acceptance":
                count = self.peek()
                self.sets = self.integer("the number of acceptance sets")
                h.acceptance = self.acceptance(self.sets, count)
            elif name == "name":
                h.name = self.expect("STRING", "the automaton's name, a quoted string").text
            elif name in _OURS:
                values = []
                while self.peek().kind in ("INT", "STRING", "IDENT"):
                    values.append(self.next())
                h.ours[name] = (tok, values)
            elif name[0].isupper():
                raise self.fail(tok, f"unsupported header {name}: (not part of HOA v1)")
            else:
                self._skip_values()

    def _skip_values(self) -> None:
        while self.peek().kind not in ("HEADER", "BODY", "EOF"):
            self.next()

    def acceptance(self, count: int, count_tok: Token) -> list[int]:
        """The sets of an ``Acceptance:`` condition after its count: ``t``, ``f``, or a
        conjunction of ``Inf(n)`` (parentheses and ``t`` conjuncts allowed); anything else is
        refused with the advice to convert it."""
        start = self.i
        self._skip_values()
        toks = self.t[start : self.i]
        if not toks:
            raise self.fail(self.peek(), "Acceptance: needs a condition after the set count")
        compact = "".join(t.text for t in toks)
        if compact == "t":
            return []
        if compact == "f":
            return [-1]
        sets = _inf_conjunction(compact)
        if sets is None:
            raise self.fail(
                toks[0],
                f"acceptance condition {compact!r} is not (generalized) Büchi; convert it "
                "first, e.g. with 'autfilt -B'",
            )
        bad = [s for s in sets if s >= count]
        if bad:
            raise self.fail(count_tok, f"acceptance set {bad[0]} used but only {count} declared")
        return sets

    # -- body -----------------------------------------------------------------------
    def label(self) -> tuple[int, int]:
        open_tok = self.next()  # '['
        start = self.i
        depth = 0
        while True:
            tok = self.peek()
            if tok.kind in ("EOF", "HEADER", "END", "BODY"):
                raise self.fail(open_tok, "label '[' is never closed")
            if tok.kind == "PUNCT" and tok.text == "]" and depth == 0:
                end = self.i
                self.next()
                if end == start:
                    raise self.fail(tok, "empty label '[]'")
                return start, end
            if tok.kind == "PUNCT" and tok.text == "(":
                depth += 1
            if tok.kind == "PUNCT" and tok.text == ")":
                depth -= 1
            self.next()

    def marks(self) -> frozenset[int]:
        if not (self.peek().kind == "PUNCT" and self.peek().text == "{"):
            return frozenset()
        self.next()
        out = set()
        while self.peek().kind == "INT":
            tok = self.next()
            if int(tok.text) >= self.sets:
                raise self.fail(
                    tok,
                    f"acceptance mark {tok.text} out of range (Acceptance: declares {self.sets})",
                )
            out.add(int(tok.text))
        self.expect("PUNCT", "'}' closing the acceptance marks", "}")
        return frozenset(out)

    def body(self) -> dict[int, _State]:
        states: dict[int, _State] = {}
        current: _State | None = None
        while True:
            tok = self.peek()
            if tok.kind == "END":
                self.next()
                return states
            if tok.kind == "ABORT":
                raise self.fail(tok, "the automaton was aborted (--ABORT--)")
            if tok.kind == "EOF":
                raise self.fail(tok, "missing --END-- at the end of the body")
            if tok.kind == "HEADER" and tok.text == "State":
                self.next()
                label = self.label() if self.peek().text == "[" else None
                num_tok = self.peek()
                q = self.integer("a state number")
                if q in states:
                    raise self.fail(num_tok, f"state {q} is defined twice")
                name = self.next().text if self.peek().kind == "STRING" else None
                current = _State(num_tok, label, name, self.marks())
                states[q] = current
                continue
            if current is None:
                raise self.fail(tok, f"expected 'State:' or --END--, got {_show(tok)}")
            label = self.label() if tok.kind == "PUNCT" and tok.text == "[" else None
            dst_tok = self.peek()
            dst = self.integer("a target state")
            if self.peek().kind == "PUNCT" and self.peek().text == "&":
                raise self.fail(
                    self.peek(), "alternating automata (conjunctive targets) are not supported"
                )
            current.edges.append(_Edge(dst, label, self.marks(), dst_tok))


def _inf_conjunction(compact: str) -> list[int] | None:
    """The sets n of a condition (blanks removed) that is a conjunction of ``Inf(n)`` and
    ``t``, parenthesized in any way; None for anything else."""
    sets: list[int] = []
    depth, operand = 0, True  # operand: an item (or '(') comes next, else '&' or ')'
    for tok in re.findall(r"Inf\(\d+\)|.", compact):
        if operand and tok == "(":
            depth += 1
        elif operand and (tok == "t" or tok.startswith("Inf(")):
            if tok != "t":
                sets.append(int(tok[4:-1]))
            operand = False
        elif not operand and tok == "&":
            operand = True
        elif not operand and tok == ")" and depth:
            depth -= 1
        else:
            return None
    return sets if not operand and not depth else None


def _show(tok: Token) -> str:
    if tok.kind == "EOF":
        return "end of file"
    if tok.kind == "HEADER":
        return f"'{tok.text}:'"
    if tok.kind == "STRING":
        return f'"{tok.text}"'
    return f"{tok.text!r}"


@dataclass(frozen=True)
class HoaFile:
    """What ``read_hoa`` found: the automaton (an ``LDBA`` with our headers), the HOA state
    each of its states comes from (transition marks split states), and the ``name:``."""

    automaton: Automaton | LDBA
    origin: tuple[int, ...]
    name: str | None


_HOA_START = re.compile(r"\A\ufeff?\s*(?:/\*.*?\*/\s*)*HOA:", re.DOTALL)


def looks_like_hoa(text: str) -> bool:
    """Does ``text`` start (after blanks and ``/* comments */``) with the ``HOA:`` header?"""
    return _HOA_START.match(text) is not None


def from_hoa(text: str, source: str = "<hoa>") -> Automaton | LDBA:
    """Read one HOA v1 automaton with (generalized) Büchi acceptance.

    Returns an ``LDBA`` when the text carries our ``ltlsynth-q_n`` header, else an
    ``Automaton``. Malformed input raises ``AutomatonError`` with ``SOURCE:LINE:COL``.
    """
    return read_hoa(text, source).automaton


def read_hoa(text: str, source: str = "<hoa>", exclusive: Iterable[str] = ()) -> HoaFile:
    """``from_hoa`` with the origin of each state and the name; ``exclusive`` (propositions of
    ``AP:``) are read as mutually exclusive, besides those of ``ltlsynth-exclusive:``, so the
    letters with two of them are dropped from every label."""
    try:
        return _read(text, frozenset(exclusive))
    except _HoaError as exc:
        raise AutomatonError(f"{source}:{exc.line}:{exc.col}: {exc.message}") from None
    except LabelError as exc:
        raise AutomatonError(f"{source}:{exc.token.line}:{exc.token.col}: {exc.message}") from None


def _read(text: str, extra_exclusive: frozenset[str]) -> HoaFile:
    tokens = _tokenize(text.removeprefix("\ufeff"))  # a byte-order mark, as editors write
    p = _Parser(tokens)
    h = p.header()
    body_tok = tokens[p.i - 1]
    states = p.body()
    extra = p.peek()
    if extra.kind != "EOF":
        raise p.fail(extra, "text after --END-- (only one automaton per file is read)")
    if h.aps is None:
        h.aps = []
    if h.acceptance is None:
        raise p.fail(body_tok, "missing 'Acceptance:' header")

    ours = {k: [t.text for t in v] for k, (_, v) in h.ours.items()}
    exclusive = ours.get("ltlsynth-exclusive", [])
    try:
        alphabet = Alphabet(tuple(h.aps), frozenset(exclusive) | extra_exclusive)
    except AutomatonError as exc:
        tok = h.ours["ltlsynth-exclusive"][0] if exclusive else (h.ap_token or body_tok)
        raise p.fail(tok, str(exc)) from None

    referenced = [q for q, _ in h.starts] + list(states)
    referenced += [e.dst for s in states.values() for e in s.edges]
    n = h.states if h.states is not None else (max(referenced) + 1 if referenced else 0)
    if n > MAX_STATES:
        raise p.fail(body_tok, f"{n:,} states is more than the {MAX_STATES:,} this reader accepts")
    for q, tok in h.starts:
        if q >= n:
            raise p.fail(tok, f"initial state {q} out of range (States: {n})")
    for q, s in states.items():
        if q >= n:
            raise p.fail(s.token, f"state {q} out of range (States: {n})")
        for e in s.edges:
            if e.dst >= n:
                raise p.fail(e.token, f"target state {e.dst} out of range (States: {n})")
    if not h.starts:
        raise p.fail(body_tok, "missing 'Start:' header (no initial state)")

    labels = LabelParser(alphabet)
    for name, (start, end) in h.aliases.items():
        guard, stop = labels.parse([*tokens[:end], _stop(tokens[end])], start)
        if stop != end:
            raise p.fail(tokens[stop], f"unexpected {_show(tokens[stop])} in alias {name}")
        labels.aliases[name] = guard

    def guard_of(span: tuple[int, int]) -> Guard:
        start, end = span
        sub = [*tokens[start:end], _stop(tokens[end])]
        guard, stop = labels.parse(sub, 0)
        if stop != len(sub) - 1:
            raise p.fail(sub[stop], f"unexpected {_show(sub[stop])} in label")
        return guard

    own_counts = _own_counts(ours, h, n, p)
    acc_sets = h.acceptance
    raw: list[list[tuple[int, Guard, frozenset[int]]]] = [[] for _ in range(n)]
    for q, s in states.items():
        edges = s.edges
        if own_counts is not None:
            edges = edges[: own_counts[q]]
        state_guard = guard_of(s.label) if s.label is not None else None
        for k, e in enumerate(edges):
            if e.label is not None and state_guard is not None:
                raise p.fail(e.token, "edge label on a state that already has a state label")
            if e.label is not None:
                g = guard_of(e.label)
            elif state_guard is not None:
                g = state_guard
            else:
                if any(x.label is not None for x in s.edges):
                    raise p.fail(e.token, "edge without a label among labelled edges")
                if k >= 1 << len(alphabet.aps):
                    raise p.fail(
                        e.token, f"more implicit edges than the {1 << len(alphabet.aps)} letters"
                    )
                g = alphabet.minterm(k)
            raw[q].append((e.dst, g, e.marks | s.marks))

    initial = sorted({q for q, _ in h.starts})
    transition_marks = any(e.marks for s in states.values() for e in s.edges)
    if transition_marks and acc_sets not in ([], [-1]):
        if h.ours:
            raise p.fail(body_tok, "ltlsynth-* headers on an automaton with transition marks")
        split, origin = _split(alphabet, n, initial, raw, acc_sets, states)
        return HoaFile(split, origin, h.name)

    acceptance = [
        frozenset() if j == -1 else frozenset(q for q, s in states.items() if j in s.marks)
        for j in acc_sets
    ]
    names: tuple[str, ...] = ()
    if any(s.name is not None for s in states.values()):
        names = tuple((states[q].name or "") if q in states else "" for q in range(n))
    epsilon = _pairs(ours.get("ltlsynth-epsilon", []), n, h, p)
    try:
        aut = Automaton.build(
            alphabet,
            n,
            initial,
            ((q, d, g) for q in range(n) for d, g, _ in raw[q]),
            acceptance,
            epsilon=epsilon,
            names=names,
        )
        if "ltlsynth-q_n" not in ours:
            return HoaFile(aut, tuple(range(n)), h.name)
        q_n = frozenset(_ints(ours["ltlsynth-q_n"], n, h, p, "ltlsynth-q_n"))
        sinks = frozenset(_ints(ours.get("ltlsynth-sinks", []), n, h, p, "ltlsynth-sinks"))
        return HoaFile(LDBA(aut, q_n, frozenset(range(n)) - q_n, sinks), tuple(range(n)), h.name)
    except AutomatonError as exc:
        raise p.fail(body_tok, f"not a valid automaton: {exc}") from None


def parse_hoa_label(
    text: str, alphabet: Alphabet, aliases: dict[str, Guard] | None = None
) -> Guard:
    """The guard of a bare HOA label expression (``!0&1 | 2``, ``t``, ``@a``) over ``alphabet``.

    AP index i is ``alphabet.aps[i]``; letters the alphabet excludes are dropped. Read with
    the lexer and label parser of ``from_hoa``; errors name ``<label>:LINE:COL``.
    """
    try:
        tokens = _tokenize(text)
        guard, pos = LabelParser(alphabet, aliases=aliases).parse(tokens)
        if tokens[pos].kind != "EOF":
            raise LabelError(tokens[pos], f"unexpected {tokens[pos].text!r} after the label")
    except _HoaError as exc:
        raise AutomatonError(f"<label>:{exc.line}:{exc.col}: {exc.message}") from None
    except LabelError as exc:
        raise AutomatonError(f"<label>:{exc.token.line}:{exc.token.col}: {exc.message}") from None
    return guard


def _stop(tok: Token) -> Token:
    """The token after a label as a sentinel the label parser cannot consume."""
    return Token("STOP", tok.text, tok.line, tok.col)


def _ints(values: list[str], n: int, h: _Header, p: _Parser, header: str) -> list[int]:
    tok = h.ours[header][0] if header in h.ours else None
    out = []
    for v in values:
        if not v.isdigit() or int(v) >= n:
            raise p.fail(tok, f"{header}: {v!r} is not a state number below {n}")
        out.append(int(v))
    return out


def _pairs(values: list[str], n: int, h: _Header, p: _Parser) -> list[tuple[int, int]]:
    nums = _ints(values, n, h, p, "ltlsynth-epsilon")
    if len(nums) % 2:
        raise p.fail(h.ours["ltlsynth-epsilon"][0], "ltlsynth-epsilon: needs pairs 'src dst'")
    return list(zip(nums[::2], nums[1::2], strict=True))


def _own_counts(ours: dict[str, list[str]], h: _Header, n: int, p: _Parser) -> list[int] | None:
    if "ltlsynth-own-edges" not in ours:
        if "ltlsynth-epsilon" in ours:
            raise p.fail(
                h.ours["ltlsynth-epsilon"][0], "ltlsynth-epsilon: needs ltlsynth-own-edges:"
            )
        return None
    tok = h.ours["ltlsynth-own-edges"][0]
    values = ours["ltlsynth-own-edges"]
    if len(values) != n or not all(v.isdigit() for v in values):
        raise p.fail(tok, f"ltlsynth-own-edges: needs one count per state ({n})")
    return [int(v) for v in values]


def _split(
    alphabet: Alphabet,
    n: int,
    initial: list[int],
    raw: list[list[tuple[int, Guard, frozenset[int]]]],
    acc_sets: list[int],
    states: dict[int, _State],
) -> tuple[Automaton, tuple[int, ...]]:
    """State-based automaton from transition marks: a state per (state, marks entering it),
    named after its HOA state when that has a name; with the HOA state of each."""
    relevant = frozenset(acc_sets)
    index: dict[tuple[int, frozenset[int]], int] = {}
    queue: deque[tuple[int, frozenset[int]]] = deque()
    for q in initial:
        key = (q, frozenset())
        index[key] = len(index)
        queue.append(key)
    edges: list[tuple[int, int, Guard]] = []
    while queue:
        key = queue.popleft()
        q, _ = key
        for dst, g, marks in raw[q]:
            if not g:
                continue
            succ = (dst, marks & relevant)
            if succ not in index:
                index[succ] = len(index)
                queue.append(succ)
            edges.append((index[key], index[succ], g))
    acceptance = [frozenset(i for (_, m), i in index.items() if j in m) for j in acc_sets]
    origin = tuple(q for q, _ in index)
    names: tuple[str, ...] = ()
    if any(s.name is not None for s in states.values()):
        names = tuple((states[q].name or "") if q in states else "" for q in origin)
    aut = Automaton.build(
        alphabet,
        len(index),
        [index[q, frozenset()] for q in initial],
        edges,
        acceptance,
        names=names,
    )
    return aut, origin
