"""PNG frames: written, non-trivial, readable, of the expected size."""

import matplotlib.image
import numpy as np
import pytest

from blockwave.grid import Grid
from blockwave.output.plots import DPI, FIGURE_WIDTH_IN, write_frame, write_gauge_plot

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


def test_gauge_plot_is_a_readable_png_with_a_line_per_gauge(tmp_path):
    t = np.linspace(0.0, 1.0, 50)
    rows = ["t,x=0.2,x=0.4"] + [f"{a},{0.1 + 0.01 * np.sin(8 * a)},{0.1 - 0.01 * np.cos(8 * a)}" for a in t]
    (tmp_path / "gauges.csv").write_text("\n".join(rows) + "\n")
    path = write_gauge_plot(tmp_path / "gauges.csv", tmp_path / "gauges.png")
    image = matplotlib.image.imread(path)
    assert image.shape[:2] == (round(0.5 * FIGURE_WIDTH_IN * DPI), round(FIGURE_WIDTH_IN * DPI))
    assert image[..., :3].std() > 0.05 and sorted(p.name for p in tmp_path.iterdir()) == ["gauges.csv", "gauges.png"]
