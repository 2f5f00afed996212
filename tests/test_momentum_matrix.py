"""The momentum matrix: assembly against a matrix-free reference, fixed pattern, second order."""

import numba
import numpy as np
import pytest

from blockwave.flow.differential import divergence
from blockwave.flow.lagrangian import ALSettings, al_step
from blockwave.flow.momentum_matrix import ROW_BLOCK, MomentumOperator
from blockwave.grid import BOTTOM, LEFT, OPEN, RIGHT, TOP, Boundary, Grid
from blockwave.threads import available_threads
from test_boundary import KIND_SETS, G, cv_lengths, padded_reference, random_problem
from test_state import step_inputs

# --------------------------------------------------------------------------- reference operator
# An independent, matrix-free NumPy version of A x: ghost-padded arrays and flux
# differences, written from the formulas, not from the kernel's row stencils.


def reference_operator(grid, boundary, x_n, x, rho_u, rho_v, mu_c, mu_k, r, dt):
    """L(x) = A x - b: affine in x through the boundary values; Dirichlet rows x - value."""
    nx, ny, dx, dy = grid.nx, grid.ny, grid.dx, grid.dy
    U, V = padded_reference(grid, boundary, x)
    Un, Vn = padded_reference(grid, boundary, x_n)
    u, v = U[G:-G, G:-G], V[G:-G, G:-G]
    lx, ly = cv_lengths(nx, dx)[:, None], cv_lengths(ny, dy)[None, :]
    # stresses
    sxx = np.pad(2 * mu_c * np.diff(u, axis=0) / dx, ((1, 1), (0, 0)))
    syy = np.pad(2 * mu_c * np.diff(v, axis=1) / dy, ((0, 0), (1, 1)))
    Uc, Vc = U[G:-G, G - 1 : -G + 1], V[G - 1 : -G + 1, G:-G]  # one ghost layer across sides
    tau = mu_k * (np.diff(Uc, axis=1) / dy + np.diff(Vc, axis=0) / dx)
    q = np.pad(r * divergence(grid, u, v), 1)
    a_u = -np.diff(sxx, axis=0) / lx - np.diff(tau, axis=1) / dy - np.diff(q[:, 1:-1], axis=0) / lx
    a_v = -np.diff(syy, axis=1) / ly - np.diff(tau, axis=0) / dx - np.diff(q[1:-1, :], axis=1) / ly
    # upwind convection: faces of the u-CVs are cell centres (x) and corners (y); each
    # face's mass flux carries the density of the CV upwind of it (zero-gradient ghosts)
    un_c = np.pad(0.5 * (Un[G : -G - 1, G:-G] + Un[G + 1 : -G, G:-G]), ((1, 1), (0, 0)))
    vn_k = 0.5 * (Vn[G - 1 : -G, G:-G] + Vn[G : -G + 1, G:-G])  # (nx+1, ny+1)
    a_u += (
        _upwind(un_c, U[G - 1 : -G + 1, G:-G], np.pad(rho_u, ((1, 1), (0, 0)), mode="edge"), axis=0) / lx
        + _upwind(vn_k, U[G:-G, G - 1 : -G + 1], np.pad(rho_u, ((0, 0), (1, 1)), mode="edge"), axis=1) / dy
    )
    vn_c = np.pad(0.5 * (Vn[G:-G, G : -G - 1] + Vn[G:-G, G + 1 : -G]), ((0, 0), (1, 1)))
    un_k = 0.5 * (Un[G:-G, G - 1 : -G] + Un[G:-G, G : -G + 1])  # (nx+1, ny+1)
    a_v += (
        _upwind(un_k, V[G - 1 : -G + 1, G:-G], np.pad(rho_v, ((1, 1), (0, 0)), mode="edge"), axis=0) / dx
        + _upwind(vn_c, V[G:-G, G - 1 : -G + 1], np.pad(rho_v, ((0, 0), (1, 1)), mode="edge"), axis=1) / ly
    )
    a_u += rho_u * u / dt
    a_v += rho_v * v / dt
    xu, xv = grid.unpack(x)
    k = boundary.kinds
    for side, face in ((LEFT, 0), (RIGHT, -1)):
        if k[side] != OPEN:
            a_u[face] = xu[face] - boundary.normal[side]
    for side, face in ((BOTTOM, 0), (TOP, -1)):
        if k[side] != OPEN:
            a_v[:, face] = xv[:, face] - boundary.normal[side]
    return grid.pack(a_u, a_v)


def _upwind(flux, values, density, axis):
    """sum over the two faces along axis of m_f (phi_f - phi_P), phi upwind, m_f = F_f rho_upwind.

    ``flux`` holds the transport velocity on the n + 1 faces along axis (zero on the
    boundary of a half CV), ``values`` and ``density`` the n + 2 values with one ghost
    each side. An outflow face carries phi_P and adds nothing, whatever its density."""
    values, density, flux = (np.moveaxis(a, axis, 0) for a in (values, density, flux))
    centre = values[1:-1]
    east = np.where(flux[1:] >= 0, 0.0, density[2:] * (values[2:] - centre))
    west = np.where(flux[:-1] >= 0, density[:-2] * (values[:-2] - centre), 0.0)
    return np.moveaxis(flux[1:] * east - flux[:-1] * west, 0, axis)


@pytest.mark.parametrize("kinds", KIND_SETS)
def test_assembled_matrix_equals_matrix_free_reference(kinds):
    """Every column A e_j and the boundary constant match the NumPy reference.

    Both compute the same finite sums in a different order: agreement to 1e-9
    relative to the largest entry (~ rho/dt = 1e5) is round-off."""
    rng = np.random.default_rng(3)
    grid = Grid(5, 4, 1.0, 0.8)
    boundary, f, x_n = random_problem(rng, grid, kinds)
    operator = MomentumOperator(grid, boundary)
    matrix, const = operator.assemble(
        boundary, *grid.unpack(x_n), f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"]
    )
    n = x_n.size
    assert np.diff(matrix.indptr).max() <= 9  # 5 of the own component + 4 of the other
    dense = matrix.toarray()
    args = (f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"])
    offset = reference_operator(grid, boundary, x_n, np.zeros(n), *args)
    columns = np.column_stack([reference_operator(grid, boundary, x_n, e, *args) - offset for e in np.eye(n)])
    scale = np.abs(dense).max()
    np.testing.assert_allclose(dense, columns, atol=1e-9 * scale, rtol=0)
    np.testing.assert_allclose(-const, offset, atol=1e-9 * scale, rtol=0)


def test_every_block_of_rows_matches_the_reference_on_every_thread_count():
    """30 x 20 cells, 1250 rows: five blocks of ROW_BLOCK rows filled by the threads. A x for
    random x matches the reference (round-off, as above), bit for bit on one thread and on all."""
    rng = np.random.default_rng(5)
    grid = Grid(30, 20, 1.5, 1.0)
    boundary, f, x_n = random_problem(rng, grid, KIND_SETS[1])
    operator = MomentumOperator(grid, boundary)
    fields = (f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"])
    assembled = []
    before = numba.get_num_threads()
    try:
        for threads in sorted({1, available_threads()}):
            numba.set_num_threads(threads)
            assembled.append(operator.assemble(boundary, *grid.unpack(x_n), *fields))
    finally:
        numba.set_num_threads(before)
    matrix, const = assembled[0]
    assert matrix.shape[0] > 4 * ROW_BLOCK
    for other, other_const in assembled[1:]:
        assert np.array_equal(other.data, matrix.data) and np.array_equal(other_const, const)
    offset = reference_operator(grid, boundary, x_n, np.zeros(x_n.size), *fields)
    np.testing.assert_allclose(-const, offset, atol=1e-9 * np.abs(matrix.data).max(), rtol=0)
    for x in rng.standard_normal((3, x_n.size)):
        expected = reference_operator(grid, boundary, x_n, x, *fields) - offset
        scale = np.abs(matrix.data).max() * np.abs(x).max()
        np.testing.assert_allclose(matrix @ x, expected, atol=1e-9 * scale, rtol=0)


def test_pattern_is_fixed_across_steps():
    rng = np.random.default_rng(4)
    grid = Grid(6, 5, 1.0, 1.0)
    boundary, f, x_n = random_problem(rng, grid, KIND_SETS[1])
    operator = MomentumOperator(grid, boundary)
    args = (f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"])
    first, _ = operator.assemble(boundary, *grid.unpack(x_n), *args)
    second, _ = operator.assemble(boundary, *grid.unpack(-x_n), *args)
    np.testing.assert_array_equal(first.indices, second.indices)
    np.testing.assert_array_equal(first.indptr, second.indptr)


# --------------------------------------------------------------------------- manufactured Stokes
# psi = S(x) S(y), S = sin^2(pi t): u = psi_y, v = -psi_x vanish on the walls of [0, 1]^2.

PI = np.pi


def _s(t, order):
    return [
        np.sin(PI * t) ** 2,
        PI * np.sin(2 * PI * t),
        2 * PI**2 * np.cos(2 * PI * t),
        -4 * PI**3 * np.sin(2 * PI * t),
    ][order]


def _velocity(x, y):
    return _s(x, 0) * _s(y, 1), -_s(x, 1) * _s(y, 0)


def _viscosity(x, y):
    return 1 + 0.5 * np.sin(x) * np.sin(y)


def _stokes_forcing(x, y):
    """f = -div[mu (grad u + grad u^T)] + grad p with p = cos(pi x) cos(pi y)."""
    mu, mu_x, mu_y = _viscosity(x, y), 0.5 * np.cos(x) * np.sin(y), 0.5 * np.sin(x) * np.cos(y)
    u_x, u_y = _s(x, 1) * _s(y, 1), _s(x, 0) * _s(y, 2)
    u_xx, u_yy, u_xy = _s(x, 2) * _s(y, 1), _s(x, 0) * _s(y, 3), _s(x, 1) * _s(y, 2)
    v_x, v_y = -_s(x, 2) * _s(y, 0), -_s(x, 1) * _s(y, 1)
    v_xx, v_yy, v_xy = -_s(x, 3) * _s(y, 0), -_s(x, 1) * _s(y, 2), -_s(x, 2) * _s(y, 1)
    p_x, p_y = -PI * np.sin(PI * x) * np.cos(PI * y), -PI * np.cos(PI * x) * np.sin(PI * y)
    f_x = -(2 * mu_x * u_x + 2 * mu * u_xx + mu_y * (u_y + v_x) + mu * (u_yy + v_xy)) + p_x
    f_y = -(mu_x * (u_y + v_x) + mu * (u_xy + v_xx) + 2 * mu_y * v_y + 2 * mu * v_yy) + p_y
    return f_x, f_y


def _stokes_error(n):
    grid = Grid(n, n, 1.0, 1.0)
    boundary = Boundary.walls(grid)
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()
    xk, yk = np.meshgrid(grid.xf, grid.yf, indexing="ij")
    force_u, force_v = _stokes_forcing(xu, yu)[0], _stokes_forcing(xv, yv)[1]
    zero_u, zero_v = np.zeros_like(xu), np.zeros_like(xv)
    result = al_step(
        grid,
        boundary,
        *step_inputs(
            zero_u,
            zero_v,
            np.zeros((n, n)),
            zero_u,
            zero_v,
            _viscosity(*grid.centres()),
            _viscosity(xk, yk),
            force_u,
            force_v,
        ),
        1.0,
        ALSettings(tolerance=1e-11),
    )
    assert result.converged
    error = np.concatenate([(result.u - _velocity(xu, yu)[0]).ravel(), (result.v - _velocity(xv, yv)[1]).ravel()])
    return np.sqrt(np.mean(error**2))


def test_variable_viscosity_stokes_is_second_order():
    """Steady Stokes, mu = 1 + 0.5 sin x sin y, no-slip walls, rho = 0 (no time term).

    MAC with mirrored ghosts is second order; 1.8 leaves room for the pre-asymptotic
    16-cell grid."""
    errors = [_stokes_error(n) for n in (16, 32, 64)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= 1.8), (errors, orders)
