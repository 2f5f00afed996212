"""The case schema: defaults, sections, checks across keys and what a case gives the solver."""

import math

import numpy as np
import pytest

from blockwave.case import Case, CaseError
from blockwave.grid import FREE_SLIP, INFLOW, LEFT, NO_SLIP, OPEN, TOP, Grid
from case_texts import DESIGN_EXAMPLE, MINIMAL, error_of, with_section


def test_minimal_case_takes_the_defaults():
    case = Case.from_text(MINIMAL)
    assert case.boundary.left == case.boundary.right == case.boundary.bottom == "no-slip"
    assert case.boundary.top == "open" and case.boundary.inflow is None
    assert (case.fluid_air.density, case.fluid_water.density) == (1.2, 1000.0)
    assert case.water is None and case.body == [] and case.obstacle == []
    assert case.physics.gravity == [0.0, -9.81]
    assert (case.time.cfl, case.time.dt_max, case.time.dt_initial) == (0.3, 1e-3, None)
    assert case.solver.scheme == "augmented-lagrangian"
    assert (case.solver.tolerance, case.solver.max_iterations, case.solver.augmentation) == (1e-11, 50, 1e4)
    assert (case.solver.limiter, case.solver.linear) == ("van-leer", "pardiso")
    assert case.collision.detection == "distance" and case.collision.zone_cells >= 1
    assert case.output.gauges == [] and case.output.fields and not case.output.movie
    assert case.output.checkpoint_every is None
    assert case.description == ""


def test_design_example_loads():
    case = Case.from_text(DESIGN_EXAMPLE)
    assert case.domain.cells == [192, 96] and case.water.region == "x < 0.1 and y < 0.2"
    disc = case.body[0]
    assert disc.shape == "disc" and disc.center == [0.3, 0.25] and disc.density == 2500.0
    assert disc.restitution is None
    slope = case.obstacle[0]
    assert slope.shape == "polygon" and math.isclose(slope.area, 0.5 * 0.2 * 0.1)
    assert np.allclose(slope.center, [(0.4 + 0.6 + 0.6) / 3, 0.1 / 3])


def test_projection_runs_and_its_keys_are_checked():
    case = Case.from_text(MINIMAL, ["solver.scheme=projection", "solver.multigrid_iterations=30"])
    case.check_runnable()
    assert (case.solver.scheme, case.solver.multigrid_iterations) == ("projection", 30)
    assert Case.from_text(MINIMAL).solver.multigrid_iterations == 100
    assert "solver.multigrid_iterations = 0: must be ≥ 1" in error_of(
        with_section("[solver]\nmultigrid_iterations = 0\n")
    )


def test_grid_from_the_domain():
    assert Case.from_text(MINIMAL).grid() == Grid(nx=20, ny=10, lx=1.0, ly=0.5)


def test_boundary_kinds_and_walls():
    case = Case.from_text(MINIMAL, ["boundary.right=free-slip"])
    boundary = case.boundary_conditions(case.grid())
    assert boundary.kinds.tolist() == [NO_SLIP, FREE_SLIP, NO_SLIP, OPEN]
    assert all(not values.any() for values in boundary.normal + boundary.tangential)


def test_inflow_profile_at_faces_and_corners():
    text = with_section(
        "[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '4*y*(0.5-y)/0.5**2', v = '0.1*y' }\n"
    )
    case = Case.from_text(text)
    grid = case.grid()
    boundary = case.boundary_conditions(grid)
    assert boundary.kinds[LEFT] == INFLOW
    assert np.allclose(boundary.normal[LEFT], 4 * grid.yc * (0.5 - grid.yc) / 0.25)
    assert np.allclose(boundary.tangential[LEFT], 0.1 * grid.yf)
    assert boundary.normal[LEFT].shape == (grid.ny,) and boundary.tangential[LEFT].shape == (grid.ny + 1,)


def test_inflow_on_top_is_a_function_of_x():
    text = with_section("[boundary]\ntop = 'inflow'\ninflow = { side = 'top', u = 'x', v = '-1' }\n")
    case = Case.from_text(text)
    grid = case.grid()
    boundary = case.boundary_conditions(grid)
    assert np.array_equal(boundary.normal[TOP], np.full(grid.nx, -1.0))
    assert np.allclose(boundary.tangential[TOP], grid.xf)


def test_an_inflow_beyond_the_incompressible_range_is_refused():
    """1.6e16 m/s is no water flow; the incompressible model holds up to Mach 0.3 in air."""
    case = Case.from_text(with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '1.6e16' }\n"))
    with pytest.raises(CaseError, match=r'boundary.inflow.u = "1.6e16": reaches 1.6e\+16 m/s; .* at most 100 m/s'):
        case.boundary_conditions(case.grid())
    fast = Case.from_text(with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '99' }\n"))
    assert fast.boundary_conditions(fast.grid()).normal[0].max() == 99.0


def test_non_finite_inflow_is_refused_when_evaluated():
    case = Case.from_text(
        with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '1/(y - 0.025)' }\n")
    )
    with pytest.raises(CaseError, match=r'boundary.inflow.u = "1/\(y - 0.025\)": is not finite'):
        case.boundary_conditions(case.grid())


def test_no_water_section_means_no_water():
    case = Case.from_text(MINIMAL)
    assert not case.water_fraction(case.grid()).any()


def test_movie_and_checkpoints_are_runnable_and_a_movie_needs_the_fields():
    text = 'name = "x"\n[domain]\nsize = [1.0, 1.0]\ncells = [8, 8]\n[time]\nend = 0.1\n[output]\n'
    Case.from_text(text + "movie = true\ncheckpoint_every = 0.1\n").check_runnable()
    with pytest.raises(CaseError) as error:
        Case.from_text(text + "movie = true\nfields = false\n").check_runnable()
    assert (
        str(error.value)
        == "case error: output.movie = true: needs output.fields = true (the movie is drawn from the field snapshots)"
    )


def test_collision_clearance_below_one_and_a_half_cells_is_refused():
    """A clearance in metres must stay out of the wall's locking range (about one cell)."""
    text = 'name = "x"\n[domain]\nsize = [1.0, 1.0]\ncells = [10, 10]\n[time]\nend = 0.1\n[collision]\n'
    Case.from_text(text + "clearance = 0.2\n").check_runnable()
    with pytest.raises(CaseError) as error:
        Case.from_text(text + "clearance = 0.1\n").check_runnable()
    assert str(error.value).startswith("case error: collision.clearance = 0.1: at least 1.5 cells (0.15 m")


def test_water_lighter_than_air_and_inviscid_water_are_refused():
    fluids = (
        "fluid = [{{ name = 'air', density = {air}, viscosity = 0.0 }},"
        " {{ name = 'water', density = {water}, viscosity = {mu} }}]\n"
    )
    assert error_of(fluids.format(air=1000.0, water=1.2, mu=1e-3) + MINIMAL) == (
        'case error: fluid.1.density = 1.2: "water" must be at least as dense as "air" (1000 kg/m³):'
        " it is the fluid below"
    )
    assert error_of(fluids.format(air=1.2, water=1000.0, mu=0.0) + MINIMAL) == (
        'case error: fluid.1.viscosity = 0.0: "water" needs a viscosity > 0: the bodies\' penalty viscosity'
        " is a multiple of it"
    )
    assert Case.from_text(fluids.format(air=1.2, water=1.2, mu=1e-3) + MINIMAL).fluid_water.density == 1.2
