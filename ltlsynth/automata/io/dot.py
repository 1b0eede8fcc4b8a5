"""Pictures of automata: Graphviz DOT text and rendering to SVG / PNG / PDF.

The picture shows states as q0, q1, … (state names, when the automaton has them, as
SVG tooltips), the initial arrow, accepting states double-circled and filled with
the colour of their accepting set (a legend when there are several sets), an LDBA's
Q_N and Q_D as two clusters, sink states in grey, ε-jumps dashed and labelled ε, and
guards printed compactly (``guards.format_guard``). The text is deterministic, so it
can be kept in golden files.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

from ltlsynth.automata.io.files import write_atomic
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.guards import format_guard
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.errors import AutomatonError, GraphvizMissingError, PictureError

__all__ = [
    "FORMATS",
    "PALETTE",
    "PICTURE_EDGES",
    "RENDER_SECONDS",
    "check_drawable",
    "render",
    "to_dot",
]

PALETTE = ("#a6cee3", "#b2df8a", "#fdbf6f", "#cab2d6", "#fb9a99", "#ffff99", "#8dd3c7", "#bebada")
"""Fill colours of accepting sets F1, F2, … (repeating after eight)."""

FORMATS = ("svg", "png", "pdf")
"""Formats ``render`` writes, chosen by the file extension."""

PICTURE_EDGES = 2000
"""A picture is refused beyond this many edges: Graphviz's ``dot`` lays out a few hundred
labelled edges in seconds and a thousand in minutes, or not at all (the paper's Victoria
mission without exclusive labels: 742 edges, 6 s; a 40-term U chain: 861, over 100 s)."""

RENDER_SECONDS = 60
"""``render`` stops Graphviz after this long: a picture it cannot lay out sooner is too
dense to read, and ``synthesize`` must not wait on it before training."""

_SINK_FILL = "#d9d9d9"
_SINK_LINE = "#7f7f7f"


def _q(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _attrs(items: dict[str, str]) -> str:
    return "[" + ", ".join(f"{k}={v}" for k, v in items.items()) + "]"


def to_dot(
    aut_or_ldba: Automaton | LDBA,
    *,
    sinks: Iterable[int] | None = None,
    style: str = "spot",
    name: str | None = None,
) -> str:
    """DOT text of an automaton or LDBA; ``sinks`` defaults to the LDBA's sink set N.

    ``style`` is the guard syntax: ``"spot"`` (``!a & b``) or ``"unicode"`` (¬a ∧ b).
    """
    ldba = aut_or_ldba if isinstance(aut_or_ldba, LDBA) else None
    aut = ldba.automaton if ldba is not None else aut_or_ldba
    sink_set = frozenset(sinks if sinks is not None else (ldba.sinks if ldba else ()))
    alph = aut.alphabet
    f = len(aut.acceptance)
    lines = [
        f"digraph {_q(name or 'automaton')} {{",
        "  rankdir=LR;",
        '  graph [fontname="Helvetica", fontsize=12];',
        '  node [shape=circle, fontname="Helvetica", fontsize=12];',
        '  edge [fontname="Helvetica", fontsize=10];',
    ]
    if name:
        lines += [f"  label={_q(name)};", '  labelloc="t";']

    def node(q: int) -> str:
        sets = [j for j, fj in enumerate(aut.acceptance) if q in fj]
        label = f"q{q}"
        attrs: dict[str, str] = {}
        if sets and f > 1:
            label += "\n" + ",".join(f"F{j + 1}" for j in sets)
        attrs["label"] = _q(label)
        if aut.names and aut.names[q]:
            attrs["tooltip"] = _q(aut.names[q])  # shown on hover in SVG
        if sets:
            attrs["shape"] = "doublecircle"
            colours = [PALETTE[j % len(PALETTE)] for j in sets]
            attrs["style"] = '"filled"' if len(colours) == 1 else '"wedged"'
            attrs["fillcolor"] = _q(":".join(colours))
        elif q in sink_set:
            attrs["style"] = '"filled"'
            attrs["fillcolor"] = _q(_SINK_FILL)
            attrs["color"] = _q(_SINK_LINE)
            attrs["fontcolor"] = _q(_SINK_LINE)
        return f"  {q} {_attrs(attrs)};"

    if ldba is not None:
        for title, part, key in (("Q_N", ldba.q_n, "qn"), ("Q_D", ldba.q_d, "qd")):
            if not part:
                continue
            lines.append(f"  subgraph cluster_{key} {{")
            lines += [
                f"    label={_q(title)};",
                '    style="rounded,dashed";',
                '    color="#999999";',
            ]
            lines += ["  " + node(q) for q in sorted(part)]
            lines.append("  }")
    else:
        lines += [node(q) for q in range(aut.num_states)]

    for i, q in enumerate(sorted(aut.initial)):
        lines.append(f'  __init{i} [shape=point, width=0.08, label=""];')
        lines.append(f"  __init{i} -> {q};")
    for e in aut.edges:
        label = format_guard(e.guard, alph, style)
        attrs = {"label": _q(label)}
        if e.dst in sink_set and e.src not in sink_set:
            attrs["color"] = _q(_SINK_LINE)
        lines.append(f"  {e.src} -> {e.dst} {_attrs(attrs)};")
    for src, dst in aut.epsilon:
        lines.append(f'  {src} -> {dst} [label="ε", style=dashed];')

    if f > 1:
        lines.append("  subgraph cluster_legend {")
        lines += ['    label="accepting sets";', '    style="rounded";', '    color="#999999";']
        for j in range(f):
            colour = _q(PALETTE[j % len(PALETTE)])
            lines.append(
                f'    __F{j + 1} [shape=box, style="filled", fillcolor={colour}, label="F{j + 1}"];'
            )
        lines.append("  }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def check_drawable(aut: Automaton | LDBA, path: str | os.PathLike[str]) -> None:
    """Raise ``PictureError`` when the automaton has more edges than a picture of it can
    have (``PICTURE_EDGES``), before its DOT text (one guard per edge) is even made."""
    edges = len((aut.automaton if isinstance(aut, LDBA) else aut).edges)
    if edges > PICTURE_EDGES:
        raise PictureError(
            f"cannot draw {os.fspath(path)}: {edges:,} edges are more than the "
            f"{PICTURE_EDGES:,} Graphviz lays out in minutes; write a .dot or .hoa file instead"
        )


def render(dot_text: str, path: str | os.PathLike[str]) -> Path:
    """Render DOT text to ``path`` (.svg, .png or .pdf) with Graphviz's ``dot``, atomically;
    ``GraphvizMissingError`` when the program is not installed, ``PictureError`` when it
    has not finished within ``RENDER_SECONDS`` (nothing is written then)."""
    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise AutomatonError(
            f"cannot render {str(target)!r}: unknown picture format {target.suffix!r} "
            f"(use one of {', '.join('.' + x for x in FORMATS)})"
        )
    program = shutil.which("dot")
    if program is None:
        raise GraphvizMissingError(
            "the Graphviz 'dot' program is not installed or not on PATH; install Graphviz "
            "(e.g. 'apt-get install graphviz') or write a .dot file instead"
        )
    try:
        done = subprocess.run(
            [program, f"-T{fmt}"],
            input=dot_text.encode(),
            capture_output=True,
            timeout=RENDER_SECONDS,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise PictureError(
            f"Graphviz did not lay out {str(target)!r} within {RENDER_SECONDS} s; write a "
            ".dot file (and lay it out with another engine, e.g. sfdp) or a .hoa file instead"
        ) from None
    if done.returncode != 0:
        detail = done.stderr.decode(errors="replace").strip()
        raise AutomatonError(f"Graphviz could not render {str(target)!r}: {detail}")
    write_atomic(target, done.stdout)
    return target
