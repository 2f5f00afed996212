"""Cell fractions of a water region."""

import math

import numpy as np
import pytest

from blockwave.bodies.shapes import Disc, Placement, Polygon
from blockwave.case import Case
from case_texts import with_section


def test_water_fraction_aligned_rectangle_is_exact():
    case = Case.load("dam-break")
    grid = case.grid()
    water = case.water_fraction(grid)
    assert water.shape == (grid.nx, grid.ny) and set(np.unique(water)) <= {0.0, 1.0}
    assert water.sum() * grid.cell_area == pytest.approx(0.05715 * 0.1143, rel=1e-12)


def test_water_fraction_boundary_inside_cells():
    case = Case.from_text(with_section("[water]\nregion = 'x < 0.325 and y <= 0.125'\n"))  # 6.5 cells, 2.5 cells
    water = case.water_fraction(case.grid())
    assert water[6, 0] == 0.5 and water[5, 2] == 0.5 and water[6, 2] == 0.25
    assert water[:6, :2].min() == 1.0 and water[7:].max() == 0.0
    assert water.sum() * case.grid().cell_area == pytest.approx(0.325 * 0.125, rel=1e-12)


def test_water_fraction_of_a_disc_is_close_to_its_area():
    case = Case.from_text(with_section("[water]\nregion = '(x-0.5)**2 + (y-0.25)**2 < 0.15**2'\n"))
    water = case.water_fraction(case.grid())
    assert ((water >= 0) & (water <= 1)).all()
    assert water.sum() * case.grid().cell_area == pytest.approx(math.pi * 0.15**2, rel=2e-3)


def _tank(cells=(40, 30)) -> Case:
    return Case.from_dict(
        {
            "name": "cut-cells",
            "domain": {"size": [0.4, 0.3], "cells": list(cells)},
            "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
            "water": {"region": "y < 0.155"},  # the surface half way up row 15
            "time": {"end": 0.01},
        }
    )


def test_a_square_displaces_the_water_of_its_cut_cells():
    """A square whose sides lie half way across cells, its top above the surface: the cell it
    half fills at the waterline holds the lower half of its free half, 0.25 (the samples are
    exact for edges at multiples of dx/32), and the water is the tank's minus the square's
    submerged area exactly."""
    case = _tank()
    grid = case.grid()
    square = Placement(Polygon.rectangle(0.1, 0.1), (0.205, 0.155))  # x in [0.155, 0.255], y in [0.105, 0.205]
    water = case.water_fraction(grid, [square])
    assert water[15, 15] == 0.25 and water[25, 15] == 0.25  # the waterline cells the square half fills
    assert water[15, 12] == 0.5 and water[20, 10] == 0.5 and water[14, 15] == 0.5 and water[20, 12] == 0.0
    assert water.sum() * grid.cell_area == pytest.approx(0.4 * 0.155 - 0.1 * 0.05, rel=1e-12)


def test_a_floating_disc_displaces_its_submerged_segment():
    """A disc of radius 0.05 m at x = 0.203 m (a cut-cell pattern with no symmetry), centre
    0.02 m below the surface: the water it displaces is the exact submerged segment to 3e-4 of
    it (each of the ~600 sample rows the edge crosses in the cut cells misses at most half a
    sample, (dx/32)²/2; errors of either sign add up to the order of √600 (dx/32)²/2 ≈ 1.2e-6
    m², 2e-4 of the segment), and no cut cell holds more than its share below the surface."""
    case = _tank()
    grid = case.grid()
    r, depth = 0.05, 0.02
    disc = Placement(Disc(r), (0.203, 0.155 - depth))
    water = case.water_fraction(grid, [disc])
    d = r + depth  # the segment's height below the surface
    segment = r**2 * math.acos((r - d) / r) - (r - d) * math.sqrt(2 * r * d - d**2)
    assert 0.4 * 0.155 - water.sum() * grid.cell_area == pytest.approx(segment, rel=3e-4)
    below = case.water_fraction(grid)  # the cells' share below the surface, no solid
    assert (water <= below).all()
    cut = (water > 0.0) & (water < below)
    assert cut.sum() >= 20  # the rim under the surface
