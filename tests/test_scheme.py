"""The flow-scheme registry: each case's scheme with its settings, what each says about the
time step and the bodies, the simulation built on it."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.flow.explicit_limit import explicit_time_step
from blockwave.flow.lagrangian import AugmentedLagrangianScheme
from blockwave.flow.projection import ProjectionScheme
from blockwave.flow.scheme import SCHEMES, FlowScheme, flow_scheme
from blockwave.flow.state import StepResult
from blockwave.simulation import Simulation


def _scheme(name: str, *overrides: str):
    case = Case.load("dam-break", ["domain.cells=[16,8]", f"solver.scheme={name}", *overrides])
    grid = case.grid()
    return flow_scheme(case.solver, grid, case.boundary_conditions(grid)), case


def test_each_scheme_is_built_with_the_settings_of_its_case():
    al, case = _scheme(
        "augmented-lagrangian",
        "solver.tolerance=1e-9",
        "solver.max_iterations=7",
        "solver.augmentation=1e3",
        "solver.limiter=upwind",
        "solver.linear=superlu",
    )
    assert isinstance(al, AugmentedLagrangianScheme) and isinstance(al, FlowScheme)
    assert (
        al.name,
        al.tolerance,
        al.settings.max_iterations,
        al.settings.augmentation,
        al.settings.limiter,
        al.settings.backend,
    ) == ("augmented-lagrangian", 1e-9, 7, 1e3, "upwind", "superlu")
    projection, _ = _scheme("projection", "solver.tolerance=1e-8", "solver.multigrid_iterations=30")
    assert isinstance(projection, ProjectionScheme) and isinstance(projection, FlowScheme)
    assert (projection.name, projection.tolerance, projection.settings.max_iterations) == ("projection", 1e-8, 30)


@pytest.mark.parametrize("name", sorted(SCHEMES))
def test_the_case_accepts_every_registered_scheme(name):
    scheme, case = _scheme(name)
    assert scheme.name == case.solver.scheme == name


def test_an_unknown_scheme_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="unknown flow scheme 'lbm'; available: .*projection"):
        flow_scheme(SimpleNamespace(scheme="lbm"), None, None)


def test_the_implicit_scheme_has_no_step_bound_and_penalises_its_bodies():
    scheme, _ = _scheme("augmented-lagrangian")
    simulation = Simulation(Case.load("dam-break", ["domain.cells=[16,8]"]), quiet=True)
    assert scheme.time_step_bound(simulation.state, simulation.current_materials, 0.5) == math.inf
    assert scheme.penalises_bodies
    result = StepResult(np.zeros((17, 8)), np.zeros((16, 9)), np.zeros((16, 8)), 1, 0.0, True, 0.0, 0.0, 0.0)
    assert scheme.hold_bodies_rigid(result, [], np.zeros((0, 2)), simulation.current_materials, 0.01) is result


def test_the_projection_bounds_the_step_by_its_predictor_and_does_not_penalise_bodies():
    simulation = Simulation(Case.load("dam-break", ["domain.cells=[16,8]", "solver.scheme=projection"]), quiet=True)
    scheme, state, materials = simulation.scheme, simulation.state, simulation.current_materials
    assert scheme.time_step_bound(state, materials, 0.5) == explicit_time_step(
        simulation.grid, simulation.boundary, state, materials, 0.5
    )
    assert not scheme.penalises_bodies


@pytest.mark.parametrize("name", sorted(SCHEMES))
def test_the_simulation_runs_its_cases_scheme_and_penalises_bodies_as_it_says(name):
    simulation = Simulation(Case.load("disc-water-entry", [f"solver.scheme={name}"]), quiet=True)
    assert simulation.scheme.name == name
    assert simulation.ensemble.penalised == simulation.scheme.penalises_bodies


def test_the_case_offers_exactly_the_registered_schemes_and_known_limiters():
    """The case schema's choices are the registry's: a scheme added to SCHEMES but not to the
    schema (or the other way round) would be unreachable or fail at run time."""
    from typing import get_args

    from blockwave.case import Solver
    from blockwave.flow.convection import LIMITERS

    assert set(get_args(Solver.model_fields["scheme"].annotation)) == set(SCHEMES)
    assert set(get_args(Solver.model_fields["limiter"].annotation)) <= set(LIMITERS)


def test_the_settings_defaults_are_the_case_defaults():
    """One home for the solver's defaults (blockwave.constants): settings built without a
    case equal those of a case that leaves [solver] empty."""
    from blockwave.case import Solver
    from blockwave.flow.lagrangian import ALSettings
    from blockwave.flow.projection import ProjectionSettings

    solver, al, projection = Solver(), ALSettings(), ProjectionSettings()
    assert (al.tolerance, al.max_iterations, al.augmentation, al.backend, al.limiter) == (
        solver.tolerance,
        solver.max_iterations,
        solver.augmentation,
        solver.linear,
        solver.limiter,
    )
    assert (projection.tolerance, projection.max_iterations, projection.limiter) == (
        solver.tolerance,
        solver.multigrid_iterations,
        solver.limiter,
    )
