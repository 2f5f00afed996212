"""The multigrid's coarsest-level direct solve (flow/band_cholesky.py) against a dense solve."""

import numpy as np
import pytest

from blockwave.flow.band_cholesky import band_factor, band_solve


def dense_operator(gx, gy):
    """The 5-point operator of the multigrid on (nx, ny) cells from its face couplings,
    values beyond the domain 0 (boundary couplings act as Dirichlet terms)."""
    nx, ny = gy.shape[0], gx.shape[1]
    index = np.arange(nx * ny).reshape(nx, ny)
    A = np.zeros((nx * ny, nx * ny))
    for i in range(nx):
        for j in range(ny):
            m = index[i, j]
            A[m, m] = gx[i + 1, j] + gx[i, j] + gy[i, j + 1] + gy[i, j]
            for ni, nj, g in (
                (i + 1, j, gx[i + 1, j]),
                (i - 1, j, gx[i, j]),
                (i, j + 1, gy[i, j + 1]),
                (i, j - 1, gy[i, j]),
            ):
                if 0 <= ni < nx and 0 <= nj < ny:
                    A[m, index[ni, nj]] = -g
    return A


@pytest.mark.parametrize("nx, ny", [(2, 2), (3, 2), (2, 5), (4, 3)])
def test_band_solve_matches_a_dense_solve(nx, ny):
    """Random positive couplings with open (Dirichlet) boundary faces: A is symmetric
    positive definite and the band solve is the dense one to round-off (1e-12 relative)."""
    rng = np.random.default_rng(nx * 10 + ny)
    gx, gy = rng.uniform(0.5, 2.0, (nx + 1, ny)), rng.uniform(0.5, 2.0, (nx, ny + 1))
    rhs = rng.standard_normal((nx, ny))
    phi = np.zeros((nx + 2, ny + 2))
    band_solve(band_factor(gx, gy, False), rhs, phi, False)
    expected = np.linalg.solve(dense_operator(gx, gy), rhs.ravel()).reshape(nx, ny)
    np.testing.assert_allclose(phi[1:-1, 1:-1], expected, rtol=1e-12, atol=1e-12)
    assert not phi[0].any() and not phi[-1].any() and not phi[:, 0].any() and not phi[:, -1].any()


def test_singular_operator_is_solved_with_cell_0_pinned():
    """Closed sides (no boundary coupling): A is singular with the constants as null space;
    pinned, the solve gives the solution that is 0 in cell 0, and A phi = rhs for a
    compatible (zero-mean) right-hand side."""
    nx, ny = 3, 4
    rng = np.random.default_rng(7)
    gx, gy = rng.uniform(0.5, 2.0, (nx + 1, ny)), rng.uniform(0.5, 2.0, (nx, ny + 1))
    gx[0], gx[-1], gy[:, 0], gy[:, -1] = 0.0, 0.0, 0.0, 0.0
    rhs = rng.standard_normal((nx, ny))
    rhs -= rhs.mean()
    phi = np.zeros((nx + 2, ny + 2))
    band_solve(band_factor(gx, gy, True), rhs, phi, True)
    solution = phi[1:-1, 1:-1]
    assert solution[0, 0] == 0.0
    np.testing.assert_allclose(dense_operator(gx, gy) @ solution.ravel(), rhs.ravel(), atol=1e-12)


@pytest.mark.parametrize("nx, ny", [(1, 1), (1, 2), (2, 1), (2, 2)])
@pytest.mark.parametrize("closed", [False, True])
def test_the_factor_is_lapacks_bit_for_bit_on_the_coarsest_levels(nx, ny, closed):
    """The coarsest levels (at most two cells a side): the factor equals SciPy's
    ``cholesky_banded`` (LAPACK dpbtrf) bit for bit, over 200 random couplings of six decades."""
    from scipy.linalg import cholesky_banded

    from blockwave.flow.band_cholesky import band_matrix

    rng = np.random.default_rng(nx * 100 + ny * 10 + closed)
    for _ in range(200):
        gx, gy = 10.0 ** rng.uniform(-3, 3, (nx + 1, ny)), 10.0 ** rng.uniform(-3, 3, (nx, ny + 1))
        if closed:
            gx[0], gx[-1], gy[:, 0], gy[:, -1] = 0.0, 0.0, 0.0, 0.0
        expected = cholesky_banded(band_matrix(gx, gy, closed), lower=True, check_finite=False)
        assert np.array_equal(band_factor(gx, gy, closed), expected)


def test_an_operator_that_is_not_positive_definite_is_refused():
    """Negative couplings (no density gives them): the first pivot is negative, as LAPACK's
    info = 1, and the factor is refused with numpy's LinAlgError, as SciPy's."""
    gx, gy = -np.ones((3, 2)), -np.ones((2, 3))
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite .column 1"):
        band_factor(gx, gy, False)
