"""Penalised bodies: rigid projection, deformation, penalty controller, materials input,
forces and Brinkman coefficients (blockwave.bodies.penalty).

Tolerances:

* ``RIGID_RTOL = 1e-12``, relative to the rigid-motion scale ``|U| + |ω| R`` (for ω: that
  scale over R). A rigid field sampled on the faces carries an error of a few eps times
  ``|U| + |ω| L`` (L the domain size, through ``ω (y − Y)`` from world coordinates); the
  normal-equation sums add ~ eps relative per term and the 3 x 3 solve is well conditioned
  (about X, ``S = Σ φ r`` is round-off-to-O(h²) small). Worst of 2000 random discs and
  rotated polygons, both methods: 3.1e-15. 1e-12 leaves a margin of 300 and fails on any
  O(h²) discretisation error (~1e-3 .. 1e-5 at these resolutions).
* ``STRAIN_RTOL = 1e-12`` for the deformation of a rigid field, relative to the rigid rate
  ``(|U| + |ω| R)/R``: ``S_xx``, ``S_yy`` are exactly 0 (equal values differenced) and a shear
  difference ``(u_j − u_{j−1})/dy`` loses ~ eps (|U| + |ω| L)/dy; measured worst 9e-16 in
  the same 2000 cases. Any real deformation of interest is ≥ 1e-6.
* Linear (shear, strain) fields are differenced exactly up to the same round-off: 1e-10.
* Sums of exact fractions (areas, forces of uniform densities): 1e-12 relative, as in
  tests/test_shapes.py.
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.penalty import (
    PenaltyViscosity,
    brinkman_coefficients,
    brinkman_force,
    brinkman_torque,
    deformation,
    face_fractions,
    integrate_over_bodies,
    momentum_balance_force,
    obstacle_fraction,
    obstacle_mask,
    rigid_motion,
    solid_properties,
    start_viscosity,
    strain_rate_norm,
)
from blockwave.bodies.shapes import Disc, Placement, Polygon, rasterise, solid_fraction
from blockwave.grid import Grid

RIGID_RTOL = 1e-12
STRAIN_RTOL = 1e-12
LINEAR_RTOL = 1e-10
AREA_RTOL = 1e-12
EXAMPLES = settings(max_examples=60, deadline=None)

GRID = Grid(48, 40, 1.2, 1.0)


def rigid_field(grid, X, U, omega):
    """u = U + ω e_z × (x − X) on the MAC faces."""
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()
    return U[0] - omega * (yu - X[1]), U[1] + omega * (xv - X[0])


def polygon(kind, size):
    if kind == "triangle":
        world = [(0.0, 0.0), (1.0, 0.1), (0.3, 0.8)]
    elif kind == "rectangle":
        world = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.45), (0.0, 0.45)]
    else:  # irregular pentagon
        world = [(0.0, 0.0), (0.9, -0.1), (1.2, 0.5), (0.6, 1.0), (-0.1, 0.6)]
    shape, _ = Polygon.from_world(np.asarray(world) * size)
    return shape


centres = st.tuples(st.floats(0.25, 0.95), st.floats(0.25, 0.75))
velocities = st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0))
spins = st.floats(-10.0, 10.0)
methods = st.sampled_from(["cells", "faces"])


def check_rigid(shape, X, angle, U, omega, method, grid=GRID):
    X, U = np.asarray(X), np.asarray(U)
    fp = solid_fraction(shape, X, angle, grid)
    u, v = rigid_field(grid, X, U, omega)
    U_k, omega_k = rigid_motion(grid, u, v, [fp], [X], method=method)
    R = shape.bounding_radius
    scale = np.hypot(*U) + abs(omega) * R + 1e-300
    assert np.max(np.abs(U_k[0] - U)) <= RIGID_RTOL * scale
    assert abs(omega_k[0] - omega) * R <= RIGID_RTOL * scale


# ----------------------------------------------------------------------------- rigid motion


@EXAMPLES
@given(centres, st.floats(0.03, 0.2), velocities, spins, methods)
def test_rigid_field_recovered_exactly_for_discs(X, radius, U, omega, method):
    check_rigid(Disc(radius), X, 0.0, U, omega, method)


@EXAMPLES
@given(centres, st.sampled_from(["triangle", "rectangle", "pentagon"]), st.floats(0.05, 0.3),
       st.floats(0.0, 2.0 * math.pi), velocities, spins, methods)
def test_rigid_field_recovered_exactly_for_rotated_polygons(X, kind, size, angle, U, omega, method):
    check_rigid(polygon(kind, size), X, angle, U, omega, method)


@pytest.mark.parametrize("method", ["cells", "faces"])
def test_rigid_field_recovered_for_a_body_cut_by_the_domain_edge(method):
    # Part of the disc lies outside the grid; the cells inside still carry the rigid field.
    check_rigid(Disc(0.15), (0.05, 0.93), 0.0, (0.4, -0.7), 3.0, method)


def test_cell_and_face_variants_coincide_away_from_the_domain_edge():
    # Summation by parts (module docstring): the same sums, so the same result to round-off,
    # for any field, rigid or not.
    rng = np.random.default_rng(3)
    u = rng.standard_normal((GRID.nx + 1, GRID.ny))
    v = rng.standard_normal((GRID.nx, GRID.ny + 1))
    X = np.array([0.61, 0.47])
    fp = solid_fraction(polygon("pentagon", 0.25), X, 0.7, GRID)
    a = rigid_motion(GRID, u, v, [fp], [X], method="cells")
    b = rigid_motion(GRID, u, v, [fp], [X], method="faces")
    np.testing.assert_allclose(a[0], b[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(a[1], b[1], rtol=0, atol=1e-12)


def test_several_bodies_each_get_their_own_motion():
    bodies = [Placement(Disc(0.1), (0.3, 0.3)), Placement(polygon("rectangle", 0.2), (0.8, 0.6), 0.4)]
    _, _, fps = rasterise(bodies, GRID)
    u = np.zeros((GRID.nx + 1, GRID.ny))
    v = np.zeros((GRID.nx, GRID.ny + 1))
    motions = [((0.5, -0.2), 1.5), ((-1.0, 0.3), -4.0)]
    for fp, body, (U, omega) in zip(fps, bodies, motions):
        # Each body's own rigid field on the faces its cells touch (the bodies are apart).
        ub, vb = rigid_field(GRID, np.asarray(body.center), np.asarray(U), omega)
        wx, wy = fp.window
        ux = slice(wx.start, wx.stop + 1)
        vy = slice(wy.start, wy.stop + 1)
        u[ux, wy], v[wx, vy] = ub[ux, wy], vb[wx, vy]
    U_k, omega_k = rigid_motion(GRID, u, v, fps, [b.center for b in bodies])
    for k, (U, omega) in enumerate(motions):
        np.testing.assert_allclose(U_k[k], U, atol=RIGID_RTOL * 5)
        assert abs(omega_k[k] - omega) <= RIGID_RTOL * 50


def test_unknown_method_is_rejected():
    fp = solid_fraction(Disc(0.1), (0.5, 0.5), 0.0, GRID)
    u, v = rigid_field(GRID, np.zeros(2), np.zeros(2), 0.0)
    with pytest.raises(ValueError):
        rigid_motion(GRID, u, v, [fp], [(0.5, 0.5)], method="nodes")


# ----------------------------------------------------------------------------- deformation


@EXAMPLES
@given(centres, st.floats(0.05, 0.2), velocities, spins)
def test_rigid_field_has_no_deformation(X, radius, U, omega):
    shape = polygon("pentagon", radius)
    fp = solid_fraction(shape, X, 1.1, GRID)
    u, v = rigid_field(GRID, np.asarray(X), np.asarray(U), omega)
    U_k, omega_k = rigid_motion(GRID, u, v, [fp], [X])
    R = shape.bounding_radius
    D, D_rel = deformation(GRID, u, v, [fp], U_k, omega_k, R, velocity_floor=0.0)
    rate = (np.hypot(*U) + abs(omega) * R) / R + 1e-300
    assert D[0] <= STRAIN_RTOL * rate
    if rate > 1e-6:
        assert D_rel[0] <= STRAIN_RTOL


def test_rigid_rotation_has_no_strain_even_on_boundary_cells():
    u, v = rigid_field(GRID, np.array([0.6, 0.5]), np.array([0.3, -0.2]), 2.5)
    assert np.max(strain_rate_norm(GRID, u, v)) <= STRAIN_RTOL * 2.5


@pytest.mark.parametrize("gamma", [0.7, -3.0])
def test_pure_shear_deformation_matches_the_analytic_strain(gamma):
    # u = γ y, v = 0: S_xy = γ/2, |S| = sqrt(2 (γ/2)²) = |γ| / sqrt(2) in every cell.
    xu, yu = GRID.u_points()
    u, v = gamma * yu, np.zeros((GRID.nx, GRID.ny + 1))
    np.testing.assert_allclose(strain_rate_norm(GRID, u, v), abs(gamma) / math.sqrt(2), rtol=LINEAR_RTOL)
    X, R = np.array([0.55, 0.45]), 0.15
    fp = solid_fraction(Disc(R), X, 0.0, GRID)
    U_k, omega_k = rigid_motion(GRID, u, v, [fp], [X])
    # The rigid part of a simple shear is its rotation ω = -γ/2 and the velocity at X.
    assert abs(omega_k[0] + gamma / 2) <= 1e-2 * abs(gamma)
    np.testing.assert_allclose(U_k[0], (gamma * X[1], 0.0), atol=1e-3 * abs(gamma))
    D, D_rel = deformation(GRID, u, v, [fp], U_k, omega_k, R, gravity=9.81)
    assert D[0] == pytest.approx(abs(gamma) / math.sqrt(2), rel=LINEAR_RTOL)
    expected = D[0] * R / (np.hypot(*U_k[0]) + abs(omega_k[0]) * R + math.sqrt(9.81 * R))
    assert D_rel[0] == pytest.approx(expected, rel=1e-14)


def test_pure_strain_deformation_matches_the_analytic_strain():
    # u = a x, v = -a y: S_xx = a, S_yy = -a, |S| = sqrt(2) |a|.
    a = 1.3
    xu, _ = GRID.u_points()
    _, yv = GRID.v_points()
    u, v = a * xu, -a * yv
    fp = solid_fraction(polygon("triangle", 0.2), (0.6, 0.5), 0.3, GRID)
    D, _ = deformation(GRID, u, v, [fp], np.zeros((1, 2)), np.zeros(1), 0.2)
    assert D[0] == pytest.approx(math.sqrt(2) * a, rel=LINEAR_RTOL)


def test_body_at_rest_in_still_fluid_has_zero_finite_deformation():
    fp = solid_fraction(Disc(0.1), (0.5, 0.5), 0.0, GRID)
    u, v = np.zeros((GRID.nx + 1, GRID.ny)), np.zeros((GRID.nx, GRID.ny + 1))
    D, D_rel = deformation(GRID, u, v, [fp], np.zeros((1, 2)), np.zeros(1), 0.1)
    assert D[0] == 0.0 and D_rel[0] == 0.0


# ----------------------------------------------------------------------------- controller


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


# ----------------------------------------------------------------------------- materials input


def test_solid_properties_sum_fraction_weighted_density_and_viscosity():
    bodies = [Placement(Disc(0.1), (0.3, 0.3)), Placement(polygon("rectangle", 0.25), (0.8, 0.6), 0.5)]
    cs_ref, _, fps = rasterise(bodies, GRID)
    cs, rho, mu = solid_properties(GRID, fps, [2000.0, 2600.0], [1e3, 1e5])
    np.testing.assert_array_equal(cs, cs_ref)
    a, b = np.zeros_like(cs), np.zeros_like(cs)
    a[fps[0].window], b[fps[1].window] = fps[0].values, fps[1].values
    np.testing.assert_allclose(rho, 2000.0 * a + 2600.0 * b, rtol=1e-15)
    np.testing.assert_allclose(mu, 1e3 * a + 1e5 * b, rtol=1e-15)
    area = sum(body.shape.area for body in bodies)
    assert cs.sum() * GRID.cell_area == pytest.approx(area, rel=AREA_RTOL)


def test_overlapping_bodies_are_capped_at_one_with_mean_properties():
    bodies = [Placement(Disc(0.15), (0.5, 0.5)), Placement(Disc(0.15), (0.52, 0.5))]
    _, _, fps = rasterise(bodies, GRID)
    cs, rho, mu = solid_properties(GRID, fps, [1000.0, 3000.0], [1.0, 1.0])
    assert cs.max() == 1.0
    full = cs == 1.0
    assert np.all(rho[full] <= 3000.0) and np.all(rho[full] >= 1000.0)
    inner = (np.abs(GRID.centres()[0] - 0.51) < 0.05) & (np.abs(GRID.centres()[1] - 0.5) < 0.05)
    np.testing.assert_allclose(rho[inner], 2000.0, rtol=1e-14)
    np.testing.assert_allclose(mu[full], 1.0, rtol=1e-14)


def test_obstacle_fraction_and_mask():
    fp = solid_fraction(Disc(0.1), (0.4, 0.5), 0.0, GRID)
    chi = obstacle_fraction(GRID, [fp])
    assert chi.sum() * GRID.cell_area == pytest.approx(math.pi * 0.01, rel=AREA_RTOL)
    np.testing.assert_array_equal(obstacle_mask(GRID, [fp]), chi >= 0.5)


# ----------------------------------------------------------------------------- forces


def test_momentum_balance_recovers_a_known_force_and_torque():
    rng = np.random.default_rng(7)
    n, dt = 3, 2e-3
    m, I = rng.uniform(1.0, 5.0, n), rng.uniform(0.1, 0.5, n)
    g = np.array([0.0, -9.81])
    F, T = rng.standard_normal((n, 2)), rng.standard_normal(n)
    B, TB = rng.standard_normal((n, 2)), rng.standard_normal(n)
    V0, w0 = rng.standard_normal((n, 2)), rng.standard_normal(n)
    V1 = V0 + dt * (F + m[:, None] * g + B) / m[:, None]
    w1 = w0 + dt * (T + TB) / I
    F_k, T_k = momentum_balance_force(m, I, V0, V1, w0, w1, dt, g, B, TB)
    # Round-off of V (size 1) divided by dt and times m: eps m / dt ~ 1e-12.
    np.testing.assert_allclose(F_k, F, atol=1e-11)
    np.testing.assert_allclose(T_k, T, atol=1e-11)
    # A body in free fall feels no hydrodynamic force.
    F0, T0 = momentum_balance_force(m, I, V0, V0 + g * dt, w0, w0, dt, g)
    np.testing.assert_allclose(F0, 0.0, atol=1e-11)
    np.testing.assert_array_equal(T0, 0.0)


def test_integrated_volume_force_of_a_uniform_density_is_density_times_area():
    shape = polygon("pentagon", 0.2)
    X = np.array([0.55, 0.5])
    fp = solid_fraction(shape, X, 0.9, GRID)
    fx = np.full((GRID.nx, GRID.ny), 3.0)
    fy = np.full((GRID.nx, GRID.ny), -2.0)
    force, torque = integrate_over_bodies(GRID, [fp], [X], fx, fy)
    np.testing.assert_allclose(force[0], (3.0 * shape.area, -2.0 * shape.area), rtol=AREA_RTOL)
    # Torque of a uniform density about the centroid: f × Σ φ r dV, the discrete first
    # moment, which is O(h²)-small (not round-off) relative to the area times the size.
    assert abs(torque[0]) <= 1e-2 * 3.0 * shape.area * shape.bounding_radius
    # A rigid-rotation density a e_z × r gives exactly a Σ φ |r_c|² dV: the polar moment J
    # up to the quadrature error of putting each cell's solid at its centre (1.6 % measured
    # here, with the body ~ 16 cells across; bound 5 %).
    rx = GRID.centres()[0] - X[0]
    ry = GRID.centres()[1] - X[1]
    _, torque = integrate_over_bodies(GRID, [fp], [X], -5.0 * ry, 5.0 * rx)
    phi = np.zeros_like(rx)
    phi[fp.window] = fp.values
    discrete = 5.0 * np.sum(phi * (rx**2 + ry**2)) * GRID.cell_area
    assert torque[0] == pytest.approx(discrete, rel=1e-13)
    assert torque[0] == pytest.approx(5.0 * shape.polar_moment, rel=5e-2)


@pytest.mark.parametrize("faces", ["touch", "mean"])
def test_brinkman_force_of_a_uniform_velocity_is_lambda_u_sum_of_face_fractions(faces):
    rho, dt, strength = 1000.0, 1e-3, 1e8
    R = 0.1
    chi = obstacle_fraction(GRID, [solid_fraction(Disc(R), (0.5, 0.45), 0.0, GRID)])
    rho_u = np.full((GRID.nx + 1, GRID.ny), rho)
    rho_v = np.full((GRID.nx, GRID.ny + 1), rho)
    lam_u, lam_v = brinkman_coefficients(GRID, chi, rho_u, rho_v, dt, strength, faces=faces)
    assert lam_u.shape == (GRID.nx + 1, GRID.ny) and lam_v.shape == (GRID.nx, GRID.ny + 1)
    lam = strength * rho / dt
    assert lam_u.max() == pytest.approx(lam) and lam_u.min() == 0.0
    u = np.full_like(rho_u, 0.3)
    v = np.full_like(rho_v, -0.2)
    F = brinkman_force(GRID, lam_u, lam_v, u, v)
    # F = Σ λ_f u_f dV whatever the rule: for a uniform velocity, λ u times Σ χ_f dV.
    np.testing.assert_allclose(F, (0.3 * lam_u.sum() * GRID.cell_area, -0.2 * lam_v.sum() * GRID.cell_area),
                               rtol=1e-14)
    area = math.pi * R**2
    if faces == "mean":
        # Each cell gives half its fraction to each of its two faces: Σ χ_f dV = area exactly.
        np.testing.assert_allclose(F, (lam * 0.3 * area, lam * (-0.2) * area), rtol=AREA_RTOL)
    else:
        # min(χ_L, χ_R) <= mean: the touched faces hold less than the area (the cut cells'
        # outer halves are left out), but all of the interior (full cells).
        assert 0.8 * lam * 0.3 * area < F[0] < lam * 0.3 * area


def test_brinkman_torque_is_the_sum_of_lever_arm_times_face_force():
    rng = np.random.default_rng(5)
    chi = obstacle_fraction(GRID, [solid_fraction(Disc(0.15), (0.4, 0.55), 0.0, GRID)])
    rho_u = rng.uniform(1.0, 1000.0, (GRID.nx + 1, GRID.ny))
    rho_v = rng.uniform(1.0, 1000.0, (GRID.nx, GRID.ny + 1))
    lam_u, lam_v = brinkman_coefficients(GRID, chi, rho_u, rho_v, 1e-3)
    u, v = rng.normal(size=lam_u.shape), rng.normal(size=lam_v.shape)
    centre = (0.4, 0.55)
    (_, yu), (xv, _) = GRID.u_points(), GRID.v_points()
    expected = GRID.cell_area * (np.sum((xv - centre[0]) * lam_v * v) - np.sum((yu - centre[1]) * lam_u * u))
    scale = GRID.cell_area * (np.sum(np.abs(lam_u * u)) + np.sum(np.abs(lam_v * v)))  # of the round-off
    assert brinkman_torque(GRID, lam_u, lam_v, u, v, centre) == pytest.approx(expected, abs=1e-14 * scale)
    # about a point d higher (or further right), the torque changes by d F_x (or -d F_y)
    force = brinkman_force(GRID, lam_u, lam_v, u, v)
    higher = brinkman_torque(GRID, lam_u, lam_v, u, v, (centre[0] + 0.1, centre[1] + 0.2))
    assert higher == pytest.approx(expected + 0.2 * force[0] - 0.1 * force[1], abs=1e-14 * scale)


def test_touch_coefficients_are_the_face_rule_times_density_over_dt_bit_for_bit():
    rng = np.random.default_rng(12)
    chi = rng.uniform(0.0, 1.0, (GRID.nx, GRID.ny)) * (rng.uniform(size=(GRID.nx, GRID.ny)) < 0.3)
    rho_u = rng.uniform(1.0, 1000.0, (GRID.nx + 1, GRID.ny))
    rho_v = rng.uniform(1.0, 1000.0, (GRID.nx, GRID.ny + 1))
    chi_u = np.concatenate([chi[:1], np.minimum(chi[:-1], chi[1:]), chi[-1:]])
    chi_v = np.concatenate([chi[:, :1], np.minimum(chi[:, :-1], chi[:, 1:]), chi[:, -1:]], axis=1)
    lam_u, lam_v = brinkman_coefficients(GRID, chi, rho_u, rho_v, 0.003, 1e8)
    np.testing.assert_array_equal(lam_u, 1e8 * chi_u * rho_u / 0.003)
    np.testing.assert_array_equal(lam_v, 1e8 * chi_v * rho_v / 0.003)
    with pytest.raises(ValueError):
        brinkman_coefficients(GRID, chi, rho_u.T, rho_v, 0.003)


def test_touch_rule_is_the_smaller_fraction_of_the_two_cells_and_the_cell_on_the_edge():
    rng = np.random.default_rng(11)
    chi = rng.uniform(0.0, 1.0, (GRID.nx, GRID.ny)) * (rng.uniform(size=(GRID.nx, GRID.ny)) < 0.3)
    rho_u = rng.uniform(1.0, 1000.0, (GRID.nx + 1, GRID.ny))
    rho_v = rng.uniform(1.0, 1000.0, (GRID.nx, GRID.ny + 1))
    dt, strength = 0.2, 1e8
    lam_u, lam_v = brinkman_coefficients(GRID, chi, rho_u, rho_v, dt, strength)  # default: touch
    k = strength / dt
    np.testing.assert_allclose(lam_u[1:-1], k * rho_u[1:-1] * np.minimum(chi[:-1], chi[1:]), rtol=1e-15)
    np.testing.assert_allclose(lam_v[:, 1:-1], k * rho_v[:, 1:-1] * np.minimum(chi[:, :-1], chi[:, 1:]), rtol=1e-15)
    np.testing.assert_allclose(lam_u[[0, -1]], k * rho_u[[0, -1]] * chi[[0, -1]], rtol=1e-15)
    np.testing.assert_allclose(lam_v[:, [0, -1]], k * rho_v[:, [0, -1]] * chi[:, [0, -1]], rtol=1e-15)
    with pytest.raises(ValueError):
        brinkman_coefficients(GRID, chi, rho_u, rho_v, dt, faces="centre")


def _segment_distance_to_centre(grid, cx, cy):
    """Distance from (cx, cy) to every u-face segment (x_i, [y_j, y_j+1]) and v-face segment."""
    xu, yu = grid.u_points()
    gap_y = np.maximum(np.maximum(yu - 0.5 * grid.dy - cy, cy - yu - 0.5 * grid.dy), 0.0)
    du = np.hypot(xu - cx, gap_y)
    xv, yv = grid.v_points()
    gap_x = np.maximum(np.maximum(xv - 0.5 * grid.dx - cx, cx - xv - 0.5 * grid.dx), 0.0)
    dv = np.hypot(gap_x, yv - cy)
    return du, dv


@EXAMPLES
@given(centres, st.floats(0.03, 0.2))
def test_touch_rule_closes_exactly_the_faces_whose_segment_meets_the_disc(X, R):
    # Convexity (docstring): min(χ_L, χ_R) > 0 exactly when the face segment meets the open
    # disc. Faces within 1e-9 of tangency are left out (the sliver fractions there are
    # round-off either way).
    chi = obstacle_fraction(GRID, [solid_fraction(Disc(R), X, 0.0, GRID)])
    ones_u, ones_v = np.ones((GRID.nx + 1, GRID.ny)), np.ones((GRID.nx, GRID.ny + 1))
    lam_u, lam_v = brinkman_coefficients(GRID, chi, ones_u, ones_v, 1.0, 1.0)
    for lam, distance in zip((lam_u, lam_v), _segment_distance_to_centre(GRID, *X)):
        gap = distance - R
        assert np.all(lam[gap < -1e-9] > 0.0)
        assert np.all(lam[gap > 1e-9] <= 1e-12)  # round-off of exact fractions at most


def test_face_fractions_are_means_and_take_the_cell_on_the_domain_edge():
    chi = np.zeros((GRID.nx, GRID.ny))
    chi[0, 3], chi[5, 6] = 1.0, 0.4
    chi_u, chi_v = face_fractions(chi)
    assert chi_u[0, 3] == 1.0 and chi_u[1, 3] == 0.5
    assert chi_u[5, 6] == chi_u[6, 6] == 0.2 and chi_v[5, 6] == chi_v[5, 7] == 0.2
    with pytest.raises(ValueError):
        brinkman_coefficients(GRID, chi.T, np.ones((1, 1)), np.ones((1, 1)), 1.0)
