"""The explicit predictor's time-step bound: the viscous decay it resolves, the instability beyond it."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.flow.explicit_limit import explicit_time_step
from blockwave.flow.projection import projection_step
from blockwave.grid import FREE_SLIP, Boundary, Grid
from test_state import step_inputs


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
    p = np.zeros((n, n))
    state, materials, _ = step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_corner, 0 * u, 0 * v)
    dt = dt_factor * explicit_time_step(grid, boundary, state, materials, cfl=0.5)
    energy = lambda a, b: float(np.sum(a**2) + np.sum(b**2))  # noqa: E731
    start = energy(u, v)
    for _ in range(steps):
        result = projection_step(grid, boundary, *step_inputs(u, v, p, rho_u, rho_v, mu_c, mu_corner, 0 * u, 0 * v), dt)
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
