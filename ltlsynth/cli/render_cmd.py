"""``ltlsynth render``: the policy's paths drawn over the map, coloured by outcome or state."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["MAX_STARTS", "add_parser", "run"]

MAX_STARTS = 1000
"""Most ``--start`` paths one picture draws."""


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``render`` with its options."""
    p = subparsers.add_parser(
        "render",
        help="draw the policy's paths from given starts over the map (png, svg, pdf; mp4 "
        "with --video)",
        description="Roll out the run's deployed policy from each --start and draw the paths "
        "over the map (axes in the map's unit, labelled areas outlined), coloured by outcome "
        "(or by automaton state), with start and end markers and each path's outcome, steps "
        "and accepting cycles in the key. The --video animation colours by automaton state.",
    )
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument(
        "--start",
        action="append",
        metavar="X,Y",
        help="a start in the map's unit (repeatable; default: four starts by the map's start rule)",
    )
    p.add_argument("-o", "--output", default="paths.png", metavar="FILE.png")
    p.add_argument("--video", metavar="OUT.mp4", help="also write an animation")
    p.add_argument(
        "--colour-by",
        choices=("outcome", "state"),
        default="outcome",
        help="colour of the paths: their outcome (default) or each step's automaton state",
    )
    p.add_argument("--checkpoint", choices=("last", "best"), default="last")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Roll out, draw, write."""
    import torch

    from ltlsynth.cli.numbers import check_seed
    from ltlsynth.cli.outputs import FIGURE_FORMATS, VIDEO_FORMATS, output_file, writing
    from ltlsynth.env.maps import UNITS
    from ltlsynth.errors import ConfigError
    from ltlsynth.learn.evaluate import parse_point, rollout, start_positions
    from ltlsynth.learn.paths_figure import OUTCOMES, plot_paths
    from ltlsynth.learn.render import map_canvas, write_video
    from ltlsynth.learn.run import load_policy
    from ltlsynth.learn.run_info import check_run_info

    check_seed(args.seed)
    if args.start and len(args.start) > MAX_STARTS:
        raise ConfigError(f"--start given {len(args.start)} times; at most {MAX_STARTS} paths")
    args.output = output_file(args.output, FIGURE_FORMATS, "-o")
    if args.video is not None:
        args.video = output_file(args.video, VIDEO_FORMATS, "--video")
    check_run_info(args.run_dir)
    torch.set_num_threads(1)
    loaded = load_policy(args.run_dir, args.checkpoint, "cpu")
    lmap = loaded.load_map()
    import numpy as np

    if args.start:
        starts = np.stack([parse_point(s, lmap) for s in args.start])
    else:
        starts = start_positions("random:4", loaded.ldba, lmap, seed=args.seed)
        unit = UNITS[lmap.unit]
        args.start = [f"{x / unit:g},{y / unit:g}" for x, y in starts]
    res = rollout(
        loaded.policy,
        loaded.ldba,
        lmap,
        starts,
        env_config=loaded.env_config,
        seed=args.seed,
        record=True,
    )
    assert res.positions is not None and res.states is not None
    sinks = loaded.layout.sinks
    title = f"{Path(args.run_dir).resolve().name} ({args.checkpoint} checkpoint)"
    with writing(args.output):
        plot_paths(args.output, lmap, res, sinks, colour_by=args.colour_by, title=title)
    for s, o, n, c in zip(args.start, res.outcome, res.steps, res.cycles, strict=True):
        name = OUTCOMES[int(o)].name
        print(f"start {s}: {name} after {int(n)} steps, {int(c)} full accepting cycles")
    print(f"wrote {args.output}")
    if args.video:
        canvas, ppm = map_canvas(lmap)
        with writing(args.video):
            write_video(args.video, canvas, ppm, res.positions, res.states, sinks)
        print(f"wrote {args.video}")
    return 0
