"""movie.mp4 from field snapshots: an MP4 with one frame per snapshot, small and fast."""

import subprocess

import imageio_ffmpeg
import numpy as np

from blockwave.grid import Grid
from blockwave.output.movie import MovieCanvas, title, write_movie
from blockwave.output.plots import draw_state
from blockwave.output.vtk import FieldWriter


def test_movie_has_a_frame_per_snapshot(tmp_path):
    grid = Grid(nx=16, ny=8, lx=1.0, ly=0.5)
    X, Y = grid.centres()
    writer = FieldWriter(tmp_path, grid)
    for k in range(4):
        water = (Y < 0.2 + 0.05 * np.sin(6 * X + k)).astype(float)
        solid = ((X - 0.2 * (k + 1)) ** 2 + (Y - 0.35) ** 2 < 0.06**2).astype(float)
        writer.write(0.1 * k, {"water": water, "solid": solid})
    path = write_movie(tmp_path / "fields.pvd", grid, tmp_path / "movie.mp4")
    assert path.read_bytes()[4:8] == b"ftyp"
    probe = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-i", str(path), "-map", "0:v", "-f", "null", "-"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "frame=    4" in probe.stderr or "frame=4" in probe.stderr.replace(" ", "")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def _states(grid):
    """Water and solid fractions changing from frame to frame: the surface moves, a body
    appears, moves and leaves, and one frame has no surface (all cells below C = 0.5)."""
    X, Y = grid.centres()
    for k in range(5):
        water = np.clip((0.2 + 0.05 * np.sin(6 * X + k) - Y) / grid.dy + 0.5, 0.0, 1.0)
        if k == 3:
            water = 0.3 * water
        solid = np.clip((0.06 - np.hypot(X - 0.2 * k, Y - 0.35)) / grid.dx + 0.5, 0.0, 1.0)
        yield 0.1 * k, water, (solid if 1 <= k <= 3 else None)


def _full_draw(grid, t, water, solid):
    """The pixels of a frame drawn whole on a new figure of the movie's size."""
    fresh = MovieCanvas(grid)
    reference, ax = fresh.figure, fresh.ax
    draw_state(ax, grid, water, solid)
    ax.set_title(title(t))
    reference.canvas.draw()
    return np.asarray(reference.canvas.buffer_rgba()).copy()


def test_each_frame_is_the_picture_a_full_draw_gives():
    """The movie draws the axes once and each frame's images, surface, frame and title on
    them; its pixels are exactly those of drawing each state whole."""
    grid = Grid(nx=40, ny=20, lx=1.0, ly=0.5)
    canvas = MovieCanvas(grid)
    for t, water, solid in _states(grid):
        reference = _full_draw(grid, t, water, solid)
        pixels = np.frombuffer(canvas.frame(t, water, solid), dtype=np.uint8).reshape(reference.shape)
        assert np.array_equal(pixels, reference), t
