"""Candidate pairs (bodies/collision/neighbours.py): the identification-array and distance
scans against the geometry, walls and obstacles by distance."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.collision.neighbours import (
    find_neighbours,
    neighbours_array,
    neighbours_distance,
    obstacle_neighbours,
    wall_neighbours,
)
from blockwave.bodies.collision.partners import Box, Obstacle
from blockwave.bodies.rasterise import rasterise as rasterise_bodies
from blockwave.bodies.rigid import RigidBodies
from blockwave.bodies.shapes import Disc, Placement
from blockwave.grid import Grid

GRID = Grid(80, 60, 0.8, 0.6)  # dx = dy = 0.01
ZONE = 5
# Rasterised by cell centres, a body holds a cell centre within s = 1.71 dx of any
# boundary point (a dx/sqrt(2) ball tucked into a right-angled corner; sqrt(2) dx on a
# disc). The distance scan (delta = ZONE dx) surely finds gaps <= (ZONE - 1.71) dx and
# never gaps > ZONE dx; the array scan surely finds gaps <= (ZONE - 1.41 - 1.71) dx =
# 1.88 dx and never gaps > sqrt(2) ZONE dx = 7.07 dx. Configurations keep every gap out
# of (NEAR, FAR), where both scans must agree with the geometry.
NEAR, FAR = 1.1 * GRID.dx, 7.1 * GRID.dx


def rasterise(centres, radii, obstacles=()) -> np.ndarray:
    """Identification array by the paper's rule: a cell centre inside a body marks it."""
    placements = [Placement(Disc(r), c) for c, r in zip(centres, radii, strict=True)]
    placements += [Placement(o.shape, o.centre) for o in obstacles]
    return rasterise_bodies(placements, GRID, rule="centre")[1]


OBSTACLE = Obstacle([[0.6, 0.0], [0.8, 0.0], [0.8, 0.15], [0.6, 0.15]])


@st.composite
def neighbour_configurations(draw):
    """Up to 6 discs placed at gaps either <= NEAR or >= FAR from the others and from the
    obstacle; returns centres, radii and the true near pairs."""
    centres, radii = [], []
    for _ in range(draw(st.integers(2, 6))):
        r = draw(st.floats(0.04, 0.08))
        anchor = draw(st.integers(0, len(centres))) if centres else 0
        if centres and anchor < len(centres):
            angle = draw(st.floats(0, 2 * np.pi))
            gap = draw(st.floats(0.0, NEAR))
            c = np.array(centres[anchor]) + (radii[anchor] + r + gap) * np.array([np.cos(angle), np.sin(angle)])
        else:
            c = np.array([draw(st.floats(0.1, 0.7)), draw(st.floats(0.1, 0.5))])
        gaps = [np.hypot(*(c - np.array(o))) - ro - r for o, ro in zip(centres, radii, strict=True)]
        gaps.append(OBSTACLE.signed_distance([c])[0][0] - r)
        margin = r + 2 * GRID.dx
        inside = margin <= c[0] <= GRID.lx - margin and margin <= c[1] <= GRID.ly - margin
        if inside and all(0.0 <= g <= NEAR or g >= FAR for g in gaps):
            centres.append(tuple(c))
            radii.append(r)
    n = len(centres)
    near = {
        (i + 1, j + 1)
        for i in range(n)
        for j in range(i + 1, n)
        if np.hypot(*(np.array(centres[i]) - centres[j])) - radii[i] - radii[j] <= NEAR
    }
    near |= {(i + 1, n + 1) for i in range(n) if OBSTACLE.signed_distance([centres[i]])[0][0] - radii[i] <= NEAR}
    return np.array(centres).reshape(-1, 2), np.array(radii), near


@settings(max_examples=60, deadline=None)
@given(neighbour_configurations())
def test_array_and_distance_scans_find_the_same_pairs(config):
    centres, radii, near = config
    ident = rasterise(centres, radii, [OBSTACLE])
    by_array = {tuple(p) for p in neighbours_array(ident, ZONE).tolist()}
    by_distance = {tuple(p) for p in neighbours_distance(ident, GRID, centres, radii, ZONE * GRID.dx).tolist()}
    assert by_array == by_distance == near


def test_find_neighbours_methods_agree_with_walls_and_obstacles():
    centres = np.array([[0.2, 0.3], [0.2 + 0.12 + 0.005, 0.3], [0.3, 0.065], [0.06, 0.45]])
    bodies = RigidBodies.discs(centres, 0.06, 1000.0)
    box = Box(GRID.lx, GRID.ly)
    ident = rasterise(centres, bodies.radius, [OBSTACLE])
    pairs = {
        method: {tuple(p) for p in find_neighbours(bodies, ident, GRID, box, [OBSTACLE], method, ZONE).tolist()}
        for method in ("array", "distance")
    }
    # 1-2 gap 0.5 dx; disc 3 is 0.5 dx above the floor, disc 4 0 from the left wall;
    # the obstacle is far from all of them
    assert pairs["array"] == pairs["distance"] == {(1, 2), (3, -3), (4, -1)}


def test_fig2_one_cell_zone():
    # Two discs whose cells are one cell apart: found with a one-cell zone, not with none.
    ident = np.zeros((10, 10), dtype=np.int32)
    ident[2:4, 2:4] = 2
    ident[4:6, 4:6] = 1
    assert neighbours_array(ident, 1).tolist() == [[1, 2]]
    assert neighbours_array(ident, 0).tolist() == []


def test_wall_and_obstacle_neighbours_by_distance():
    box = Box(1.0, 1.0, walls=(True, True, True, False))
    centres, radii = np.array([[0.15, 0.5], [0.5, 0.96]]), np.array([0.1, 0.05])
    assert wall_neighbours(centres, radii, box, 0.06).tolist() == [[1, -1]]  # top is open
    triangle = Obstacle([[0.305, 0.2], [0.6, 0.5], [0.305, 0.8]])  # 0.055 right of disc 1
    assert obstacle_neighbours(centres, radii, [triangle], 0.05).tolist() == []
    assert obstacle_neighbours(centres, radii, [triangle], 0.06).tolist() == [[1, 3]]
