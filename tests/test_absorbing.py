"""Absorbing zones (blockwave.flow.absorbing): the damping profile, the relaxation of the surface,
the volume they add counted in the balance, and nothing touched outside them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.case.errors import CaseError
from blockwave.flow.absorbing import AbsorbingZones, ramp
from blockwave.grid import LEFT, RIGHT, Grid
from blockwave.simulation import Simulation

TANK = """
name = "step"
[domain]
size = [4.0, 0.75]
cells = [64, 12]
[boundary]
left = "free-slip"
right = "free-slip"
bottom = "free-slip"
top = "open"
[water]
region = "y < 0.5 + 0.1*(x < 1.5)"
[time]
end = 1.0
dt_max = 0.01
[solver]
scheme = "projection"
[output]
fields = false
"""


def test_ramp_rises_from_zero_at_the_inner_edge_to_one_at_the_side():
    """σ/σ_max = ξ²: 0 at the zone's inner edge and beyond, 1 at the side, 1/4 half way."""
    distance = np.array([0.0, 0.5, 1.0, 2.0])
    assert np.array_equal(ramp(distance, 1.0), [1.0, 0.25, 0.0, 0.0])


def test_relaxation_is_exponential_and_its_volume_is_counted():
    """One relaxation of a full column over dt: C − C_still shrinks by e^{−σ dt} exactly, and the
    volume returned is the change of Σ C dx dy to round-off."""
    grid = Grid(nx=8, ny=4, lx=8.0, ly=4.0)
    zones = AbsorbingZones(grid, {RIGHT: 4.0}, level=2.0, damping=3.0)
    water = np.ones((8, 4))
    relaxed, added = zones.relax_water(water, np.ones((8, 4)), 0.1)
    expected = zones.still + (1.0 - zones.still) * np.exp(-zones.sigma_c * 0.1)
    np.testing.assert_allclose(relaxed, expected, rtol=0, atol=1e-15)
    assert added == pytest.approx((relaxed.sum() - water.sum()) * grid.cell_area, abs=1e-13)
    assert np.array_equal(relaxed[:4], water[:4])  # outside the zone: untouched


def test_zone_damps_a_step_of_the_surface_and_the_balance_closes(tmp_path):
    """A step of 0.1 m on 0.5 m of still water with a 1.5 m zone at the right: after 4 s (the
    bore crosses the 4 m tank and the zone about twice) the surface outside the zone is within
    1/4 of the step of its mean, the zone has removed water (added < 0), and the volume balance
    with that removal counted closes to 1e-10 (the advection and the relaxation are each
    conservative to round-off)."""
    case = Case.from_text(TANK, ["time.end=4.0", "absorbing={ right = 1.5, level = 0.5 }"])
    simulation = Simulation(case, out_dir=tmp_path / "zone", quiet=True)
    summary = simulation.run()
    assert summary["status"] == "ok"
    heights = simulation.state.water.sum(axis=1) * simulation.grid.dy
    outside = heights[simulation.grid.xc < 2.5]
    assert np.ptp(outside) < 0.25 * 0.1
    assert summary["water_added_by_absorbing_zones"] < 0.0
    assert abs(summary["water_volume_error"]) <= 1e-10


def test_coefficients_are_exactly_zero_outside_the_zones():
    """Outside a zone the damping and the relaxation rate are exactly 0, so the flow there is
    discretised as without one; a case without zones builds none, and its numbers are the
    same bit for bit (tools/bitwise_states.py)."""
    grid = Grid(nx=40, ny=10, lx=4.0, ly=1.0)
    zones = AbsorbingZones(grid, {LEFT: 0.5, RIGHT: 1.0}, level=0.5, damping=5.0)
    xu, _ = grid.u_points()
    inside_u = (xu < 0.5) | (xu > 3.0)
    assert np.all(zones.sigma_u[~inside_u] == 0.0) and np.all(zones.sigma_u[inside_u & (xu != 0.5)] >= 0.0)
    assert zones.sigma_u[-1, 0] == 5.0 and zones.sigma_u[0, 0] == 5.0
    assert np.all(zones.sigma_c[(grid.xc > 0.5) & (grid.xc < 3.0)] == 0.0)
    assert AbsorbingZones.of(Case.from_text(TANK), grid, 9.81) is None


def test_case_refuses_zones_longer_than_the_domain():
    with pytest.raises(CaseError, match="absorbing.left"):
        Case.from_text(TANK, ["absorbing={ left = 2.0, right = 2.0, level = 0.5 }"])
    with pytest.raises(CaseError, match="absorbing.level"):
        Case.from_text(TANK, ["absorbing={ right = 1.0, level = 1.0 }"])


def test_default_damping_is_twice_root_g_over_h():
    case = Case.from_text(TANK, ["absorbing={ right = 1.0, level = 0.5 }"])
    zones = AbsorbingZones.of(case, case.grid(), 9.81)
    assert zones.damping == pytest.approx(2.0 * math.sqrt(9.81 / 0.5))
    assert set(zones.lengths) == {RIGHT} and LEFT not in zones.lengths
