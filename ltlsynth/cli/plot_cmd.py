"""``ltlsynth plot``: learning curves (outcomes, greedy checks, return, losses) of a run."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "run", "target_rate"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``plot`` with its options."""
    p = subparsers.add_parser(
        "plot",
        help="learning curves of a run (outcomes, greedy checks, return, losses) as a picture",
        description="Draw RUN_DIR/metrics.csv: the rolling success, fail and time-out rates, the "
        "greedy checks and the --until target in %%, the mean return and each module's critic "
        "and actor loss, one panel each (png, svg, pdf, ...; the format by the extension).",
    )
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("-o", "--output", default="curves.png", metavar="FILE.png")
    p.add_argument(
        "--x",
        choices=("steps", "updates", "time"),
        default="steps",
        help="x axis: rover-steps (default) or gradient steps, in thousands, or wall time",
    )
    p.set_defaults(handler=run)
    return p


def target_rate(info: dict[str, Any]) -> float | None:
    """The success rate the run trained --until (from its run.json), None when it had none."""
    until = info.get("until")
    rate = until.get("rate") if isinstance(until, dict) else None
    if isinstance(rate, int | float) and not isinstance(rate, bool) and math.isfinite(rate):
        return float(rate)
    return None


def run(args: argparse.Namespace) -> int:
    """Read metrics.csv (and the target from run.json where there is one), draw, write."""
    from ltlsynth.cli.outputs import FIGURE_FORMATS, output_file, writing
    from ltlsynth.errors import CheckpointError
    from ltlsynth.learn.checkpoint import RunDir
    from ltlsynth.learn.curves import plot_curves
    from ltlsynth.learn.run_info import check_run_info

    out = output_file(args.output, FIGURE_FORMATS, "-o")
    if not args.run_dir or not Path(args.run_dir).is_dir():
        raise CheckpointError(f"{args.run_dir}: not a run folder (no such directory)")
    run_dir = RunDir(args.run_dir)
    info = check_run_info(run_dir.root) if run_dir.info.is_file() else {}
    with writing(out):
        plot_curves(run_dir.metrics, out, x=args.x, target=target_rate(info))
    print(f"wrote {args.output}")
    return 0
