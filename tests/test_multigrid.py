"""The multigrid pressure solver: exactness, order of accuracy, robustness to density jumps."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.flow.multigrid import PoissonMultigrid
from blockwave.flow.multigrid_levels import level_shapes
from blockwave.grid import FREE_SLIP, NO_SLIP, OPEN, Grid
from blockwave.materials import x_face_mean, y_face_mean

WALLS_OPEN_TOP = (NO_SLIP, NO_SLIP, NO_SLIP, OPEN)
CLOSED = (NO_SLIP, FREE_SLIP, NO_SLIP, NO_SLIP)


def face_betas(rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return 1.0 / x_face_mean(rho), 1.0 / y_face_mean(rho)


def two_phase_density(grid: Grid, ratio: float = 1000.0) -> np.ndarray:
    """A water layer (y < 0.3 ly) and a water drop in air above it, 1000:1."""
    X, Y = grid.centres()
    drop = (X - 0.5 * grid.lx) ** 2 + (Y - 0.65 * grid.ly) ** 2 < (0.15 * min(grid.lx, grid.ly)) ** 2
    return np.where((Y < 0.3 * grid.ly) | drop, ratio, 1.0)


def test_levels_halve_the_short_cells_down_to_two_cells():
    """Square cells halve both sides, odd sides ending in one-cell aggregates; cells more
    than sqrt(2) longer one way are coarsened along the other only, until the cells are
    near square; every grid ends with at most 2 x 2 cells."""
    assert level_shapes(48, 48, 1.0, 1.0) == [(48, 48), (24, 24), (12, 12), (6, 6), (3, 3), (2, 2)]
    assert level_shapes(175, 175, 1.0, 1.0)[:3] == [(175, 175), (88, 88), (44, 44)]
    assert level_shapes(48, 48, 2.0, 1.0)[:3] == [(48, 48), (48, 24), (24, 12)]
    assert level_shapes(512, 8, 1.0, 1.0)[1:4] == [(256, 4), (128, 2), (64, 2)]
    assert level_shapes(33, 97, 1.0, 3.0)[1:4] == [(17, 97), (9, 97), (5, 49)]
    for nx, ny, hx, hy in ((175, 175, 1.0, 1.0), (440, 82, 1.0, 1.0), (512, 8, 1.0, 1.0), (33, 97, 1.0, 3.0)):
        assert max(level_shapes(nx, ny, hx, hy)[-1]) <= 2


@pytest.mark.parametrize("kinds", [WALLS_OPEN_TOP, CLOSED])
def test_matches_a_direct_solve_of_the_same_matrix(kinds):
    """24 x 18 grid (levels 24x18, 12x9, 6x5 with one-cell aggregates, 3x3, 2x2), 1000:1
    density: the multigrid solution equals a dense LU solve of the 5-point matrix (built
    column by column from the operator) to 1e-10 of its size. The tolerance: the
    solve stops at 1e-13 relative residual and the matrix's condition number at this
    size and contrast is ~1e3 * 1e3 (h^-2 and the density ratio), so the error is below
    1e-13 * 1e6 = 1e-7 in the worst case and in practice near 1e-12. For the closed box
    the singular matrix gets one cell pinned and both solutions are compared after
    removing their means (the solution is defined up to a constant)."""
    grid = Grid(24, 18, 1.2, 0.9)
    multigrid = PoissonMultigrid(grid, kinds)
    beta_u, beta_v = face_betas(two_phase_density(grid))
    b = np.random.default_rng(3).standard_normal((24, 18))
    if multigrid.singular:
        b -= b.mean()
    result = multigrid.solve(beta_u, beta_v, b, rtol=1e-13)
    unit = np.eye(b.size).reshape(b.size, *b.shape)
    matrix = np.array([multigrid.operator(beta_u, beta_v, e).ravel() for e in unit]).T
    rhs = b.ravel().copy()
    if multigrid.singular:
        matrix[0, :], matrix[:, 0], matrix[0, 0], rhs[0] = 0.0, 0.0, 1.0, 0.0
    direct = np.linalg.solve(matrix, rhs).reshape(b.shape)
    phi = result.phi
    if multigrid.singular:
        direct, phi = direct - direct.mean(), phi - phi.mean()
    assert result.converged
    assert np.max(np.abs(phi - direct)) <= 1e-10 * np.max(np.abs(direct))


def manufactured_error(n: int) -> float:
    """-div(beta grad phi) = f with phi = cos(pi x) cos(pi y/2)... on [0,1]^2, walls on three
    sides (zero normal gradient of phi) and phi = 0 on the open top y = 1; beta = 1/rho
    with rho = 1 + x smooth: returns the max error of phi at the cell centres."""
    grid = Grid(n, n, 1.0, 1.0)
    exact = lambda x, y: np.cos(np.pi * x) * np.cos(0.5 * np.pi * y)  # noqa: E731
    beta = lambda x: 1.0 / (1.0 + x)  # noqa: E731
    X, Y = grid.centres()
    # -d/dx(beta dphi/dx) - d/dy(beta dphi/dy), analytic
    phi_x = -np.pi * np.sin(np.pi * X) * np.cos(0.5 * np.pi * Y)
    phi_xx = -(np.pi**2) * exact(X, Y)
    phi_yy = -0.25 * np.pi**2 * exact(X, Y)
    f = -(-1.0 / (1.0 + X) ** 2 * phi_x + beta(X) * phi_xx) - beta(X) * phi_yy
    xu, _ = grid.u_points()
    beta_u = beta(xu)
    beta_v = np.repeat(beta(grid.xc)[:, None], n + 1, axis=1)
    result = PoissonMultigrid(grid, WALLS_OPEN_TOP).solve(beta_u, beta_v, f, rtol=1e-12)
    assert result.converged
    return float(np.max(np.abs(result.phi - exact(X, Y))))


def test_manufactured_solution_converges_at_second_order():
    """Errors at 32, 64, 128: the 5-point scheme with face coefficients is second order
    in the max norm for a smooth solution, including the Dirichlet side closed half a
    cell from the centres; observed orders must lie in [1.8, 2.2] (asymptotic range:
    the errors are ~1e-4 and below, far above the 1e-12 solver tolerance)."""
    errors = [manufactured_error(n) for n in (32, 64, 128)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders >= 1.8) & (orders <= 2.2)), (errors, orders)


@pytest.mark.parametrize("kinds", [WALLS_OPEN_TOP, CLOSED])
def test_iterations_are_bounded_for_a_1000_to_1_density_field(kinds):
    """A water layer and a drop in air (1000:1) from 64^2 to 512^2, random right-hand
    side (every scale at once), to 1e-10 relative max-norm residual: at most 15
    iterations and no growth beyond 3 from the coarsest to the finest grid (measured
    10-13 with an open top, cost per iteration linear in the cells). Uniform density
    needs 8-9, so the density jump costs at most a few iterations."""
    counts = []
    for n in (64, 128, 256, 512):
        grid = Grid(n, n, 1.0, 1.0)
        beta_u, beta_v = face_betas(two_phase_density(grid))
        b = np.random.default_rng(n).standard_normal((n, n))
        result = PoissonMultigrid(grid, kinds).solve(beta_u, beta_v, b, rtol=1e-10, max_iterations=40)
        assert result.converged
        counts.append(result.iterations)
    assert max(counts) <= 15, counts
    assert counts[-1] - counts[0] <= 3, counts


@pytest.mark.parametrize(
    "nx, ny, lx",
    [
        (48, 48, 2.0),
        (160, 80, 2.0),
        (175, 175, 1.0),
        (101, 37, 2.0),
        (440, 82, 2.2 / 0.41),
        (440, 82, 2.0),
        (512, 8, 1.0),
    ],
)
def test_odd_and_anisotropic_grids_converge(nx, ny, lx):
    """The same field on grids with odd sides (one-cell aggregates), cells up to 2.7:1
    (semi-coarsening) and a 64:1 strip: at most 18 iterations. Measured 11-17 with an open
    top (the most, 16-17, on grids whose sides turn odd on several levels: the one-cell
    aggregates make the coarse correction less accurate); a 2:1 grid coarsened in both
    directions took 37 at 440 x 82, so the bound also checks the semi-coarsening."""
    grid = Grid(nx, ny, lx, 1.0)
    beta_u, beta_v = face_betas(two_phase_density(grid))
    b = np.random.default_rng(0).standard_normal((nx, ny))
    result = PoissonMultigrid(grid, WALLS_OPEN_TOP).solve(beta_u, beta_v, b, rtol=1e-10)
    assert result.converged and result.iterations <= 18, result.iterations


def test_all_neumann_solution_has_zero_mean_residual():
    """Closed box: the right-hand side is projected onto zero mean (the range of the
    singular operator), the solution satisfies the projected equations to the tolerance."""
    grid = Grid(32, 32, 1.0, 1.0)
    multigrid = PoissonMultigrid(grid, CLOSED)
    beta_u, beta_v = face_betas(two_phase_density(grid))
    b = np.random.default_rng(1).standard_normal((32, 32)) + 5.0  # inconsistent mean
    result = multigrid.solve(beta_u, beta_v, b, rtol=1e-10)
    residual = (b - b.mean()) - multigrid.operator(beta_u, beta_v, result.phi)
    assert result.converged
    assert np.max(np.abs(residual)) <= 1e-10 * np.max(np.abs(b - b.mean()))
