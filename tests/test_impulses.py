"""Post-collision velocities (bodies/collision/impulses.py): two-disc impacts against the
closed form, energy, cradles, walls, resting contacts, and the LCP's properties.

Tolerances: the closed forms and the solvers differ only by round-off on O(1) numbers
(a few 1e-16), so 1e-12 leaves four orders of margin and still fails on any error in a
formula; sums of momenta are compared relative to sum(m |V|), the size of their terms.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.collision.impulses import (
    normal_speeds,
    resolve_contacts,
    solve_simultaneous,
    two_disc_gauss,
)
from blockwave.bodies.collision.neighbours import candidate_pairs
from blockwave.bodies.collision.partners import Box
from blockwave.bodies.collision.prediction import (
    Contacts,
    predict_contacts,
    touching_contacts,
)
from blockwave.bodies.rigid import RigidBodies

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
