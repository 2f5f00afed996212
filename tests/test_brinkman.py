"""Brinkman coefficients of fixed obstacles, the force and torque through them
(blockwave.bodies.brinkman).

Sums of exact fractions (areas): 1e-12 relative, as in tests/test_rasterise.py.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from blockwave.bodies.brinkman import (
    brinkman_coefficients,
    brinkman_force,
    brinkman_torque,
)
from blockwave.bodies.rasterise import solid_fraction
from blockwave.bodies.shapes import Disc
from blockwave.bodies.solids import obstacle_fraction
from test_footprint import EXAMPLES, GRID, centres

AREA_RTOL = 1e-12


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
    np.testing.assert_allclose(F, (0.3 * lam_u.sum() * GRID.cell_area, -0.2 * lam_v.sum() * GRID.cell_area), rtol=1e-14)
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
    for lam, distance in zip((lam_u, lam_v), _segment_distance_to_centre(GRID, *X), strict=True):
        gap = distance - R
        assert np.all(lam[gap < -1e-9] > 0.0)
        assert np.all(lam[gap > 1e-9] <= 1e-12)  # round-off of exact fractions at most


def test_coefficients_reject_a_fraction_of_the_wrong_shape():
    chi = np.zeros((GRID.nx, GRID.ny))
    with pytest.raises(ValueError):
        brinkman_coefficients(GRID, chi.T, np.ones((1, 1)), np.ones((1, 1)), 1.0)
