"""``movie.mp4``: water, air and bodies, one movie frame per field snapshot.

The frames are drawn from the snapshots a run already writes (``fields.pvd`` and
``fields/*.vtr``, every ``output.every`` s; a case with ``movie = true`` needs ``fields =
true``), so asking for no movie costs nothing during the run. Each frame shows the water
fraction (blues, its C = 0.5 contour as the free surface), air (white) and the solids
(grey), titled with t, drawn on one :class:`~blockwave.output.canvas.StateCanvas` (the
axes drawn once, each frame blitted on them).

Encoding: ``imageio_ffmpeg.write_frames`` pipes the raw RGBA frames to the ffmpeg
binary of the ``imageio-ffmpeg`` wheel; H.264 in MP4, ``yuv420p`` pixels (what players
expect; it needs an even number of pixels on each side), :data:`MOVIE_FPS` frames per
second. The movie is encoded under a temporary name and renamed over ``movie.mp4`` when
complete.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..grid import Grid
from .canvas import StateCanvas
from .vtk import read_cell_data, read_pvd

MOVIE_FPS = 10


def write_movie(fields_pvd: str | os.PathLike, grid: Grid, path: str | os.PathLike) -> Path:
    """Encode every snapshot listed in ``fields_pvd`` into the MP4 ``path``; returns the path."""
    import imageio_ffmpeg  # the encoder and matplotlib load with the first movie, not with the run

    target = Path(path)
    canvas = StateCanvas(grid, arrows=False, even=True)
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
        canvas.close()
    return target
