"""Contact prediction (bodies/collision/prediction.py): contact times and normals of discs,
walls, polygon edges and corners, fixed discs and polygon outlines; pair restitution.

Tolerances: contact times and normals are O(1) numbers from closed forms, equal to a few
1e-16; 1e-14 and 1e-12 leave two to four orders of margin and still fail on any error in a
formula.
"""

import numpy as np
import pytest

from blockwave.bodies import shapes
from blockwave.bodies.collision.impulses import resolve_contacts
from blockwave.bodies.collision.neighbours import candidate_pairs, obstacle_neighbours
from blockwave.bodies.collision.partners import (
    Box,
    DiscObstacle,
    Obstacle,
    Outlines,
    wall_id,
)
from blockwave.bodies.collision.prediction import (
    contact_gaps,
    contact_time_quadratic,
    predict_contacts,
    touching_contacts,
)
from blockwave.bodies.rigid import RigidBodies
from blockwave.grid import BOTTOM

R = 0.1  # the paper's Fig. 4 radius


def paper_setup(y: float, e: float) -> RigidBodies:
    return RigidBodies.discs([[0.0, 0.0], [0.5, y]], R, 1000.0, [[1.0, 0.0], [0.0, 0.0]], restitution=e)


def test_pair_restitution_is_the_smaller_one_and_walls_default_to_the_bodys():
    bodies = RigidBodies.discs([[R, 0.5], [3 * R, 0.5]], R, 1000.0, restitution=[0.8, 0.3])
    pairs = [[1, 2], [1, -1]]
    for box, expected in ((Box(1.0, 1.0), [0.3, 0.8]), (Box(1.0, 1.0, restitution=0.5), [0.3, 0.5])):
        assert touching_contacts(bodies, pairs, box, gap_tol=1e-12).restitution.tolist() == expected


def test_disc_wall_contact_time_and_normal():
    box = Box(1.0, 1.0)
    bodies = RigidBodies.discs([[0.5, 0.5]], R, 1000.0, [[0.0, -2.0]])
    contacts = predict_contacts(bodies, candidate_pairs(1, box), box)
    assert list(contacts.b) == [-3]
    assert contacts.time[0] == pytest.approx((0.5 - R) / 2.0, rel=1e-14)
    np.testing.assert_allclose(contacts.normal[0], [0.0, -1.0])


def test_overlapping_and_approaching_is_contact_now_separating_is_none():
    bodies = RigidBodies.discs([[0.0, 0.0], [0.19, 0.0]], R, 1000.0, [[1.0, 0.0], [0.0, 0.0]])
    assert predict_contacts(bodies, [[1, 2]]).time.tolist() == [0.0]
    bodies.V[0] = [-1.0, 0.0]
    assert len(predict_contacts(bodies, [[1, 2]])) == 0


def test_horizon_limits_the_report():
    bodies = paper_setup(0.0, 1.0)  # contact at t = 0.3
    assert len(predict_contacts(bodies, [[1, 2]], horizon=0.29)) == 0
    assert len(predict_contacts(bodies, [[1, 2]], horizon=0.31)) == 1


SQUARE = Obstacle([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])


def test_polygon_edge_contact():
    bodies = RigidBodies.discs([[0.5, 1.5]], R, 1000.0, [[2.0, 0.0]])
    contacts = predict_contacts(bodies, [[1, 2]], obstacles=[SQUARE])
    assert contacts.time[0] == pytest.approx((1.0 - R - 0.5) / 2.0, rel=1e-14)
    np.testing.assert_allclose(contacts.normal[0], [1.0, 0.0], atol=1e-15)


def test_polygon_corner_contact_is_the_point_quadratic():
    # Passing below the corner (1, 1) with centre height 1 - R/2: touches it when
    # (x - 1)^2 + (R/2)^2 = R^2, i.e. x = 1 - R sqrt(3)/2, normal (cos 30, sin 30).
    bodies = RigidBodies.discs([[0.0, 1.0 - R / 2]], R, 1000.0, [[1.0, 0.0]])
    contacts = predict_contacts(bodies, [[1, 2]], obstacles=[SQUARE])
    assert contacts.time[0] == pytest.approx(1.0 - R * np.sqrt(3) / 2, rel=1e-14)
    np.testing.assert_allclose(contacts.normal[0], [np.sqrt(3) / 2, 0.5], atol=1e-14)
    t = contact_time_quadratic(np.array([[1.0, 1.0]]) - bodies.X, -bodies.V, bodies.radius)  # r2 = 0
    assert t[0] == pytest.approx(contacts.time[0], rel=1e-14)


def test_polygon_missed_and_signed_distance():
    bodies = RigidBodies.discs([[0.0, 1.0 - 1.01 * R]], R, 1000.0, [[1.0, 0.0]])
    assert len(predict_contacts(bodies, [[1, 2]], obstacles=[SQUARE])) == 0
    d, n = SQUARE.signed_distance([[1.5, 1.4], [2.5, 2.5], [1.5, 0.0]])
    np.testing.assert_allclose(d, [-0.4, np.sqrt(0.5), 1.0], atol=1e-15)
    np.testing.assert_allclose(n, [[0, -1], [np.sqrt(0.5), np.sqrt(0.5)], [0, -1]], atol=1e-15)


def test_disc_obstacle_is_a_disc_at_rest_of_infinite_mass():
    # The paper's set-up with D2 fixed: same contact time and normal as the moving pair
    # (t_c = 0.5 - 2R cos(theta)), and the impulse of an infinite mass: V1+ = V1 - (1 + e)(V1.N) N.
    y, e = 0.12, 0.5
    fixed = DiscObstacle([0.5, y], R)
    bodies = RigidBodies.discs([[0.0, 0.0]], R, 1000.0, [[1.0, 0.0]], restitution=e)
    contacts = predict_contacts(bodies, [[1, 2]], obstacles=[fixed])
    moving = predict_contacts(paper_setup(y, e), [[1, 2]])
    assert contacts.time[0] == pytest.approx(moving.time[0], rel=1e-14)
    np.testing.assert_allclose(contacts.normal[0], moving.normal[0], atol=1e-14)
    V, impacts = resolve_contacts(bodies.mass, bodies.V, contacts)
    N = contacts.normal[0]
    np.testing.assert_allclose(V[0], [1.0, 0.0] - (1 + e) * N[0] * N, atol=1e-14)
    d, n = fixed.signed_distance([[0.5, y + 0.3], [0.5, y]])
    np.testing.assert_allclose(d, [0.3 - R, -R], atol=1e-15)
    np.testing.assert_allclose(n[0], [0.0, 1.0], atol=1e-15)
    assert obstacle_neighbours([[0.5, y + 0.21]], [R], [fixed], 0.02).tolist() == [[1, 2]]


def test_bad_pairs_are_refused():
    bodies = paper_setup(0.0, 1.0)
    with pytest.raises(ValueError):
        predict_contacts(bodies, [[1, 3]])  # no obstacle 3
    with pytest.raises(ValueError):
        predict_contacts(bodies, [[1, -1]], Box(1.0, 1.0, walls=(False, True, True, True)))  # left is open


# ----------------------------------------------------------------------------- polygon outlines


def _polygon_body(world_vertices, velocity):
    shape, centre = shapes.Polygon.from_world(world_vertices)
    bodies = RigidBodies(
        centre[None, :],
        np.array([velocity], dtype=float),
        np.zeros(1),
        np.zeros(1),
        np.array([shape.bounding_radius]),
        np.ones(1),
        np.ones(1),
        np.ones(1),
    )
    return bodies, Outlines([shape])


@pytest.mark.parametrize("angle, reach", [(0.0, 0.1), (np.pi / 4, 0.1 * np.sqrt(2.0))])
def test_a_square_meets_the_floor_by_its_outline(angle, reach):
    """A 0.2 m square falling at 1 m/s with its centre 0.3 m above the floor touches it when its
    lowest point does: after 0.2 s flat, 0.3 - 0.1 sqrt(2) s on a corner (its bounding disc would
    touch after 0.159 s either way). Exact to round-off: linear motion."""
    bodies, outlines = _polygon_body([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]], (0.0, -1.0))
    bodies.X[0] = (0.5, 0.3)
    bodies.angle[0] = angle
    box = Box(1.0, 1.0)
    contacts = predict_contacts(bodies, np.array([[1, wall_id(BOTTOM)]]), box, outlines=outlines)
    assert contacts.time[0] == pytest.approx(0.3 - reach, rel=1e-12)
    np.testing.assert_allclose(contacts.normal[0], (0.0, -1.0), atol=1e-15)


def test_a_wedge_on_a_slope_sees_its_true_gap_and_slides_without_contact():
    """The landslide-wedge geometry: a right-angled wedge with its hypotenuse parallel to a 45-degree
    slope, 0.075 m off it. Its gap is that offset (its bounding disc overlaps the slope by 0.18 m),
    the normal is the slope's inward normal; sliding along the slope at 1.4 m/s it does not meet it
    within 0.5 s, and moving into it at 1 m/s it meets it after 0.075 s. (Near the toe the model
    meets the slope's corner with the wedge's support circle towards it, an approximation: along
    the slope that reports a contact after 1.03 s that the exact outlines would miss by 7.5 cm.)"""
    offset = 0.075 / np.sqrt(2.0)  # along x and y
    wedge = np.array([[0.1, 1.5], [0.6, 1.0], [0.6, 1.5]]) + offset
    slope = Obstacle([[0.0, 0.0], [1.6, 0.0], [0.0, 1.6]])
    inward = np.array([-1.0, -1.0]) / np.sqrt(2.0)
    pair = np.array([[1, 2]])
    for velocity, expected in (((1.0, -1.0), np.inf), (tuple(inward), 0.075)):
        bodies, outlines = _polygon_body(wedge, velocity)
        assert contact_gaps(bodies, pair, None, [slope], outlines)[0] == pytest.approx(0.075, rel=1e-9)
        contacts = predict_contacts(bodies, pair, None, [slope], horizon=0.5, outlines=outlines)
        if np.isinf(expected):
            assert len(contacts) == 0
        else:
            assert contacts.time[0] == pytest.approx(expected, rel=1e-9)
            np.testing.assert_allclose(contacts.normal[0], inward, atol=1e-12)
        touching = touching_contacts(bodies, pair, None, [slope], gap_tol=0.1, outlines=outlines)
        np.testing.assert_allclose(touching.normal[0], inward, atol=1e-12)
