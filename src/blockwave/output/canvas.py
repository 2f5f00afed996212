"""Frames of the state: ``frames/*.png`` and the movie's frames, drawn on axes kept from frame to frame.

A frame is :func:`~blockwave.output.plots.draw_state`'s picture, titled with t; a PNG frame
adds velocity arrows at about :data:`ARROWS_ACROSS` cell centres across the domain, all
scaled alike so that the fastest arrow spans one arrow spacing, and the largest speed in
its title.

A :class:`StateCanvas` draws what stays from frame to frame (the axes' ticks, tick labels
and axis labels: most of a full draw's time, their text) once and keeps it as a
background; each frame restores it and draws on it only what changes (matplotlib's
blitting, "Faster rendering by using blitting" in its user guide): the images, the
surface contour and the arrows, updated in place, the axes' frame over them and the
title. The pixels are those of drawing the frame whole (tests/test_canvas.py). A run's
frames and a movie use one canvas each; a PNG is the canvas's pixels written by
matplotlib's ``imsave`` at zlib level :data:`PNG_COMPRESSION` (a third of the time of
``savefig``'s 6 for a file a few per cent larger, docs/measurements.md), under a temporary
name renamed over the target.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..grid import Grid
from .plots import DPI, FIGURE_WIDTH_IN, draw_state, frame_height_in, new_figure, redraw_state
from .series import replacing
from .vtk import cell_centred_velocity

ARROWS_ACROSS = 25
PNG_COMPRESSION = 3  # zlib level of the PNG frames (module docstring)


class StateCanvas:
    """A frame's figure, :data:`FIGURE_WIDTH_IN` wide at :data:`DPI`; ``arrows``: a PNG frame's
    velocity arrows; ``even``: both sides an even number of pixels (what H.264 in yuv420p needs)."""

    def __init__(self, grid: Grid, arrows: bool, even: bool = False):
        self.grid = grid
        self.arrows = arrows
        size = (FIGURE_WIDTH_IN, frame_height_in(grid))
        self.figure = new_figure(*(_even_inches(side) for side in size) if even else size)
        self.ax = self.figure.add_subplot()
        self.size = self.figure.canvas.get_width_height()
        self._state = self._quiver = self._background = None

    def frame(self, t: float, water, solid, velocity: tuple | None = None) -> memoryview:
        """The RGBA pixels (height, width, 4) of the water and solid fractions (solid: None
        for none) and, with arrows, the cell-centred ``velocity`` (uc, vc), at ``t`` (s)."""
        title = f"t = {t:.4f} s"
        if self.arrows:
            title += f", max |u| = {self._set_arrows(*velocity):.3g} m/s"
        ax, canvas = self.ax, self.figure.canvas
        if self._state is None:
            self._state = draw_state(ax, self.grid, water, solid)
            ax.set_title(title)
            for artist in self._changing():
                artist.set_animated(True)
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        else:
            redraw_state(ax, self.grid, self._state, water, solid)
            ax.title.set_text(title)
        canvas.restore_region(self._background)
        for artist in self._changing():
            self.figure.draw_artist(artist)
        return canvas.buffer_rgba()

    def close(self) -> None:
        self.figure.clear()

    def _set_arrows(self, uc: np.ndarray, vc: np.ndarray) -> float:
        """Arrows at sub-sampled cell centres, the fastest one arrow spacing long; returns the
        largest cell-centred speed."""
        max_speed = float(np.hypot(uc, vc).max())
        grid = self.grid
        sx, sy = _arrow_strides(grid)
        first_x, first_y = sx // 2, sy // 2
        U, V = uc[first_x::sx, first_y::sy], vc[first_x::sx, first_y::sy]
        scale = max_speed / (sx * grid.dx) if max_speed > 0.0 else 1.0
        if self._quiver is None:
            X, Y = np.meshgrid(grid.xc[first_x::sx], grid.yc[first_y::sy], indexing="ij")
            self._quiver = self.ax.quiver(
                X, Y, U, V, angles="xy", scale_units="xy", scale=scale, width=0.002, color="crimson"
            )
        else:
            self._quiver.set_UVC(U, V)
            self._quiver.scale = scale
        return max_speed

    def _changing(self) -> list:
        """What each frame draws over the background, in the order a full draw stacks it (by zorder)."""
        state = self._state
        drawn = [state.water, state.solid, state.surface, self._quiver, *self.ax.spines.values(), self.ax.title]
        return sorted((artist for artist in drawn if artist is not None), key=lambda artist: artist.get_zorder())


def write_frame(
    path: str | os.PathLike,
    grid: Grid,
    C: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    t: float,
    solid: np.ndarray | None = None,
    canvas: StateCanvas | None = None,
) -> Path:
    """Write one PNG frame of the state at time ``t`` (s) to ``path`` (face velocities u, v);
    returns the path. ``canvas``: the frames' canvas (a new one for this frame alone by default)."""
    return write_frame_centred(path, grid, C, *cell_centred_velocity(u, v), t, solid, canvas)


def write_frame_centred(
    path: str | os.PathLike,
    grid: Grid,
    C: np.ndarray,
    uc: np.ndarray,
    vc: np.ndarray,
    t: float,
    solid: np.ndarray | None = None,
    canvas: StateCanvas | None = None,
) -> Path:
    """:func:`write_frame` from cell-centred velocities (nx, ny), as the field snapshots hold them."""
    from matplotlib.image import imsave

    own = canvas is None
    canvas = StateCanvas(grid, arrows=True) if own else canvas
    target = Path(path)
    try:
        pixels = np.asarray(canvas.frame(t, C, solid, (uc, vc)))
        with replacing(target, sync=False) as temporary:
            imsave(temporary, pixels, format="png", dpi=DPI, pil_kwargs={"compress_level": PNG_COMPRESSION})
    finally:
        if own:
            canvas.close()
    return target


def _arrow_strides(grid: Grid) -> tuple[int, int]:
    """Cell strides in x and y giving ~ARROWS_ACROSS arrows across, square spacing."""
    stride_x = max(1, round(grid.nx / ARROWS_ACROSS))
    stride_y = max(1, round(stride_x * grid.dx / grid.dy))
    return stride_x, stride_y


def _even_inches(inches: float) -> float:
    """``inches`` rounded up to an even number of pixels at :data:`DPI`."""
    return 2 * math.ceil(inches * DPI / 2) / DPI
