"""The shipped landslide cases: a short landslide-discs run keeps water and keeps bodies apart."""

from __future__ import annotations

import math

import pytest

from blockwave.case import Case
from blockwave.simulation import Simulation
from blockwave.validation.landslide import acceptance


def test_landslide_discs_short_run_conserves_water_and_keeps_bodies_apart(tmp_path):
    """The shipped case (120 × 60 cells) to t = 0.32 s: the pile slides from resting contact
    and its front disc enters the water (a frictionless slide brings its lowest point to the
    still level 0.25 m at t = 0.26 s).
    Water volume: the VOF conserves it to round-off (measured 1.5e-12 at 0.5 s); bound 1e-8
    (the issue's). Bodies: no two discs overlap by more than a cell and none reaches more
    than a cell into the slope or crosses it (the contacts keep 4.75 and 2.75 cells)."""
    case = Case.load("landslide-discs", ["time.end=0.32", "output.fields=false", "output.movie=false"])
    summary = Simulation(case, out_dir=tmp_path, quiet=True).run()
    assert summary["status"] == "ok"
    measured = acceptance(tmp_path)
    assert abs(measured["water_volume_error"]) <= 1e-8
    assert measured["overlap_cells"] <= 1.0
    assert measured["obstacle_penetration_cells"] <= 1.0 and not measured["crossed_obstacle"]
    assert measured["energy"]["bodies_reaching_water"] >= 1
    assert math.isfinite(measured["energy"]["energy_transfer_ratio"])


@pytest.mark.parametrize("name", ["landslide-discs", "landslide-wedge"])
def test_landslide_cases_load(name):
    """Both cases validate, have water, obstacles, bodies and gauges."""
    case = Case.load(name)
    assert case.water is not None and case.obstacle and case.body and case.output.gauges
