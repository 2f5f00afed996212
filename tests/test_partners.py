"""Collision partners (bodies/collision/partners.py): walls from the boundary kinds, convex obstacles."""

import pytest

from blockwave.bodies.collision.partners import Box, Obstacle
from blockwave.grid import FREE_SLIP, NO_SLIP, OPEN, Boundary, Grid


def test_box_walls_from_boundary_kinds():
    grid = Grid(4, 4, 1.0, 1.0)
    box = Box.from_boundary(grid, Boundary.walls(grid, (NO_SLIP, FREE_SLIP, NO_SLIP, OPEN)))
    assert box.walls == (True, True, True, False)
    assert [wid for wid, _, _ in box.planes()] == [-1, -2, -3]


def test_a_concave_obstacle_is_refused():
    with pytest.raises(ValueError):
        Obstacle([[0, 0], [1, 0], [0.2, 0.2], [0, 1]])  # not convex
