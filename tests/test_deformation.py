"""The deformation of a body: strain-rate norm and the relative deformation over a
footprint (blockwave.bodies.deformation).

Tolerances:

* ``STRAIN_RTOL = 1e-12`` for the deformation of a rigid field, relative to the rigid rate
  ``(|U| + |ω| R)/R``: ``S_xx``, ``S_yy`` are exactly 0 (equal values differenced) and a shear
  difference ``(u_j − u_{j−1})/dy`` loses ~ eps (|U| + |ω| L)/dy; measured worst 9e-16 in
  2000 random discs and rotated polygons. Any real deformation of interest is ≥ 1e-6.
* Linear (shear, strain) fields are differenced exactly up to the same round-off: 1e-10.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from blockwave.bodies.deformation import deformation, strain_rate_norm
from blockwave.bodies.footprint import rigid_motion
from blockwave.bodies.rasterise import solid_fraction
from blockwave.bodies.shapes import Disc
from test_footprint import (
    EXAMPLES,
    GRID,
    centres,
    polygon,
    rigid_field,
    spins,
    velocities,
)

STRAIN_RTOL = 1e-12
LINEAR_RTOL = 1e-10


@EXAMPLES
@given(centres, st.floats(0.05, 0.2), velocities, spins)
def test_rigid_field_has_no_deformation(X, radius, U, omega):
    shape = polygon("pentagon", radius)
    fp = solid_fraction(shape, X, 1.1, GRID)
    u, v = rigid_field(GRID, np.asarray(X), np.asarray(U), omega)
    U_k, omega_k = rigid_motion(GRID, u, v, [fp], [X])
    R = shape.bounding_radius
    D, D_rel = deformation(GRID, u, v, [fp], U_k, omega_k, R, velocity_floor=0.0)
    rate = (np.hypot(*U) + abs(omega) * R) / R + 1e-300
    assert D[0] <= STRAIN_RTOL * rate
    if rate > 1e-6:
        assert D_rel[0] <= STRAIN_RTOL


def test_rigid_rotation_has_no_strain_even_on_boundary_cells():
    u, v = rigid_field(GRID, np.array([0.6, 0.5]), np.array([0.3, -0.2]), 2.5)
    assert np.max(strain_rate_norm(GRID, u, v)) <= STRAIN_RTOL * 2.5


@pytest.mark.parametrize("gamma", [0.7, -3.0])
def test_pure_shear_deformation_matches_the_analytic_strain(gamma):
    # u = γ y, v = 0: S_xy = γ/2, |S| = sqrt(2 (γ/2)²) = |γ| / sqrt(2) in every cell.
    xu, yu = GRID.u_points()
    u, v = gamma * yu, np.zeros((GRID.nx, GRID.ny + 1))
    np.testing.assert_allclose(strain_rate_norm(GRID, u, v), abs(gamma) / math.sqrt(2), rtol=LINEAR_RTOL)
    X, R = np.array([0.55, 0.45]), 0.15
    fp = solid_fraction(Disc(R), X, 0.0, GRID)
    U_k, omega_k = rigid_motion(GRID, u, v, [fp], [X])
    # The rigid part of a simple shear is its rotation ω = -γ/2 and the velocity at X.
    assert abs(omega_k[0] + gamma / 2) <= 1e-2 * abs(gamma)
    np.testing.assert_allclose(U_k[0], (gamma * X[1], 0.0), atol=1e-3 * abs(gamma))
    D, D_rel = deformation(GRID, u, v, [fp], U_k, omega_k, R, gravity=9.81)
    assert D[0] == pytest.approx(abs(gamma) / math.sqrt(2), rel=LINEAR_RTOL)
    expected = D[0] * R / (np.hypot(*U_k[0]) + abs(omega_k[0]) * R + math.sqrt(9.81 * R))
    assert D_rel[0] == pytest.approx(expected, rel=1e-14)


def test_pure_strain_deformation_matches_the_analytic_strain():
    # u = a x, v = -a y: S_xx = a, S_yy = -a, |S| = sqrt(2) |a|.
    a = 1.3
    xu, _ = GRID.u_points()
    _, yv = GRID.v_points()
    u, v = a * xu, -a * yv
    fp = solid_fraction(polygon("triangle", 0.2), (0.6, 0.5), 0.3, GRID)
    D, _ = deformation(GRID, u, v, [fp], np.zeros((1, 2)), np.zeros(1), 0.2)
    assert D[0] == pytest.approx(math.sqrt(2) * a, rel=LINEAR_RTOL)


def test_body_at_rest_in_still_fluid_has_zero_finite_deformation():
    fp = solid_fraction(Disc(0.1), (0.5, 0.5), 0.0, GRID)
    u, v = np.zeros((GRID.nx + 1, GRID.ny)), np.zeros((GRID.nx, GRID.ny + 1))
    D, D_rel = deformation(GRID, u, v, [fp], np.zeros((1, 2)), np.zeros(1), 0.1)
    assert D[0] == 0.0 and D_rel[0] == 0.0
