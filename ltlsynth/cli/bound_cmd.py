"""``ltlsynth bound``: the ceiling — the best success any policy can reach on a map — by dynamic
programming over the discretised rover, the LDBA and the success rule (docs/bound.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``bound`` with its options."""
    p = subparsers.add_parser(
        "bound",
        help="the ceiling: the best success probability any policy can reach, per start",
        description="Compute the maximal probability of meeting the environment's success rule "
        "for SPEC (its accepting cycles and the dwell, within the episode limit) from every start "
        "on the map by value iteration over grid cells × automaton states × the rule's phases "
        "(the rover's real step distribution), print it for evaluate's start protocols, and write "
        "a run folder whose policy is the DP's table (evaluate and render accept it), with "
        "bound.json and the picture bound.png.",
    )
    p.add_argument("spec", metavar="SPEC", help="the mission, a .ltl file or an HOA automaton")
    p.add_argument("--map", required=True, metavar="MAP.toml", help="the labelled map's legend")
    p.add_argument("--out", metavar="RUN_DIR", help="run folder (default runs/<spec name>-bound)")
    p.add_argument(
        "--headings", type=int, default=32, metavar="N", help="headings per cell (default 32)"
    )
    p.add_argument(
        "--cell",
        type=int,
        metavar="PX",
        help="cell side in pixels (default 1, coarser on maps over 160,000 pixels)",
    )
    p.add_argument(
        "--disturbance",
        type=float,
        default=0.0,
        metavar="BETA",
        help="EnvConfig.disturbance, a fraction of D (default 0, the environment's default)",
    )
    p.add_argument("--max-steps", type=int, help="episode limit (default the map's max_steps)")
    p.add_argument(
        "--grid-size", type=int, default=4000, metavar="N", help="as evaluate's (default 4000)"
    )
    p.add_argument("--json", action="store_true", help="print bound.json")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Translate, solve, write the run folder, print the ceilings."""
    from ltlsynth.cli.missions import load_mission, planned_env_config
    from ltlsynth.cli.outputs import output_dir, writing
    from ltlsynth.env.config import EnvConfig
    from ltlsynth.env.maps import UNITS
    from ltlsynth.errors import ConfigError
    from ltlsynth.learn.ceiling import compute, protocol_ceilings, write_run

    for name, value, least in (
        ("--headings", args.headings, 4),
        ("--grid-size", args.grid_size, 1),
        ("--cell", args.cell or 1, 1),
        ("--max-steps", args.max_steps or 1, 1),
    ):
        if value < least:
            raise ConfigError(f"{name} must be at least {least}, got {value}")
    spec = Path(args.spec)
    out = output_dir(args.out if args.out else Path("runs") / f"{spec.stem}-bound", "--out")
    mission = load_mission(spec, args.map, max_states=10_000)
    ldba, lmap = mission.ldba, mission.lmap
    env_config = EnvConfig(disturbance=args.disturbance, max_steps=args.max_steps)
    env_config = planned_env_config(mission, env_config, args.map)
    ceiling = compute(ldba, lmap, env_config, headings=args.headings, factor=args.cell)
    ceilings = protocol_ceilings(
        ceiling.bound.value, ceiling.grid.factor, ldba, lmap, grid_size=args.grid_size
    )
    with writing(out):
        run_dir = write_run(
            out,
            spec_text=mission.spec_text,
            ldba=ldba,
            lmap=lmap,
            map_path=args.map,
            env_config=env_config,
            ceiling=ceiling,
            ceilings=ceilings,
        )
    if args.json:
        print(run_dir.bound_info.read_text(encoding="utf-8"), end="")
        return 0
    g, b = ceiling.grid, ceiling.bound
    rows, cols = g.shape
    side = lmap.width_m / lmap.shape[1] * g.factor / UNITS[lmap.unit]
    how = "converged" if b.converged else "stopped at the horizon"
    print(
        f"{rows} × {cols} cells of {g.factor} px ({side:.3g} {lmap.unit}), "
        f"{ldba.num_states} automaton states ({g.layers.count} with the success rule's phases), "
        f"{g.kernel.num_headings} headings: {b.iterations} iterations ({how}; horizon "
        f"{g.horizon}) in {ceiling.wall_s:.1f} s, peak {ceiling.peak_mib:.0f} MiB"
    )
    for kind, c in ceilings.items():
        print(f"ceiling ({kind}, {c['starts']} starts): {c['ceiling']:.2%}")
    print(f"wrote {run_dir.root} (table policy, bound.json, {run_dir.bound_picture.name})")
    return 0
