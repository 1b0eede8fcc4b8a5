"""``ltlsynth export``: the deployed policy as a TorchScript program, loadable with torch alone."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``export`` with its options."""
    p = subparsers.add_parser(
        "export",
        help="write the run's deployed policy as a TorchScript program (torch.jit.load)",
        description="Write the run's deployed policy (greedy, SWA weights where active) as a "
        "self-contained TorchScript program: forward(position [N, 2] m, automaton state q [N], "
        "frontier bits) returns the heading and the ε-choice; label_at, start and advance track "
        "the automaton on the map. The LDBA (ldba.hoa) and the map's geometry (map.json) are "
        "stored beside it as extra files (docs/failure.md lists what the file holds).",
    )
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("-o", "--output", type=Path, default=Path("policy.pt"), metavar="POLICY.pt")
    p.add_argument("--checkpoint", choices=("last", "best"), default="best")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Load the run's policy and its map, script, write."""
    import torch

    from ltlsynth.learn.export import export_policy
    from ltlsynth.learn.run import load_policy

    torch.set_num_threads(1)
    loaded = load_policy(args.run_dir, args.checkpoint, "cpu")
    lmap = loaded.load_map()
    export_policy(loaded.policy, lmap, loaded.ldba, args.output)
    print(f"wrote {args.output} (load it with torch.jit.load; extra files ldba.hoa, map.json)")
    return 0
