"""Benchmark: parse, print, simplify and compile time of deep and long formulas (issue 16).

One command (``python bench/depth.py [--quick] [--out FILE]``) prints a table and writes
bench/results/depth.json. Times are CPU seconds of this process (``time.process_time``),
so a loaded machine slows them less than wall clock; a failure is recorded by its
exception name (``RecursionError``, ``TooManyStatesError``) instead of a time.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import platform
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlsynth.automata.translate import translate  # noqa: E402
from ltlsynth.cli.main import main as ltlsynth  # noqa: E402
from ltlsynth.logic.parser import parse  # noqa: E402
from ltlsynth.logic.printer import to_string  # noqa: E402
from ltlsynth.logic.simplify import simplify  # noqa: E402


def conjunction(n: int) -> str:
    """``a0 & a1 & … a(n-1)``: a long left-nested chain (40,000 atoms: 350 kB)."""
    return " & ".join(f"a{i}" for i in range(n))


def until_chain(n: int) -> str:
    """``p0 U p1 U …``: a right-nested chain of distinct atoms."""
    return " U ".join(f"p{i}" for i in range(n))


def and_or(n: int) -> str:
    """``(a & (b | (a & …))))``: propositional nesting n deep."""
    return "(a & (b | " * (n // 2) + "c" + "))" * (n // 2)


def next_chain(n: int) -> str:
    """``X X … X a``."""
    return "X " * n + "a"


def sequence(n: int) -> str:
    """The exclusive checkpoint sequence ``F(t1 & F(t2 & … F tn)) & G !u``."""
    return "".join(f"F(t{i} & " for i in range(1, n)) + f"F t{n}" + ")" * (n - 1) + " & G !u"


def equivalence(n: int) -> str:
    """``p0 <-> (p1 <-> … q)`` over five propositions: 3 states, but its negation normal
    form holds each operand twice per level (its text: 2^n copies of ``q``)."""
    return "".join(f"(p{i % 5} <-> " for i in range(n)) + "q" + ")" * n


def revisits(n: int) -> str:
    """``F(p0 & F(p1 & … F(p4 & F(p0 & …))))`` over five labels that may hold together: each
    state moves to every later one (a letter with all five jumps to the end)."""
    return "".join(f"F(p{i % 5} & " for i in range(n)) + "q" + ")" * n


class Family(NamedTuple):
    """Formulas of one shape: their sizes, the operations timed, the exclusive labels."""

    name: str
    make: Callable[[int], str]
    sizes: tuple[int, ...]
    ops: tuple[str, ...]
    exclusive: str = "all"


FULL = [
    Family("conjunction", conjunction, (10_000, 40_000, 120_000), ("parse", "print")),
    Family("until_chain", until_chain, (1_000, 3_000, 10_000), ("parse", "print", "simplify")),
    Family("and_or", and_or, (200, 1_000, 10_000), ("parse", "print", "simplify", "compile")),
    Family("next_chain", next_chain, (200, 1_000, 10_000), ("parse", "print", "simplify")),
    Family("sequence", sequence, (20, 60, 100), ("compile",)),
    Family("equivalence", equivalence, (30, 1_000, 10_000), ("parse", "print", "cli"), ""),
    Family("revisits", revisits, (100, 200, 300), ("cli",), ""),
]
QUICK = [
    Family("conjunction", conjunction, (10_000, 40_000), ("parse", "print")),
    Family("until_chain", until_chain, (1_000, 3_000), ("parse", "print", "simplify")),
    Family("and_or", and_or, (200, 1_000, 10_000), ("parse", "print", "simplify", "compile")),
    Family("next_chain", next_chain, (200, 1_000), ("parse", "print", "simplify")),
    Family("sequence", sequence, (20, 60, 100), ("compile",)),
    Family("equivalence", equivalence, (30, 1_000), ("parse", "print", "cli"), ""),
    Family("revisits", revisits, (100, 200), ("cli",), ""),
]
OPS = ("parse", "print", "simplify", "compile", "cli")
"""``print``: ``to_string``; ``compile``: ``translate``; ``cli``: ``ltlsynth compile -e``
in this process, its summary printed (to nowhere) as a user sees it."""


class _OutOfTime(BaseException):
    """Raised by the alarm: a BaseException, so the CLI's error handling lets it through."""


def _alarm(signum: int, frame: object) -> None:
    raise _OutOfTime


def timed(fn: Callable[[], object], limit: float) -> float | str:
    """CPU seconds of ``fn()``, the name of the exception it raised, or ``timeout`` after
    ``limit`` wall-clock seconds (old code may never finish: a text of 2^30 copies)."""
    start = time.process_time()
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        fn()
    except _OutOfTime:
        return "timeout"
    except Exception as exc:
        return type(exc).__name__
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    return time.process_time() - start


def measure(plan: list[Family], limit: float) -> list[dict]:
    """One row per family and size: the seconds of each operation (at most ``limit``)."""
    rows = []
    for family in plan:
        for n in family.sizes:
            text = family.make(n)
            row: dict = {"family": family.name, "n": n, "chars": len(text)}
            row["parse"] = timed(lambda t=text: parse(t), limit)
            f = parse(text) if isinstance(row["parse"], float) else None
            for op in family.ops:
                if op == "parse":
                    continue
                if f is None:
                    row[op] = "-"
                elif op == "print":
                    row[op] = timed(lambda f=f: to_string(f), limit)
                elif op == "simplify":
                    row[op] = timed(lambda f=f: simplify(f), limit)
                elif op == "compile":
                    row[op] = timed(
                        lambda f=f, x=family.exclusive: translate(f, exclusive=x), limit
                    )
                elif op == "cli":
                    row[op] = timed(
                        lambda t=text, x=family.exclusive: _compile_command(t, x), limit
                    )
            rows.append(row)
            print(_line(row), flush=True)
    return rows


def _compile_command(text: str, exclusive: str) -> None:
    """``ltlsynth compile -e TEXT`` with its printed summary thrown away; a failure raises."""
    argv = ["compile", "-e", text] + (["--exclusive", exclusive] if exclusive else [])
    with contextlib.redirect_stdout(io.StringIO()):
        code = ltlsynth(argv)
    if code != 0:
        raise RuntimeError(f"exit {code}")


def _cell(value: object) -> str:
    return f"{value:9.3f}" if isinstance(value, float) else f"{value or '':>9}"


def _line(row: dict) -> str:
    cells = "".join(_cell(row.get(op)) for op in OPS)
    return f"{row['family']:12} {row['n']:>7} {row['chars']:>9} {cells}"


def main() -> None:
    """Run the plan, print the table, write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (for old code)")
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "depth.json"))
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per operation")
    args = ap.parse_args()
    print(
        f"{'family':12} {'n':>7} {'chars':>9} {'parse':>9}{'print':>9}{'simplify':>9}"
        f"{'compile':>9}{'cli':>9}   (CPU s)"
    )
    rows = measure(QUICK if args.quick else FULL, args.timeout)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"python": platform.python_version(), "machine": platform.machine(), "rows": rows}
    out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
