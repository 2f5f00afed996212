"""The projection scheme: its explicit terms against the implicit operator, the
projection's divergence, still water, viscous decay and its stability bound, Brinkman
obstacles and rigid bodies (the infinite-viscosity limit of the penalty).

The whole-loop validations (still water, dam break, sloshing) run both schemes in
tests/test_simulation.py."""
from __future__ import annotations

import numpy as np
import pytest
from test_ensemble import TANK

from blockwave.case import Case
from blockwave.flow.convection import convection_correction
from blockwave.flow.differential import divergence, hydrostatic_pressure
from blockwave.flow.momentum_matrix import MomentumOperator
from blockwave.flow.projection import (
    ProjectionSettings,
    _rigid_faces,
    _rigid_fit,
    _set_rigid,
    explicit_time_step,
    predictor,
    projection_step,
)
from blockwave.grid import (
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
from blockwave.materials import x_face_mean, y_face_mean
from blockwave.simulation import Simulation


def random_state(grid: Grid, seed: int = 0):
    rng = np.random.default_rng(seed)
    nx, ny = grid.nx, grid.ny
    rho_c = np.where(rng.random((nx, ny)) < 0.5, 1000.0, 1.2)
    mu_c = rng.uniform(1e-3, 2e-3, (nx, ny))
    return {
        "u_n": rng.standard_normal((nx + 1, ny)), "v_n": rng.standard_normal((nx, ny + 1)),
        "rho_u": x_face_mean(rho_c), "rho_v": y_face_mean(rho_c),
        "mu_c": mu_c, "mu_corner": rng.uniform(1e-3, 2e-3, (nx + 1, ny + 1)),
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
        u_star, v_star, rho_u_star, rho_v_star = predictor(grid, boundary, s["u_n"], s["v_n"], p, s["rho_u"],
                                                           s["rho_v"], s["mu_c"], s["mu_corner"], zero_u, zero_v,
                                                           step, limiter)
        np.testing.assert_array_equal(rho_u_star, s["rho_u"])
        np.testing.assert_array_equal(rho_v_star, s["rho_v"])
        np.testing.assert_array_equal(u_star[0], boundary.normal[LEFT])
        return rho * (grid.pack(u_star, v_star) - x_n) / step

    matrix, const = MomentumOperator(grid, boundary).assemble(boundary, s["u_n"], s["v_n"], s["rho_u"], s["rho_v"],
                                                              s["mu_c"], s["mu_corner"], np.zeros_like(p), dt)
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
    cells' ~1e-16). The advective form rho_f (u.grad) u of the implicit operator (the
    former predictor) misses the momentum balance by more than 1e-3 of it (measured 3.7e-3)."""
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
    u_star, v_star, rho_u_star, rho_v_star = predictor(grid, boundary, u, v, p, rho_u, rho_v, mu_c, mu_corner,
                                                       zero_u, zero_v, dt, limiter)
    scale = np.sum(np.abs(rho_u * u)) + np.sum(np.abs(rho_v * v))
    assert np.sum(rho_u_star) == pytest.approx(np.sum(rho_u), rel=1e-12)
    assert np.sum(rho_v_star) == pytest.approx(np.sum(rho_v), rel=1e-12)
    assert abs(np.sum(rho_u_star * u_star) - np.sum(rho_u * u)) <= 1e-12 * scale
    assert abs(np.sum(rho_v_star * v_star) - np.sum(rho_v * v)) <= 1e-12 * scale
    assert rho_u_star.min() >= 1.0 and rho_u_star.max() <= 1000.0  # a convex combination
    matrix, const = MomentumOperator(grid, boundary).assemble(boundary, u, v, rho_u, rho_v, mu_c, mu_corner,
                                                              np.zeros_like(p), dt)
    x_n = grid.pack(u, v)
    advective = -(matrix @ x_n - const - grid.pack(rho_u, rho_v) * x_n / dt)
    advective += convection_correction(grid, boundary, x_n, x_n, rho_u, rho_v, limiter)
    adv_u, adv_v = grid.unpack(advective * dt)
    assert abs(np.sum(adv_u)) + abs(np.sum(adv_v)) > 1e-3 * scale


@pytest.mark.parametrize("kinds", [(INFLOW, OPEN, NO_SLIP, FREE_SLIP), (NO_SLIP, NO_SLIP, NO_SLIP, OPEN),
                                   (FREE_SLIP, NO_SLIP, NO_SLIP, NO_SLIP)])
def test_projected_velocity_is_solenoidal(kinds):
    """After the step max|div u| dt <= the tolerance 1e-11 (the stop criterion, checked on
    the returned velocity), for inflow/open, open-top and closed boxes, a 1000:1 water
    layer under air and a random velocity; the prescribed normal velocities are kept.
    At most 20 iterations (measured 9-13 on such fields; a density that jumps 1000:1
    between random neighbouring cells everywhere, no interface at all, needs ~45)."""
    grid = Grid(32, 16, 2.0, 1.0)
    boundary = mixed_boundary(grid) if kinds[LEFT] == INFLOW else Boundary.walls(grid, kinds)
    s = random_state(grid, seed=1)
    X, Y = grid.centres()
    layer = np.where(Y < 0.4 + 0.2 * np.sin(3.0 * X), 1000.0, 1.2)
    s["rho_u"], s["rho_v"] = x_face_mean(layer), y_face_mean(layer)
    s["u_n"][0], s["u_n"][-1] = boundary.normal[LEFT], boundary.normal[RIGHT] if kinds[RIGHT] != OPEN else 0.0
    s["v_n"][:, 0] = 0.0
    if kinds[TOP] != OPEN:
        s["v_n"][:, -1] = 0.0
    dt = 1e-3
    settings = ProjectionSettings(tolerance=1e-11)
    result = projection_step(grid, boundary, s["u_n"], s["v_n"], np.zeros((32, 16)), s["rho_u"], s["rho_v"],
                             s["mu_c"], s["mu_corner"], np.zeros_like(s["u_n"]), np.zeros_like(s["v_n"]), dt, settings)
    assert result.converged and result.iterations <= 20
    assert result.max_div * dt <= 1e-11
    assert np.max(np.abs(divergence(grid, result.u, result.v))) == pytest.approx(result.max_div)
    if kinds[LEFT] == INFLOW:
        np.testing.assert_array_equal(result.u[0], boundary.normal[LEFT])


def test_still_water_is_exactly_still():
    """Hydrostatic p^n balances rho_f g face by face: u* is the round-off of that balance
    (|u| <= 1e-15 m/s: eps x g dt x the ~10 terms summed into p, ~1e-17), far below the
    g dt = 1e-2 m/s a mismatch of the face densities in rho g and grad p would give."""
    grid = Grid(16, 16, 1.0, 1.0)
    boundary = Boundary.walls(grid, (NO_SLIP, NO_SLIP, NO_SLIP, OPEN))
    _, Y = grid.centres()
    rho_c = np.where(Y < 0.43, 1000.0, 1.2)
    rho_u, rho_v = x_face_mean(rho_c), y_face_mean(rho_c)
    p = hydrostatic_pressure(grid, boundary, rho_v, -9.81)
    zero_u, zero_v = np.zeros((17, 16)), np.zeros((16, 17))
    result = projection_step(grid, boundary, zero_u, zero_v, p, rho_u, rho_v, np.full((16, 16), 1e-3),
                             np.full((17, 17), 1e-3), zero_u, -9.81 * rho_v, 1e-3)
    assert np.max(np.abs(result.u)) <= 1e-15 and np.max(np.abs(result.v)) <= 1e-15
    np.testing.assert_allclose(result.p, p, rtol=1e-12, atol=1e-12)


def taylor_green_decay(dt_factor: float, steps: int) -> float:
    """Kinetic-energy ratio after ``steps`` steps of a small Taylor-Green vortex in a
    free-slip unit box, nu = 1, dt = dt_factor x the explicit bound."""
    n = 24
    grid = Grid(n, n, 1.0, 1.0)
    boundary = Boundary.walls(grid, (FREE_SLIP,) * 4)
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()
    u = 1e-6 * np.sin(np.pi * xu) * np.cos(np.pi * yu)
    v = -1e-6 * np.cos(np.pi * xv) * np.sin(np.pi * yv)
    rho_u, rho_v = np.ones_like(u), np.ones_like(v)
    mu_c, mu_corner = np.ones((n, n)), np.ones((n + 1, n + 1))
    dt = dt_factor * explicit_time_step(grid, boundary, u, v, rho_u, rho_v, mu_c, mu_corner, cfl=0.5)
    p = np.zeros((n, n))
    energy = lambda a, b: float(np.sum(a**2) + np.sum(b**2))  # noqa: E731
    start = energy(u, v)
    for _ in range(steps):
        result = projection_step(grid, boundary, u, v, p, rho_u, rho_v, mu_c, mu_corner, 0 * u, 0 * v, dt)
        u, v, p = result.u, result.v, result.p
    return energy(u, v) / start, dt * steps


def test_viscous_decay_rate_and_the_explicit_bound():
    """Taylor-Green vortex (linear: amplitude 1e-6), nu = 1: at the bound of
    ``explicit_time_step`` the energy decays as exp(-4 pi^2 nu t) to 2 % in the rate
    (spatial error (pi h)^2/12 ~ 1.4e-3 at 24 cells, forward Euler's O(dt lambda) ~ 1e-2
    at this step); at 4x the bound (2x the forward-Euler limit of the grid-scale modes)
    the round-off at the grid scale grows without bound instead. The bound is what the
    time loop respects."""
    ratio, elapsed = taylor_green_decay(1.0, 200)
    rate = -np.log(ratio) / elapsed
    assert rate == pytest.approx(4 * np.pi**2, rel=0.02)
    unstable, _ = taylor_green_decay(4.0, 200)
    assert not unstable < 1.0


def test_brinkman_obstacle_stays_at_rest():
    """A uniform stream through a channel with a square Brinkman block (lambda = 1e8 rho/dt):
    the faces inside the block keep |u| <= 1e-6 of the stream after the projection (the
    correction is divided by rho + lambda dt as the predictor), the flow outside goes round."""
    grid = Grid(32, 16, 2.0, 1.0)
    boundary = mixed_boundary(grid)
    boundary.normal[LEFT] = np.ones(grid.ny)
    boundary.tangential[LEFT] = np.zeros(grid.ny + 1)
    u = np.ones((33, 16))
    v = np.zeros((32, 17))
    block_u = np.zeros_like(u, dtype=bool)
    block_u[12:17, 6:10] = True
    block_v = np.zeros_like(v, dtype=bool)
    block_v[12:16, 6:11] = True
    dt = 1e-2
    lam_u, lam_v = 1e8 * block_u / dt, 1e8 * block_v / dt
    result = projection_step(grid, boundary, u, v, np.zeros((32, 16)), np.ones_like(u), np.ones_like(v),
                             np.full((32, 16), 1e-3), np.full((33, 17), 1e-3), 0 * u, 0 * v, dt,
                             penalty=grid.pack(lam_u, lam_v))
    assert result.converged
    assert np.max(np.abs(result.u[block_u])) <= 1e-6 and np.max(np.abs(result.v[block_v])) <= 1e-6
    assert result.max_div * dt <= 1e-10
    assert np.max(result.u) > 1.2  # accelerated past the block


def test_rigid_fit_conserves_momentum_and_keeps_rigid_fields():
    """The rigid replacement over a disc's faces conserves sum(rho u), sum(rho v) and
    sum(rho r x u) of those faces to round-off, and returns a rigid field unchanged."""
    grid = Grid(20, 20, 1.0, 1.0)
    X, Y = grid.centres()
    values = np.clip((0.3 - np.hypot(X - 0.5, Y - 0.45)) / grid.dx + 0.5, 0.0, 1.0)
    on_u, on_v = _rigid_faces(values, 0, 0, 20, 20, np.zeros(4, dtype=bool))
    rng = np.random.default_rng(2)
    u, v = rng.standard_normal((21, 20)), rng.standard_normal((20, 21))
    rho_u, rho_v = rng.uniform(1.0, 2.0, (21, 20)), rng.uniform(1.0, 2.0, (20, 21))
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()

    def moments(a, b):
        ru, rv = rho_u * a, rho_v * b
        return np.array([ru[on_u].sum(), rv[on_v].sum(),
                         ((xv - 0.5) * rv)[on_v].sum() - ((yu - 0.45) * ru)[on_u].sum()])

    before = moments(u, v)
    motion = _rigid_fit(u, v, rho_u, rho_v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45)
    _set_rigid(u, v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45, motion)
    np.testing.assert_allclose(moments(u, v), before, rtol=1e-12, atol=1e-12 * np.abs(before).max())
    again = _rigid_fit(u, v, rho_u, rho_v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45)
    np.testing.assert_allclose(again, motion, rtol=1e-12)


def run_tank(tmp_path, **keys):
    """The penalised bodies' tank of tests/test_ensemble.py, run with the projection scheme."""
    simulation = Simulation(Case.from_text(TANK.format(**keys), ["solver.scheme=projection"]), out_dir=tmp_path,
                            quiet=True)
    summary = simulation.run()
    assert summary["status"] == "ok"
    return simulation, summary, np.genfromtxt(tmp_path / "bodies.csv", delimiter=",", names=True)


def test_neutrally_buoyant_disc_stays_and_feels_its_buoyancy(tmp_path):
    """The bodies' neutral-buoyancy validation (tests/test_ensemble.py) with the projection:
    drift < 1 % of R over 2 s, force = Archimedes' rho_w g pi R^2 to 1e-6."""
    _, _, log = run_tank(tmp_path, top="no-slip", water='[water]\nregion = "y < 1"', end=2.0, dt_max=0.01,
                         y=0.25, density=1000.0)
    assert np.hypot(log["x"] - 0.25, log["y"] - 0.25).max() < 0.01 * 0.05
    np.testing.assert_allclose(log["fy"][1:], 1000.0 * 9.81 * np.pi * 0.05**2, rtol=1e-6)


def test_disc_falls_freely_in_air_and_stays_rigid(tmp_path):
    """A 2500 kg/m^3 disc in air, 0.06 s: v = -g t within 3 % (air drag and added mass
    ~5e-4 of gravity), no sideways motion nor spin; the body faces are rigid by construction."""
    _, _, log = run_tank(tmp_path, top="open", water="", end=0.06, dt_max=0.002, y=0.35, density=2500.0)
    np.testing.assert_allclose(log["v"][-1], -9.81 * log["t"][-1], rtol=0.03)
    assert np.abs(log["u"]).max() < 1e-6 and np.abs(log["omega"]).max() < 1e-4


def test_water_volume_is_conserved_through_a_water_entry(tmp_path):
    """A disc dropped into water: the second projection after the rigid replacement keeps
    the velocity solenoidal, so the water volume is conserved to the bodies' 1e-8
    (measured 1.5e-13; without the second projection 2.5e-3 was lost)."""
    simulation, summary, log = run_tank(tmp_path, top="open", water='[water]\nregion = "y < 0.2"', end=0.35,
                                        dt_max=0.002, y=0.37, density=1500.0)
    assert log["y"].min() < 0.2
    assert abs(summary["water_volume_error"]) <= 1e-8
    assert np.all(simulation.state.water <= 1.0 - simulation.solid.fraction + 1e-12)


@pytest.mark.parametrize("cells, cfl", [(40, 0.45), pytest.param(88, 0.45, marks=pytest.mark.slow)])
def test_dam_break_with_obstacle_keeps_its_energy_and_its_water(tmp_path, cells, cfl):
    """The interFoam dam break with obstacle, to t = 1 s. With the advective convection
    rho_f (u.grad) u the faces water filled kept the velocity of the air they held:
    at 40 x 40, CFL 0.45 the kinetic energy reached 1320 J/m and 0.085 m^2 of water (twice
    the column) came in through the open top; at 88 x 88 the run diverged (|u| > 338 m/s,
    step 2179). With the mass-momentum consistent convection: status ok, the kinetic
    energy stays below the potential energy the column can release (the column's centroid
    0.146 m down to a flat layer's, 45.8 J/m; measured 24 and 27 J/m), water leaves
    through the top at most (measured 0 and -1.1e-4 m^2) and the volume is conserved to
    the VOF's round-off (<= 1e-10; measured 4e-14 and 4e-15). The 88 x 88 run takes ~25 s."""
    case = Case.load("dam-break-obstacle", [f"domain.cells=[{cells},{cells}]", "solver.scheme=projection",
                                            f"time.cfl={cfl}", "output.fields=false", "output.frames=false"])
    simulation = Simulation(case, out_dir=tmp_path, quiet=True)
    summary = simulation.run()
    assert summary["status"] == "ok"
    volume, height = 0.1461 * 0.292, 0.292
    released = 1000.0 * 9.81 * volume * (0.5 * height - 0.5 * volume / 0.584)
    series = np.genfromtxt(tmp_path / "series.csv", delimiter=",", names=True)
    assert series["kinetic_energy"].max() < released
    assert summary["water_through_boundaries"] <= 0.0
    assert abs(summary["water_volume_error"]) <= 1e-10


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
        _, v, _, _ = predictor(grid, boundary, u, v, p, rho_u, rho_v, mu_c, mu_corner, 0 * u, 0 * v,
                               courant * grid.dx, limiter)
        assert v.min() >= -1e-12 and v.max() <= 1.0 + 1e-12, (v.min(), v.max())
