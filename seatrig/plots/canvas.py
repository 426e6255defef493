"""The canvas of seatrig's figures: matplotlib figures of their own, each on its own Agg canvas
(no display is needed, and pyplot, the user's backend and the global style are left alone), a
fixed size in pixels (`FIGURE_DPI` times the figure size in inches; no tight bounding box, so
the size is predictable), written atomically (`seatrig.files.atomic_path`) as PNG, SVG or PDF."""

from __future__ import annotations

import functools
from pathlib import Path

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .. import files
from ..errors import SeatrigError

#: Formats `savefig` is asked for; PNG is the default.
FORMATS = ("png", "svg", "pdf")
#: Resolution of raster figures (dots per inch); the pixel size is figsize * FIGURE_DPI.
FIGURE_DPI = 100
#: Figure sizes in inches: a single panel and the multi-panel figures.
PANEL_SIZE = (8.0, 5.0)
WIDE_SIZE = (12.0, 8.0)

LINE_STYLES = ("-", "--", "-.", ":")


#: matplotlib settings of seatrig's figures, applied only while one is drawn (`_styled`).
STYLE = {"font.size": 11, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4,
         "legend.fontsize": 9, "axes.titlesize": 11}


def _styled(draw):
    """Draw under STYLE: matplotlib reads it as each artist is made, so the whole function runs in it."""
    @functools.wraps(draw)
    def styled(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)
    return styled


# --- output ---------------------------------------------------------------------------------

def check_format(fmt: str) -> str:
    """The normalised figure format, or SeatrigError naming the allowed ones."""
    text = str(fmt).lower().lstrip(".")
    if text not in FORMATS:
        raise SeatrigError(f"figure format {fmt!r} is not allowed: use one of {', '.join(FORMATS)}")
    return text


def check_output(folder, fmt: str = "png") -> Path:
    """Check the format and that `folder` can be written, before a run. Nothing is created (a
    refused run leaves no folder behind): the figures' writes make the folder."""
    check_format(fmt)
    return files.check_output_folder(folder)


def save(fig, path) -> Path:
    """Write `fig` atomically to `path` (the format from its suffix)."""
    path = Path(path)
    fmt = check_format(path.suffix or "png")
    with files.atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=FIGURE_DPI)
    return path


def _target(folder, name: str, fmt: str) -> Path:
    return Path(folder) / f"{name}.{check_format(fmt)}"


def _figure(size=PANEL_SIZE, rows: int = 1, cols: int = 1, **kw):
    """(figure, axes) like pyplot.subplots, but on a canvas of its own: pyplot never holds it
    (nothing to close) and the process's backend is not consulted."""
    fig = Figure(figsize=size, dpi=FIGURE_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, **kw)
