"""Impulses with torque and Coulomb friction (bodies/collision/friction.py): oblique impacts of a
disc on a wall against rigid Coulomb theory, box-box impacts' momenta, energy never created.

Tolerances: one impact is a few dozen floating-point operations on O(1) numbers, and the
Gauss-Seidel sweeps stop at 1e-12 of the impulse scale, so the closed forms hold to 1e-10
(two orders above the sweeps' tolerance, far below any modelling difference); momenta are
sums of impulses applied in equal and opposite pairs, so they are kept to round-off (1e-12
of sum(m |V|) and of the angular momentum's terms).
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.collision import friction
from blockwave.bodies.collision.friction import point_speeds, resolve_point_contacts
from blockwave.bodies.collision.outline import SolidTable, outline_contacts
from blockwave.bodies.collision.partners import Box
from blockwave.bodies.rigid import RigidBodies
from blockwave.bodies.rigidsim import simulate
from blockwave.bodies.shapes import Disc, Polygon

R = 0.1
FLOOR = Box(10.0, 10.0, walls=(False, False, True, False))


def rigid_coulomb_disc(v_t: float, v_n: float, mu: float, e: float) -> tuple[float, float]:
    """Tangential velocity and rim speed ω'R of a spinless disc after hitting a wall at (v_t, v_n)
    (v_n > 0 towards the wall): sliding throughout while v_t > 3 mu (1 + e) v_n (I = m R^2 / 2 gives
    K_tt = 3 / m), else rolling contact, v_t' = ω'R = 2/3 v_t."""
    if v_t > 3.0 * mu * (1.0 + e) * v_n:
        return v_t - mu * (1.0 + e) * v_n, 2.0 * mu * (1.0 + e) * v_n
    return 2.0 / 3.0 * v_t, 2.0 / 3.0 * v_t


@pytest.mark.parametrize("mu", [0.1, 0.5])
@pytest.mark.parametrize("incidence", np.radians([10, 20, 30, 40, 50, 60, 70, 80]))
def test_oblique_impact_of_a_spinless_disc_on_a_wall_follows_rigid_coulomb_theory(incidence, mu):
    e, speed = 0.8, 1.0
    v_t, v_n = speed * np.sin(incidence), speed * np.cos(incidence)
    bodies = RigidBodies.discs([[1.0, R]], R, 2600.0, [[v_t, -v_n]], restitution=e)
    table = SolidTable.build([Disc(R)])
    contacts = outline_contacts(bodies, table, [[1, -3]], FLOOR, friction=[[mu, mu]], gap_tol=1e-12)
    V, omega, impacts = resolve_point_contacts(bodies.mass, bodies.inertia, bodies.V, bodies.omega, contacts)
    expected_vt, expected_rim = rigid_coulomb_disc(v_t, v_n, mu, e)
    assert len(impacts) == 1
    assert V[0, 0] == pytest.approx(expected_vt, abs=1e-10)
    assert V[0, 1] == pytest.approx(e * v_n, abs=1e-10)  # Newton's restitution
    assert -omega[0] * R == pytest.approx(expected_rim, abs=1e-10)  # clockwise spin for +x motion


def test_frictionless_discs_keep_the_paper_numbers_bit_for_bit():
    from blockwave.bodies.collision.impulses import resolve_contacts
    from blockwave.bodies.collision.prediction import touching_contacts

    velocities = [[1.0, 0.2], [-0.3, 0.0]]
    bodies = RigidBodies.discs([[0.0, 0.0], [0.19, 0.06]], R, [1000.0, 3000.0], velocities, restitution=0.7)
    bodies.X[1] = bodies.X[0] + 2 * R * np.array([np.cos(0.3), np.sin(0.3)])
    pairs = [[1, 2]]
    old, _ = resolve_contacts(bodies.mass, bodies.V, touching_contacts(bodies, pairs, gap_tol=1e-12))
    contacts = outline_contacts(bodies, SolidTable.build([Disc(R), Disc(R)]), pairs, gap_tol=1e-12)
    V, omega, _ = resolve_point_contacts(bodies.mass, bodies.inertia, bodies.V, bodies.omega, contacts)
    assert np.array_equal(V, old)
    assert np.array_equal(omega, bodies.omega)


def angular_momentum(bodies: RigidBodies, V, omega) -> float:
    """About the origin: sum I ω + m X x V."""
    return float(np.sum(bodies.inertia * omega + bodies.mass * (bodies.X[:, 0] * V[:, 1] - bodies.X[:, 1] * V[:, 0])))


BOX = Polygon.rectangle(0.2, 0.1)


@pytest.mark.parametrize(
    "angle_b, offset",
    [(0.0, 0.03), (np.pi / 5, 0.0), (np.pi / 4, 0.04)],
    ids=["edge-on", "corner-first", "corner-off-centre"],
)
@pytest.mark.parametrize("mu, e", [(0.0, 1.0), (0.4, 0.5), (1.0, 0.0)])
def test_box_box_impacts_keep_linear_and_angular_momentum_and_lose_energy(angle_b, offset, mu, e):
    a = RigidBodies.from_shapes([BOX, BOX], [[0.0, 0.0], [0.5, offset]], [2600.0, 1500.0], angles=[0.0, angle_b])
    a.V[:] = [[3.0, 0.4], [-1.0, 0.0]]
    a.omega[:] = [0.5, -2.0]
    a.restitution[:] = e
    traj, log = simulate(a, gravity=(0.0, 0.0), t_end=0.2, dt=1e-3, shapes=[BOX, BOX], friction=mu)
    assert len(log) >= 1
    P = np.einsum("n,tnd->td", a.mass, traj.V)
    np.testing.assert_allclose(P, np.broadcast_to(a.momentum(), P.shape), rtol=0, atol=1e-12 * np.sum(a.mass * 3.0))
    L = [
        angular_momentum(RigidBodies(x, v, th, w, a.radius, a.mass, a.inertia, a.restitution), v, w)
        for x, v, th, w in zip(traj.X, traj.V, traj.angle, traj.omega, strict=True)
    ]
    scale = np.sum(a.inertia * np.abs(a.omega)) + np.sum(a.mass * 3.0 * 0.5)
    np.testing.assert_allclose(L, L[0], rtol=0, atol=1e-12 * scale)
    energy = 0.5 * (np.einsum("n,tnd->t", a.mass, traj.V**2) + np.einsum("n,tn->t", a.inertia, traj.omega**2))
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    if e == 1.0 and mu == 0.0:
        assert energy[-1] == pytest.approx(energy[0], rel=1e-12)


@st.composite
def polygon(draw):
    """A random convex polygon: 3-7 corners at random angles on an ellipse, about its centroid."""
    k = draw(st.integers(3, 7))
    angles = np.sort(np.array(draw(st.lists(st.floats(0, 2 * np.pi), min_size=k, max_size=k, unique=True))))
    if np.min(np.diff(np.concatenate((angles, [angles[0] + 2 * np.pi])))) < 0.3:
        angles = np.linspace(0, 2 * np.pi, k, endpoint=False) + angles[0]
    a, b = draw(st.floats(0.05, 0.2)), draw(st.floats(0.05, 0.2))
    shape, _ = Polygon.from_world(np.column_stack((a * np.cos(angles), b * np.sin(angles))))
    return shape


@settings(max_examples=25, deadline=None)
@given(
    shapes=st.tuples(polygon(), st.one_of(polygon(), st.floats(0.05, 0.15).map(Disc))),
    angles=st.tuples(st.floats(0, 2 * np.pi), st.floats(0, 2 * np.pi)),
    aim=st.floats(-0.15, 0.15),
    spins=st.tuples(st.floats(-10, 10), st.floats(-10, 10)),
    density=st.tuples(st.floats(500, 5000), st.floats(500, 5000)),
    mu=st.floats(0, 2),
    e=st.floats(0, 1),
)
def test_kinetic_energy_never_grows_in_random_impacts(shapes, angles, aim, spins, density, mu, e):
    bodies = RigidBodies.from_shapes(
        list(shapes), [[0.0, 0.0], [0.6, aim]], list(density), angles=list(angles), spins=list(spins), restitution=e
    )
    bodies.V[:] = [[2.0, 0.0], [-2.0, 0.0]]
    traj, _ = simulate(bodies, gravity=(0.0, 0.0), t_end=0.3, dt=2e-3, shapes=list(shapes), friction=mu)
    energy = 0.5 * (np.einsum("n,tnd->t", bodies.mass, traj.V**2) + np.einsum("n,tn->t", bodies.inertia, traj.omega**2))
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    P = np.einsum("n,tnd->td", bodies.mass, traj.V)
    scale = np.sum(bodies.mass * 2.0)
    np.testing.assert_allclose(P, np.broadcast_to(bodies.momentum(), P.shape), rtol=0, atol=1e-12 * scale)


def test_resting_points_leave_nothing_approaching_and_stay_in_the_cone():
    table = SolidTable.build([BOX])
    bodies = RigidBodies.from_shapes([BOX], [[1.0, 0.05]], 2600.0, angles=[0.0])
    bodies.V[:] = [[0.3, -0.01]]
    contacts = outline_contacts(bodies, table, [[1, -3]], FLOOR, friction=[[0.5, 0.4]], gap_tol=1e-12)
    V, omega, impacts = resolve_point_contacts(bodies.mass, bodies.inertia, bodies.V, bodies.omega, contacts, 0.02)
    vn, _ = point_speeds(V, omega, contacts)
    assert impacts == []
    assert np.abs(vn).max() <= 1e-12
    # sliding: the kinetic impulse mu_k m v_n slows it, no spin is made by a centred face
    assert V[0, 0] == pytest.approx(0.3 - 0.4 * 0.01, abs=1e-12)
    assert omega[0] == pytest.approx(0.0, abs=1e-10)


def test_an_overlap_is_pushed_out_at_the_separating_speed_asked():
    """A sliding box 1 mm into the floor, asked to separate at 0.2 m/s: both corners leave at
    exactly that speed, and the kinetic friction of the larger normal impulse, mu_k m (0.2 + 0.01),
    slows it. A frictionless disc 1 mm into the floor likewise, through the exact LCP."""
    table = SolidTable.build([BOX])
    bodies = RigidBodies.from_shapes([BOX], [[1.0, 0.049]], 2600.0, angles=[0.0])
    bodies.V[:] = [[0.3, -0.01]]
    contacts = outline_contacts(bodies, table, [[1, -3]], FLOOR, friction=[[0.5, 0.4]], gap_tol=1e-12)
    assert len(contacts) == 2 and np.allclose(contacts.gap, -1e-3, atol=1e-12)
    push = np.full(2, 0.2)
    V, omega, impacts = resolve_point_contacts(
        bodies.mass, bodies.inertia, bodies.V, bodies.omega, contacts, 0.02, push_out=push
    )
    vn, _ = point_speeds(V, omega, contacts)
    assert impacts == []
    np.testing.assert_allclose(vn, 0.2, atol=1e-12)
    assert V[0, 0] == pytest.approx(0.3 - 0.4 * 0.21, abs=1e-12)
    disc = Disc(0.05)
    bodies = RigidBodies.from_shapes([disc], [[1.0, 0.049]], 2600.0, angles=[0.0])
    bodies.V[:] = [[0.0, -0.01]]
    contacts = outline_contacts(bodies, SolidTable.build([disc]), [[1, -3]], FLOOR, gap_tol=1e-12)
    masses = bodies.mass, bodies.inertia
    V, _, _ = resolve_point_contacts(*masses, bodies.V, bodies.omega, contacts, 0.02, push_out=[0.2])
    np.testing.assert_allclose(V[0], [0.0, 0.2], atol=1e-12)


def test_an_over_determined_stack_is_held_at_rest():
    """Box 3 lies across boxes 1 and 2 on the floor: four points for its three freedoms, so its
    normal impulses are not unique and only the velocities are. A step's gravity kick g dt is taken
    out of every body, the floor's impulses carry the whole stack's weight, and every point stays
    inside its friction cone. Velocities to 1e-10 of the kick: they are sums of hundreds of sweeps'
    impulse increments of the kick's size, each exact to round-off (1.3e-14 m/s measured, 1.4e-12
    of the kick), and the sweeps stop once a sweep changes them by 1e-12 of the speed scale."""
    table = SolidTable.build([BOX, BOX, BOX])
    centres = [[1.0, 0.05], [1.2, 0.05], [1.1, 0.15]]
    bodies = RigidBodies.from_shapes([BOX, BOX, BOX], centres, 2600.0, angles=[0.0, 0.0, 0.0])
    kick = 9.81 * 1e-3
    bodies.V[:] = [[0.0, -kick]] * 3
    pairs = [[1, -3], [2, -3], [1, 3], [2, 3]]
    contacts = outline_contacts(bodies, table, pairs, FLOOR, friction=[[0.5, 0.5]] * 3, gap_tol=1e-12)
    assert len(contacts) == 8
    warm = (np.zeros(8), np.zeros(8))
    V, omega, impacts = resolve_point_contacts(
        bodies.mass, bodies.inertia, bodies.V, bodies.omega, contacts, 0.02, warm=warm
    )
    assert impacts == []
    assert np.abs(V).max() <= 1e-10 * kick
    assert np.abs(omega).max() * 0.1 <= 1e-10 * kick  # a rim speed, 0.1 m from the centre
    jn, jt = warm
    on_floor = contacts.b < 0
    assert jn[on_floor].sum() == pytest.approx(bodies.mass.sum() * kick, rel=1e-12)
    assert np.all(np.abs(jt) <= 0.5 * jn + 1e-15)


def _jammed_solve():
    """The resting solve of landslide-blocks' 15 blocks at step 50 (70 points, friction 0.5), as
    the CFD loop handed it to the sweeps: a jammed pile whose velocities creep by a constant
    2.9e-11 of the speed scale a sweep from sweep 500 on (tests/data, the arrays of ``_sweeps``)."""
    data = np.load(Path(__file__).parent / "data" / "jammed-pile-solve.npz")
    names = "ia ib normal arm_a arm_b target mu_s mu_k inv_m inv_i V omega jn jt".split()
    return [data[name].copy() for name in names], tuple(data["tols"])


def test_a_jammed_pile_stops_sweeping_once_its_creep_stops_falling():
    """The creep never reaches the tolerances; the sweeps end when it stops falling, and the
    velocities are those of 40 000 sweeps to 2e-7 m/s (the creep's drift over the sweeps left
    out, 1.4e-7 m/s; the speed scale is 0.13 m/s). The reference sweeps run in calls of
    STALL_WINDOW - 1 sweeps, with no tolerance, so that nothing ends them early."""
    arrays, tols = _jammed_solve()
    taken = friction._sweeps(*arrays, tols, friction.MAX_SWEEPS)
    assert friction.CREEP_SWEEPS < taken <= friction.CREEP_SWEEPS + 2 * friction.STALL_WINDOW
    reference, _ = _jammed_solve()
    for _ in range(40_000 // (friction.STALL_WINDOW - 1)):
        friction._sweeps(*reference, (0.0, 0.0), friction.STALL_WINDOW - 1)
    arm_a, arm_b = arrays[3], arrays[4]
    reach = max(np.hypot(*arm_a.T).max(), np.hypot(*arm_b.T).max())
    assert np.abs(arrays[10] - reference[10]).max() < 2e-7
    assert np.abs(arrays[11] - reference[11]).max() * reach < 2e-7
