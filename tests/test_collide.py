"""Collision model: neighbours, contact prediction, post-collision velocities.

Tolerances: the closed forms and the solvers differ only by round-off on O(1) numbers
(a few 1e-16), so 1e-12 leaves four orders of margin and still fails on any error in a
formula; sums of momenta are compared relative to sum(m |V|), the size of their terms.
"""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.collide import (
    Box,
    Contacts,
    DiscObstacle,
    Obstacle,
    Outlines,
    candidate_pairs,
    contact_gaps,
    contact_time_quadratic,
    find_neighbours,
    neighbours_array,
    neighbours_distance,
    normal_speeds,
    obstacle_neighbours,
    predict_contacts,
    resolve_contacts,
    solve_simultaneous,
    touching_contacts,
    two_disc_gauss,
    wall_id,
    wall_neighbours,
)
from blockwave.bodies import shapes
from blockwave.bodies.rasterise import rasterise as rasterise_bodies
from blockwave.bodies.rigid import RigidBodies
from blockwave.bodies.shapes import Disc, Placement
from blockwave.grid import BOTTOM, FREE_SLIP, NO_SLIP, OPEN, Boundary, Grid

R = 0.1  # the paper's Fig. 4 radius


def reference_two_disc(y: float, e: float) -> tuple[np.ndarray, np.ndarray]:
    """reference/two-disc-collision.md, equal masses: V2+ = k (cos, sin), V1+ = (1 - k cos, -k sin)."""
    sin = y / (2 * R)
    cos = np.sqrt(1.0 - sin**2)
    k = (1 + e) / 2 * cos
    return np.array([1 - k * cos, -k * sin]), np.array([k * cos, k * sin])


def paper_setup(y: float, e: float) -> RigidBodies:
    return RigidBodies.discs([[0.0, 0.0], [0.5, y]], R, 1000.0, [[1.0, 0.0], [0.0, 0.0]], restitution=e)


def single(a, b, normal, e) -> Contacts:
    return Contacts(np.array([a]), np.array([b]), np.zeros(1), np.array([normal], dtype=float), np.array([e]))


# ----------------------------------------------------------------------------- Fig. 5 sweep


@pytest.mark.parametrize("e", [1.0, 0.5])
@pytest.mark.parametrize("y", np.linspace(0.0, 2 * R, 21)[:-1])
def test_fig5_sweep_against_closed_form(y, e):
    bodies = paper_setup(y, e)
    contacts = predict_contacts(bodies, [[1, 2]])
    theta = np.arcsin(y / (2 * R))
    assert len(contacts) == 1
    assert contacts.time[0] == pytest.approx(0.5 - 2 * R * np.cos(theta), abs=1e-12)
    np.testing.assert_allclose(contacts.normal[0], [np.cos(theta), np.sin(theta)], atol=1e-12)
    V1, V2 = reference_two_disc(y, e)
    g1, g2 = two_disc_gauss(bodies.mass[0], bodies.mass[1], bodies.V[0], bodies.V[1], contacts.normal[0], e)
    seq, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
    sim, lam = solve_simultaneous(bodies.mass, bodies.V, contacts)
    for got in ((g1, g2), seq, sim):
        np.testing.assert_allclose(got[0], V1, atol=1e-12)
        np.testing.assert_allclose(got[1], V2, atol=1e-12)
    assert lam[0] >= 0


def test_fig5_grazing_and_beyond_change_nothing():
    # y = 2R grazes (round-off decides whether the quadratic touches): any contact found
    # has zero normal approach, so velocities stay; y > 2R: no contact at all.
    grazing = paper_setup(2 * R, 1.0)
    contacts = predict_contacts(grazing, [[1, 2]])
    V, impacts = resolve_contacts(grazing.mass, grazing.V, contacts)
    np.testing.assert_allclose(V, grazing.V, atol=1e-12)
    assert impacts == []
    assert len(predict_contacts(paper_setup(2 * R + 1e-6, 1.0), [[1, 2]])) == 0


# ----------------------------------------------------------------------------- energy


@pytest.mark.parametrize("e", [0.0, 0.3, 0.5, 0.9, 1.0])
def test_energy_factor_head_on_and_oblique(e):
    for y in (0.0, 0.12):  # head-on, oblique (sin theta = 0.6)
        bodies = paper_setup(y, e)
        contacts = predict_contacts(bodies, [[1, 2]])
        E0 = bodies.kinetic_energy()
        bodies.V, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
        cos = np.sqrt(1 - (y / (2 * R)) ** 2)
        # equal masses, D2 at rest: E+/E- = 1 - (1 - e^2) cos^2(theta) / 2
        assert bodies.kinetic_energy() / E0 == pytest.approx(1 - (1 - e * e) * cos**2 / 2, abs=1e-12)


def test_energy_loss_unequal_masses():
    # Delta E = (1 - e^2) mu v_n^2 / 2 with mu = m1 m2 / (m1 + m2)
    bodies = RigidBodies.discs(
        [[0, 0], [0.25, 0.1]], [0.1, 0.2], [3000.0, 500.0], [[2.0, 0.5], [-1.0, 0.3]], restitution=0.6
    )
    n = np.array([0.25, 0.1]) / np.hypot(0.25, 0.1)
    contacts = single(1, 2, n, 0.6)
    vn = (bodies.V[1] - bodies.V[0]) @ n
    mu = np.prod(bodies.mass) / np.sum(bodies.mass)
    E0 = bodies.kinetic_energy()
    bodies.V, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
    assert E0 - bodies.kinetic_energy() == pytest.approx(0.5 * (1 - 0.36) * mu * vn**2, rel=1e-12)


# ----------------------------------------------------------------------------- chains


def chain(velocities) -> tuple[RigidBodies, Contacts]:
    k = len(velocities)
    bodies = RigidBodies.discs([[2 * R * i, 0.0] for i in range(k)], R, 1000.0, [[v, 0.0] for v in velocities])
    along_x = np.tile([1.0, 0.0], (k - 1, 1))
    contacts = Contacts(np.arange(1, k), np.arange(2, k + 1), np.zeros(k - 1), along_x, np.ones(k - 1))
    return bodies, contacts


def test_three_disc_cradle_textbook():
    bodies, contacts = chain([1.0, 0.0, 0.0])
    V, impacts = resolve_contacts(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(V, [[0, 0], [0, 0], [1, 0]], atol=1e-12)
    assert [i.contact for i in impacts] == [0, 1]


def test_five_disc_cradle_two_in_two_out():
    bodies, contacts = chain([1.0, 1.0, 0.0, 0.0, 0.0])
    V, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(V[:, 0], [0, 0, 0, 1, 1], atol=1e-12)


def test_simultaneous_solve_of_cradle_is_not_textbook():
    # The eq. (20) LCP applied at once: (-1/3, 2/3, 2/3), momentum and (here) energy kept.
    bodies, contacts = chain([1.0, 0.0, 0.0])
    V, lam = solve_simultaneous(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(V[:, 0], [-1 / 3, 2 / 3, 2 / 3], atol=1e-12)
    assert np.all(lam > 0)


def test_disc_into_corner_bounces_off_both_walls():
    box = Box(1.0, 1.0)
    bodies = RigidBodies.discs([[R, R]], R, 1000.0, [[-1.0, -2.0]], restitution=0.5)
    contacts = touching_contacts(bodies, candidate_pairs(1, box), box)
    V, impacts = resolve_contacts(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(V, [[0.5, 1.0]], atol=1e-12)  # each normal component times -e
    assert sorted(contacts.b[i.contact] for i in impacts) == [-3, -1]


def test_slow_contact_is_resting_and_stops():
    # Closing at 0.01 < rest_speed: e = 0, not the body's 0.5; tangential motion stays.
    bodies = RigidBodies.discs([[0.5, R]], R, 1000.0, [[0.3, -0.01]], restitution=0.5)
    V, impacts = resolve_contacts(bodies.mass, bodies.V, single(1, -3, [0.0, -1.0], 0.5), rest_speed=0.02)
    assert impacts == []
    np.testing.assert_allclose(V, [[0.3, 0.0]], atol=1e-15)


def test_pair_restitution_is_the_smaller_one_and_walls_default_to_the_bodys():
    bodies = RigidBodies.discs([[R, 0.5], [3 * R, 0.5]], R, 1000.0, restitution=[0.8, 0.3])
    pairs = [[1, 2], [1, -1]]
    for box, expected in ((Box(1.0, 1.0), [0.3, 0.8]), (Box(1.0, 1.0, restitution=0.5), [0.3, 0.5])):
        assert touching_contacts(bodies, pairs, box, gap_tol=1e-12).restitution.tolist() == expected


def test_box_walls_from_boundary_kinds():
    grid = Grid(4, 4, 1.0, 1.0)
    box = Box.from_boundary(grid, Boundary.walls(grid, (NO_SLIP, FREE_SLIP, NO_SLIP, OPEN)))
    assert box.walls == (True, True, True, False)
    assert [wid for wid, _, _ in box.planes()] == [-1, -2, -3]


# ----------------------------------------------------------------------------- properties


@st.composite
def touching_clusters(draw, restitution=None, floor=False):
    """2-6 discs, each placed touching an earlier one at a random angle (or far away if
    that would overlap), random radii, masses, velocities, restitutions; optionally the
    whole cluster lowered onto a floor."""
    n = draw(st.integers(2, 6))
    floats = lambda lo, hi: st.floats(lo, hi, allow_nan=False)  # noqa: E731
    radii = np.array(draw(st.lists(floats(0.5, 2.0), min_size=n, max_size=n)))
    density = np.array(draw(st.lists(floats(0.1, 10.0), min_size=n, max_size=n)))
    V = np.array(draw(st.lists(st.tuples(floats(-1, 1), floats(-1, 1)), min_size=n, max_size=n)))
    e = restitution if restitution is not None else np.array(draw(st.lists(floats(0, 1), min_size=n, max_size=n)))
    X = np.zeros((n, 2))
    for k in range(1, n):
        parent = draw(st.integers(0, k - 1))
        angle = draw(floats(0, 2 * np.pi))
        X[k] = X[parent] + (radii[parent] + radii[k]) * np.array([np.cos(angle), np.sin(angle)])
        if np.any(np.hypot(*(X[:k] - X[k]).T) - radii[:k] - radii[k] < -1e-9):
            X[k] = [100.0 * k, 100.0]
    box = None
    if floor:
        X[:, 1] -= np.min(X[:, 1] - radii)
        box = Box(1e4, 1e4, walls=(False, False, True, False))
    bodies = RigidBodies.discs(X + 1000.0 * (not floor), radii, density, V, restitution=e)
    contacts = touching_contacts(bodies, candidate_pairs(n, box), box, gap_tol=1e-9)
    return bodies, contacts


def scale_of(bodies: RigidBodies) -> float:
    return float(np.sum(bodies.mass * np.hypot(*bodies.V.T)))


@settings(max_examples=150, deadline=None)
@given(touching_clusters())
def test_sequential_conserves_momentum_and_leaves_nothing_approaching(case):
    bodies, contacts = case
    P0, E0 = bodies.momentum(), bodies.kinetic_energy()
    V, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(bodies.mass @ V, P0, rtol=0, atol=1e-12 * scale_of(bodies))
    assert 0.5 * np.sum(bodies.mass * np.sum(V**2, axis=1)) <= E0 * (1 + 1e-12)
    if len(contacts):
        # the resting contacts' simultaneous solve leaves the round-off of a k x k system
        # amplified by its conditioning: clusters whose normals are nearly dependent reach
        # 1.04e-12 of max|V| (found by hypothesis on a clean clone), so 1e-11 here, still eight
        # orders below the slowest approach the model acts on (1e-3 of the speed scale)
        assert normal_speeds(V, contacts).min() >= -1e-11 * np.abs(bodies.V).max()


@settings(max_examples=150, deadline=None)
@given(touching_clusters(restitution=1.0, floor=True))
def test_sequential_elastic_keeps_energy_with_a_floor(case):
    bodies, contacts = case
    P0, E0 = bodies.momentum(), bodies.kinetic_energy()
    V, _ = resolve_contacts(bodies.mass, bodies.V, contacts)
    E = 0.5 * np.sum(bodies.mass * np.sum(V**2, axis=1))
    assert E == pytest.approx(E0, rel=1e-12)
    # the floor only pushes vertically: horizontal momentum is kept
    assert bodies.mass @ V[:, 0] == pytest.approx(P0[0], abs=1e-12 * scale_of(bodies))


@settings(max_examples=150, deadline=None)
@given(touching_clusters())
def test_simultaneous_lcp_solution(case):
    bodies, contacts = case
    V, lam = solve_simultaneous(bodies.mass, bodies.V, contacts)
    np.testing.assert_allclose(bodies.mass @ V, bodies.momentum(), rtol=0, atol=1e-12 * scale_of(bodies))
    vn0 = normal_speeds(bodies.V, contacts)
    w = normal_speeds(V, contacts) - np.maximum(-contacts.restitution * vn0, 0.0)
    tol_v = 1e-10 * max(np.abs(bodies.V).max(), 1e-300)
    assert np.all(lam >= -tol_v * bodies.mass.max())  # impulses only push
    assert np.all(w >= -tol_v)  # restitution law or separation met everywhere
    assert np.all(np.abs(lam * w) <= tol_v * bodies.mass.max() * np.abs(bodies.V).max() + 1e-300)


# ----------------------------------------------------------------------------- prediction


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


def test_bad_pairs_and_shapes_are_refused():
    bodies = paper_setup(0.0, 1.0)
    with pytest.raises(ValueError):
        predict_contacts(bodies, [[1, 3]])  # no obstacle 3
    with pytest.raises(ValueError):
        predict_contacts(bodies, [[1, -1]], Box(1.0, 1.0, walls=(False, True, True, True)))  # left is open
    with pytest.raises(ValueError):
        Obstacle([[0, 0], [1, 0], [0.2, 0.2], [0, 1]])  # not convex


# ----------------------------------------------------------------------------- neighbours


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
    placements = [Placement(Disc(r), c) for c, r in zip(centres, radii)]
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
        gaps = [np.hypot(*(c - np.array(o))) - ro - r for o, ro in zip(centres, radii)]
        gaps.append(OBSTACLE.signed_distance([c])[0][0] - r)
        margin = r + 2 * GRID.dx
        inside = margin <= c[0] <= GRID.lx - margin and margin <= c[1] <= GRID.ly - margin
        if inside and all(0.0 <= g <= NEAR or g >= FAR for g in gaps):
            centres.append(tuple(c))
            radii.append(r)
    n = len(centres)
    near = {(i + 1, j + 1) for i in range(n) for j in range(i + 1, n)
            if np.hypot(*(np.array(centres[i]) - centres[j])) - radii[i] - radii[j] <= NEAR}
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


# ----------------------------------------------------------------------------- polygon outlines


def _polygon_body(world_vertices, velocity):
    shape, centre = shapes.Polygon.from_world(world_vertices)
    bodies = RigidBodies(centre[None, :], np.array([velocity], dtype=float), np.zeros(1), np.zeros(1),
                         np.array([shape.bounding_radius]), np.ones(1), np.ones(1), np.ones(1))
    return bodies, Outlines([shape])


@pytest.mark.parametrize("angle, reach", [(0.0, 0.1), (np.pi / 4, 0.1 * np.sqrt(2.0))])
def test_a_square_meets_the_floor_by_its_outline(angle, reach):
    """A 0.2 m square falling at 1 m/s with its centre 0.3 m above the floor touches it when its
    lowest point does: after 0.2 s flat, 0.3 - 0.1 sqrt(2) s on a corner (its bounding disc, the
    former model, touched after 0.159 s either way). Exact to round-off: linear motion."""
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
