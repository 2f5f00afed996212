"""Rasterisation: exact cell fractions of shapes, identification array
(blockwave.bodies.rasterise).

Tolerance used for summed areas, 1e-12 relative: each cut cell's area is computed from
coordinates of the size of the body (L) with a few roundings, so it carries an absolute
error of a few eps * L * h (polygons) or eps * L^2 (discs, via quadrant areas of size L^2);
cells fully inside or outside are exact (1 or 0). With about P / h cut cells and bodies of
at most ~40 cells across the total relative error stays below ~1e-13 (the worst of 3000
random cases measured 7e-15), so 1e-12 leaves a wide margin and still catches any lost or
doubled piece of a cell.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from blockwave.bodies.rasterise import accumulate_fraction, lower_halves, rasterise, solid_fraction
from blockwave.bodies.shapes import Disc, Placement, Polygon
from blockwave.grid import Grid
from test_shapes import (
    EXAMPLES,
    any_shape,
    boxes_in_cells,
    discs_in_cells,
    hulls_in_cells,
    placed_on_grid,
    wedges_in_cells,
)

AREA_RTOL = 1e-12  # see the module docstring


def fraction_area(footprint, grid):
    return math.fsum(footprint.values.ravel()) * grid.cell_area


def cell_centres(footprint, grid):
    window_x, window_y = footprint.window
    return np.meshgrid(grid.xc[window_x], grid.yc[window_y], indexing="ij")


# --------------------------------------------------------------------- exact areas


@EXAMPLES
@given(placed_on_grid(discs_in_cells()))
def test_disc_fractions_sum_to_its_area(case):
    shape, centre, angle, grid = case
    footprint = solid_fraction(shape, centre, angle, grid)
    assert np.all((footprint.values >= 0.0) & (footprint.values <= 1.0))
    assert fraction_area(footprint, grid) == pytest.approx(shape.area, rel=AREA_RTOL)


@EXAMPLES
@given(placed_on_grid(st.one_of(hulls_in_cells(), boxes_in_cells(), wedges_in_cells())))
def test_polygon_fractions_sum_to_its_area(case):
    shape, centre, angle, grid = case
    footprint = solid_fraction(shape, centre, angle, grid)
    assert np.all((footprint.values >= 0.0) & (footprint.values <= 1.0))
    assert fraction_area(footprint, grid) == pytest.approx(shape.area, rel=AREA_RTOL)


@EXAMPLES
@given(placed_on_grid(any_shape))
def test_cells_far_inside_are_1_and_far_outside_are_0(case):
    shape, centre, angle, grid = case
    footprint = solid_fraction(shape, centre, angle, grid)
    x, y = cell_centres(footprint, grid)
    distance = shape.signed_distance(x, y, centre, angle)
    far = 0.5 * math.hypot(grid.dx, grid.dy) * (1.0 + 1e-9)  # half a diagonal: cell on one side
    inside, outside = distance < -far, distance > far
    decided = inside | outside
    np.testing.assert_array_equal(shape.contains(x, y, centre, angle)[decided], inside[decided])
    assert np.all(footprint.values[inside] == 1.0)  # exactly, not to round-off
    assert np.all(footprint.values[outside] == 0.0)


def test_disc_covering_known_cells():
    grid = Grid(16, 16, 2.0, 2.0)  # dx = dy = 1/8
    h = grid.dx
    # Centred on a cell centre with radius h/2: the inscribed disc, pi/4 of that cell only.
    fraction = np.zeros((16, 16))
    accumulate_fraction(fraction, Disc(0.5 * h), (grid.xc[5], grid.yc[9]), 0.0, grid)
    assert fraction[5, 9] == pytest.approx(math.pi / 4, rel=1e-15)
    assert np.count_nonzero(fraction) == 1
    # Centred on a grid corner with radius h: a quarter disc, pi/4, in each of its 4 cells.
    fraction[:] = 0.0
    accumulate_fraction(fraction, Disc(h), (grid.xf[8], grid.yf[8]), 0.0, grid)
    np.testing.assert_allclose(fraction[7:9, 7:9], math.pi / 4, rtol=1e-15)
    assert np.count_nonzero(fraction) == 4
    # Circumscribing a cell: the cell is full, its 4 neighbours hold (pi/2 - 1)/4 each.
    fraction[:] = 0.0
    accumulate_fraction(fraction, Disc(h / math.sqrt(2.0)), (grid.xc[3], grid.yc[4]), 0.0, grid)
    assert fraction[3, 4] == pytest.approx(1.0, rel=1e-15)
    np.testing.assert_allclose(fraction[[2, 4, 3, 3], [4, 4, 3, 5]], (math.pi / 2 - 1) / 4, rtol=1e-13)
    assert np.count_nonzero(fraction) == 5
    # Centred on a grid corner with radius 3h: per quadrant, the 2 x 2 cells next to the
    # centre are full ((a + 1)^2 + (b + 1)^2 <= 9), and the quadrants are mirror images.
    footprint = solid_fraction(Disc(3 * h), (grid.xf[8], grid.yf[8]), 0.0, grid)
    full = np.zeros((16, 16), dtype=bool)
    full[6:10, 6:10] = True
    fraction[:] = 0.0
    fraction[footprint.window] = footprint.values
    np.testing.assert_array_equal(fraction == 1.0, full)
    quadrant = fraction[8:11, 8:11]
    for mirrored in (fraction[7:4:-1, 8:11], fraction[8:11, 7:4:-1], fraction[7:4:-1, 7:4:-1]):
        np.testing.assert_allclose(mirrored, quadrant, rtol=0, atol=1e-15)
    assert fraction.sum() * grid.cell_area == pytest.approx(9 * math.pi * h * h, rel=AREA_RTOL)


@EXAMPLES
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(0, 8),
    st.integers(0, 8),
    st.integers(1, 6),
    st.sampled_from([1, 2]),
)
def test_square_aligned_with_grid_is_exactly_0_or_1(width, height, i0, j0, level, aspect):
    dx = 2.0**-level  # dyadic sizes: every coordinate below is exact in binary
    dy = aspect * dx
    grid = Grid(i0 + width + 3, j0 + height + 3, (i0 + width + 3) * dx, (j0 + height + 3) * dy)
    box = Polygon.rectangle(width * dx, height * dy)
    centre = ((i0 + 0.5 * width) * dx, (j0 + 0.5 * height) * dy)
    fraction = np.zeros((grid.nx, grid.ny))
    accumulate_fraction(fraction, box, centre, 0.0, grid)
    expected = np.zeros_like(fraction)
    expected[i0 : i0 + width, j0 : j0 + height] = 1.0
    np.testing.assert_array_equal(fraction, expected)


def test_domain_clips_shapes():
    # A disc centred on the domain's corner: only its quarter inside the domain counts.
    grid = Grid(20, 20, 1.0, 1.0)
    footprint = solid_fraction(Disc(0.3), (0.0, 0.0), 0.0, grid)
    assert fraction_area(footprint, grid) == pytest.approx(math.pi * 0.09 / 4, rel=AREA_RTOL)


# --------------------------------------------------------------------- rasterise


def two_discs():
    grid = Grid(64, 32, 2.0, 1.0)
    return grid, [Placement(Disc(0.2), (0.5, 0.5)), Placement(Disc(0.15), (1.4, 0.45), 0.3)]


def test_ident_fraction_rule_on_two_separate_discs():
    grid, bodies = two_discs()
    cs, ident, footprints = rasterise(bodies, grid)
    assert ident.dtype == np.int32
    expected = np.zeros_like(ident)
    for body_id, footprint in enumerate(footprints, start=1):
        expected[footprint.window][footprint.values >= 0.5] = body_id
    np.testing.assert_array_equal(ident, expected)
    assert set(np.unique(ident)) == {0, 1, 2}
    assert cs.sum() * grid.cell_area == pytest.approx(sum(b.shape.area for b in bodies), rel=AREA_RTOL)


def test_ident_centre_rule_on_two_separate_discs():
    grid, bodies = two_discs()
    _, ident, _ = rasterise(bodies, grid, rule="centre")
    x, y = grid.centres()
    expected = np.zeros_like(ident)
    for body_id, body in enumerate(bodies, start=1):
        expected[body.shape.contains(x, y, body.center, body.angle)] = body_id
    np.testing.assert_array_equal(ident, expected)


def test_overlapping_bodies_cap_cs_and_largest_fraction_owns_the_cell():
    grid = Grid(32, 32, 1.0, 1.0)
    bodies = [Placement(Disc(0.2), (0.4, 0.5)), Placement(Polygon.rectangle(0.3, 0.3), (0.65, 0.5), 0.2)]
    cs, ident, (first, second) = rasterise(bodies, grid)
    assert cs.max() == 1.0
    both = np.zeros((2, grid.nx, grid.ny))
    both[0][first.window], both[1][second.window] = first.values, second.values
    owner = np.where(both.max(axis=0) >= 0.5, both.argmax(axis=0) + 1, 0)
    np.testing.assert_array_equal(ident, owner)
    with pytest.raises(ValueError, match="rule"):
        rasterise(bodies, grid, rule="nearest")


# --------------------------------------------------------------------- lower halves


@EXAMPLES
@given(placed_on_grid(any_shape))
def test_the_lower_halves_and_the_cells_make_the_upper_halves_a_fraction(case):
    """The lower half's share and the cell's give the upper half's, 2 φ − φ_lo, in [0, 1] to the
    1e-12 of the summed areas (each a few roundings of the body's size)."""
    shape, centre, angle, grid = case
    cs, _, _ = rasterise([Placement(shape, centre, angle)], grid)
    lower = lower_halves([Placement(shape, centre, angle)], grid)
    upper = 2.0 * cs - lower
    assert np.all((lower >= 0.0) & (lower <= 1.0))
    assert upper.min() >= -1e-12 and upper.max() <= 1.0 + 1e-12


def test_a_box_edge_across_the_cells_lower_halves():
    """A box whose top lies a quarter of a cell above the rows' floor: its top row's lower halves
    half full, exactly, the upper halves empty; below it full; a disc's bottom row is fuller above."""
    grid = Grid(8, 8, 1.0, 1.0)
    box = Placement(Polygon.rectangle(0.5, 0.28125), (0.5, 0.265625))  # from y = 0.125 to 0.40625
    lower = lower_halves([box], grid)
    cs, _, _ = rasterise([box], grid)
    np.testing.assert_allclose(lower[2:6, 1:3], 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(lower[2:6, 3], 0.5, rtol=0, atol=1e-15)
    np.testing.assert_allclose(cs[2:6, 3], 0.25, rtol=0, atol=1e-15)
    disc = Placement(Disc(0.3), (0.5, 0.55))  # bottom at y = 0.25: row 2 cut from its top
    lower, cs = lower_halves([disc], grid), rasterise([disc], grid)[0]
    assert np.all(lower[3:5, 2] < cs[3:5, 2])
