"""``ltlsynth compile``: a mission (an LTL formula, or an HOA automaton) to its LDBA, with a
summary, pictures, HOA and JSON.

Prints the summary table (or one JSON object with ``--json``) and writes each ``-o``
file as soon as it is ready, atomically (temporary file + rename), so an error later
on loses nothing already written.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["OUTPUT_FORMATS", "add_parser", "run"]

OUTPUT_FORMATS = ("svg", "png", "pdf", "dot", "hoa", "json")
"""File extensions ``-o`` accepts."""


def _max_states(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``compile`` and its options."""
    p = subparsers.add_parser(
        "compile",
        help="translate an LTL mission to an LDBA; print its summary, write pictures/HOA/JSON",
        description="Translate an LTL mission (a .ltl file or -e FORMULA, Spot syntax) to a "
        "limit-deterministic Büchi automaton, or check and complete one given as an HOA file "
        "(.hoa, or text starting with 'HOA:'), and print a summary: states, edges, accepting "
        "sets, Q_N/Q_D, ε-edges, sink states, the sub-tasks the learner trains, and timings.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "spec",
        nargs="?",
        metavar="SPEC",
        help="a .ltl mission file or an HOA automaton ('-' reads stdin)",
    )
    src.add_argument("-e", "--formula", metavar="FORMULA", help="the formula itself")
    alphabet = p.add_mutually_exclusive_group()
    alphabet.add_argument(
        "--exclusive",
        metavar="AP,AP|all",
        help="mutually exclusive propositions (at most one true at a time, e.g. map labels), "
        "comma-separated, or 'all'",
    )
    alphabet.add_argument(
        "--map",
        metavar="MAP.toml",
        help="the map the mission is for: its labels that share no pixel are exclusive, as "
        "under synthesize (the automaton synthesize trains)",
    )
    p.add_argument(
        "-o",
        "--output",
        action="append",
        default=[],
        metavar="FILE",
        help="write FILE; the extension picks the format: "
        + ", ".join("." + x for x in OUTPUT_FORMATS)
        + " (repeatable)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument(
        "--max-states",
        type=_max_states,
        default=None,
        metavar="N",
        help="stop when the automaton would exceed N states (default: 10000 plus one per "
        "node of the formula, so that a chain as long as the formula is no blow-up)",
    )
    p.add_argument(
        "--no-simplify", action="store_true", help="translate the formula without simplifying it"
    )
    p.add_argument("--unicode", action="store_true", help="print guards with ¬ ∧ ∨ ⊤ ⊥")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Translate, print the summary, write the requested files; returns the exit code."""
    from ltlsynth.automata.io.dot import FORMATS as PICTURES
    from ltlsynth.automata.io.dot import check_drawable, render, to_dot
    from ltlsynth.automata.io.files import write_atomic
    from ltlsynth.automata.io.hoa import to_hoa
    from ltlsynth.automata.io.summary import LISTED_EXITS, summarize
    from ltlsynth.cli.missions import compile_text, exclusive_on_map
    from ltlsynth.cli.outputs import output_file, writing
    from ltlsynth.cli.specs import is_hoa, read_source
    from ltlsynth.logic.printer import to_string

    args.output = [output_file(path, OUTPUT_FORMATS, "-o") for path in args.output]
    if args.formula is not None:
        text, where, hoa = args.formula, "<-e>", False
    else:
        text, where = read_source(args.spec)
        hoa = is_hoa(args.spec, text)
    exclusive = args.exclusive if args.exclusive is not None else ()
    if args.map is not None:
        from ltlsynth.env.maps import load_map

        exclusive = exclusive_on_map(text, where, hoa, load_map(args.map))
    translation = compile_text(
        text,
        where,
        hoa=hoa,
        exclusive=exclusive,
        max_states=args.max_states,
        simplify=not args.no_simplify,
    )
    style = "unicode" if args.unicode else "spot"
    whole = args.json or any(p.suffix.lower() == ".json" for p in args.output)
    # the printed table lists what a person reads; the JSON has every sub-task and exit
    advise = args.map is None
    summary = summarize(
        translation, style=style, listed=None if whole else LISTED_EXITS, advise=advise
    )
    formula = translation.formula
    name = formula if isinstance(formula, str) else to_string(formula)
    title = formula if isinstance(formula, str) else to_string(formula, unicode=args.unicode)
    dot_text: str | None = None
    written = []
    for path in args.output:
        ext = path.suffix.lower().lstrip(".")
        if ext in PICTURES:  # refused before the DOT text of an automaton too large to draw
            check_drawable(translation.ldba, path)
        if ext not in ("hoa", "json") and dot_text is None:
            dot_text = to_dot(translation.ldba, style=style, name=title)
        with writing(path):
            if ext == "hoa":
                write_atomic(path, to_hoa(translation.ldba, name=name).encode())
            elif ext == "json":
                write_atomic(path, (summary.to_json() + "\n").encode())
            elif ext == "dot":
                assert dot_text is not None
                write_atomic(path, dot_text.encode())
            else:
                assert dot_text is not None
                render(dot_text, path)
        written.append(str(path))
    if args.json:
        print(summary.to_json())
    else:
        if whole:  # the JSON file has every exit; the table lists the first ones
            summary = summarize(translation, style=style, listed=LISTED_EXITS, advise=advise)
        sys.stdout.write(summary.to_text(unicode=args.unicode))
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0
