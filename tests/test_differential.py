"""Divergence, pressure gradient and hydrostatic pressure: adjointness, open sides, still water."""

import numpy as np
import pytest

from blockwave.constants import PARALLEL_CELLS
from blockwave.flow.differential import (
    divergence,
    hydrostatic_pressure,
    max_abs_divergence,
    pressure_gradient,
)
from blockwave.grid import INFLOW, NO_SLIP, OPEN, Boundary, Grid


def test_gradient_is_minus_adjoint_of_divergence_in_a_closed_box():
    """Interior MAC identity sum_c p (D x) dA = -sum_f (G p) x dA for walls (exact)."""
    rng = np.random.default_rng(5)
    grid = Grid(7, 6, 1.4, 0.9)
    boundary = Boundary.walls(grid)
    p = rng.normal(size=(grid.nx, grid.ny))
    u, v = rng.normal(size=(grid.nx + 1, grid.ny)), rng.normal(size=(grid.nx, grid.ny + 1))
    u[[0, -1]] = 0
    v[:, [0, -1]] = 0
    gu, gv = pressure_gradient(grid, boundary, p)
    assert np.sum(p * divergence(grid, u, v)) == pytest.approx(-np.sum(gu * u) - np.sum(gv * v), rel=1e-12)


def test_open_boundary_gradient_uses_half_distance():
    grid = Grid(4, 3, 1.0, 0.6)
    boundary = Boundary.walls(grid, (NO_SLIP, OPEN, NO_SLIP, OPEN))
    p = np.ones((4, 3))
    gu, gv = pressure_gradient(grid, boundary, p)
    assert np.allclose(gu[-1], -1 / (0.5 * grid.dx)) and np.allclose(gu[0], 0) and np.allclose(gu[1:-1], 0)
    assert np.allclose(gv[:, -1], -1 / (0.5 * grid.dy)) and np.allclose(gv[:, 0], 0)


@pytest.mark.parametrize("top", [NO_SLIP, OPEN])
def test_hydrostatic_pressure_balances_gravity_on_every_face(top):
    """1000:1 layers: G p = rho_v g on every non-Dirichlet v face, to round-off of p/dy."""
    grid = Grid(8, 10, 0.4, 0.5)
    boundary = Boundary.walls(grid, (NO_SLIP, NO_SLIP, NO_SLIP, top))
    _, y = grid.v_points()
    rho_v = np.where(y < 0.23, 1000.0, 1.2)
    p = hydrostatic_pressure(grid, boundary, rho_v, -9.81)
    gu, gv = pressure_gradient(grid, boundary, p)
    faces = slice(1, None) if top == OPEN else slice(1, -1)
    np.testing.assert_allclose(gv[:, faces], rho_v[:, faces] * -9.81, rtol=1e-12, atol=1e-10)
    assert np.abs(gu).max() == 0.0


@pytest.fixture
def large_grid():
    """A 163 x 127 grid (above PARALLEL_CELLS: the rows on the threads), open right and top, and
    random faces and cells."""
    grid = Grid(163, 127, 1.3, 0.7)
    assert grid.nx * grid.ny >= PARALLEL_CELLS
    rng = np.random.default_rng(3)
    u, v = rng.normal(size=(grid.nx + 1, grid.ny)), rng.normal(size=(grid.nx, grid.ny + 1))
    return grid, Boundary.walls(grid, (INFLOW, OPEN, NO_SLIP, OPEN)), u, v, rng.normal(size=(grid.nx, grid.ny))


@pytest.mark.usefixtures("threads")
def test_the_divergence_on_the_threads_is_numpys(large_grid):
    """Bit for bit: every cell is the same expression in the same order; divided by -dt it is
    the negated divergence over dt (IEEE division rounds symmetrically in sign); max|D x| is
    NumPy's maximum exactly, and NaN where a cell's divergence is."""
    grid, _, u, v, _ = large_grid
    expected = (u[1:] - u[:-1]) / grid.dx + (v[:, 1:] - v[:, :-1]) / grid.dy
    np.testing.assert_array_equal(divergence(grid, u, v), expected)
    np.testing.assert_array_equal(divergence(grid, u, v, divisor=-3e-4), -expected / 3e-4)
    assert max_abs_divergence(grid, u, v) == np.max(np.abs(expected))
    u[40, 7] = np.nan
    assert np.isnan(max_abs_divergence(grid, u, v))


@pytest.mark.usefixtures("threads")
def test_the_gradient_on_the_threads_is_numpys(large_grid):
    """Bit for bit against the NumPy form: differences over dx inside, over dx/2 to p = 0 on the
    open sides, zero on the inflow and wall faces."""
    grid, boundary, _, _, p = large_grid
    gu, gv = pressure_gradient(grid, boundary, p)
    np.testing.assert_array_equal(gu[1:-1], (p[1:] - p[:-1]) / grid.dx)
    np.testing.assert_array_equal(gu[0], 0.0)
    np.testing.assert_array_equal(gu[-1], (0.0 - p[-1]) / (0.5 * grid.dx))
    np.testing.assert_array_equal(gv[:, 1:-1], (p[:, 1:] - p[:, :-1]) / grid.dy)
    np.testing.assert_array_equal(gv[:, 0], 0.0)
    np.testing.assert_array_equal(gv[:, -1], (0.0 - p[:, -1]) / (0.5 * grid.dy))
