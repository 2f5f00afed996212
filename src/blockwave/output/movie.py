"""``movie.mp4``: water, air and bodies, one movie frame per field snapshot.

The frames are drawn from the snapshots a run already writes (``fields.pvd`` and
``fields/*.vtr``, every ``output.every`` s; a case with ``movie = true`` needs ``fields =
true``), so asking for no movie costs nothing during the run. Each frame shows the water
fraction (blues, its C = 0.5 contour as the free surface), air (white) and the solids
(grey), titled with t, as :func:`blockwave.output.plots.draw_state` draws them.

Encoding: matplotlib's :class:`~matplotlib.animation.FFMpegWriter` piping raw RGBA
frames to the ffmpeg binary of the ``imageio-ffmpeg`` wheel (set as
``matplotlib.rcParams["animation.ffmpeg_path"]``); H.264 in MP4, ``yuv420p`` pixels (what
players expect), :data:`MOVIE_FPS` frames per second. The movie is encoded under a
temporary name and renamed over ``movie.mp4`` when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..grid import Grid
from .plots import DPI, FIGURE_WIDTH_IN, draw_state, frame_height_in, new_figure
from .vtk import read_cell_data, read_pvd

MOVIE_FPS = 10


def write_movie(fields_pvd: str | os.PathLike, grid: Grid, path: str | os.PathLike) -> Path:
    """Encode every snapshot listed in ``fields_pvd`` into the MP4 ``path``; returns the path."""
    import imageio_ffmpeg  # the encoder and matplotlib load with the first movie, not with the run
    import matplotlib
    from matplotlib.animation import FFMpegWriter

    target = Path(path)
    matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    figure = new_figure(FIGURE_WIDTH_IN, frame_height_in(grid))
    ax = figure.add_subplot()
    writer = FFMpegWriter(fps=MOVIE_FPS, codec="h264", extra_args=["-pix_fmt", "yuv420p"])
    partial = target.with_name(f".{target.stem}.partial{target.suffix}")
    try:
        with writer.saving(figure, str(partial), DPI):
            for t, snapshot in read_pvd(fields_pvd):
                cells = read_cell_data(snapshot)
                ax.clear()
                draw_state(ax, grid, cells["water"], cells["solid"] if cells["solid"].any() else None)
                ax.set_title(f"t = {t:.4f} s")
                writer.grab_frame()
        os.replace(partial, target)
    finally:
        partial.unlink(missing_ok=True)
        figure.clear()
    return target
