"""Loads on moving bodies: momentum balance and integrals over bodies
(blockwave.bodies.loads).

Sums of exact fractions (areas, forces of uniform densities): 1e-12 relative, as in
tests/test_rasterise.py.
"""

import numpy as np
import pytest

from blockwave.bodies.loads import integrate_over_bodies, momentum_balance_force
from blockwave.bodies.rasterise import solid_fraction
from test_footprint import GRID, polygon

AREA_RTOL = 1e-12


def test_momentum_balance_recovers_a_known_force_and_torque():
    rng = np.random.default_rng(7)
    n, dt = 3, 2e-3
    m, inertia = rng.uniform(1.0, 5.0, n), rng.uniform(0.1, 0.5, n)
    g = np.array([0.0, -9.81])
    F, T = rng.standard_normal((n, 2)), rng.standard_normal(n)
    B, TB = rng.standard_normal((n, 2)), rng.standard_normal(n)
    V0, w0 = rng.standard_normal((n, 2)), rng.standard_normal(n)
    V1 = V0 + dt * (F + m[:, None] * g + B) / m[:, None]
    w1 = w0 + dt * (T + TB) / inertia
    F_k, T_k = momentum_balance_force(m, inertia, V0, V1, w0, w1, dt, g, B, TB)
    # Round-off of V (size 1) divided by dt and times m: eps m / dt ~ 1e-12.
    np.testing.assert_allclose(F_k, F, atol=1e-11)
    np.testing.assert_allclose(T_k, T, atol=1e-11)
    # A body in free fall feels no hydrodynamic force.
    F0, T0 = momentum_balance_force(m, inertia, V0, V0 + g * dt, w0, w0, dt, g)
    np.testing.assert_allclose(F0, 0.0, atol=1e-11)
    np.testing.assert_array_equal(T0, 0.0)


def test_integrated_volume_force_of_a_uniform_density_is_density_times_area():
    shape = polygon("pentagon", 0.2)
    X = np.array([0.55, 0.5])
    fp = solid_fraction(shape, X, 0.9, GRID)
    fx = np.full((GRID.nx, GRID.ny), 3.0)
    fy = np.full((GRID.nx, GRID.ny), -2.0)
    force, torque = integrate_over_bodies(GRID, [fp], [X], fx, fy)
    np.testing.assert_allclose(force[0], (3.0 * shape.area, -2.0 * shape.area), rtol=AREA_RTOL)
    # Torque of a uniform density about the centroid: f × Σ φ r dV, the discrete first
    # moment, which is O(h²)-small (not round-off) relative to the area times the size.
    assert abs(torque[0]) <= 1e-2 * 3.0 * shape.area * shape.bounding_radius
    # A rigid-rotation density a e_z × r gives exactly a Σ φ |r_c|² dV: the polar moment J
    # up to the quadrature error of putting each cell's solid at its centre (1.6 % measured
    # here, with the body ~ 16 cells across; bound 5 %).
    rx = GRID.centres()[0] - X[0]
    ry = GRID.centres()[1] - X[1]
    _, torque = integrate_over_bodies(GRID, [fp], [X], -5.0 * ry, 5.0 * rx)
    phi = np.zeros_like(rx)
    phi[fp.window] = fp.values
    discrete = 5.0 * np.sum(phi * (rx**2 + ry**2)) * GRID.cell_area
    assert torque[0] == pytest.approx(discrete, rel=1e-13)
    assert torque[0] == pytest.approx(5.0 * shape.polar_moment, rel=5e-2)
