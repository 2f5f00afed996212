"""Rigid-body state: disc mass properties, ballistic motion, energy and momentum, per-body
arguments."""

import numpy as np
import pytest

from blockwave.bodies.rigid import RigidBodies, as_centres, per_body


def two_discs() -> RigidBodies:
    return RigidBodies.discs(
        [[0.0, 0.0], [1.0, 2.0]], [0.1, 0.2], [2000.0, 1000.0], [[1.0, 0.0], [0.0, -2.0]], [3.0, 0.0], [0.5, 0.8]
    )


def test_disc_mass_and_inertia_per_unit_depth():
    b = two_discs()
    # m = rho pi r^2, I = m r^2 / 2 (solid disc); exact up to one rounding
    np.testing.assert_allclose(b.mass, [2000 * np.pi * 0.01, 1000 * np.pi * 0.04], rtol=1e-15)
    np.testing.assert_allclose(b.inertia, 0.5 * b.mass * np.array([0.01, 0.04]), rtol=1e-15)
    assert b.n == 2 and list(b.ids) == [1, 2]


def test_energy_and_momentum_by_hand():
    b = two_discs()
    m1, m2 = b.mass
    i1 = b.inertia[0]
    # E = (m1 |V1|^2 + I1 w1^2 + m2 |V2|^2) / 2 with V1 = (1, 0), w1 = 3, V2 = (0, -2)
    assert b.kinetic_energy() == pytest.approx(0.5 * (m1 + 9 * i1 + 4 * m2), rel=1e-14)
    np.testing.assert_allclose(b.momentum(), [m1, -2 * m2], rtol=1e-15)


def test_kick_then_drift_is_exact_linear_motion():
    b = two_discs()
    X0, V0, a0 = b.X.copy(), b.V.copy(), b.angle.copy()
    g, dt = np.array([0.0, -9.81]), 1e-3
    b.accelerate(g, dt)
    b.move(dt)
    np.testing.assert_allclose(b.V, V0 + g * dt, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.X, X0 + (V0 + g * dt) * dt, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.angle, a0 + b.omega * dt, rtol=0, atol=1e-15)


def test_copy_is_independent():
    b = two_discs()
    c = b.copy()
    c.X[0] = 7.0
    c.V[1] = 7.0
    assert b.X[0, 0] == 0.0 and b.V[1, 0] == 0.0


@pytest.mark.parametrize(
    "kwargs",
    [dict(restitution=1.5), dict(radii=-0.1), dict(velocities=np.zeros((3, 2)))],
)
def test_invalid_state_is_refused(kwargs):
    args = dict(centres=[[0.0, 0.0], [1.0, 0.0]], radii=0.1, density=1000.0)
    args.update(kwargs)
    with pytest.raises(ValueError):
        RigidBodies.discs(**args)


def test_per_body_arguments_broadcast_scalars_and_check_centres():
    values = np.array([1.0, 2.0, 3.0])
    assert per_body(values, 3) is values  # already (n,) float64: not copied
    np.testing.assert_array_equal(per_body(2.5, 3), [2.5, 2.5, 2.5])
    np.testing.assert_array_equal(as_centres([(0.1, 0.2), (0.3, 0.4)], 2), [[0.1, 0.2], [0.3, 0.4]])
    with pytest.raises(ValueError, match="centres"):
        as_centres([0.1, 0.2], 2)
