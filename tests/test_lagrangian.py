"""Augmented-Lagrangian step: incompressibility, still water, order in time, convection."""

import numpy as np
import pytest

from blockwave.flow.differential import divergence, hydrostatic_pressure
from blockwave.flow.lagrangian import ALSettings, al_step, augmentation_parameter
from blockwave.grid import FREE_SLIP, INFLOW, NO_SLIP, OPEN, Boundary, Grid
from test_state import step_inputs

AIR, WATER = (1.2, 1.8e-5), (1000.0, 1.0e-3)


def _layered(grid, level):
    """Face densities and viscosities of water below ``level`` (a cell face), air above."""
    _, yu = grid.u_points()
    _, yv = grid.v_points()
    _, yc = grid.centres()
    yk = np.broadcast_to(grid.yf, (grid.nx + 1, grid.ny + 1))
    rho_u = np.where(yu < level, WATER[0], AIR[0])
    rho_v = np.where(yv < level, WATER[0], np.where(np.isclose(yv, level), 0.5 * (WATER[0] + AIR[0]), AIR[0]))
    mu_c = np.where(yc < level, WATER[1], AIR[1])
    mu_k = np.where(yk < level, WATER[1], AIR[1])
    return rho_u, rho_v, mu_c, mu_k


@pytest.mark.parametrize("top", [NO_SLIP, OPEN])
def test_still_water_stays_still(top):
    """Tank 0.4 x 0.3 m, water below 0.15 m, 1000:1, 10 s of 10 ms steps.

    rho g and grad p balance on every face (hydrostatic_pressure), so the velocity
    is round-off: p ~ 1.5e3 Pa, eps p / dy ~ 1e-11 N/m^3 per step in air; 1e-6 m/s
    is the required bound, orders of magnitude above that."""
    grid = Grid(16, 12, 0.4, 0.3)
    boundary = Boundary.walls(grid, (NO_SLIP, NO_SLIP, NO_SLIP, top))
    rho_u, rho_v, mu_c, mu_k = _layered(grid, 0.15)
    p = hydrostatic_pressure(grid, boundary, rho_v, -9.81)
    u, v = np.zeros_like(rho_u), np.zeros_like(rho_v)
    force_u, force_v = np.zeros_like(rho_u), rho_v * -9.81
    largest = 0.0
    for _ in range(1000):
        result = al_step(grid, boundary, *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_k, force_u, force_v), 1e-2)
        u, v, p = result.u, result.v, result.p
        assert result.converged
        largest = max(largest, np.abs(u).max(), np.abs(v).max())
    assert largest <= 1e-6


def _perturbed_tank():
    grid = Grid(24, 24, 0.3, 0.3)
    boundary = Boundary.walls(grid, (NO_SLIP, NO_SLIP, NO_SLIP, OPEN))
    rho_u, rho_v, mu_c, mu_k = _layered(grid, 0.15)
    xu, yu = grid.u_points()
    u = 0.1 * np.sin(20 * xu) * np.sin(10 * yu)  # not divergence-free: the AL must fix it
    p = hydrostatic_pressure(grid, boundary, rho_v, -9.81)
    return (
        grid,
        boundary,
        *step_inputs(u, np.zeros_like(rho_v), p, rho_u, rho_v, mu_c, mu_k, np.zeros_like(rho_u), rho_v * -9.81),
    )


@pytest.mark.parametrize("factor", [1e3, 1e5, 1e7])
def test_divergence_below_tolerance(factor):
    args = _perturbed_tank()
    settings = ALSettings(tolerance=1e-10, augmentation=factor)
    result = al_step(*args, 1e-3, settings)
    grid = args[0]
    assert result.converged and 1 <= result.iterations < settings.max_iterations
    assert np.abs(divergence(grid, result.u, result.v)).max() * 1e-3 <= 1e-10
    assert result.max_div * 1e-3 <= 1e-10
    assert min(result.t_assembly, result.t_factor, result.t_iterations) >= 0


def test_iterations_fall_with_augmentation():
    """One Uzawa sweep divides the slowest divergence mode by ~1 + K (h k)^2."""
    args = _perturbed_tank()
    counts = [al_step(*args, 1e-3, ALSettings(augmentation=k)).iterations for k in (1e2, 1e4, 1e6)]
    assert counts[0] > counts[1] > counts[2]


def test_iteration_cap_is_reported():
    result = al_step(*_perturbed_tank(), 1e-3, ALSettings(augmentation=10.0, max_iterations=3))
    assert not result.converged and result.iterations == 3


def test_augmentation_parameter_scales_with_local_density_and_viscosity():
    grid = Grid(4, 4, 1.0, 1.0)
    rho_u, rho_v = np.full((5, 4), 2.0), np.full((4, 5), 2.0)
    r = augmentation_parameter(grid, rho_u, rho_v, np.full((4, 4), 3.0), 0.5, 10.0)
    assert np.allclose(r, 10.0 * (2.0 * grid.dx * grid.dy / 0.5 + 3.0))


def test_unknown_limiter_is_refused():
    with pytest.raises(ValueError, match="limiter"):
        ALSettings(limiter="superbee-ish")


# --------------------------------------------------------------------------- order in time
# Taylor-Green vortex in a free-slip box: an exact Navier-Stokes solution whose
# walls are symmetry lines (u = 0, dv/dx = 0 on x = 0, 1 and alike on y).

NU = 0.05
DECAY = 2 * np.pi**2 * NU


def _taylor_green(grid, t):
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()
    x, y = grid.centres()
    a = np.exp(-DECAY * t)
    u = np.sin(np.pi * xu) * np.cos(np.pi * yu) * a
    v = -np.cos(np.pi * xv) * np.sin(np.pi * yv) * a
    p = -0.25 * (np.cos(2 * np.pi * x) + np.cos(2 * np.pi * y)) * a**2
    return u, v, p


def _taylor_green_run(grid, dt, end):
    boundary = Boundary.walls(grid, (FREE_SLIP,) * 4)
    u, v, p = _taylor_green(grid, 0.0)
    ones_u, ones_v = np.ones_like(u), np.ones_like(v)
    mu_c, mu_k = np.full((grid.nx, grid.ny), NU), np.full((grid.nx + 1, grid.ny + 1), NU)
    zeros_u, zeros_v = np.zeros_like(u), np.zeros_like(v)
    for _ in range(round(end / dt)):
        result = al_step(grid, boundary, *step_inputs(u, v, p, ones_u, ones_v, mu_c, mu_k, zeros_u, zeros_v), dt)
        assert result.converged
        u, v, p = result.u, result.v, result.p
    return np.concatenate([u.ravel(), v.ravel()])


def test_full_scheme_is_first_order_in_time():
    """Implicit Euler: error at t = 0.4 halves with dt (0.1, 0.05, 0.025) on 64^2.

    The spatial error at 64^2 (~1e-5) is far below the temporal one (~1e-3), so
    the orders against the exact solution are clean; the self-convergence orders
    (differences of successive runs, same grid) remove the spatial error entirely."""
    grid = Grid(64, 64, 1.0, 1.0)
    exact = np.concatenate([a.ravel() for a in _taylor_green(grid, 0.4)[:2]])
    runs = [_taylor_green_run(grid, dt, 0.4) for dt in (0.1, 0.05, 0.025)]
    errors = [np.sqrt(np.mean((run - exact) ** 2)) for run in runs]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    self_order = np.log2(np.sqrt(np.mean((runs[0] - runs[1]) ** 2)) / np.sqrt(np.mean((runs[1] - runs[2]) ** 2)))
    assert np.all(orders >= 0.9) and self_order >= 0.9, (errors, orders, self_order)


# --------------------------------------------------------------------------- convection
# A shear wave v = g(x - t) carried by u = 1 solves the inviscid equations exactly
# (v does not vary along y, so v dv/dy = 0 and div u = 0; p is uniform). Inflow on
# the left, open elsewhere: zero normal gradient and p = 0 hold for the exact wave.


def _pulse(s):
    return 0.1 * np.exp(-(((s - 0.5) / 0.1) ** 2))


def _shear_wave_error(limiter):
    grid = Grid(128, 4, 2.0, 4 / 64)
    xu, _ = grid.u_points()
    xv, _ = grid.v_points()
    u, v = np.ones_like(xu), _pulse(xv)
    p = np.zeros((grid.nx, grid.ny))
    dt, steps = 0.1 * grid.dx, 384  # CFL 0.1, the pulse travels 0.6
    ones_u, ones_v = np.ones_like(u), np.ones_like(v)
    mu_c, mu_k = np.zeros((grid.nx, grid.ny)), np.zeros((grid.nx + 1, grid.ny + 1))
    settings = ALSettings(limiter=limiter)
    for step in range(1, steps + 1):
        boundary = Boundary.walls(grid, (INFLOW, OPEN, OPEN, OPEN))
        boundary.normal[0][:] = 1.0
        boundary.tangential[0][:] = _pulse(-step * dt)
        result = al_step(
            grid,
            boundary,
            *step_inputs(u, v, p, ones_u, ones_v, mu_c, mu_k, np.zeros_like(u), np.zeros_like(v)),
            dt,
            settings,
        )
        u, v, p = result.u, result.v, result.p
    return np.sqrt(np.mean((v - _pulse(xv - steps * dt)) ** 2))


def test_deferred_correction_beats_upwind_on_an_advected_profile():
    """Upwind smears the pulse with numerical viscosity h/2 (peak 0.1 -> 0.057); the
    limited correction leaves the implicit-Euler viscosity dt/2 (ten times smaller at
    CFL 0.1) and the clipping at the crest (peak 0.085): measured ratio ~3.9."""
    upwind, van_leer = _shear_wave_error("upwind"), _shear_wave_error("van-leer")
    assert van_leer < upwind / 3, (upwind, van_leer)


def test_brinkman_penalty_holds_a_fixed_solid_at_rest():
    """A penalised block in a box of falling-free fluid driven by a body force.

    With λ = 1e8 ρ/dt on the block's faces, the implicit term λu dominates every
    other term of its rows by ≥ 1e6, so the velocity there is ≤ 1e-6 of the
    velocity the same force drives in the free fluid (measured: ~1e-8).
    """
    grid = Grid(16, 16, 1.0, 1.0)
    boundary = Boundary.walls(grid)
    u = np.zeros((17, 16))
    v = np.zeros((16, 17))
    p = np.zeros((16, 16))
    rho_u, rho_v = np.ones_like(u), np.ones_like(v)
    mu_c, mu_k = np.full((16, 16), 1e-2), np.full((17, 17), 1e-2)
    X, Y = grid.u_points()
    force_u = np.sin(2 * np.pi * Y)  # a shear force: not a gradient, so it drives a flow
    force_v = np.zeros_like(v)
    dt = 0.1
    block_u = (X > 0.3) & (X < 0.6) & (Y > 0.3) & (Y < 0.6)
    penalty = grid.pack(np.where(block_u, 1e8 / dt, 0.0), np.zeros_like(v))
    free = al_step(grid, boundary, *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_k, force_u, force_v), dt)
    held = al_step(grid, boundary, *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_k, force_u, force_v, penalty), dt)
    scale = np.abs(free.u).max()
    assert scale > 1e-3
    assert np.abs(held.u[block_u]).max() <= 1e-6 * scale


def _dam_break_after(steps: int, *overrides: str):
    """(u, v) of a 16² dam break with obstacle at CFL 0.9 after ``steps`` steps, and its Uzawa iterations."""
    from blockwave.case import Case
    from blockwave.simulation import Simulation

    case = Case.load(
        "dam-break-obstacle",
        ["domain.cells=[16,16]", "time.cfl=0.9", "time.dt_max=0.01", "output.fields=false", *overrides],
    )
    simulation = Simulation(case, out_dir=None, quiet=True)
    iterations = 0
    for _ in range(steps):
        iterations += simulation.advance(simulation.next_dt()).iterations
    return simulation.state.u.copy(), simulation.state.v.copy(), iterations


def test_anderson_mixing_reaches_the_plain_uzawa_answer_in_fewer_iterations():
    """15 steps of a collapsing water column, the limited convection iterated with Uzawa: the
    mixing (depth 3) against the plain iteration (depth 0), both to the default stop, each
    measured from a run stopped at 1e-14 (the fixed point). The mixed run is to be as close
    to it as the plain one (a factor 2 for where the stop falls within an iteration) and to
    take at most 80 % of the iterations (127 against 236 measured: 54 %)."""
    iterated = "solver.correction=iterated"
    fixed_u, fixed_v, _ = _dam_break_after(
        15, iterated, "solver.acceleration=0", "solver.tolerance=1e-14", "solver.max_iterations=400"
    )
    scale = max(np.abs(fixed_u).max(), np.abs(fixed_v).max())
    errors, counts = [], []
    for depth in (0, 3):
        u, v, count = _dam_break_after(15, iterated, f"solver.acceleration={depth}")
        errors.append(max(np.abs(u - fixed_u).max(), np.abs(v - fixed_v).max()) / scale)
        counts.append(count)
    assert errors[1] <= 2.0 * errors[0]
    assert counts[1] <= 0.8 * counts[0]


def _relative_gap(run, reference) -> float:
    """Largest velocity difference between two (u, v, ...) results, relative to the reference's largest speed."""
    scale = max(np.abs(reference[0]).max(), np.abs(reference[1]).max())
    return max(np.abs(run[0] - reference[0]).max(), np.abs(run[1] - reference[1]).max()) / scale


def test_the_lagged_correction_is_an_order_dt_change_inside_implicit_eulers_own_error():
    """The collapsing column to t = 0.04 s in 10, 20 and 40 equal steps, the deferred correction lagged
    (from u^n) and iterated (from each Uzawa iterate): the lagged run's distance from the
    iterated one is first order in dt — it halves with dt (ratios 0.50 and 0.54 measured;
    0.4-0.65 allowed, which a second-order gap, 0.25, and one that does not shrink, 1, both
    fail) — and smaller than half of what the iterated scheme itself changes when its dt is
    halved (0.35 and 0.33 of it measured), the part of implicit Euler's own time error a halving
    shows."""
    runs = {}
    for steps in (10, 20, 40):
        dt = f"{0.04 / steps!r}"
        for correction in ("lagged", "iterated"):
            runs[steps, correction] = _dam_break_after(
                steps, f"solver.correction={correction}", f"time.dt_max={dt}", f"time.dt_initial={dt}"
            )
    lag = {steps: _relative_gap(runs[steps, "lagged"], runs[steps, "iterated"]) for steps in (10, 20, 40)}
    assert 0.4 <= lag[20] / lag[10] <= 0.65 and 0.4 <= lag[40] / lag[20] <= 0.65
    for steps in (10, 20):
        own_change = _relative_gap(runs[steps, "iterated"], runs[2 * steps, "iterated"])
        assert lag[steps] <= 0.5 * own_change
