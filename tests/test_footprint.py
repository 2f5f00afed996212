"""A body's footprint: its face fractions and the rigid fit of a velocity field over it
(blockwave.bodies.footprint).

Tolerance ``RIGID_RTOL = 1e-12``, relative to the rigid-motion scale ``|U| + |ω| R`` (for ω:
that scale over R). A rigid field sampled on the faces carries an error of a few eps times
``|U| + |ω| L`` (L the domain size, through ``ω (y − Y)`` from world coordinates); the
normal-equation sums add ~ eps relative per term and the 3 x 3 solve is well conditioned
(about X, ``S = Σ φ r`` is round-off-to-O(h²) small). Worst of 2000 random discs and
rotated polygons, both methods: 3.1e-15. 1e-12 leaves a margin of 300 and fails on any
O(h²) discretisation error (~1e-3 .. 1e-5 at these resolutions).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.footprint import (
    face_fractions,
    rigid_cell_faces,
    rigid_face_fit,
    rigid_motion,
    set_rigid_motion,
    window_face_fractions,
)
from blockwave.bodies.rasterise import rasterise, solid_fraction
from blockwave.bodies.shapes import Disc, Placement, Polygon
from blockwave.grid import Grid

RIGID_RTOL = 1e-12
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
@given(
    centres,
    st.sampled_from(["triangle", "rectangle", "pentagon"]),
    st.floats(0.05, 0.3),
    st.floats(0.0, 2.0 * math.pi),
    velocities,
    spins,
    methods,
)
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
    for fp, body, (U, omega) in zip(fps, bodies, motions, strict=True):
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


def test_rigid_fit_conserves_momentum_and_keeps_rigid_fields():
    """The rigid replacement over a disc's faces conserves sum(rho u), sum(rho v) and
    sum(rho r x u) of those faces to round-off, and returns a rigid field unchanged."""
    grid = Grid(20, 20, 1.0, 1.0)
    X, Y = grid.centres()
    values = np.clip((0.3 - np.hypot(X - 0.5, Y - 0.45)) / grid.dx + 0.5, 0.0, 1.0)
    on_u, on_v = rigid_cell_faces(values >= 0.5, 0, 0, 20, 20, np.zeros(4, dtype=bool))
    rng = np.random.default_rng(2)
    u, v = rng.standard_normal((21, 20)), rng.standard_normal((20, 21))
    rho_u, rho_v = rng.uniform(1.0, 2.0, (21, 20)), rng.uniform(1.0, 2.0, (20, 21))
    xu, yu = grid.u_points()
    xv, yv = grid.v_points()

    def moments(a, b):
        ru, rv = rho_u * a, rho_v * b
        return np.array(
            [ru[on_u].sum(), rv[on_v].sum(), ((xv - 0.5) * rv)[on_v].sum() - ((yu - 0.45) * ru)[on_u].sum()]
        )

    before = moments(u, v)
    motion = rigid_face_fit(u, v, rho_u, rho_v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45)
    set_rigid_motion(u, v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45, motion)
    np.testing.assert_allclose(moments(u, v), before, rtol=1e-12, atol=1e-12 * np.abs(before).max())
    again = rigid_face_fit(u, v, rho_u, rho_v, on_u, on_v, 0, 0, grid.dx, grid.dy, 0.5, 0.45)
    np.testing.assert_allclose(again, motion, rtol=1e-12)


def test_face_fractions_are_means_and_take_the_cell_on_the_domain_edge():
    chi = np.zeros((GRID.nx, GRID.ny))
    chi[0, 3], chi[5, 6] = 1.0, 0.4
    chi_u, chi_v = face_fractions(chi)
    assert chi_u[0, 3] == 1.0 and chi_u[1, 3] == 0.5
    assert chi_u[5, 6] == chi_u[6, 6] == 0.2 and chi_v[5, 6] == chi_v[5, 7] == 0.2


def test_footprint_windows_index_its_cells_and_faces():
    fp = solid_fraction(Disc(0.1), (0.4, 0.5), 0.0, GRID)
    ni, nj = fp.values.shape
    cells, u_faces, v_faces = (
        np.zeros((GRID.nx, GRID.ny)),
        np.zeros((GRID.nx + 1, GRID.ny)),
        np.zeros((GRID.nx, GRID.ny + 1)),
    )
    assert cells[fp.window].shape == (ni, nj)
    assert u_faces[fp.u_faces].shape == (ni + 1, nj) and v_faces[fp.v_faces].shape == (ni, nj + 1)
    chi_u, chi_v = face_fractions(np.pad(fp.values, ((fp.i0, GRID.nx - fp.i0 - ni), (fp.j0, GRID.ny - fp.j0 - nj))))
    window_u, window_v = window_face_fractions(fp.values, fp.i0, fp.j0, GRID.nx, GRID.ny)
    np.testing.assert_array_equal(window_u, chi_u[fp.u_faces])  # the body clear of the domain edge
    np.testing.assert_array_equal(window_v, chi_v[fp.v_faces])
    inner = np.zeros((GRID.nx, GRID.ny), dtype=bool)
    inner[fp.window] = fp.values == 1.0
    np.testing.assert_array_equal(fp.within(inner).values, np.where(fp.values == 1.0, fp.values, 0.0))


def test_rigid_cell_faces_are_every_side_of_the_cells_and_leave_closed_domain_faces_out():
    fp = solid_fraction(Disc(0.15), (0.05, 0.5), 0.0, GRID)  # cut by the left side
    assert fp.i0 == 0
    cells = fp.values >= 0.5
    walls = rigid_cell_faces(cells, fp.i0, fp.j0, GRID.nx, GRID.ny, np.zeros(4, dtype=bool))
    open_left = rigid_cell_faces(cells, fp.i0, fp.j0, GRID.nx, GRID.ny, np.array([True, False, False, False]))
    sides_u = np.zeros((cells.shape[0] + 1, cells.shape[1]), dtype=bool)
    sides_v = np.zeros((cells.shape[0], cells.shape[1] + 1), dtype=bool)
    sides_u[:-1] |= cells
    sides_u[1:] |= cells
    sides_v[:, :-1] |= cells
    sides_v[:, 1:] |= cells
    np.testing.assert_array_equal(open_left[0], sides_u)
    np.testing.assert_array_equal(open_left[1], sides_v)
    assert open_left[0][0].any() and not walls[0][0].any()
    np.testing.assert_array_equal(walls[0][1:], open_left[0][1:])
    np.testing.assert_array_equal(walls[1], open_left[1])
