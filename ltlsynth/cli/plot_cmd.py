"""``ltlsynth plot``: learning curves (success rate, return) from a run's metrics.csv."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``plot`` with its options."""
    p = subparsers.add_parser(
        "plot",
        help="learning curves of a run (success/fail rate, return) as an image",
        description="Draw the rolling success and fail rates and the mean return against "
        "rover-steps from RUN_DIR/metrics.csv (opencv; no matplotlib needed).",
    )
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("-o", "--output", default="curves.png", metavar="FILE.png")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Read metrics.csv, draw, write."""
    from ltlsynth.cli.outputs import IMAGE_FORMATS, output_file, writing
    from ltlsynth.errors import CheckpointError
    from ltlsynth.learn.checkpoint import RunDir
    from ltlsynth.learn.render import plot_curves

    out = output_file(args.output, IMAGE_FORMATS, "-o")
    if not args.run_dir or not Path(args.run_dir).is_dir():
        raise CheckpointError(f"{args.run_dir}: not a run folder (no such directory)")
    with writing(out):
        plot_curves(RunDir(args.run_dir).metrics, out)
    print(f"wrote {args.output}")
    return 0
