"""Learning curves of a run from its metrics.csv (``ltlsynth plot``): episode outcomes and the
greedy checks in %, the return, and each module's critic and actor loss, one panel each, against
rover-steps, gradient steps or wall time, with every key outside the data."""

from __future__ import annotations

import csv
import io
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ltlsynth.errors import CheckpointError
from ltlsynth.learn.figures import figure_style, new_figure, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["CURVE_COLUMNS", "X_AXES", "curves_figure", "plot_curves", "read_metrics"]

CURVE_COLUMNS = ("success_rate", "fail_rate", "mean_return")
"""metrics.csv columns a run always logs; a missing one is warned about and its curve left out."""


@dataclass(frozen=True)
class XAxis:
    """A metrics.csv column as the x axis, shown divided by ``scale`` under ``label``."""

    column: str
    scale: float
    label: str


X_AXES = {
    "steps": XAxis("env_steps", 1e3, "rover-steps (thousands)"),
    "updates": XAxis("grad_steps", 1e3, "gradient steps (thousands)"),
    "time": XAxis("wall_s", 60.0, "wall time (minutes)"),
}
"""The choices of ``ltlsynth plot --x``."""
SECONDS = XAxis("wall_s", 1.0, "wall time (s)")
"""``--x time`` of a run shorter than two minutes."""

OUTCOMES = (
    ("success_rate", "success", "#2ca02c"),
    ("fail_rate", "fail", "#d62728"),
    ("timeout_rate", "time-out", "#ff7f0e"),
)
"""Rolling outcome columns of the rovers that are not explorers, their key and colour."""
CHECKS = (
    ("eval_success", "greedy check", {"color": "black", "lw": 1.6}),
    ("best_check", "best check (deployed)", {"color": "#7f7f7f", "lw": 1.2, "ls": "--"}),
)
"""Greedy-check columns (NaN before the first check), their key and line style."""
WINDOW = 100
"""Episodes behind the rolling rates and return (``modular_ddpg.RECENT``, which loads torch)."""
LOSS = re.compile(r"(critic|actor)_loss_q(\d+)\Z")
"""Per-module loss columns, ``critic_loss_q3``."""
MARKERS_BELOW = 30
"""Rows under which every point gets a marker (one row draws no line)."""


def _cell(text: str | None) -> float:
    try:
        return float(text) if text is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def read_metrics(path: str | Path, x_column: str = "env_steps") -> dict[str, np.ndarray]:
    """metrics.csv as numeric columns (a bad or infinite cell reads as NaN), rows without an x
    value dropped; CheckpointError naming the file when it is missing, not UTF-8 CSV, empty, or
    has no ``x_column``."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no metrics file at {path}")
    try:
        text = path.read_bytes().decode("utf-8")
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise CheckpointError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise CheckpointError(f"{path}: not a CSV file ({exc})") from None
    if not rows:
        raise CheckpointError(f"{path}: no metrics rows yet")
    keys = [k for k in rows[0] if isinstance(k, str)]
    if x_column not in keys:
        raise CheckpointError(f"{path}: no {x_column!r} column (the x axis of every curve)")
    out = {}
    for key in keys:
        col = np.array([_cell(r.get(key)) for r in rows])
        col[~np.isfinite(col) | (np.abs(col) > 1e300)] = math.nan  # 1e308 would overflow the axes
        out[key] = col
    keep = np.isfinite(out[x_column])
    if not keep.any():
        raise CheckpointError(f"{path}: no row has a number in column {x_column!r}")
    return {k: v[keep] for k, v in out.items()}


def _line(ax: Axes, x: np.ndarray, y: np.ndarray, **style: object) -> bool:
    """Draw y over x where y is a number (markers when there are few rows); False if none is."""
    ok = np.isfinite(y)
    if not ok.any():
        return False
    if len(x) < MARKERS_BELOW:
        style.setdefault("marker", "o")
        style.setdefault("markersize", 3)
    ax.plot(x[ok], y[ok], **style)
    return True


def _key_outside(ax: Axes) -> None:
    """The panel's key to the right of its data, top-aligned."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _outcomes(ax: Axes, x: np.ndarray, m: dict[str, np.ndarray], target: float | None) -> None:
    from matplotlib.ticker import PercentFormatter

    for z, (column, name, colour) in enumerate(OUTCOMES):
        if column in m:  # success drawn last: on top where the rates coincide
            _line(ax, x, 100 * m[column], color=colour, lw=1.4, label=name, zorder=2.5 - 0.1 * z)
    for column, name, style in CHECKS:
        if column in m:
            _line(ax, x, 100 * m[column], drawstyle="steps-post", label=name, **style)
    if target is not None:
        ax.axhline(100 * target, color="#1f77b4", lw=1.0, ls=":", label=f"--until {target:.0%}")
    ax.set_ylim(-3, 103)
    ax.yaxis.set_major_formatter(PercentFormatter(100, decimals=0))
    ax.set_title(f"Episode outcomes (last {WINDOW} episodes) and greedy checks")


def _losses(m: dict[str, np.ndarray], kind: str) -> list[tuple[int, np.ndarray]]:
    """(module state, column) of every ``{kind}_loss_qK`` column, by state."""
    found = [(int(g[2]), v) for k, v in m.items() if (g := LOSS.match(k)) and g[1] == kind]
    return sorted(found, key=lambda item: item[0])


def _loss_panel(ax: Axes, x: np.ndarray, m: dict[str, np.ndarray], kind: str) -> None:
    from matplotlib import colormaps

    colours = colormaps["tab10"]
    series = _losses(m, kind)
    if kind == "critic":  # squared TD errors: positive, over decades; 0 before the first update
        series = [(q, np.where(v > 0, v, math.nan)) for q, v in series]
    drawn = [_line(ax, x, v, color=colours(q % 10), lw=1.2, label=f"q{q}") for q, v in series]
    if kind == "critic" and any(drawn):
        ax.set_yscale("log")
    ax.set_title(f"{kind.capitalize()} loss per module")


def _x_values(m: dict[str, np.ndarray], x: str) -> tuple[XAxis, np.ndarray]:
    """The x axis and its values: wall time summed over resumes (each restarts its clock at 0),
    in seconds for a run under two minutes."""
    axis = X_AXES[x]
    values = m[axis.column]
    if x != "time":
        return axis, values / axis.scale
    step = np.diff(values, prepend=0.0)
    step[step < 0] = values[step < 0]  # a resume: its clock started again
    values = np.cumsum(step)
    axis = SECONDS if values[-1] < 120 else axis
    return axis, values / axis.scale


def curves_figure(
    m: dict[str, np.ndarray], *, x: str = "steps", target: float | None = None
) -> Figure:
    """The learning-curve figure of metrics columns ``m`` (``read_metrics``), x axis one of
    ``X_AXES``, with ``target`` (the run's --until rate) as a line when known."""
    from matplotlib.ticker import FuncFormatter

    axis, xs = _x_values(m, x)
    panels = ["outcomes"]
    if "mean_return" in m and np.isfinite(m["mean_return"]).any():
        panels.append("return")
    panels += [
        k for k in ("critic", "actor") if any(np.isfinite(v).any() for _, v in _losses(m, k))
    ]
    fig = new_figure(9.0, 1.0 + 2.3 * len(panels))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        if panel == "outcomes":
            _outcomes(ax, xs, m, target)
        elif panel == "return":
            _line(ax, xs, m["mean_return"], color="#1f77b4", lw=1.4, label="mean return")
            ax.set_title(f"Return (last {WINDOW} episodes)")
        else:
            _loss_panel(ax, xs, m, panel)
        _key_outside(ax)
    axes[-1].set_xlabel(axis.label)
    axes[-1].xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.10g}"))
    return fig


def plot_curves(
    metrics_csv: str | Path, out: str | Path, *, x: str = "steps", target: float | None = None
) -> Path:
    """Read ``metrics_csv``, draw its learning curves (``curves_figure``) and write them to
    ``out`` (the format by its suffix); a missing curve column is a warning, not an error."""
    path = Path(metrics_csv)
    m = read_metrics(path, X_AXES[x].column)
    missing = [c for c in CURVE_COLUMNS if c not in m]
    if missing:
        warnings.warn(
            f"{path}: no column {', '.join(map(repr, missing))}; its curve is left out",
            UserWarning,
            stacklevel=2,
        )
    with figure_style():
        return save_figure(curves_figure(m, x=x, target=target), out)
