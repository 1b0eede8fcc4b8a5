"""The picture of ``ltlsynth render``: the map with its label classes outlined, axes in the
map's unit, and the policy's paths coloured by outcome (or by automaton state, the paper's
Figs. 5–6), each with a start and an end marker; the keys sit outside the map."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ltlsynth.env.maps import UNITS, LabelledMap
from ltlsynth.learn.figures import figure_style, new_figure, save_figure
from ltlsynth.learn.render import label_colour, map_image, state_colour

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ltlsynth.learn.evaluate import Rollout

__all__ = ["OUTCOMES", "Outcome", "paths_figure", "plot_paths"]


@dataclass(frozen=True)
class Outcome:
    """How a path that ended one way is drawn: its name, line colour and end marker."""

    name: str
    colour: str
    end: str


OUTCOMES = (
    Outcome("success", "#00a651", "*"),
    Outcome("fail", "#e7298a", "X"),
    Outcome("time-out", "#ffb000", "s"),
)
"""By ``Rollout.outcome`` (0 success, 1 fail, 2 time-out); no red: maps draw unsafe areas red."""
PATH_KEYS = 12
"""Most paths the key lists one by one (with more, it counts them per outcome)."""
MAP_WIDTH_IN = 6.5
"""Width of the map panel in inches; its height follows the map's aspect."""


def _halo(width: float) -> list:
    """A white edge under a line, so it reads on dark and light ground alike."""
    from matplotlib import patheffects

    return [patheffects.Stroke(linewidth=width + 1.8, foreground="white"), patheffects.Normal()]


def _rgb(bgr: tuple[int, int, int]) -> tuple[float, float, float]:
    blue, green, red = bgr
    return (red / 255, green / 255, blue / 255)


def _label_classes(ax: Axes, lmap: LabelledMap, extent: tuple[float, float, float, float]) -> list:
    """Outline every label class on the map; the key entries (a swatch per class)."""
    from matplotlib.patches import Patch

    rows, cols = lmap.shape
    xs = (np.arange(cols) + 0.5) * (extent[1] / cols)
    ys = (np.arange(rows) + 0.5) * (extent[2] / rows)
    handles = []
    for k in range(1, len(lmap.classes)):
        name = lmap.class_name(k)
        inside = lmap.labels == k
        if not inside.any():  # a label met only beside another (the site on the slope)
            continue
        if not inside.all():
            ax.contour(
                xs, ys, inside.astype(np.float32), levels=[0.5], colors="#1e1e1e", linewidths=0.7
            )
        colour = tuple(c / 255 for c in label_colour(lmap, k))
        handles.append(Patch(facecolor=colour, edgecolor="#1e1e1e", lw=0.7, label=name))
    return handles


def _draw_path(
    ax: Axes, xy: np.ndarray, q: np.ndarray, outcome: Outcome, sinks: np.ndarray, by: str
) -> None:
    """One path: its line (one colour, or a colour per automaton state), start and end."""
    from matplotlib.collections import LineCollection

    if by == "outcome":
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            color=outcome.colour,
            lw=1.6,
            path_effects=_halo(1.6),
            solid_capstyle="round",
            zorder=3,
        )
        end_colour = outcome.colour
    else:
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        colours = [_rgb(state_colour(int(s), sinks)) for s in q[1:]]
        lines = LineCollection(
            segments, colors=colours, lw=1.6, path_effects=_halo(1.6), capstyle="round", zorder=3
        )
        ax.add_collection(lines)
        end_colour = "white"
    ax.plot(*xy[0], "o", ms=7, mfc="white", mec="black", mew=1.2, zorder=4, clip_on=False)
    ax.plot(
        *xy[-1], outcome.end, ms=9, mfc=end_colour, mec="black", mew=1.0, zorder=4, clip_on=False
    )


def _path_keys(res: Rollout, starts: list[str], sinks: np.ndarray, by: str) -> list[Artist]:
    """The key entries of the paths: each path (few) or each outcome (many), then the states."""
    from matplotlib.lines import Line2D

    def entry(o: Outcome, label: str) -> Line2D:
        line = o.colour if by == "outcome" else "none"
        end = o.colour if by == "outcome" else "white"
        return Line2D(
            [], [], color=line, lw=1.6, marker=o.end, ms=8, mfc=end, mec="black", label=label
        )

    n = len(res.outcome)
    if n <= PATH_KEYS:
        keys = [
            entry(
                OUTCOMES[int(o)],
                f"{i + 1}: {s} → {OUTCOMES[int(o)].name}, {int(t)} steps, {int(c)} cycles",
            )
            for i, (s, o, t, c) in enumerate(
                zip(starts, res.outcome, res.steps, res.cycles, strict=True)
            )
        ]
    else:
        counts = np.bincount(res.outcome.astype(np.int64), minlength=len(OUTCOMES))
        keys = [
            entry(o, f"{o.name}: {int(k)} of {n}") for o, k in zip(OUTCOMES, counts, strict=True)
        ]
    keys.append(
        Line2D([], [], ls="none", marker="o", ms=7, mfc="white", mec="black", label="start")
    )
    if by == "state":
        keys += [
            Line2D(
                [],
                [],
                color=_rgb(state_colour(q, sinks)),
                lw=2.5,
                label=f"q{q}" + (" (sink)" if sinks[q] else ""),
            )
            for q in range(len(sinks))
        ]
    return keys


def paths_figure(
    lmap: LabelledMap,
    res: Rollout,
    sinks: np.ndarray,
    *,
    colour_by: str = "outcome",
    title: str = "",
) -> Figure:
    """The map with the recorded paths of rollout ``res`` (``record=True``) drawn over it, keyed
    by start, outcome, steps and accepting cycles; ``colour_by``: "outcome" (one colour per
    path) or "state" (each step in its automaton state's colour, sinks black)."""
    if res.positions is None or res.states is None:
        raise ValueError("paths_figure needs a rollout recorded with record=True")
    if colour_by not in ("outcome", "state"):
        raise ValueError(f"colour_by must be 'outcome' or 'state', not {colour_by!r}")
    unit = UNITS[lmap.unit]
    extent = (0.0, lmap.width_m / unit, lmap.height_m / unit, 0.0)
    aspect = lmap.height_m / lmap.width_m
    fig = new_figure(MAP_WIDTH_IN + 3.4, min(max(MAP_WIDTH_IN * aspect, 2.5), 9.0) + 1.3)
    ax = fig.add_subplot()
    ax.imshow(map_image(lmap), extent=extent, interpolation="nearest", zorder=0)
    ax.grid(False)
    ax.spines[:].set_visible(True)
    classes = _label_classes(ax, lmap, extent)
    digits = max(0, 2 - int(np.floor(np.log10(extent[1]))))  # a 457 km map: (303, 278)
    starts = []
    for n in range(res.positions.shape[1]):
        stop = int(res.steps[n]) + 1
        xy = res.positions[:stop, n] / unit
        _draw_path(ax, xy, res.states[:stop, n], OUTCOMES[int(res.outcome[n])], sinks, colour_by)
        starts.append(f"({xy[0, 0]:.{digits}f}, {xy[0, 1]:.{digits}f})")
        if len(res.outcome) <= PATH_KEYS:
            ax.annotate(
                str(n + 1),
                xy[0],
                xytext=(5, 5),
                textcoords="offset points",
                fontsize=8,
                fontweight="bold",
                path_effects=_halo(0.5),
                zorder=5,
            )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel(f"x ({lmap.unit})")
    ax.set_ylabel(f"y ({lmap.unit})")
    counts = np.bincount(res.outcome.astype(np.int64), minlength=len(OUTCOMES))
    tally = ", ".join(f"{int(k)} {o.name}" for o, k in zip(OUTCOMES, counts, strict=True) if k)
    n = len(res.outcome)
    ax.set_title(f"{title}{': ' if title else ''}{n} path{'s' * (n != 1)}, {tally}")
    keys = _path_keys(res, starts, sinks, colour_by)
    fig.legend(handles=keys, loc="outside right upper", title=f"paths (start in {lmap.unit})")
    if classes:
        fig.legend(
            handles=classes,
            loc="outside lower center",
            ncols=min(len(classes), 6),
            title="label classes",
        )
    return fig


def plot_paths(
    out: str | Path,
    lmap: LabelledMap,
    res: Rollout,
    sinks: np.ndarray,
    *,
    colour_by: str = "outcome",
    title: str = "",
) -> Path:
    """Draw ``paths_figure`` and write it to ``out`` (the format by its suffix)."""
    with figure_style():
        return save_figure(paths_figure(lmap, res, sinks, colour_by=colour_by, title=title), out)
