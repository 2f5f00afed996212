"""``movie.mp4``: water, air and bodies, one movie frame per field snapshot.

The frames are drawn from the snapshots a run already writes (``fields.pvd`` and
``fields/*.vtr``, every ``output.every`` s; a case with ``movie = true`` needs ``fields =
true``), so asking for no movie costs nothing during the run. Each frame shows the water
fraction (blues, its C = 0.5 contour as the free surface), air (white) and the solids
(grey), titled with t, as :func:`blockwave.output.plots.draw_state` draws them.

Drawing: what stays from frame to frame (the axes' ticks, tick labels and axis labels,
most of a full draw's time: their text) is drawn once and kept as a background; each
frame restores it and draws on it only what changes (matplotlib's blitting, "Faster
rendering by using blitting" in its user guide): the water and solid images and the
surface contour, updated in place (:func:`~blockwave.output.plots.redraw_state`), the
axes' frame over them and the title.

Encoding: ``imageio_ffmpeg.write_frames`` pipes the raw RGBA frames to the ffmpeg
binary of the ``imageio-ffmpeg`` wheel; H.264 in MP4, ``yuv420p`` pixels (what players
expect, which needs even sides: the figure is widened and heightened to the next even
pixel), :data:`MOVIE_FPS` frames per second. The movie is encoded under a temporary name
and renamed over ``movie.mp4`` when complete.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from ..grid import Grid
from .plots import DPI, FIGURE_WIDTH_IN, draw_state, frame_height_in, new_figure, redraw_state
from .vtk import read_cell_data, read_pvd

MOVIE_FPS = 10


def write_movie(fields_pvd: str | os.PathLike, grid: Grid, path: str | os.PathLike) -> Path:
    """Encode every snapshot listed in ``fields_pvd`` into the MP4 ``path``; returns the path."""
    import imageio_ffmpeg  # the encoder and matplotlib load with the first movie, not with the run

    target = Path(path)
    canvas = MovieCanvas(grid)
    partial = target.with_name(f".{target.stem}.partial{target.suffix}")
    frames = imageio_ffmpeg.write_frames(
        str(partial), canvas.size, pix_fmt_in="rgba", fps=MOVIE_FPS, codec="libx264", quality=None, macro_block_size=1
    )
    try:
        frames.send(None)
        for t, snapshot in read_pvd(fields_pvd):
            cells = read_cell_data(snapshot)
            frames.send(canvas.frame(t, cells["water"], cells["solid"] if cells["solid"].any() else None))
        frames.close()
        os.replace(partial, target)
    finally:
        frames.close()
        partial.unlink(missing_ok=True)
        canvas.figure.clear()
    return target


class MovieCanvas:
    """A movie's figure: :meth:`frame` gives the RGBA pixels of one state (module docstring)."""

    def __init__(self, grid: Grid):
        self.grid = grid
        self.figure = new_figure(_even_inches(FIGURE_WIDTH_IN), _even_inches(frame_height_in(grid)))
        self.ax = self.figure.add_subplot()
        self.size = self.figure.canvas.get_width_height()
        self._artists = self._background = None

    def frame(self, t: float, water, solid) -> bytes:
        """The frame of the water fraction ``water`` and solid fraction ``solid`` (or None) at ``t`` (s)."""
        ax, canvas = self.ax, self.figure.canvas
        if self._artists is None:
            self._artists = draw_state(ax, self.grid, water, solid)
            ax.set_title(title(t))
            for artist in self._changing():
                artist.set_animated(True)
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        else:
            redraw_state(ax, self.grid, self._artists, water, solid)
            ax.title.set_text(title(t))
        canvas.restore_region(self._background)
        for artist in self._changing():
            self.figure.draw_artist(artist)
        return bytes(canvas.buffer_rgba())

    def _changing(self) -> list:
        """What each frame draws over the background, in the order a full draw stacks it (by zorder)."""
        artists = self._artists
        drawn = [artists.water, artists.solid, artists.surface, *self.ax.spines.values(), self.ax.title]
        return sorted((artist for artist in drawn if artist is not None), key=lambda artist: artist.get_zorder())


def title(t: float) -> str:
    """A frame's title."""
    return f"t = {t:.4f} s"


def _even_inches(inches: float) -> float:
    """``inches`` rounded up to an even number of pixels at :data:`DPI`."""
    return 2 * math.ceil(inches * DPI / 2) / DPI
