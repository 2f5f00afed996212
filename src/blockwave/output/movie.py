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
complete; :class:`Movie` encodes it a snapshot at a time, as the snapshots are written
(:mod:`blockwave.output.figure_helper`), and :func:`write_movie` from a finished run's files.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..grid import Grid
from .canvas import StateCanvas
from .vtk import read_cell_data, read_pvd

MOVIE_FPS = 10


class Movie:
    """``movie.mp4`` encoded a snapshot at a time; :meth:`finish` renames the complete file over the
    target, :meth:`abandon` drops what was encoded. ``encoded``: the ``(t, .vtr)`` of the frames so far."""

    def __init__(self, grid: Grid, path: str | os.PathLike):
        import imageio_ffmpeg  # the encoder and matplotlib load with the first movie, not with the run

        self.target = Path(path)
        self.encoded: list[tuple[float, Path]] = []
        self._canvas = StateCanvas(grid, arrows=False, even=True)
        # the process in the name: a run and its figure helper never write the same partial file
        self._partial = self.target.with_name(f".{self.target.stem}.{os.getpid()}.partial{self.target.suffix}")
        self._frames = imageio_ffmpeg.write_frames(
            str(self._partial),
            self._canvas.size,
            pix_fmt_in="rgba",
            fps=MOVIE_FPS,
            codec="libx264",
            quality=None,
            macro_block_size=1,
        )
        self._frames.send(None)

    def add(self, t: float, snapshot: Path) -> None:
        """The frame of the snapshot ``snapshot`` (a ``.vtr``) at time ``t``."""
        cells = read_cell_data(snapshot)
        self._frames.send(self._canvas.frame(t, cells["water"], cells["solid"] if cells["solid"].any() else None))
        self.encoded.append((t, snapshot))

    def finish(self) -> Path:
        """Close the encoding and rename the movie over the target; returns the target."""
        self._frames.close()
        os.replace(self._partial, self.target)
        self.abandon()
        return self.target

    def abandon(self) -> None:
        """Stop encoding and remove the partial file (nothing once :meth:`finish` has renamed it)."""
        self._frames.close()
        self._partial.unlink(missing_ok=True)
        self._canvas.close()


def write_movie(fields_pvd: str | os.PathLike, grid: Grid, path: str | os.PathLike) -> Path:
    """Encode every snapshot listed in ``fields_pvd`` into the MP4 ``path``; returns the path."""
    movie = Movie(grid, path)
    try:
        for t, snapshot in read_pvd(fields_pvd):
            movie.add(t, snapshot)
        return movie.finish()
    finally:
        movie.abandon()
