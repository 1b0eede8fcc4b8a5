"""``ltlsynth parse``: read a formula (file or ``-e``) and print it back, optionally normalised."""

from __future__ import annotations

import argparse
import json

from ltlsynth.cli.specs import read_source
from ltlsynth.errors import SpecError
from ltlsynth.logic.formula import Atom, Binary, Const, Formula, Unary
from ltlsynth.logic.nnf import to_nnf
from ltlsynth.logic.parser import parse
from ltlsynth.logic.printer import printed_length, to_string
from ltlsynth.logic.simplify import simplify

__all__ = ["JSON_NODES", "PRINTED_CHARS", "add_parser", "formula_json", "run"]

PRINTED_CHARS = 100_000_000
"""``parse`` refuses to print a text longer than this (100 MB): a formula's text can be
exponentially longer than the formula, whose equal subformulas are one node."""

JSON_NODES = 1_000_000
"""``parse --json`` refuses a syntax tree of more nodes (its JSON repeats shared ones)."""


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``parse`` with its options."""
    p = subparsers.add_parser(
        "parse",
        help="parse an LTL formula and print it back",
        description="Parse an LTL formula in Spot's syntax (a .ltl file or -e TEXT) and print "
        "it back with minimal parentheses; optionally in negation normal form, simplified, "
        "in Unicode, or as JSON with its syntax tree.",
    )
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", metavar="FILE", help="a .ltl file ('-' reads stdin)")
    source.add_argument("-e", "--formula", metavar="FORMULA", help="the formula itself")
    p.add_argument("--nnf", action="store_true", help="print the negation normal form")
    p.add_argument("--simplify", action="store_true", help="apply the LTL rewrite rules")
    p.add_argument("--unicode", action="store_true", help="print with ¬ ∧ ∨ → ◯ ◇ □ (parses back)")
    p.add_argument("--json", action="store_true", help="print formula, ast, atoms and size as JSON")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Parse, transform as asked, print; errors surface as ``SpecError`` (exit 1)."""
    if args.formula is not None:
        text, where = args.formula, "<-e>"
    else:
        text, where = read_source(args.file)  # "-" is named "<stdin>", as its parse errors
    formula = parse(text, source=where)
    if args.nnf:
        formula = to_nnf(formula)
    if args.simplify:
        formula = simplify(formula)
    form = "its negation normal form" if args.nnf else "the formula"
    why = "(in negation normal form each <-> and xor repeats its operands)"
    length = printed_length(formula, unicode=args.unicode)
    if length > PRINTED_CHARS:
        raise SpecError(
            f"{where}: {form} prints as {length:,} characters, more than the "
            f"{PRINTED_CHARS:,} 'parse' prints {why}"
        )
    if args.json and formula.size > JSON_NODES:
        raise SpecError(
            f"{where}: the syntax tree of {form} has {formula.size:,} nodes, more than the "
            f"{JSON_NODES:,} 'parse --json' writes {why}"
        )
    printed = to_string(formula, unicode=args.unicode)
    if args.json:
        doc = {
            "formula": printed,
            "ast": formula_json(formula),
            "atoms": sorted(_atoms(formula)),
            "size": formula.size,
        }
        try:
            text = json.dumps(doc, ensure_ascii=False, indent=2)
        except RecursionError:
            raise SpecError("the formula is nested too deeply to print as JSON") from None
        print(text)
    else:
        print(printed)
    return 0


def formula_json(formula: Formula) -> dict:
    """The syntax tree as nested dicts: ``{"op": "Until", "args": [...]}``, atoms and constants."""
    out: dict[Formula, dict] = {}
    for node in formula.subformulas():
        match node:
            case Const(value):
                out[node] = {"op": "Const", "value": value}
            case Atom(name):
                out[node] = {"op": "Atom", "name": name}
            case Unary() | Binary():
                out[node] = {"op": type(node).__name__, "args": [out[c] for c in node.children]}
    return out[formula]


def _atoms(formula: Formula) -> set[str]:
    return {node.name for node in formula.subformulas() if isinstance(node, Atom)}
