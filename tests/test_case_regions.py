"""Cell fractions of a water region."""

import math

import numpy as np
import pytest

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
