"""The checks that stop a run leaving the physical range (run_checks.py): what they accept,
and the face, place and time the refusal names."""

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.grid import Grid
from blockwave.run_checks import Divergence, check_time_step, check_velocity, speed_limit

GRID = Grid(nx=4, ny=2, lx=1.0, ly=0.5)  # dx = dy = 0.25


def fields():
    return np.zeros((GRID.nx + 1, GRID.ny)), np.zeros((GRID.nx, GRID.ny + 1))


def test_speed_limit_is_a_hundred_times_the_free_fall_speed_over_the_domain():
    """dam-break: at rest, no inflow, so the scale is the free fall over the larger side: 100 √(2 g L)."""
    case = Case.load("dam-break")
    grid = case.grid()
    expected = 100.0 * np.sqrt(2.0 * 9.81 * max(case.domain.size))
    assert speed_limit(case, case.boundary_conditions(grid), np.zeros((0, 2))) == pytest.approx(expected, rel=1e-12)
    assert speed_limit(case, case.boundary_conditions(grid), np.array([[0.0, -400.0]])) == pytest.approx(40_000.0)


def test_velocities_within_the_limit_pass():
    u, v = fields()
    u[2, 1], v[1, 2] = 9.99, -9.99
    check_velocity(GRID, u, v, 10.0, 0.5, 7)


def test_the_first_nan_is_named_with_its_face_and_position():
    u, v = fields()
    u[1, 0], u[3, 1] = 50.0, np.nan
    with pytest.raises(
        Divergence,
        match=r"\|u\| = nan m/s \(limit 10\) at face \(3, 1\) \(x = 0.75 m, y = 0.375 m\), t = 0.5 s, step 7",
    ):
        check_velocity(GRID, u, v, 10.0, 0.5, 7)


def test_the_largest_v_is_named_where_it_lies():
    u, v = fields()
    v[2, 1] = -20.0
    with pytest.raises(Divergence, match=r"\|v\| = 2.000e\+01 m/s .* at face \(2, 1\) \(x = 0.625 m, y = 0.25 m\)"):
        check_velocity(GRID, u, v, 10.0, 0.5, 7)


def test_a_collapsed_time_step_stops_the_run():
    check_time_step(1.1e-12, 1.0, 0.3)
    with pytest.raises(Divergence, match="time step collapsed to 1.000e-12 s at t = 0.3 s"):
        check_time_step(1e-12, 1.0, 0.3)


def test_the_first_nan_comes_before_an_infinity_and_the_first_largest_speed_is_named():
    """A run stops at the first NaN, else the first infinity, else the first largest speed:
    the face named is the one that makes the velocity field unusable first."""
    u, v = fields()
    u[2, 1] = -0.5 * 10.0
    check_velocity(GRID, u, v, 10.0, 0.0, 1)
    for position, value in (((3, 2), np.nan), ((1, 0), np.inf)):
        v[position] = value
        with pytest.raises(Divergence, match=r"\|v\| = (nan|inf) m/s .* at face \(3, 2\)"):
            check_velocity(GRID, u, v, 10.0, 0.0, 1)
    u[1, 1] = u[3, 0] = 20.0
    with pytest.raises(Divergence, match=r"\|u\| = 2.000e\+01 m/s .* at face \(1, 1\) \(x = 0.25 m, y = 0.375 m\)"):
        check_velocity(GRID, u, v, 10.0, 0.0, 1)
