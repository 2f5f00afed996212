"""Volume-force controller: force density, stopping rule, step cap, log.

A body is modelled without fluid by its response to the force: each step its velocity
moves a fraction ``f`` of the way the force asks, ``V += f b dt / rho_s`` (f = 1: a free
rigid body; f < 1: fluid and penalty drag taking part of the push).
"""

import numpy as np
import pytest

from blockwave.bodies.collision.forcing import VolumeForcing

RHO, DT = 2500.0, 1e-3


def step(forcing: VolumeForcing, V, omega, dt):
    """One step as the contact model takes it: end the drives that are done, count the step
    for the others, and the force densities for it."""
    forcing.finish(V, omega)
    forcing.count_step()
    return forcing.force(V, omega, dt)


def run(forcing: VolumeForcing, V, omega, response: float, steps: int = 20):
    for _ in range(steps):
        linear, angular = step(forcing, V, omega, DT)
        V = V + response * linear * DT / RHO
        omega = omega + response * angular * DT / RHO
    return V, omega


def test_force_density_is_solid_density_times_velocity_jump_over_dt():
    forcing = VolumeForcing(RHO, [0.1, 0.1])
    V, omega = np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([0.0, 2.0])
    forcing.drive([1], V, omega, [[0.2, 0.6]], [5.0])
    linear, angular = step(forcing, V, omega, DT)
    np.testing.assert_allclose(linear[0], RHO * np.array([-0.8, 0.6]) / DT, rtol=1e-15)
    assert angular[0] == pytest.approx(RHO * 5.0 / DT, rel=1e-15)
    assert np.all(linear[1] == 0) and angular[1] == 0  # body 2 is not driven


def test_free_body_reaches_target_in_one_step():
    forcing = VolumeForcing(RHO, [0.1])
    V, omega = run_drive(forcing, response=1.0)
    np.testing.assert_allclose(V, [[0.2, 0.6]], atol=1e-12)
    assert omega[0] == pytest.approx(5.0, abs=1e-12)
    assert forcing.log == [(1, 1, True)]
    assert not forcing.active.any()


def run_drive(forcing, response):
    V, omega = np.array([[1.0, 0.0]]), np.array([0.0])
    forcing.drive([1], V, omega, [[0.2, 0.6]], [5.0])
    return run(forcing, V, omega, response)


@pytest.mark.parametrize("response", [0.6, 0.75, 0.85])
def test_lagging_body_steps_until_within_one_percent(response):
    # error after s steps = (1 - f)^s of the requested change: stops at the first s with
    # (1 - f)^s <= 0.01
    forcing = VolumeForcing(RHO, [0.1])
    run_drive(forcing, response)
    expected = int(np.ceil(np.log(0.01) / np.log(1.0 - response)))  # no case sits on the boundary
    assert forcing.log == [(1, expected, True)]


def test_weak_response_is_stopped_after_ten_steps():
    forcing = VolumeForcing(RHO, [0.1])
    run_drive(forcing, response=0.1)  # 0.9^10 = 0.35 > 0.01
    assert forcing.log == [(1, 10, False)]


def test_target_at_rest_converges():
    # Head-on between equal masses: the striker's target is 0, and the test relative to
    # the requested change still passes (one relative to |V_target| never would).
    forcing = VolumeForcing(RHO, [0.1])
    V, omega = np.array([[1.0, 0.0]]), np.array([0.0])
    forcing.drive([1], V, omega, [[0.0, 0.0]], [0.0])
    run(forcing, V, omega, response=0.7)
    assert forcing.log == [(1, 4, True)]  # 0.3^4 = 0.0081


def test_restart_replaces_the_drive():
    forcing = VolumeForcing(RHO, [0.1])
    V, omega = np.array([[1.0, 0.0]]), np.array([0.0])
    forcing.drive([1], V, omega, [[0.0, 0.0]], [0.0])
    step(forcing, V, omega, DT)
    forcing.drive([1], V, omega, [[2.0, 0.0]], [0.0])
    assert forcing.steps[0] == 0
    linear, _ = step(forcing, V, omega, DT)
    assert linear[0, 0] == pytest.approx(RHO * 1.0 / DT)


def test_the_contact_models_view_counts_follows_and_reports_the_drives():
    forcing = VolumeForcing(RHO, [0.1, 0.1])
    V, omega = np.array([[1.0, 0.0], [0.0, 0.5]]), np.array([0.0, 1.0])
    forcing.drive([2], V, omega, [[0.0, -1.0]], [3.0])
    assert forcing.driving and forcing.driven.tolist() == [False, True]
    assert forcing.is_driven(2) and not forcing.is_driven(1)
    with pytest.raises(ValueError):
        forcing.driven[0] = True  # a view to read, not to drive with
    held_V, held_omega = forcing.driven_motion(V, omega)
    np.testing.assert_array_equal(held_V, [[1.0, 0.0], [0.0, -1.0]])
    np.testing.assert_array_equal(held_omega, [0.0, 3.0])
    forcing.count_step()
    assert forcing.steps_of(2) == 1 and forcing.steps_of(1) == 0
    change = np.array([[0.0, -0.1]])
    forcing.follow(forcing.driven, change)  # both ends of the drive move: the change it asks stays
    np.testing.assert_array_equal(forcing.V_target[1], [0.0, -1.1])
    np.testing.assert_array_equal(forcing.V_before[1], [0.0, 0.4])
    mark = forcing.mark()
    forcing.stop([2])
    assert forcing.records_since(mark) == [(2, 1, False)] and not forcing.driving
