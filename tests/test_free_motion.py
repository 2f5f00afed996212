"""The free motion the contact model predicts (bodies/collision/free_motion.py): gravity less
the buoyancy of the fluid around each body."""

from types import SimpleNamespace

import numpy as np
import pytest

from blockwave.bodies.collision.free_motion import buoyant_acceleration, surrounding_density
from blockwave.bodies.footprint import Footprint

GRAVITY = np.array([0.0, -9.81])


def test_a_body_twice_waters_density_falls_at_half_g_in_water_and_almost_g_in_air():
    a = buoyant_acceleration(GRAVITY, np.array([1000.0, 1.2]), np.array([2000.0, 2000.0]))
    np.testing.assert_allclose(a, [[0.0, -9.81 / 2], [0.0, -9.81 * (1 - 1.2 / 2000.0)]], rtol=1e-15)


def solid_with_one_body(nx=10, ny=10):
    """A 2 x 2-cell body at cells (4..5, 4..5), all solid there."""
    fraction = np.zeros((nx, ny))
    fraction[4:6, 4:6] = 1.0
    return SimpleNamespace(fraction=fraction, footprints=[Footprint(4, 4, np.ones((2, 2)))])


@pytest.mark.parametrize("water_rows, expected_part", [(10, 1.0), (0, 0.0), (5, 0.5)])
def test_surrounding_density_weights_water_and_air_by_the_fluid_volume_around_the_body(water_rows, expected_part):
    """Window grown by 2 cells: cells 2..7 x 2..7, 36 cells of which the body fills 4; water
    in the rows below ``water_rows`` (all, none, or rows 0..4: half of the 32 fluid cells)."""
    solid = solid_with_one_body()
    water = np.zeros((10, 10))
    water[:, :water_rows] = 1.0
    water = np.minimum(water, 1.0 - solid.fraction)
    (density,) = surrounding_density(solid, water, 1.2, 1000.0)
    assert density == pytest.approx(expected_part * 1000.0 + (1 - expected_part) * 1.2, rel=1e-12)
