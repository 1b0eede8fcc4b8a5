"""Matplotlib plumbing shared by the learning curves and the path pictures: one house style,
figures on the Agg canvas (no display, no pyplot state), and an atomic write by file suffix.

matplotlib is imported inside these functions, so commands that draw nothing never load it.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from ltlsynth.automata.io.files import write_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["DPI", "STYLE", "figure_style", "new_figure", "save_figure"]

DPI = 150
"""Pixels per inch of raster outputs (png, jpg, tif, webp); svg and pdf are vector."""
STYLE = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.titlelocation": "left",
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.color": "#dddddd",
    "grid.linewidth": 0.6,
    "legend.fontsize": 8,
    "legend.frameon": False,
    "svg.fonttype": "none",
    "svg.hashsalt": "ltlsynth",
}
"""rc settings of every picture (a user's matplotlibrc does not change them); the SVG keeps
its text as text and its ids fixed, so the same run gives the same file."""
_METADATA = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}
"""Dates left out of vector files, so they depend on the data only."""


@contextmanager
def figure_style() -> Iterator[None]:
    """Draw and save inside this block to get the house style."""
    import matplotlib

    with matplotlib.rc_context(STYLE):
        yield


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure on the Agg canvas with constrained layout (legends outside axes fit in)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Encode ``fig`` by the suffix of ``path`` (.png, .svg, .pdf, .jpg, .tif, .webp) and
    write it all or nothing."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".") or "png"
    buf = io.BytesIO()
    fig.savefig(
        buf,
        format=fmt,
        dpi=DPI,
        metadata=_METADATA.get(fmt),
        facecolor="white",
        bbox_inches="tight",
        pad_inches=0.08,
    )
    write_atomic(path, buf.getvalue())
    return path
