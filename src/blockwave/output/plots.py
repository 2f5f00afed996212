"""The pictures of a run's state and the gauge plot (``gauges.png``).

:func:`draw_state` draws the water fraction C in blues (0 white, 1 dark blue) with its
C = 0.5 contour as the free surface and the solid fraction in grey (opacity = solid
fraction) when given, axes in m with equal aspect; :func:`redraw_state` makes the same
picture of another state by updating what it drew. The frames and the movie are drawn
with them (:mod:`blockwave.output.canvas`).

The gauge plot draws ``gauges.csv`` (:mod:`blockwave.output.recorder`): the free-surface
elevation (m) against t (s), one line per gauge, labelled by its column name ``x=…``.

Figures are drawn on a private :class:`matplotlib.figure.Figure` with the Agg
canvas (no pyplot, so no global figure state is shared between calls or with the
caller), saved under a temporary name and renamed over the target (a redraw never
leaves half a PNG), and freed when written.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from blockwave.grid import Grid
from blockwave.output.series import read_rows, replacing

FIGURE_WIDTH_IN = 8.0
DPI = 100
SOLID_GREY = 0.45

if TYPE_CHECKING:
    from matplotlib.contour import ContourSet
    from matplotlib.figure import Figure
    from matplotlib.image import AxesImage


def new_figure(width_in: float, height_in: float) -> Figure:
    """A private figure with its own Agg canvas (no pyplot state); matplotlib is imported here, by
    the first figure a run draws, so a run that draws none never loads it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width_in, height_in), dpi=DPI)
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, target: Path) -> None:
    """PNG to a temporary name beside ``target``, then renamed over it; the figure is freed."""
    try:
        with replacing(target, sync=False) as temporary:
            figure.savefig(temporary, dpi=DPI, format="png")
    finally:
        figure.clear()


@dataclass
class StateArtists:
    """What :func:`draw_state` put on an axes, for :func:`redraw_state` to update."""

    water: AxesImage
    surface: ContourSet | None  # the C = 0.5 contour; none where all cells are on one side
    solid: AxesImage | None


def draw_state(ax, grid: Grid, C: np.ndarray, solid: np.ndarray | None) -> StateArtists:
    """Water (blues, the C = 0.5 contour), air (white) and solids (grey) on ``ax``, in m."""
    extent = [0.0, grid.lx, 0.0, grid.ly]
    water = ax.imshow(C.T, origin="lower", extent=extent, cmap="Blues", vmin=0.0, vmax=1.0, interpolation="nearest")
    artists = StateArtists(water, _draw_surface(ax, grid, C), None)
    if solid is not None:
        artists.solid = ax.imshow(_solid_rgba(solid), origin="lower", extent=extent, interpolation="nearest")
    ax.set_xlim(0.0, grid.lx)
    ax.set_ylim(0.0, grid.ly)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def redraw_state(ax, grid: Grid, artists: StateArtists, C: np.ndarray, solid: np.ndarray | None) -> None:
    """The picture :func:`draw_state` draws of ``C`` and ``solid``, made by updating ``artists``
    on ``ax``: the axes, ticks and labels stay, which is most of a frame's drawing time."""
    artists.water.set_data(C.T)
    if artists.surface is not None:
        artists.surface.remove()
    artists.surface = _draw_surface(ax, grid, C)
    if solid is None and artists.solid is not None:
        artists.solid.remove()
        artists.solid = None
    elif solid is not None and artists.solid is None:
        extent = [0.0, grid.lx, 0.0, grid.ly]
        artists.solid = ax.imshow(_solid_rgba(solid), origin="lower", extent=extent, interpolation="nearest")
    elif solid is not None:
        artists.solid.set_data(_solid_rgba(solid))


def frame_height_in(grid: Grid) -> float:
    """Figure height (in) of a frame :data:`FIGURE_WIDTH_IN` wide: the domain's aspect plus a margin."""
    return FIGURE_WIDTH_IN * grid.ly / grid.lx + 1.0


def _draw_surface(ax, grid: Grid, C: np.ndarray) -> ContourSet | None:
    if C.min() < 0.5 < C.max():
        return ax.contour(grid.xc, grid.yc, C.T, levels=[0.5], colors="black", linewidths=1.0)
    return None


def _solid_rgba(solid: np.ndarray) -> np.ndarray:
    rgba = np.empty(solid.T.shape + (4,))
    rgba[..., :3] = SOLID_GREY
    rgba[..., 3] = np.clip(solid.T, 0.0, 1.0)
    return rgba


def read_gauges(path: str | os.PathLike) -> tuple[list[str], np.ndarray]:
    """Column names after ``t`` and the complete rows (n, 1 + gauges) of a ``gauges.csv``
    (a killed run's torn last line left out, :func:`~blockwave.output.series.read_rows`)."""
    header, rows = read_rows(path)
    return header[1:], np.array(rows, dtype=float).reshape(-1, len(header))


def write_gauge_plot(csv_path: str | os.PathLike, png_path: str | os.PathLike) -> Path:
    """Draw ``gauges.csv`` (elevation against time, a line per gauge) into ``png_path``."""
    names, values = read_gauges(csv_path)
    figure = new_figure(FIGURE_WIDTH_IN, 0.5 * FIGURE_WIDTH_IN)
    ax = figure.add_subplot()
    for column, name in enumerate(names, start=1):
        ax.plot(values[:, 0], values[:, column], label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("free-surface elevation (m)")
    ax.set_title("wave gauges")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    target = Path(png_path)
    save_figure(figure, target)
    return target
