"""The projection's explicit predictor: the implicit operator's terms, mass and momentum moving
together across density jumps, boundedness up to Courant number one."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.flow.convection import convection_correction
from blockwave.flow.differential import divergence
from blockwave.flow.momentum_matrix import MomentumOperator
from blockwave.flow.predictor import predictor
from blockwave.grid import FREE_SLIP, INFLOW, LEFT, NO_SLIP, OPEN, Boundary, Grid
from blockwave.materials import x_face_mean, y_face_mean
from test_state import step_inputs


def random_state(grid: Grid, seed: int = 0):
    rng = np.random.default_rng(seed)
    nx, ny = grid.nx, grid.ny
    rho_c = np.where(rng.random((nx, ny)) < 0.5, 1000.0, 1.2)
    mu_c = rng.uniform(1e-3, 2e-3, (nx, ny))
    return {
        "u_n": rng.standard_normal((nx + 1, ny)),
        "v_n": rng.standard_normal((nx, ny + 1)),
        "rho_u": x_face_mean(rho_c),
        "rho_v": y_face_mean(rho_c),
        "mu_c": mu_c,
        "mu_corner": rng.uniform(1e-3, 2e-3, (nx + 1, ny + 1)),
    }


def mixed_boundary(grid: Grid) -> Boundary:
    """Inflow left (with a tangential velocity), open right, no-slip bottom, free-slip top."""
    boundary = Boundary.walls(grid, (INFLOW, OPEN, NO_SLIP, FREE_SLIP))
    boundary.normal[LEFT] = np.linspace(0.5, 1.0, grid.ny)
    boundary.tangential[LEFT] = np.linspace(0.0, 0.2, grid.ny + 1)
    return boundary


@pytest.mark.parametrize("limiter", ["upwind", "van-leer"])
def test_explicit_terms_are_the_implicit_operator_applied_to_u_n(limiter):
    """At uniform density (rho* = rho_f, the mass-weighted convection is the advective form,
    bit for bit) rho (u* - u^n)/dt = -(A - rho/dt) u^n + const + DC(u^n): the explicit
    convection, viscous stress and boundary ghosts are the same discrete operator as the
    implicit matrix of the augmented Lagrangian (r = 0), with the TVD correction added;
    equal to round-off (1e-9 of the terms, which reach ~1e4 with rho = 1000 on a 10 x 8 grid).
    The predictor's correction carries Sweby's factor 1 - nu_f (nu_f = |w_f| dt / L, exactly
    linear in dt), so with the limiter the terms are compared at dt -> 0 by Richardson's
    extrapolation 2 T(dt/2) - T(dt), exact for a linear dependence on dt."""
    grid = Grid(10, 8, 1.0, 0.8)
    boundary = mixed_boundary(grid)
    s = random_state(grid)
    s["rho_u"], s["rho_v"] = np.full_like(s["rho_u"], 1000.0), np.full_like(s["rho_v"], 1000.0)
    dt = 1e-3
    s["u_n"][0, :] = boundary.normal[LEFT]
    zero_u, zero_v = np.zeros_like(s["u_n"]), np.zeros_like(s["v_n"])
    p = np.zeros((grid.nx, grid.ny))
    x_n = grid.pack(s["u_n"], s["v_n"])
    rho = grid.pack(s["rho_u"], s["rho_v"])

    def measured(step: float) -> np.ndarray:
        u_star, v_star, rho_u_star, rho_v_star = predictor(
            grid,
            boundary,
            *step_inputs(s["u_n"], s["v_n"], p, s["rho_u"], s["rho_v"], s["mu_c"], s["mu_corner"], zero_u, zero_v),
            step,
            limiter,
        )
        np.testing.assert_array_equal(rho_u_star, s["rho_u"])
        np.testing.assert_array_equal(rho_v_star, s["rho_v"])
        np.testing.assert_array_equal(u_star[0], boundary.normal[LEFT])
        return rho * (grid.pack(u_star, v_star) - x_n) / step

    matrix, const = MomentumOperator(grid, boundary).assemble(
        boundary, s["u_n"], s["v_n"], s["rho_u"], s["rho_v"], s["mu_c"], s["mu_corner"], np.zeros_like(p), dt
    )
    explicit = -(matrix @ x_n - const - rho * x_n / dt)
    explicit += convection_correction(grid, boundary, x_n, x_n, s["rho_u"], s["rho_v"], limiter)
    free = ~MomentumOperator(grid, boundary).dirichlet
    terms = measured(dt) if limiter == "upwind" else 2.0 * measured(0.5 * dt) - measured(dt)
    np.testing.assert_allclose(terms[free], explicit[free], rtol=0, atol=1e-9 * np.max(np.abs(explicit)))


@pytest.mark.parametrize("limiter", ["upwind", "van-leer"])
def test_convection_moves_mass_and_momentum_together(limiter):
    """Mass-momentum consistency across 1000:1 density jumps: in a closed box, a solenoidal
    u^n (a random stream function, at rest in the two cell layers along the walls, so no
    CV face flux reaches a wall), mu = p = f = 0: the predictor conserves the mass
    sum(rho* V) and the momentum sum(rho* u* V), sum(rho* v* V) of the faces to round-off
    (1e-12 of sum |rho u| V: the fluxes telescope, the CV divergences are the mean of two
    cells' ~1e-16). The advective form rho_f (u.grad) u of the implicit operator (a
    predictor without the mass fluxes) misses the momentum balance by more than 1e-3 of it (measured 3.7e-3)."""
    grid = Grid(24, 20, 1.2, 1.0)
    boundary = Boundary.walls(grid, (NO_SLIP,) * 4)
    rng = np.random.default_rng(4)
    psi = np.zeros((grid.nx + 1, grid.ny + 1))
    psi[3:-3, 3:-3] = rng.standard_normal((grid.nx - 5, grid.ny - 5)) * grid.dx
    u = (psi[:, 1:] - psi[:, :-1]) / grid.dy
    v = -(psi[1:, :] - psi[:-1, :]) / grid.dx
    assert np.max(np.abs(divergence(grid, u, v))) <= 1e-12
    rho_c = np.where(rng.random((grid.nx, grid.ny)) < 0.5, 1000.0, 1.0)
    rho_u, rho_v = x_face_mean(rho_c), y_face_mean(rho_c)
    mu_c, mu_corner = np.zeros((grid.nx, grid.ny)), np.zeros((grid.nx + 1, grid.ny + 1))
    dt = 0.2 * grid.dx / max(np.abs(u).max(), np.abs(v).max())
    zero_u, zero_v, p = np.zeros_like(u), np.zeros_like(v), np.zeros((grid.nx, grid.ny))
    u_star, v_star, rho_u_star, rho_v_star = predictor(
        grid, boundary, *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_corner, zero_u, zero_v), dt, limiter
    )
    scale = np.sum(np.abs(rho_u * u)) + np.sum(np.abs(rho_v * v))
    assert np.sum(rho_u_star) == pytest.approx(np.sum(rho_u), rel=1e-12)
    assert np.sum(rho_v_star) == pytest.approx(np.sum(rho_v), rel=1e-12)
    assert abs(np.sum(rho_u_star * u_star) - np.sum(rho_u * u)) <= 1e-12 * scale
    assert abs(np.sum(rho_v_star * v_star) - np.sum(rho_v * v)) <= 1e-12 * scale
    assert rho_u_star.min() >= 1.0 and rho_u_star.max() <= 1000.0  # a convex combination
    matrix, const = MomentumOperator(grid, boundary).assemble(
        boundary, u, v, rho_u, rho_v, mu_c, mu_corner, np.zeros_like(p), dt
    )
    x_n = grid.pack(u, v)
    advective = -(matrix @ x_n - const - grid.pack(rho_u, rho_v) * x_n / dt)
    advective += convection_correction(grid, boundary, x_n, x_n, rho_u, rho_v, limiter)
    adv_u, adv_v = grid.unpack(advective * dt)
    assert abs(np.sum(adv_u)) + abs(np.sum(adv_v)) > 1e-3 * scale


@pytest.mark.parametrize("courant", [0.5, 0.9, 1.0])
@pytest.mark.parametrize("limiter", ["van-leer", "mc"])
def test_limited_convection_stays_bounded_up_to_courant_one(limiter, courant):
    """A step in v carried by a uniform u = 1 (inviscid, no pressure) for 30 steps at face
    Courant number 0.5, 0.9 and 1 (v uniform along y, open top and bottom, so that only
    the transport along x changes it): v* stays within the step's values [0, 1] to round-off,
    which Sweby's factor 1 - nu on the limited correction gives (TVD for nu <= 1, Sweby
    1984); forward Euler on the plain MUSCL correction is TVD only to nu = 1/2 and
    overshoots above 1/2 (measured: 7 % at 0.9, 8 % at 1)."""
    grid = Grid(40, 4, 1.0, 0.1)
    boundary = Boundary.walls(grid, (INFLOW, OPEN, OPEN, OPEN))
    boundary.normal[LEFT] = np.ones(grid.ny)
    boundary.tangential[LEFT] = np.ones(grid.ny + 1)  # v = 1 flows in
    u = np.ones((grid.nx + 1, grid.ny))
    v = np.zeros((grid.nx, grid.ny + 1))
    v[: grid.nx // 2, :] = 1.0
    rho_u, rho_v = np.ones_like(u), np.ones_like(v)
    mu_c, mu_corner = np.zeros((grid.nx, grid.ny)), np.zeros((grid.nx + 1, grid.ny + 1))
    p = np.zeros((grid.nx, grid.ny))
    for _ in range(30):
        _, v, _, _ = predictor(
            grid,
            boundary,
            *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_corner, 0 * u, 0 * v),
            courant * grid.dx,
            limiter,
        )
        assert v.min() >= -1e-12 and v.max() <= 1.0 + 1e-12, (v.min(), v.max())


@pytest.mark.parametrize("sides", [(INFLOW, OPEN, NO_SLIP, FREE_SLIP), (NO_SLIP, NO_SLIP, NO_SLIP, OPEN)])
def test_the_column_blocks_of_the_threads_give_the_one_pass_numbers(monkeypatch, sides):
    """The parallel predictor (blocks of COLUMN_BLOCK columns, each computing its first column's
    faces itself) against the one pass over the columns of a small grid: the same bits, on a grid
    of three blocks and a partial one, with open, inflow and wall sides (blockwave.threads)."""
    from blockwave.flow import predictor as module

    grid = Grid(3 * module.COLUMN_BLOCK + 5, 9, 2.0, 0.2)
    boundary = mixed_boundary(grid) if sides[0] == INFLOW else Boundary.walls(grid, sides)
    s = random_state(grid, seed=3)
    rng = np.random.default_rng(8)
    p, force_u, force_v = (rng.standard_normal(a.shape) for a in (s["mu_c"], s["u_n"], s["v_n"]))
    inputs = step_inputs(s["u_n"], s["v_n"], p, s["rho_u"], s["rho_v"], s["mu_c"], s["mu_corner"], force_u, force_v)
    results = []
    for threshold in (0, grid.nx * grid.ny + 1):  # every grid parallel, then none
        monkeypatch.setattr(module, "PARALLEL_CELLS", threshold)
        results.append(predictor(grid, boundary, *inputs, 1e-3, "van-leer"))
    for parallel, serial in zip(*results):
        assert np.array_equal(parallel, serial) and np.isfinite(serial).all()


@pytest.mark.usefixtures("threads")
def test_the_corner_shear_on_the_threads_is_numpys():
    """mu (du/dy + dv/dx) at the corners of a 163 x 127 grid (above PARALLEL_CELLS: a row per
    thread), bit for bit the NumPy expression: the same operations in the same order."""
    from blockwave.flow.predictor import _corner_shear

    random = np.random.default_rng(2)
    nx, ny, dx, dy = 163, 127, 0.01, 0.02
    U, V = random.normal(size=(nx + 5, ny + 4)), random.normal(size=(nx + 4, ny + 5))
    mu_k = random.uniform(1e-5, 1e-3, (nx + 1, ny + 1))
    inner_u, inner_v = U[2 : nx + 3, 2 : ny + 3], V[2 : nx + 3, 2 : ny + 3]
    expected = mu_k * ((inner_u - U[2 : nx + 3, 1 : ny + 2]) / dy + (inner_v - V[1 : nx + 2, 2 : ny + 3]) / dx)
    np.testing.assert_array_equal(_corner_shear(U, V, mu_k, dx, dy), expected)
