"""Body shapes: area, moments, inside test, signed distance, closest point
(blockwave.bodies.shapes); the strategies of random shapes on random grids, shared with
tests/test_rasterise.py."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from blockwave.bodies.shapes import Disc, Polygon
from blockwave.grid import Grid

ROUND_OFF = 1e-12  # relative to the body size, for distances computed from a few operations
EXAMPLES = settings(max_examples=80, deadline=None)

angles = st.one_of(st.sampled_from([0.0, math.pi / 4, math.pi / 2, math.pi]), st.floats(0.0, 2.0 * math.pi))


# --------------------------------------------------------------------- strategies


def scaled(shape, h):
    """The shape given in units of a cell, at cell size h."""
    if isinstance(shape, Disc):
        return Disc(shape.radius * h)
    return Polygon(shape.vertices * h)


@st.composite
def discs_in_cells(draw):
    return Disc(draw(st.floats(0.05, 40.0)))


@st.composite
def hulls_in_cells(draw):
    size = draw(st.floats(0.3, 30.0))
    points = np.array(draw(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=12)))
    try:
        hull = ConvexHull(points * size)
    except QhullError:
        assume(False)
    assume(hull.volume > 1e-2 * size**2)  # not a sliver
    return Polygon.from_world(hull.points[hull.vertices])[0]  # 2-D hull vertices are CCW


@st.composite
def boxes_in_cells(draw):
    return Polygon.rectangle(draw(st.floats(0.2, 40.0)), draw(st.floats(0.2, 40.0)))


@st.composite
def wedges_in_cells(draw):
    length = draw(st.floats(0.5, 30.0))
    opening = math.radians(draw(st.floats(2.0, 80.0)))
    return Polygon.from_world([[0.0, 0.0], [length, 0.0], [length, length * math.tan(opening)]])[0]


def coordinates(lo, hi, h):
    """Floats in [lo, hi], often exactly on a grid line or a cell centre (where one lies inside)."""
    first, last = math.ceil(lo / h), math.floor(hi / h) - 1
    if last < first:
        return st.floats(lo, hi)
    k = st.integers(first, last)
    return st.one_of(st.floats(lo, hi), k.map(lambda i: i * h), k.map(lambda i: (i + 0.5) * h))


@st.composite
def placed_on_grid(draw, shapes_in_cells):
    """(shape, centre, angle, grid) with the shape inside the domain."""
    dx = draw(st.floats(0.01, 1.0))
    dy = dx * draw(st.floats(0.5, 2.0))
    shape = scaled(draw(shapes_in_cells), min(dx, dy))
    extent = shape.bounding_radius
    nx = math.ceil(2.0 * extent / dx) + draw(st.integers(2, 6))
    ny = math.ceil(2.0 * extent / dy) + draw(st.integers(2, 6))
    grid = Grid(nx, ny, nx * dx, ny * dy)
    centre = (
        draw(coordinates(extent, grid.lx - extent, grid.dx)),
        draw(coordinates(extent, grid.ly - extent, grid.dy)),
    )
    return shape, centre, draw(angles), grid


any_shape = st.one_of(discs_in_cells(), hulls_in_cells(), boxes_in_cells(), wedges_in_cells())


# --------------------------------------------------------------------- geometry


@EXAMPLES
@given(st.floats(1e-3, 1e3))
def test_disc_area_and_inertia(radius):
    disc = Disc(radius)
    assert disc.area == pytest.approx(math.pi * radius**2, rel=1e-15)
    assert disc.polar_moment == pytest.approx(math.pi * radius**4 / 2, rel=1e-15)


@EXAMPLES
@given(st.floats(1e-3, 1e3), st.floats(1e-3, 1e3), st.floats(-10, 10), st.floats(-10, 10))
def test_rectangle_from_world_area_centroid_inertia(a, b, x, y):
    box, centroid = Polygon.from_world([[x, y], [x + a, y], [x + a, y + b], [x, y + b]])
    # Re-centring subtracts coordinates of size |x| + |y| + a + b, so the body-frame vertices
    # carry errors delta ~ eps * size, and area and J relative errors ~ delta (a + b) / (a b);
    # 1e-14 is about 50 eps.
    size = abs(x) + abs(y) + a + b
    rel = 1e-14 * size * (a + b) / (a * b)
    np.testing.assert_allclose(centroid, [x + a / 2, y + b / 2], rtol=0, atol=ROUND_OFF * size)
    assert box.area == pytest.approx(a * b, rel=rel)
    assert box.polar_moment == pytest.approx(a * b * (a * a + b * b) / 12, rel=rel)
    exact = Polygon.rectangle(a, b)
    assert exact.polar_moment == pytest.approx(a * b * (a * a + b * b) / 12, rel=1e-14)


@EXAMPLES
@given(hulls_in_cells().filter(lambda p: len(p.vertices) == 3))
def test_triangle_inertia_matches_side_formula(triangle):
    # Independent formula: J = A (a^2 + b^2 + c^2) / 36 about the centroid.
    sides = np.roll(triangle.vertices, -1, axis=0) - triangle.vertices
    expected = triangle.area * float((sides**2).sum()) / 36
    assert triangle.polar_moment == pytest.approx(expected, rel=1e-12)


@EXAMPLES
@given(placed_on_grid(any_shape), st.floats(-2, 2), st.floats(-2, 2))
def test_closest_point_is_on_the_boundary_at_the_signed_distance(case, s, t):
    shape, centre, angle, _ = case
    size = shape.bounding_radius
    x, y = centre[0] + s * size, centre[1] + t * size
    qx, qy = shape.closest_point(x, y, centre, angle)
    distance = shape.signed_distance(x, y, centre, angle)
    # q is rounded to the world coordinates' precision.
    world_size = size + abs(centre[0]) + abs(centre[1])
    assert abs(shape.signed_distance(qx, qy, centre, angle)) <= ROUND_OFF * world_size
    assert math.hypot(x - qx, y - qy) == pytest.approx(abs(distance), abs=ROUND_OFF * 10 * size)
    if abs(distance) > ROUND_OFF * 10 * size:
        assert bool(shape.contains(x, y, centre, angle)) == (distance < 0)


@EXAMPLES
@given(hulls_in_cells(), st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=8))
def test_the_distance_is_that_of_the_nearest_edge(hull, points):
    """|signed distance| of body-frame points is the least distance to an edge: the endpoint's
    beyond the edge's ends, else |e x (p - a)| / |e| (a formula other than the kernel's)."""
    size = hull.bounding_radius
    p = np.array(points) * size
    a = hull.vertices
    e = np.roll(a, -1, axis=0) - a
    rel = p[:, None, :] - a[None, :, :]
    along = (rel * e).sum(axis=-1) / (e * e).sum(axis=-1)
    across = np.abs(e[:, 0] * rel[..., 1] - e[:, 1] * rel[..., 0]) / np.hypot(e[:, 0], e[:, 1])
    to_start = np.hypot(rel[..., 0], rel[..., 1])
    to_end = np.roll(to_start, -1, axis=1)
    edge_distance = np.where(along < 0.0, to_start, np.where(along > 1.0, to_end, across))
    distance = hull.signed_distance(p[:, 0], p[:, 1], (0.0, 0.0))
    np.testing.assert_allclose(np.abs(distance), edge_distance.min(axis=1), rtol=0, atol=10 * ROUND_OFF * size)


def test_world_vertices_rotate_about_the_centroid():
    box = Polygon.rectangle(2.0, 1.0)
    world = box.world_vertices((3.0, 4.0), math.pi / 2)
    np.testing.assert_allclose(world, [[3.5, 3.0], [3.5, 5.0], [2.5, 5.0], [2.5, 3.0]], atol=1e-15)


def test_invalid_polygons_are_refused():
    with pytest.raises(ValueError, match="convex"):
        Polygon.from_world([[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]])
    with pytest.raises(ValueError, match="distinct"):
        Polygon.from_world([[0, 0], [1, 0], [1, 0], [0, 1]])
    with pytest.raises(ValueError, match="centroid"):
        Polygon([[0, 0], [1, 0], [0, 1]])
    clockwise, _ = Polygon.from_world([[0, 0], [0, 1], [1, 0]])
    assert clockwise.area == pytest.approx(0.5)
