"""``ltlsynth map``: inspect a labelled map — ``show`` draws its label classes, ``stats`` counts."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "run"]


def add_parser(subparsers: Any) -> None:
    """Register ``map show`` and ``map stats``."""
    p = subparsers.add_parser(
        "map",
        help="inspect a labelled map (image + TOML legend)",
        description="Inspect a labelled map: draw its label classes or count their pixels.",
    )
    sub = p.add_subparsers(dest="map_command", metavar="ACTION", required=True)
    show = sub.add_parser("show", help="draw the label classes over the image, with a legend")
    show.add_argument("legend", metavar="MAP.toml", help="the map's legend file")
    show.add_argument("-o", "--output", metavar="FILE.png", required=True, help="image to write")
    stats = sub.add_parser("stats", help="print the pixel count and area of every proposition")
    stats.add_argument("legend", metavar="MAP.toml", help="the map's legend file")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Load the map (validating it) and draw or count it."""
    from ltlsynth.cli.outputs import IMAGE_FORMATS, output_file
    from ltlsynth.env.maps import load_map

    out = output_file(args.output, IMAGE_FORMATS, "-o") if args.map_command == "show" else None
    lmap = load_map(args.legend)
    if out is None:
        print(stats_table(lmap))
        return 0
    _show(lmap, out)
    print(f"wrote {args.output}")
    return 0


def stats_table(lmap: Any) -> str:
    """Pixels, share and area of each label class (and of the unlabelled rest)."""
    from ltlsynth.env.maps import UNITS

    rows, cols = lmap.shape
    unit = lmap.unit
    px_area = (lmap.width_m / cols) * (lmap.height_m / rows) / UNITS[unit] ** 2
    counts = lmap.pixel_counts()
    colour, tol = {}, {}
    for k in range(1, len(lmap.classes)):  # the colours that paint the class
        colours = lmap.class_colours(k)
        colour[lmap.class_name(k)] = ", ".join("#{:02x}{:02x}{:02x}".format(*c) for c in colours)
        tol[lmap.class_name(k)] = str(
            min(b.tolerance for b in lmap.bindings if b.name in lmap.classes[k])
        )
    lines = [
        f"{lmap.legend_path}: {cols} × {rows} px, {lmap.width_m / UNITS[unit]:g} × "
        f"{lmap.height_m / UNITS[unit]:g} {unit}, D = {lmap.step_length_m / UNITS[unit]:g} {unit}, "
        f"start {lmap.start.kind}, "
        + (
            f"max {lmap.max_steps} steps"
            if lmap.max_steps_given
            else "max steps planned per mission"
        ),
        f"{'label':<12} {'colour':<20} {'tol':>4} {'pixels':>10} {'share':>7} "
        f"{'area ' + unit + '²':>12}",
    ]
    total = rows * cols
    for name, n in counts.items():
        lines.append(
            f"{name or '(none)':<12} {colour.get(name, ''):<20} {tol.get(name, ''):>4} {n:>10,} "
            f"{100 * n / total:>6.2f}% {n * px_area:>12,.3f}"
        )
    return "\n".join(lines)


def _show(lmap: Any, out: Path) -> None:
    import cv2
    import numpy as np

    from ltlsynth.automata.io.files import write_atomic
    from ltlsynth.cli.outputs import writing
    from ltlsynth.env.maps import read_rgb
    from ltlsynth.errors import MapError
    from ltlsynth.learn.render import label_colour

    img = read_rgb(lmap.image_path)  # faded in place, in uint8: a big map costs a few bytes/px
    grey = cv2.cvtColor(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), cv2.COLOR_GRAY2RGB)
    cv2.addWeighted(img, 0.35, grey, 0.35, 60, dst=img)
    del grey
    mask = np.empty(lmap.labels.shape, np.uint8)
    for k in range(1, len(lmap.classes)):
        np.equal(lmap.labels, k, out=mask.view(bool))
        img[mask.view(bool)] = label_colour(lmap, k)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(img, contours, -1, (255, 255, 255), 1)
    scale = max(1, int(np.ceil(400 / max(img.shape[:2]))))
    if scale > 1:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    counts = lmap.pixel_counts()
    row_h, pad = 20, 8
    panel_h = max(img.shape[0], pad * 2 + row_h * len(lmap.classes))
    panel = np.full((panel_h, 190, 3), 255, np.uint8)
    entries = [(lmap.class_name(k), label_colour(lmap, k)) for k in range(1, len(lmap.classes))]
    entries.append(("(none)", None))
    for i, (name, col) in enumerate(entries):
        y = pad + i * row_h
        if col is not None:
            cv2.rectangle(panel, (pad, y), (pad + 14, y + 14), tuple(int(c) for c in col), -1)
        cv2.rectangle(panel, (pad, y), (pad + 14, y + 14), (0, 0, 0), 1)
        n = counts["" if name == "(none)" else name]
        cv2.putText(
            panel,
            f"{name}: {n:,} px",
            (pad + 22, y + 12),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.42,
            (0, 0, 0),
            1,
            cv2.LINE_AA,
        )
    canvas = np.full((panel_h, img.shape[1] + panel.shape[1], 3), 255, np.uint8)
    canvas[: img.shape[0], : img.shape[1]] = img
    canvas[:, img.shape[1] :] = panel
    with writing(out):
        ok, data = cv2.imencode(out.suffix.lower(), np.ascontiguousarray(canvas[:, :, ::-1]))
        if not ok:
            raise MapError(f"cannot encode an image as {out.suffix!r} for {out}")
        write_atomic(out, data.tobytes())
