"""Frames: PNG frames written, readable, of the figure's size; each frame drawn on the kept
axes is, pixel for pixel, the frame drawn whole."""

import matplotlib.image
import numpy as np
import pytest

from blockwave.grid import Grid
from blockwave.output.canvas import StateCanvas, write_frame
from blockwave.output.plots import DPI, FIGURE_WIDTH_IN, draw_state

GRID = Grid(nx=64, ny=32, lx=0.6, ly=0.3)


def wave_state(grid):
    X, Y = grid.centres()
    C = np.clip((0.1 + 0.05 * np.sin(20 * X) - Y) / grid.dy + 0.5, 0.0, 1.0)
    solid = ((X - 0.3) ** 2 + (Y - 0.2) ** 2 < 0.03**2).astype(float)
    u = np.ones((grid.nx + 1, grid.ny))
    v = np.zeros((grid.nx, grid.ny + 1))
    return C, u, v, solid


@pytest.mark.parametrize("with_solid", [False, True])
def test_frame_is_a_readable_png_of_the_figure_size(tmp_path, with_solid):
    C, u, v, solid = wave_state(GRID)
    path = write_frame(
        tmp_path / "frames" / "frame_00000.png", GRID, C, u, v, 0.25, solid=solid if with_solid else None
    )
    assert path.stat().st_size > 10_000  # axes, image, arrows: far above an empty PNG
    image = matplotlib.image.imread(path)
    height_in = FIGURE_WIDTH_IN * GRID.ly / GRID.lx + 1.0
    assert image.shape == (round(height_in * DPI), round(FIGURE_WIDTH_IN * DPI), 4)
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_still_dry_or_full_states_draw_without_contour_or_arrows(tmp_path):
    still = np.zeros((GRID.nx + 1, GRID.ny)), np.zeros((GRID.nx, GRID.ny + 1))
    for C in (np.zeros((GRID.nx, GRID.ny)), np.ones((GRID.nx, GRID.ny))):
        path = write_frame(tmp_path / "f.png", GRID, C, *still, 0.0)
        assert matplotlib.image.imread(path).ndim == 3


def test_frame_of_a_fine_grid_with_solids_has_the_size_of_a_coarse_one(tmp_path):
    """The frame's pixel size is the figure's, not the grid's: 256 x 128 cells with solids
    give the same image size as the coarse grid's frame."""
    coarse = matplotlib.image.imread(write_frame(tmp_path / "coarse.png", GRID, *wave_state(GRID)[:3], 0.0))
    grid = Grid(nx=256, ny=128, lx=0.6, ly=0.3)
    C, u, v, solid = wave_state(grid)
    fine = matplotlib.image.imread(write_frame(tmp_path / "fine.png", grid, C, u, v, 0.1, solid))
    assert fine.shape == coarse.shape and fine[..., :3].std() > 0.05


def _states(grid):
    """Water, solid and velocity changing from frame to frame: the surface moves, a body
    appears, moves and leaves, one frame has no surface (all cells below C = 0.5) and one
    is still (no arrows)."""
    X, Y = grid.centres()
    for k in range(5):
        water = np.clip((0.2 + 0.05 * np.sin(6 * X + k) - Y) / grid.dy + 0.5, 0.0, 1.0)
        if k == 3:
            water = 0.3 * water
        solid = np.clip((0.06 - np.hypot(X - 0.2 * k, Y - 0.35)) / grid.dx + 0.5, 0.0, 1.0)
        velocity = (np.cos(3 * Y + k) * (k != 2), np.sin(5 * X) * (1 + k) * (k != 2))
        yield 0.1 * k, water, (solid if 1 <= k <= 3 else None), velocity


def _full_draw(grid, arrows, even, t, water, solid, velocity):
    """The pixels of a frame drawn whole, on a canvas's figure with nothing drawn before."""
    fresh = StateCanvas(grid, arrows, even)
    title = f"t = {t:.4f} s"
    if arrows:
        title += f", max |u| = {fresh._set_arrows(*velocity):.3g} m/s"
    draw_state(fresh.ax, grid, water, solid)
    fresh.ax.set_title(title)
    fresh.figure.canvas.draw()
    return np.asarray(fresh.figure.canvas.buffer_rgba()).copy()


@pytest.mark.parametrize(("arrows", "even"), [(True, False), (False, True)])
def test_each_frame_is_the_picture_a_full_draw_gives(arrows, even):
    """A canvas draws the axes once and each frame's images, surface, arrows, frame and title
    on them; its pixels are exactly those of drawing each state whole (the PNG frames with
    arrows, the movie's without on even sides)."""
    grid = Grid(nx=40, ny=20, lx=1.0, ly=0.5)
    canvas = StateCanvas(grid, arrows, even)
    for t, water, solid, velocity in _states(grid):
        pixels = np.asarray(canvas.frame(t, water, solid, velocity))
        assert np.array_equal(pixels, _full_draw(grid, arrows, even, t, water, solid, velocity)), t


def test_a_movie_canvas_has_even_sides():
    width, height = StateCanvas(Grid(nx=30, ny=7, lx=1.0, ly=0.233), arrows=False, even=True).size
    assert width % 2 == 0 and height % 2 == 0
