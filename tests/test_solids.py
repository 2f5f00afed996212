"""The solids' input to the materials: fraction-weighted sums and obstacle fractions
(blockwave.bodies.solids).

Sums of exact fractions (areas): 1e-12 relative, as in tests/test_rasterise.py.
"""

import math

import numpy as np
import pytest

from blockwave.bodies.rasterise import rasterise, solid_fraction
from blockwave.bodies.shapes import Disc, Placement
from blockwave.bodies.solids import (
    obstacle_fraction,
    obstacle_mask,
    owners,
    solid_properties,
)
from test_footprint import GRID, polygon

AREA_RTOL = 1e-12


def test_solid_properties_sum_fraction_weighted_density_and_viscosity():
    bodies = [Placement(Disc(0.1), (0.3, 0.3)), Placement(polygon("rectangle", 0.25), (0.8, 0.6), 0.5)]
    cs_ref, _, fps = rasterise(bodies, GRID)
    cs, rho, mu = solid_properties(GRID, fps, [2000.0, 2600.0], [1e3, 1e5])
    np.testing.assert_array_equal(cs, cs_ref)
    a, b = np.zeros_like(cs), np.zeros_like(cs)
    a[fps[0].window], b[fps[1].window] = fps[0].values, fps[1].values
    np.testing.assert_allclose(rho, 2000.0 * a + 2600.0 * b, rtol=1e-15)
    np.testing.assert_allclose(mu, 1e3 * a + 1e5 * b, rtol=1e-15)
    area = sum(body.shape.area for body in bodies)
    assert cs.sum() * GRID.cell_area == pytest.approx(area, rel=AREA_RTOL)


def test_overlapping_bodies_are_capped_at_one_with_mean_properties():
    bodies = [Placement(Disc(0.15), (0.5, 0.5)), Placement(Disc(0.15), (0.52, 0.5))]
    _, _, fps = rasterise(bodies, GRID)
    cs, rho, mu = solid_properties(GRID, fps, [1000.0, 3000.0], [1.0, 1.0])
    assert cs.max() == 1.0
    full = cs == 1.0
    assert np.all(rho[full] <= 3000.0) and np.all(rho[full] >= 1000.0)
    inner = (np.abs(GRID.centres()[0] - 0.51) < 0.05) & (np.abs(GRID.centres()[1] - 0.5) < 0.05)
    np.testing.assert_allclose(rho[inner], 2000.0, rtol=1e-14)
    np.testing.assert_allclose(mu[full], 1.0, rtol=1e-14)


def test_obstacle_fraction_and_mask():
    fp = solid_fraction(Disc(0.1), (0.4, 0.5), 0.0, GRID)
    chi = obstacle_fraction(GRID, [fp])
    assert chi.sum() * GRID.cell_area == pytest.approx(math.pi * 0.01, rel=AREA_RTOL)
    np.testing.assert_array_equal(obstacle_mask(GRID, [fp]), chi >= 0.5)


def test_owner_is_the_body_with_the_largest_fraction_and_the_first_on_a_tie():
    bodies = [Placement(Disc(0.15), (0.5, 0.5)), Placement(Disc(0.15), (0.6, 0.5))]
    _, _, fps = rasterise(bodies, GRID)
    both = np.zeros((2, GRID.nx, GRID.ny))
    both[0][fps[0].window], both[1][fps[1].window] = fps[0].values, fps[1].values
    expected = np.where(both.max(axis=0) > 0.0, both.argmax(axis=0) + 1, 0)
    np.testing.assert_array_equal(owners((GRID.nx, GRID.ny), fps), expected)
