"""The projection scheme: the projection's divergence, still water, Brinkman obstacles and
rigid bodies (the infinite-viscosity limit of the penalty).

The whole-loop validations (still water, dam break, sloshing) run both schemes in
tests/test_simulation.py."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.flow.differential import divergence, hydrostatic_pressure
from blockwave.flow.projection import (
    ProjectionSettings,
    _corrected,
    _inverse_density,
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
from test_ensemble import TANK
from test_predictor import mixed_boundary, random_state
from test_state import step_inputs


@pytest.mark.parametrize(
    "kinds",
    [(INFLOW, OPEN, NO_SLIP, FREE_SLIP), (NO_SLIP, NO_SLIP, NO_SLIP, OPEN), (FREE_SLIP, NO_SLIP, NO_SLIP, NO_SLIP)],
)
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
    result = projection_step(
        grid,
        boundary,
        *step_inputs(
            s["u_n"],
            s["v_n"],
            np.zeros((32, 16)),
            s["rho_u"],
            s["rho_v"],
            s["mu_c"],
            s["mu_corner"],
            np.zeros_like(s["u_n"]),
            np.zeros_like(s["v_n"]),
        ),
        dt,
        settings,
    )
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
    result = projection_step(
        grid,
        boundary,
        *step_inputs(
            zero_u, zero_v, p, rho_u, rho_v, np.full((16, 16), 1e-3), np.full((17, 17), 1e-3), zero_u, -9.81 * rho_v
        ),
        1e-3,
    )
    assert np.max(np.abs(result.u)) <= 1e-15 and np.max(np.abs(result.v)) <= 1e-15
    np.testing.assert_allclose(result.p, p, rtol=1e-12, atol=1e-12)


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
    result = projection_step(
        grid,
        boundary,
        *step_inputs(
            u,
            v,
            np.zeros((32, 16)),
            np.ones_like(u),
            np.ones_like(v),
            np.full((32, 16), 1e-3),
            np.full((33, 17), 1e-3),
            0 * u,
            0 * v,
            grid.pack(lam_u, lam_v),
        ),
        dt,
    )
    assert result.converged
    assert np.max(np.abs(result.u[block_u])) <= 1e-6 and np.max(np.abs(result.v[block_v])) <= 1e-6
    assert result.max_div * dt <= 1e-10
    assert np.max(result.u) > 1.2  # accelerated past the block


def run_tank(tmp_path, **keys):
    """The penalised bodies' tank of tests/test_ensemble.py, run with the projection scheme."""
    simulation = Simulation(
        Case.from_text(TANK.format(**keys), ["solver.scheme=projection"]), out_dir=tmp_path, quiet=True
    )
    summary = simulation.run()
    assert summary["status"] == "ok"
    return simulation, summary, np.genfromtxt(tmp_path / "bodies.csv", delimiter=",", names=True)


def test_neutrally_buoyant_disc_stays_and_feels_its_buoyancy(tmp_path):
    """The bodies' neutral-buoyancy validation (tests/test_ensemble.py) with the projection:
    drift < 1 % of R over 2 s, force = Archimedes' rho_w g pi R^2 to 1e-6."""
    _, _, log = run_tank(
        tmp_path, top="no-slip", water='[water]\nregion = "y < 1"', end=2.0, dt_max=0.01, y=0.25, density=1000.0
    )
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
    simulation, summary, log = run_tank(
        tmp_path, top="open", water='[water]\nregion = "y < 0.2"', end=0.35, dt_max=0.002, y=0.37, density=1500.0
    )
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
    case = Case.load(
        "dam-break-obstacle",
        [
            f"domain.cells=[{cells},{cells}]",
            "solver.scheme=projection",
            f"time.cfl={cfl}",
            "output.fields=false",
            "output.frames=false",
        ],
    )
    simulation = Simulation(case, out_dir=tmp_path, quiet=True)
    summary = simulation.run()
    assert summary["status"] == "ok"
    volume, height = 0.1461 * 0.292, 0.292
    released = 1000.0 * 9.81 * volume * (0.5 * height - 0.5 * volume / 0.584)
    series = np.genfromtxt(tmp_path / "series.csv", delimiter=",", names=True)
    assert series["kinetic_energy"].max() < released
    assert summary["water_through_boundaries"] <= 0.0
    assert abs(summary["water_volume_error"]) <= 1e-10


@pytest.mark.usefixtures("threads")
@pytest.mark.parametrize("penalised", [False, True])
def test_the_face_passes_on_the_threads_are_numpys(penalised):
    """beta = 1 / (rho* + lambda dt) and the correction u* - dt beta G phi, a row per thread on a
    163 x 127 grid (above PARALLEL_CELLS), bit for bit the NumPy expressions: the same operations
    in the same order on every face."""
    grid = Grid(163, 127, 1.0, 1.0)
    rng = np.random.default_rng(9)
    rho_u, rho_v = rng.uniform(1.0, 1000.0, (164, 127)), rng.uniform(1.0, 1000.0, (163, 128))
    lam_u, lam_v = (rng.uniform(0.0, 1e6, a.shape) for a in (rho_u, rho_v))
    dt = 7e-4
    penalty = grid.pack(lam_u, lam_v) if penalised else None
    beta_u, beta_v = _inverse_density(grid, rho_u, rho_v, penalty, dt)
    np.testing.assert_array_equal(beta_u, 1.0 / (rho_u + lam_u * dt) if penalised else 1.0 / rho_u)
    np.testing.assert_array_equal(beta_v, 1.0 / (rho_v + lam_v * dt) if penalised else 1.0 / rho_v)
    star, gradient = rng.normal(size=(164, 127)), rng.normal(size=(164, 127))
    expected = star - dt * beta_u * gradient
    np.testing.assert_array_equal(_corrected(grid, star, beta_u, gradient, dt), expected)
    _corrected(grid, star, beta_u, gradient, dt, out=star)
    np.testing.assert_array_equal(star, expected)
