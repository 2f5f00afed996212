"""Discrete operators of the flow solver: assembly, balance, order of accuracy."""
import numpy as np
import pytest

from blockwave.flow.lagrangian import ALSettings, al_step
from blockwave.flow.operators import (
    ConvectionCorrection,
    MomentumOperator,
    convection_correction,
    divergence,
    hydrostatic_pressure,
    pressure_gradient,
)
from blockwave.grid import BOTTOM, FREE_SLIP, INFLOW, LEFT, NO_SLIP, OPEN, RIGHT, TOP, Boundary, Grid

# --------------------------------------------------------------------------- reference operator
# An independent, matrix-free NumPy version of A x: ghost-padded arrays and flux
# differences, written from the formulas, not from the kernel's row stencils.

G = 2  # ghost layers


def _mirror_coefficients(kind, wall):
    if kind in (NO_SLIP, INFLOW):
        return -1.0, 2.0 * wall
    return 1.0, 0.0


def _padded(grid, boundary, x):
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


def _cv_lengths(n, h):
    length = np.full(n + 1, h)
    length[0] = length[-1] = 0.5 * h
    return length


def reference_operator(grid, boundary, x_n, x, rho_u, rho_v, mu_c, mu_k, r, dt):
    """L(x) = A x - b: affine in x through the boundary values; Dirichlet rows x - value."""
    nx, ny, dx, dy = grid.nx, grid.ny, grid.dx, grid.dy
    U, V = _padded(grid, boundary, x)
    Un, Vn = _padded(grid, boundary, x_n)
    u, v = U[G:-G, G:-G], V[G:-G, G:-G]
    lx, ly = _cv_lengths(nx, dx)[:, None], _cv_lengths(ny, dy)[None, :]
    # stresses
    sxx = np.pad(2 * mu_c * np.diff(u, axis=0) / dx, ((1, 1), (0, 0)))
    syy = np.pad(2 * mu_c * np.diff(v, axis=1) / dy, ((0, 0), (1, 1)))
    Uc, Vc = U[G:-G, G - 1:-G + 1], V[G - 1:-G + 1, G:-G]  # one ghost layer across sides
    tau = mu_k * (np.diff(Uc, axis=1) / dy + np.diff(Vc, axis=0) / dx)
    q = np.pad(r * divergence(grid, u, v), 1)
    a_u = -np.diff(sxx, axis=0) / lx - np.diff(tau, axis=1) / dy - np.diff(q[:, 1:-1], axis=0) / lx
    a_v = -np.diff(syy, axis=1) / ly - np.diff(tau, axis=0) / dx - np.diff(q[1:-1, :], axis=1) / ly
    # upwind convection: faces of the u-CVs are cell centres (x) and corners (y); each
    # face's mass flux carries the density of the CV upwind of it (zero-gradient ghosts)
    un_c = np.pad(0.5 * (Un[G:-G - 1, G:-G] + Un[G + 1:-G, G:-G]), ((1, 1), (0, 0)))
    vn_k = 0.5 * (Vn[G - 1:-G, G:-G] + Vn[G:-G + 1, G:-G])  # (nx+1, ny+1)
    a_u += (_upwind(un_c, U[G - 1:-G + 1, G:-G], np.pad(rho_u, ((1, 1), (0, 0)), mode="edge"), axis=0) / lx
            + _upwind(vn_k, U[G:-G, G - 1:-G + 1], np.pad(rho_u, ((0, 0), (1, 1)), mode="edge"), axis=1) / dy)
    vn_c = np.pad(0.5 * (Vn[G:-G, G:-G - 1] + Vn[G:-G, G + 1:-G]), ((0, 0), (1, 1)))
    un_k = 0.5 * (Un[G:-G, G - 1:-G] + Un[G:-G, G:-G + 1])  # (nx+1, ny+1)
    a_v += (_upwind(un_k, V[G - 1:-G + 1, G:-G], np.pad(rho_v, ((1, 1), (0, 0)), mode="edge"), axis=0) / dx
            + _upwind(vn_c, V[G:-G, G - 1:-G + 1], np.pad(rho_v, ((0, 0), (1, 1)), mode="edge"), axis=1) / ly)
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


def _random_problem(rng, grid, kinds):
    boundary = Boundary.walls(grid, kinds)
    for side in range(4):
        if kinds[side] == INFLOW:
            boundary.normal[side] = rng.normal(size=boundary.normal[side].size)
        if kinds[side] in (INFLOW, NO_SLIP):
            boundary.tangential[side] = rng.normal(size=boundary.tangential[side].size)
    nx, ny = grid.nx, grid.ny
    fields = dict(
        rho_u=rng.uniform(1, 1000, (nx + 1, ny)), rho_v=rng.uniform(1, 1000, (nx, ny + 1)),
        mu_c=rng.uniform(0.1, 10, (nx, ny)), mu_k=rng.uniform(0.1, 10, (nx + 1, ny + 1)),
        r=rng.uniform(1, 100, (nx, ny)), dt=0.01,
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
def test_assembled_matrix_equals_matrix_free_reference(kinds):
    """Every column A e_j and the boundary constant match the NumPy reference.

    Both compute the same finite sums in a different order: agreement to 1e-9
    relative to the largest entry (~ rho/dt = 1e5) is round-off."""
    rng = np.random.default_rng(3)
    grid = Grid(5, 4, 1.0, 0.8)
    boundary, f, x_n = _random_problem(rng, grid, kinds)
    operator = MomentumOperator(grid, boundary)
    matrix, const = operator.assemble(boundary, *grid.unpack(x_n), f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"],
                                      f["r"], f["dt"])
    n = x_n.size
    assert np.diff(matrix.indptr).max() <= 9  # 5 of the own component + 4 of the other
    dense = matrix.toarray()
    args = (f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"])
    offset = reference_operator(grid, boundary, x_n, np.zeros(n), *args)
    columns = np.column_stack([reference_operator(grid, boundary, x_n, e, *args) - offset for e in np.eye(n)])
    scale = np.abs(dense).max()
    np.testing.assert_allclose(dense, columns, atol=1e-9 * scale, rtol=0)
    np.testing.assert_allclose(-const, offset, atol=1e-9 * scale, rtol=0)


def test_pattern_is_fixed_across_steps():
    rng = np.random.default_rng(4)
    grid = Grid(6, 5, 1.0, 1.0)
    boundary, f, x_n = _random_problem(rng, grid, KIND_SETS[1])
    operator = MomentumOperator(grid, boundary)
    args = (f["rho_u"], f["rho_v"], f["mu_c"], f["mu_k"], f["r"], f["dt"])
    first, _ = operator.assemble(boundary, *grid.unpack(x_n), *args)
    second, _ = operator.assemble(boundary, *grid.unpack(-x_n), *args)
    np.testing.assert_array_equal(first.indices, second.indices)
    np.testing.assert_array_equal(first.indptr, second.indptr)


# --------------------------------------------------------------------------- grad, div, hydrostatics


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


# --------------------------------------------------------------------------- manufactured Stokes
# psi = S(x) S(y), S = sin^2(pi t): u = psi_y, v = -psi_x vanish on the walls of [0, 1]^2.

PI = np.pi


def _s(t, order):
    return [np.sin(PI * t) ** 2, PI * np.sin(2 * PI * t), 2 * PI**2 * np.cos(2 * PI * t),
            -4 * PI**3 * np.sin(2 * PI * t)][order]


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
    result = al_step(grid, boundary, zero_u, zero_v, np.zeros((n, n)), zero_u, zero_v,
                     _viscosity(*grid.centres()), _viscosity(xk, yk), force_u, force_v, 1.0,
                     ALSettings(tolerance=1e-11))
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


# --------------------------------------------------------------------------- convection


def _convective_term(grid, boundary, x, limiter):
    """Discrete (u.grad)u with rho = 1: the matrix part (dt -> infinity, mu = r = 0) plus DC."""
    nx, ny = grid.nx, grid.ny
    ones_u, ones_v = np.ones((nx + 1, ny)), np.ones((nx, ny + 1))
    operator = MomentumOperator(grid, boundary)
    matrix, const = operator.assemble(boundary, *grid.unpack(x), ones_u, ones_v, np.zeros((nx, ny)),
                                      np.zeros((nx + 1, ny + 1)), np.zeros((nx, ny)), 1e300)
    return matrix @ x - const - convection_correction(grid, boundary, x, x, ones_u, ones_v, limiter)


@pytest.mark.parametrize("limiter, least_order", [("upwind", 0.9), ("van-leer", 1.8), ("mc", 1.8)])
def test_convection_order(limiter, least_order):
    """Truncation error of (u.grad)u for a smooth field away from the boundary strips.

    Upwind is first order. The limited deferred correction is second order where the
    field is monotone (chosen here: no extremum in the box); at an extremum line the
    limiter drops to first order on O(1/h) points, which would cap the L2 order at 1.5."""
    errors = []
    for n in (32, 64, 128):
        grid = Grid(n, n, 1.0, 1.0)
        boundary = Boundary.walls(grid, (OPEN,) * 4)
        xu, yu = grid.u_points()
        xv, yv = grid.v_points()
        x = grid.pack(1 + 0.3 * np.sin(xu + 0.5 * yu), 0.5 + 0.3 * np.sin(0.5 * xv - yv))
        conv_u, conv_v = grid.unpack(_convective_term(grid, boundary, x, limiter))
        u_u, v_u = 1 + 0.3 * np.sin(xu + 0.5 * yu), 0.5 + 0.3 * np.sin(0.5 * xu - yu)
        u_v, v_v = 1 + 0.3 * np.sin(xv + 0.5 * yv), 0.5 + 0.3 * np.sin(0.5 * xv - yv)
        exact_u = (u_u * 0.3 + v_u * 0.15) * np.cos(xu + 0.5 * yu)
        exact_v = (u_v * 0.15 - v_v * 0.3) * np.cos(0.5 * xv - yv)
        inner = slice(n // 8, -n // 8)
        errors.append(np.sqrt(np.mean((conv_u - exact_u)[inner, inner] ** 2)
                              + np.mean((conv_v - exact_v)[inner, inner] ** 2)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= least_order), (errors, orders)


def _limited_difference(x0, x1, x2, x3, w, limiter):
    """TVD minus upwind value of faces between x1 and x2 (line x0..x3) for transport w."""
    back, front = np.where(w >= 0, x1 - x0, x2 - x3), np.where(w >= 0, x2 - x1, x1 - x2)
    same_sign = back * front > 0
    if limiter == "van-leer":
        slope = 2 * back * front / np.where(same_sign, back + front, 1.0)
    else:
        slope = np.sign(front) * np.minimum(np.minimum(2 * abs(back), 2 * abs(front)), 0.5 * abs(back + front))
    return np.where(same_sign, 0.5 * slope, 0.0)


def reference_correction(grid, boundary, x_n, x, rho_u, rho_v, limiter):
    """-(1/V) sum_f m_f (x_f^TVD - x_f^UP) per CV, from padded arrays: each CV's four faces
    (the boundary faces of half CVs carry nothing), m_f = F_f rho_upwind; 0 on Dirichlet rows."""
    nx, ny, dx, dy, k = grid.nx, grid.ny, grid.dx, grid.dy, boundary.kinds
    U, V = _padded(grid, boundary, x)
    Un, Vn = _padded(grid, boundary, x_n)
    # u-CVs: x-faces at the cell centres (between u(i) and u(i + 1)), y-faces at the corners
    w = 0.5 * (Un[G:G + nx, G:-G] + Un[G + 1:G + nx + 1, G:-G])
    rho = np.where(w >= 0, rho_u[:-1], rho_u[1:])
    fx = w * rho * _limited_difference(*(U[G + s:G + nx + s, G:-G] for s in (-1, 0, 1, 2)), w, limiter)
    w = 0.5 * (Vn[G - 1:G + nx, G:-G] + Vn[G:G + nx + 1, G:-G])
    padded_rho = np.pad(rho_u, ((0, 0), (1, 1)), mode="edge")
    rho = np.where(w >= 0, padded_rho[:, :-1], padded_rho[:, 1:])
    fy = w * rho * _limited_difference(*(U[G:-G, G + s:G + ny + 1 + s] for s in (-2, -1, 0, 1)), w, limiter)
    c_u = np.pad(fx, ((0, 1), (0, 0))) - np.pad(fx, ((1, 0), (0, 0)))
    c_u = c_u / _cv_lengths(nx, dx)[:, None] + np.diff(fy, axis=1) / dy
    # v-CVs: x-faces at the corners, y-faces at the cell centres (between v(j) and v(j + 1))
    w = 0.5 * (Un[G:-G, G - 1:G + ny] + Un[G:-G, G:G + ny + 1])
    padded_rho = np.pad(rho_v, ((1, 1), (0, 0)), mode="edge")
    rho = np.where(w >= 0, padded_rho[:-1], padded_rho[1:])
    fx = w * rho * _limited_difference(*(V[G + s:G + nx + 1 + s, G:-G] for s in (-2, -1, 0, 1)), w, limiter)
    w = 0.5 * (Vn[G:-G, G:G + ny] + Vn[G:-G, G + 1:G + ny + 1])
    rho = np.where(w >= 0, rho_v[:, :-1], rho_v[:, 1:])
    fy = w * rho * _limited_difference(*(V[G:-G, G + s:G + ny + s] for s in (-1, 0, 1, 2)), w, limiter)
    c_v = np.pad(fy, ((0, 0), (0, 1))) - np.pad(fy, ((0, 0), (1, 0)))
    c_v = np.diff(fx, axis=0) / dx + c_v / _cv_lengths(ny, dy)[None, :]
    for side, face in ((LEFT, 0), (RIGHT, -1)):
        if k[side] != OPEN:
            c_u[face] = 0.0
    for side, face in ((BOTTOM, 0), (TOP, -1)):
        if k[side] != OPEN:
            c_v[:, face] = 0.0
    return -grid.pack(c_u, c_v)


@pytest.mark.parametrize("limiter", ["van-leer", "mc"])
@pytest.mark.parametrize("kinds", KIND_SETS)
def test_deferred_correction_equals_face_by_face_reference(kinds, limiter):
    """The correction of an iterate (carried) by x_n (carrying) matches the NumPy reference,
    with one ConvectionCorrection serving several iterates as in the Uzawa loop."""
    rng = np.random.default_rng(6)
    grid = Grid(7, 5, 1.0, 0.8)
    boundary, f, x_n = _random_problem(rng, grid, kinds)
    correction = ConvectionCorrection(grid, boundary, x_n, f["rho_u"], f["rho_v"], limiter)
    for x in (x_n, x_n + 0.5 * rng.normal(size=x_n.size)):
        expected = reference_correction(grid, boundary, x_n, x, f["rho_u"], f["rho_v"], limiter)
        assert np.abs(expected).max() > 0
        np.testing.assert_allclose(correction(x), expected, atol=1e-12 * np.abs(expected).max(), rtol=0)
        np.testing.assert_array_equal(convection_correction(grid, boundary, x_n, x, f["rho_u"], f["rho_v"], limiter),
                                      correction(x))
    assert not np.any(ConvectionCorrection(grid, boundary, x_n, f["rho_u"], f["rho_v"], "upwind")(x_n))
