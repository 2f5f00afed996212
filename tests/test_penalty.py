"""The penalty-viscosity controller and its start (blockwave.bodies.penalty)."""

import numpy as np
import pytest

from blockwave.bodies.penalty import PenaltyViscosity, start_viscosity


def test_controller_starts_at_1e3_mu_ref_and_raises_by_factor_until_rigid():
    c = PenaltyViscosity(mu_ref=1e-3, n_bodies=2)
    np.testing.assert_allclose(c.viscosity, 1.0)
    assert c.mu_max == pytest.approx(1e7)
    mu = c.update(0, 5e-3)  # above the tolerance 1e-3: x10
    np.testing.assert_allclose(mu, [10.0, 1.0])
    c.update(0, 1e-4)  # below: unchanged
    c.update(1, 1e-3)  # exactly at the tolerance is accepted
    np.testing.assert_allclose(c.viscosity, [10.0, 1.0])
    assert [(r.body, r.mu_before, r.mu_after) for r in c.log] == [(1, 1.0, 10.0), (1, 10.0, 10.0), (2, 1.0, 1.0)]
    assert c.log[0].deformation == 5e-3 and c.log[1].step == 2


def test_controller_never_decreases_and_is_capped():
    c = PenaltyViscosity(mu_ref=1.0, tolerance=1e-3, factor=10.0, mu_max=1e5)
    history = []
    for d in [1.0, 0.0, 1.0, 1e-9, 1.0, 1.0, 1.0, 0.0]:
        history.append(float(c.update_all([d])[0]))
    assert history == [1e4, 1e4, 1e5, 1e5, 1e5, 1e5, 1e5, 1e5]
    assert np.all(np.diff(history) >= 0)


def test_start_viscosity_uses_the_larger_of_ratio_and_body_time_scale():
    mu = start_viscosity(1e-3, density=[2000.0, 2000.0], radius=[0.05, 5e-4], dt=1e-3)
    np.testing.assert_allclose(mu, [2000.0 * 0.05**2 / 1e-3, 1.0])
    c = PenaltyViscosity(1e-3, n_bodies=2, mu_start=mu)
    np.testing.assert_allclose(c.viscosity, mu)


def test_controller_rejects_bad_parameters():
    with pytest.raises(ValueError):
        PenaltyViscosity(mu_ref=0.0)
    with pytest.raises(ValueError):
        PenaltyViscosity(mu_ref=1.0, factor=1.0)
