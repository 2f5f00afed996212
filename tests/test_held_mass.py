"""A body's mass on the faces it holds: the same mass in all, stratified on the fluid faces, a
floating disc at rest, a body falling at g."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from blockwave.case import Case
from blockwave.held_mass import half_densities, held_materials
from blockwave.materials import mix
from blockwave.simulation import Simulation

RADIUS, DEPTH, WATER, AIR, G = 0.05, 0.15, 1000.0, 1.2, 9.81


def segment_area(d: float) -> float:
    """The area of the disc's segment below a chord at height ``d`` above its bottom."""
    r = RADIUS
    return r**2 * math.acos((r - d) / r) - (r - d) * math.sqrt(max(2 * r * d - d**2, 0.0))


def archimedes_centre(ratio: float) -> float:
    """The centre height of a disc of density ``ratio`` ρ_w floating in still water DEPTH deep."""
    buoyant = (ratio * WATER - AIR) / (WATER - AIR) * math.pi * RADIUS**2
    return DEPTH + RADIUS - brentq(lambda d: segment_area(d) - buoyant, 0.0, 2 * RADIUS, xtol=1e-14)


def floating_disc(ratio: float, bodies: bool = True, end: float = 0.02) -> Simulation:
    """A disc at its Archimedes draft in a 0.4 m × 0.3 m tank at 10 cells per diameter (open top)."""
    table = {
        "name": "floating-disc",
        "domain": {"size": [0.4, 0.3], "cells": [40, 30]},
        "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
        "water": {"region": f"y < {DEPTH}"},
        "time": {"end": end, "cfl": 0.3, "dt_max": 0.002},
        "solver": {"scheme": "projection"},
        "output": {"every": end, "fields": False},
    }
    if bodies:
        table["body"] = [
            {"shape": "disc", "radius": RADIUS, "center": [0.2, archimedes_centre(ratio)], "density": ratio * WATER}
        ]
    return Simulation(Case.from_dict(table), quiet=True)


def both(simulation: Simulation):
    """The mixed and the held materials of the simulation's present state."""
    arguments = (simulation.grid, simulation.state.water, simulation.air, simulation.water, simulation.solid)
    return mix(*arguments, simulation.walls), held_materials(*arguments, simulation.walls)


def halves_of(water, share, lower, own=False):
    """(ρ_lo, ρ_hi) of one cell; ρ_g given as -1 to tell where it is kept."""
    cell = lambda value: np.full((1, 1), value, dtype=np.float64)  # noqa: E731
    low, high = half_densities(
        cell(water), cell(share), cell(lower), cell(0.0), np.full((1, 1), own), cell(-1.0), AIR, WATER
    )
    return low[0, 0], high[0, 0]


def test_a_cut_cells_water_lies_in_its_lower_half_first():
    """φ = 0.4, the same in both halves (room 0.3 each): water 0.2 fills 2/3 of the lower half's
    room, none of the upper; water 0.45 fills the lower and half the upper."""
    low, high = halves_of(0.2, 0.4, 0.4)
    assert low == pytest.approx((0.2 * WATER + 0.1 * AIR) / 0.3, rel=1e-14) and high == pytest.approx(AIR, rel=1e-14)
    low, high = halves_of(0.45, 0.4, 0.4)
    assert low == pytest.approx(WATER, rel=1e-14) and high == pytest.approx(0.5 * (WATER + AIR), rel=1e-14)


def test_each_half_has_the_room_the_outline_leaves_it():
    """A disc's bottom in the upper half (φ = 0.3: lower half 0.1, upper 0.5; rooms 0.45 and 0.25):
    water 0.5 fills the lower half and a fifth of the upper's room."""
    low, high = halves_of(0.5, 0.3, 0.1)
    assert low == pytest.approx(WATER, rel=1e-14)
    assert high == pytest.approx((0.05 * WATER + 0.2 * AIR) / 0.25, rel=1e-14)


def test_a_full_half_a_sliver_and_a_rigid_cell_keep_the_cells_fluid_density():
    assert halves_of(0.4, 0.5, 1.0)[0] == -1.0  # lower half all body
    assert halves_of(0.5, 4e-17, 4e-17) == (-1.0, -1.0)  # a side on the grid line
    assert halves_of(0.1, 0.4, 0.4, own=True) == (-1.0, -1.0)


def test_without_bodies_the_face_densities_are_the_mixed_ones():
    mixed, held = both(floating_disc(0.5, bodies=False))
    assert np.array_equal(held.rho_u, mixed.rho_u) and np.array_equal(held.rho_v, mixed.rho_v)


@pytest.mark.parametrize("ratio", [0.1, 0.5, 0.9])
def test_the_total_mass_is_that_of_the_mixed_densities(ratio):
    """The mass moves from the cut cells to the held faces, none is made or lost: the sums agree
    to round-off (1e-12 relative, a few hundred faces of terms ~1e3 summed in float64)."""
    mixed, held = both(floating_disc(ratio))
    for moved, before in ((held.rho_u, mixed.rho_u), (held.rho_v, mixed.rho_v)):
        assert abs(moved.sum() - before.sum()) <= 1e-12 * before.sum()
        assert not np.array_equal(moved, before)  # the disc cuts cells


@pytest.mark.parametrize("ratio", [0.1, 0.5])
def test_a_disc_at_its_archimedes_draft_stays_at_rest(ratio):
    """Ten steps from rest: the fluid's largest speed stays below 1e-6 m/s (with the mixed
    densities the cut cells' imbalance, 0.3-0.4 g on the rim faces, drives 1e-2 m/s (s = 0.1) and
    8e-3 m/s (0.5) in these ten steps; what is left here, ~1e-9 m/s, is the body's discrete draft
    against Archimedes' and the solver's tolerance)."""
    simulation = floating_disc(ratio)
    simulation.run()
    speed = max(np.abs(simulation.state.u).max(), np.abs(simulation.state.v).max())
    assert speed < 1e-6


@pytest.mark.slow
def test_a_disc_of_half_the_waters_density_stays_at_rest_over_a_second():
    """500 steps (about 4 s of wall time): the air at the disc's waterline stays below 1e-5 m/s, 1 %
    of the 1 mm/s a floating body must come to rest within (measured 2.5e-7 m/s; the disc at
    2.5e-11 m/s, bound 1e-8). With 1/ρ_f on the coupled projection's fluid faces and a held-face
    conductance of 1e-6 the air grows to 2.4e-3 m/s by 1 s in this tank."""
    simulation = floating_disc(0.5, end=1.0)
    simulation.run()
    speed = max(np.abs(simulation.state.u).max(), np.abs(simulation.state.v).max())
    assert speed < 1e-5
    assert abs(simulation.ensemble.state.V[0, 1]) < 1e-8


@pytest.mark.slow
def test_a_disc_of_half_the_waters_density_does_not_drift_from_noise():
    """500 steps (about 5 s of wall time) from 1e-6 m/s of noise on the x faces: the fluid stays
    below the 1 mm/s a floating body must come to rest within (measured 3.5e-4 m/s, the level the
    noise leaves in a still tank). With the water the disc displaces sideways poured into its rigid
    cells above the waterline, that water's weight rolls the disc, which drifts, and the fluid grows
    with an e-fold of 0.4 s, to 1.8e-3 m/s by 1 s (docs/measurements.md, "Floating at rest")."""
    simulation = floating_disc(0.5, end=1.0)
    noise = 1e-6 * np.random.default_rng(3).standard_normal(simulation.state.u.shape)
    noise[0] = noise[-1] = 0.0  # the walls
    simulation.state.u = simulation.state.u + noise
    simulation.run()
    assert max(np.abs(simulation.state.u).max(), np.abs(simulation.state.v).max()) < 1e-3


@pytest.mark.slow
def test_a_disc_released_above_its_draft_comes_to_rest():
    """A disc of 0.5 ρ_w released 0.1 D above its draft at 10 cells per diameter, the surface on a
    grid line, in a 1 m tank of water 0.3 m deep with 0.5 m absorbing zones at its ends (the tank
    of `blockwave validate floating`), 5 s (about 20 s of wall time): its largest speed over the
    fifth second below 1 mm/s (measured 3.3e-4 m/s, decaying to 4e-6 by 7 s; with the cut cells'
    whole-cell fluid density on their y-faces it heaves on, 2.9e-3 m/s over the fifth second)."""
    draft = brentq(lambda d: segment_area(d) - (0.5 * WATER - AIR) / (WATER - AIR) * math.pi * RADIUS**2, 0.0, 0.1)
    depth, width = 0.3, 2.0
    case = Case.from_dict(
        {
            "name": "released-disc",
            "domain": {"size": [width, 0.6], "cells": [200, 60]},
            "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
            "water": {"region": f"y < {depth}"},
            "time": {"end": 5.0, "cfl": 0.3, "dt_max": 0.002},
            "solver": {"scheme": "projection"},
            "absorbing": {"left": 0.5, "right": 0.5, "level": depth},
            "body": [
                {
                    "shape": "disc",
                    "radius": RADIUS,
                    "center": [width / 2, depth + RADIUS - draft + 0.2 * RADIUS],
                    "density": 0.5 * WATER,
                }
            ],
            "output": {"every": 5.0, "fields": False},
        }
    )
    simulation = Simulation(case, quiet=True)
    speeds = []
    while simulation.state.t < 5.0 * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        if simulation.state.t >= 4.0:
            speeds.append(float(np.hypot(*simulation.ensemble.state.V[0])))
    assert max(speeds) < 1e-3, max(speeds)
