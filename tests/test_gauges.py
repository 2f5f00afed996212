"""Free-surface gauges and the water front.

Tolerances: the answers are exact in real arithmetic; the only error is the
round-off of summing ny fractions times dy (a few ulp of heights of order 0.1 m),
so 1e-12 m is far above round-off and far below any discretisation effect.
"""

import numpy as np
import pytest

from blockwave.grid import Grid
from blockwave.output.gauges import WET, attached_water, front_position, surface_heights

TOL = 1e-12
GRID = Grid(nx=40, ny=20, lx=2.0, ly=1.0)


def fraction_below(grid, height_of_x):
    """Exact water fraction of each cell under a surface y = h(x) linear per cell.

    The wetted height clip(h(x) - y0, 0, dy) is piecewise linear in x with kinks
    where h crosses y0 and y0 + dy, so the trapezoid rule over the cell edges and
    those kinks integrates it exactly.
    """
    C = np.zeros((grid.nx, grid.ny))
    for i in range(grid.nx):
        x0, x1 = grid.xf[i], grid.xf[i + 1]
        h0, h1 = height_of_x(x0), height_of_x(x1)
        for j in range(grid.ny):
            y0 = grid.yf[j]
            knots = [x0, x1]
            if h1 != h0:
                for level in (y0, y0 + grid.dy):
                    s = (level - h0) / (h1 - h0)
                    if 0.0 < s < 1.0:
                        knots.append(x0 + s * (x1 - x0))
            knots = np.sort(knots)
            wet = np.clip(height_of_x(knots) - y0, 0.0, grid.dy)
            C[i, j] = np.sum(np.diff(knots) * (wet[1:] + wet[:-1]) / 2) / (grid.dx * grid.dy)
    return C


def test_flat_surface_reads_its_height_everywhere():
    h = 0.37
    C = fraction_below(GRID, lambda x: np.full_like(np.asarray(x, float), h))
    xs = [0.0, 0.01, 0.5, 1.234, 2.0]
    np.testing.assert_allclose(surface_heights(GRID, C, xs), h, rtol=0, atol=TOL)


def ramp(x):
    """A sloping surface: 0.2 m at x = 0 to 0.8 m at x = 2."""
    return 0.2 + 0.3 * np.asarray(x, float)


def test_linear_ramp_is_reproduced_exactly_between_centres():
    C = fraction_below(GRID, ramp)
    xs = np.array([GRID.xc[0], 0.333, 1.0, 1.777, GRID.xc[-1]])
    np.testing.assert_allclose(surface_heights(GRID, C, xs), ramp(xs), rtol=0, atol=TOL)


def test_solid_under_the_surface_counts_and_solid_in_the_air_does_not():
    """Water 0.37 m deep over a submerged block (cells 2-4 of a column, partly solid in cell
    5) and a block in the air above it: the gauge reads the surface, 0.37 m, as it would with
    water in place of the submerged solid, whatever the solid above the surface is."""
    h = 0.37
    C = fraction_below(GRID, lambda x: np.full_like(np.asarray(x, float), h))
    solid = np.zeros_like(C)
    solid[10, 2:5] = 1.0
    solid[10, 5] = 0.4
    solid[10, 15:17] = 1.0  # in the air
    C_displaced = C.copy()
    C_displaced[10] -= solid[10] * (C[10] > 0)  # the water the solid displaces in its cells
    x = GRID.xc[10]
    np.testing.assert_allclose(surface_heights(GRID, C_displaced, [x], solid), h, rtol=0, atol=TOL)
    # the water column alone misses the submerged solid's 3.4 cells
    np.testing.assert_allclose(surface_heights(GRID, C_displaced, [x]), h - 3.4 * GRID.dy, rtol=0, atol=TOL)


def flat(h):
    return fraction_below(GRID, lambda x: np.full_like(np.asarray(x, float), h))


def test_a_drop_over_the_surface_is_not_read_as_a_crest():
    """A drop of 2 x 2 cells, half water, eight cells above still water 0.37 m deep: the gauge
    under it reads the surface exactly, where the column sum reads 0.37 + 2 * 0.5 dy."""
    C = flat(0.37)
    C[10:12, 15:17] = 0.5
    x = GRID.xc[10]
    np.testing.assert_allclose(surface_heights(GRID, C, [x]), 0.37, rtol=0, atol=TOL)
    assert C[10].sum() * GRID.dy == pytest.approx(0.37 + GRID.dy, abs=TOL)


def test_water_joined_to_the_surface_counts():
    """An overturning crest (a sheet over an air gap, joined to the water only through a
    diagonal neighbour), a pool standing on a solid block in the air and a film on a side wall
    are all attached: the gauges read their column sums."""
    C = flat(0.37)  # 7.4 cells: row 7 is 0.4 water
    C[20, 7] = 1.0
    C[21, 8] = 1.0  # diagonal to the crest cell
    C[22:25, 10] = 1.0  # the overhanging sheet, above air
    C[22:25, 9] = 1.0
    solid = np.zeros_like(C)
    solid[30:33, 12] = 1.0
    C[30:33, 13] = 0.6  # a pool standing on the block
    C[39, 8:18] = 0.05  # a thin film up the right wall
    kept = attached_water(C, solid)
    assert kept is C
    columns = C[[22, 31, 39]].sum(axis=1) + [0.0, 1.0, 0.0]  # the block is under the pool's surface
    np.testing.assert_allclose(surface_heights(GRID, C, GRID.xc[[22, 31, 39]], solid), columns * GRID.dy, atol=TOL)


def test_a_drop_touching_a_block_in_the_air_stays_and_one_a_cell_off_it_goes():
    """Beside a block in the air, a drop diagonal to its corner rests on it (attached); a drop
    with one air cell between it and the block is flying (detached), and so is its water alone."""
    C = flat(0.37)
    solid = np.zeros_like(C)
    solid[20:23, 14:16] = 1.0
    C[23, 16] = 0.8  # diagonal to the block's corner cell (22, 15)
    C[25, 14] = 0.7  # two columns right of the block: one air column between
    kept = attached_water(C, solid)
    assert kept[23, 16] == 0.8 and kept[25, 14] == 0.0
    np.testing.assert_array_equal(np.delete(kept, 25, axis=0), np.delete(C, 25, axis=0))


def labelled_attached_water(C, solid):
    """The attached water by connected-component labelling (``scipy.ndimage.label``, eight
    neighbours): the oracle for the flood fill of :func:`attached_water`."""
    from scipy import ndimage

    holds_solid = solid > 0.0
    labels, count = ndimage.label((C >= WET) | holds_solid, np.ones((3, 3), dtype=bool))
    supported = np.zeros(count + 1, dtype=bool)
    for touching in (labels[:, 0], labels[0, :], labels[-1, :], labels[holds_solid]):
        supported[touching] = True
    supported[0] = True
    return np.where(supported[labels], C, 0.0)


@pytest.mark.parametrize("seed", range(20))
def test_attached_water_is_the_connected_components_touching_a_wall_or_a_solid(seed):
    """On random speckles of water (some below WET) and solid over a water layer, the flood fill
    keeps exactly what labelling the components keeps: equality, as both only copy or zero cells."""
    rng = np.random.default_rng(seed)
    C = flat(0.2)
    speckles = rng.random(C.shape) < 0.25
    C[speckles] = rng.choice([0.005, 0.3, 1.0], size=speckles.sum())
    solid = np.where(rng.random(C.shape) < 0.02 * (seed % 3), 1.0, 0.0)
    expected = labelled_attached_water(C, solid)
    assert (expected != C).any()  # some water is detached: the case tests the fill
    np.testing.assert_array_equal(attached_water(C, solid), expected)
    np.testing.assert_array_equal(attached_water(C), labelled_attached_water(C, np.zeros_like(C)))


def test_traces_below_wet_stay():
    """Cells below WET join no body of water: a trace of 1e-3 in the air stays."""
    C = flat(0.37)
    C[5, 18] = 1e-3
    assert attached_water(C) is C


def test_gauges_beyond_the_first_and_last_centre_are_clamped():
    C = fraction_below(GRID, ramp)
    heights = surface_heights(GRID, C, [0.0, GRID.lx])
    np.testing.assert_allclose(heights, ramp([GRID.xc[0], GRID.xc[-1]]), rtol=0, atol=TOL)


@pytest.mark.parametrize("x_face", [0.5, 0.51, 0.5249, 0.54, 0.549, 1.0 - 1e-9])
def test_front_of_a_vertical_water_face_is_exact(x_face):
    C = np.zeros((GRID.nx, GRID.ny))
    C[:, :5] = np.clip((x_face - GRID.xf[:-1]) / GRID.dx, 0.0, 1.0)[:, None]
    assert front_position(GRID, C) == pytest.approx(x_face, abs=TOL)


def test_front_without_water_is_zero_and_full_row_is_the_right_wall():
    C = np.zeros((GRID.nx, GRID.ny))
    assert front_position(GRID, C) == 0.0
    C[:, 0] = 1.0
    assert front_position(GRID, C) == pytest.approx(GRID.lx, abs=TOL)


def test_front_ignores_water_above_the_bottom_row():
    C = np.zeros((GRID.nx, GRID.ny))
    C[:10, 0] = 1.0
    C[:30, 3] = 1.0  # an overhanging jet does not move the front
    assert front_position(GRID, C) == pytest.approx(GRID.xf[10], abs=TOL)
