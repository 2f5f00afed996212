"""The boundary's ghost values and padded fields against a NumPy reference written from the rules."""

import numpy as np
import pytest

from blockwave.constants import PARALLEL_CELLS
from blockwave.flow.boundary import boundary_arrays, padded, padded_density
from blockwave.grid import (
    BOTTOM,
    FREE_SLIP,
    INFLOW,
    LEFT,
    NO_SLIP,
    OPEN,
    RIGHT,
    TOP,
    Boundary,
    Grid,
)

# --------------------------------------------------------------------------- reference padding
# Ghost-padded NumPy arrays written from the boundary rules, not from the kernels; the
# matrix-free operators of tests/test_momentum_matrix.py and tests/test_convection.py use them.

G = 2  # ghost layers


def _mirror_coefficients(kind, wall):
    if kind in (NO_SLIP, INFLOW):
        return -1.0, 2.0 * wall
    return 1.0, 0.0


def padded_reference(grid, boundary, x):
    nx, ny, k = grid.nx, grid.ny, boundary.kinds
    u, v = (a.copy() for a in grid.unpack(x))
    if k[LEFT] != OPEN:
        u[0] = boundary.normal[LEFT]
    if k[RIGHT] != OPEN:
        u[-1] = boundary.normal[RIGHT]
    if k[BOTTOM] != OPEN:
        v[:, 0] = boundary.normal[BOTTOM]
    if k[TOP] != OPEN:
        v[:, -1] = boundary.normal[TOP]
    U = np.pad(u, G, mode="edge")  # x: zero normal gradient beyond the boundary faces
    for g in range(1, G + 1):
        s, t = _mirror_coefficients(k[BOTTOM], np.pad(boundary.tangential[BOTTOM], G, mode="edge"))
        U[:, G - g] = s * U[:, G + g - 1] + t
        s, t = _mirror_coefficients(k[TOP], np.pad(boundary.tangential[TOP], G, mode="edge"))
        U[:, G + ny - 1 + g] = s * U[:, G + ny - g] + t
    V = np.pad(v, G, mode="edge")
    for g in range(1, G + 1):
        s, t = _mirror_coefficients(k[LEFT], np.pad(boundary.tangential[LEFT], G, mode="edge"))
        V[G - g, :] = s * V[G + g - 1, :] + t
        s, t = _mirror_coefficients(k[RIGHT], np.pad(boundary.tangential[RIGHT], G, mode="edge"))
        V[G + nx - 1 + g, :] = s * V[G + nx - g, :] + t
    return U, V


def cv_lengths(n, h):
    length = np.full(n + 1, h)
    length[0] = length[-1] = 0.5 * h
    return length


def random_problem(rng, grid, kinds):
    boundary = Boundary.walls(grid, kinds)
    for side in range(4):
        if kinds[side] == INFLOW:
            boundary.normal[side] = rng.normal(size=boundary.normal[side].size)
        if kinds[side] in (INFLOW, NO_SLIP):
            boundary.tangential[side] = rng.normal(size=boundary.tangential[side].size)
    nx, ny = grid.nx, grid.ny
    fields = dict(
        rho_u=rng.uniform(1, 1000, (nx + 1, ny)),
        rho_v=rng.uniform(1, 1000, (nx, ny + 1)),
        mu_c=rng.uniform(0.1, 10, (nx, ny)),
        mu_k=rng.uniform(0.1, 10, (nx + 1, ny + 1)),
        r=rng.uniform(1, 100, (nx, ny)),
        dt=0.01,
    )
    x_n = rng.normal(size=grid.n_u + grid.n_v)
    return boundary, fields, x_n


KIND_SETS = [
    (NO_SLIP, NO_SLIP, NO_SLIP, NO_SLIP),
    (INFLOW, OPEN, NO_SLIP, FREE_SLIP),
    (FREE_SLIP, NO_SLIP, OPEN, OPEN),
    (OPEN, INFLOW, INFLOW, NO_SLIP),
]


@pytest.mark.parametrize("kinds", KIND_SETS)
def test_padded_fields_equal_the_reference_padding(kinds):
    """Dirichlet faces, copies beyond the normal faces and mirrored tangential ghosts, two layers."""
    rng = np.random.default_rng(7)
    grid = Grid(5, 4, 1.0, 0.8)
    boundary, _, x = random_problem(rng, grid, kinds)
    U, V = padded(x, boundary_arrays(grid, boundary))
    expected_u, expected_v = padded_reference(grid, boundary, x)
    np.testing.assert_allclose(U, expected_u, rtol=1e-15, atol=0)
    np.testing.assert_allclose(V, expected_v, rtol=1e-15, atol=0)


@pytest.mark.usefixtures("threads")
@pytest.mark.parametrize("kinds", KIND_SETS)
def test_the_padding_on_the_threads_equals_the_reference(kinds):
    """On a 163 x 127 grid (above PARALLEL_CELLS: the lines on the threads), the same reference and
    tolerance as above; the densities' edge padding is NumPy's ``mode="edge"`` exactly (copies)."""
    rng = np.random.default_rng(8)
    grid = Grid(163, 127, 1.0, 0.8)
    assert grid.nx * grid.ny >= PARALLEL_CELLS
    boundary, fields, x = random_problem(rng, grid, kinds)
    U, V = padded(x, boundary_arrays(grid, boundary))
    expected_u, expected_v = padded_reference(grid, boundary, x)
    np.testing.assert_allclose(U, expected_u, rtol=1e-15, atol=0)
    np.testing.assert_allclose(V, expected_v, rtol=1e-15, atol=0)
    Ru, Rv = padded_density(fields["rho_u"], fields["rho_v"])
    np.testing.assert_array_equal(Ru, np.pad(fields["rho_u"], 2, mode="edge"))
    np.testing.assert_array_equal(Rv, np.pad(fields["rho_v"], 2, mode="edge"))
