"""The explicit predictor's time-step bound: the viscous decay it resolves, the instability beyond it."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.flow.explicit_limit import _convective_rate, _viscous_rate, explicit_time_step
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


@pytest.fixture
def random_faces():
    """Face densities and viscosities of a 163 x 127 grid (above PARALLEL_CELLS) and its velocity."""
    random = np.random.default_rng(5)
    nx, ny = 163, 127
    rho_u, rho_v = random.uniform(1.0, 1000.0, (nx + 1, ny)), random.uniform(1.0, 1000.0, (nx, ny + 1))
    mu_c, mu_k = random.uniform(1e-5, 1e-3, (nx, ny)), random.uniform(1e-5, 1e-3, (nx + 1, ny + 1))
    u, v = random.normal(size=(nx + 1, ny)), random.normal(size=(nx, ny + 1))
    return rho_u, rho_v, mu_c, mu_k, u, v


@pytest.mark.parametrize("parallel", [False, True])
def test_the_viscous_rate_is_the_largest_face_rate_of_numpy(random_faces, parallel):
    """The kernel's maximum equals that of the same face rates written in NumPy, exactly: each
    face's rate is the same expression in the same order, and a maximum has no rounding."""
    rho_u, rho_v, mu_c, mu_k, _, _ = random_faces
    dx, dy = 0.01, 0.02
    nx, ny = mu_c.shape
    along_x, along_y = np.zeros((nx + 2, ny)), np.zeros((nx, ny + 2))
    along_x[1:-1], along_y[:, 1:-1] = mu_c, mu_c
    ends_x, ends_y = np.ones((nx + 1, 1)), np.ones((1, ny + 1))
    ends_x[[0, -1]], ends_y[:, [0, -1]] = 2.0, 2.0
    d_u = 2.0 * (along_x[1:] + along_x[:-1]) / (dx * dx) * ends_x + (mu_k[:, :-1] + mu_k[:, 1:]) / (dy * dy)
    d_v = 2.0 * (along_y[:, 1:] + along_y[:, :-1]) / (dy * dy) * ends_y + (mu_k[:-1] + mu_k[1:]) / (dx * dx)
    expected = max(np.max(d_u / rho_u), np.max(d_v / rho_v))
    assert _viscous_rate(rho_u, rho_v, mu_c, mu_k, dx, dy, parallel) == expected


@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("open_sides", [(False,) * 4, (True, False, False, True)])
def test_the_convective_rate_is_the_largest_cell_rate_of_numpy(random_faces, parallel, open_sides):
    """The kernel's maximum equals the cells' outflow rates written in NumPy (and the half CVs
    of an open left and top side), exactly, as above."""
    _, _, _, _, u, v = random_faces
    dx, dy = 0.01, 0.02
    across = (np.maximum(u[1:], 0.0) - np.minimum(u[:-1], 0.0)) / dx
    along = (np.maximum(v[:, 1:], 0.0) - np.minimum(v[:, :-1], 0.0)) / dy
    rates = [np.max(across + along)]
    if open_sides[0]:
        rates.append(np.max(2.0 * np.maximum(np.abs(u[0]), np.abs(u[1])) / dx + along[0]))
    if open_sides[3]:
        rates.append(np.max(2.0 * np.maximum(np.abs(v[:, -1]), np.abs(v[:, -2])) / dy + across[:, -1]))
    assert _convective_rate(u, v, dx, dy, np.array(open_sides), parallel) == max(rates)
