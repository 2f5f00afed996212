"""The landslide cases: the short tank's pile keeps water and bodies apart; the shipped flumes
have the layout the wave measurements need and run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.output.runup import shoreline
from blockwave.simulation import Simulation
from blockwave.validation.landslide import acceptance

TANK = Path(__file__).parent / "data" / "landslide-discs-tank.toml"
FLUMES = ["landslide-discs", "landslide-wedge"]


@pytest.mark.slow
def test_landslide_discs_short_run_conserves_water_and_keeps_bodies_apart(tmp_path):
    """The 12-disc pile in its short tank (120 × 60 cells) to t = 0.32 s: the pile slides from
    resting contact and its front disc enters the water (a frictionless slide brings its lowest
    point to the still level 0.25 m at t = 0.26 s). The tank is a fixed copy in tests/data: its
    pile of 12 discs stacked in resting contact is what this test checks, and the shipped
    landslide-discs is a flume of a few larger discs.
    Water volume: the VOF conserves it to round-off (measured 1.5e-12 at 0.5 s); bound 1e-8
    (the issue's). Bodies: no two discs overlap by more than a cell and none reaches more
    than a cell into the slope or crosses it (the contacts keep 4.75 and 2.75 cells)."""
    case = Case.load(TANK, ["time.end=0.32", "output.fields=false", "output.movie=false"])
    summary = Simulation(case, out_dir=tmp_path, quiet=True).run()
    assert summary["status"] == "ok"
    measured = acceptance(tmp_path)
    assert abs(measured["water_volume_error"]) <= 1e-8
    assert measured["overlap_cells"] <= 1.0
    assert measured["obstacle_penetration_cells"] <= 1.0 and not measured["crossed_obstacle"]
    assert measured["energy"]["bodies_reaching_water"] >= 1
    assert math.isfinite(measured["energy"]["energy_transfer_ratio"])


@pytest.mark.parametrize("name", FLUMES)
def test_landslide_cases_load(name):
    """Both cases validate, have water, obstacles, bodies and gauges."""
    case = Case.load(name)
    assert case.water is not None and case.obstacle and case.body and case.output.gauges


@pytest.mark.parametrize("name", FLUMES)
def test_flumes_reach_15_depths_past_the_shoreline_with_gauges_at_2_5_10_depths(name):
    """The flume layout: the domain reaches at least 15 still-water depths h beyond the
    shoreline (where the slope meets the still water, from the rasterised slope), the gauges
    stand 2, 5 and 10 h from it (to a quarter cell: the positions are written to 4 digits), and
    the absorbing zone at the far end starts beyond the last gauge, relaxing to the still level."""
    case = Case.load(name)
    simulation = Simulation(case, quiet=True)
    depth = case.absorbing.level
    shore = shoreline(simulation.grid, simulation.solid.obstacle, depth)
    assert case.domain.size[0] - shore >= 15 * depth
    distances = (np.asarray(case.output.gauges) - shore) / depth
    assert np.allclose(distances, [2, 5, 10], atol=0.25 * simulation.grid.dx / depth)
    assert case.domain.size[0] - case.absorbing.right > case.output.gauges[-1]
    assert case.absorbing.left == 0.0 and case.water.region == f"y < {depth:g}"


def test_the_demo_resolves_its_discs_by_six_cells_per_radius_with_the_projection():
    case = Case.load("landslide-discs")
    grid = case.grid()
    assert min(body.radius for body in case.body) / max(grid.dx, grid.dy) >= 6.0
    assert case.solver.scheme == "projection"


@pytest.mark.parametrize("name", FLUMES)
def test_flumes_run_a_few_steps(name):
    """Five steps at the shipped resolution: finite, water kept to round-off (bound 1e-10 of the
    initial volume: the zone's relaxation is counted)."""
    simulation = Simulation(Case.load(name), quiet=True)
    volume = simulation.state.water.sum()
    for _ in range(5):
        simulation.advance(simulation.next_dt())
    assert np.isfinite(simulation.state.u).all() and np.isfinite(simulation.ensemble.state.V).all()
    added = simulation.water_absorbed / simulation.grid.cell_area
    assert abs(simulation.state.water.sum() - volume - added) <= 1e-10 * volume
