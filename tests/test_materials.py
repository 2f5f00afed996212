"""Mixing rules: volume-weighted blends and their staggered means."""

import numpy as np
import pytest

from blockwave.bodies.solids import SolidField
from blockwave.case import Case
from blockwave.grid import Grid
from blockwave.materials import Phase, corner_value, corner_viscosity, mix
from blockwave.simulation import Simulation

AIR = Phase(1.2, 1.8e-5)
WATER = Phase(1000.0, 1.0e-3)


def test_pure_phases_and_linear_blend():
    grid = Grid(4, 3, 1.0, 0.75)
    fraction = np.array([[0.0, 0.5, 1.0]] * 4)
    m = mix(grid, fraction, AIR, WATER)
    # Exact arithmetic: pure cells take the phase value, the half cell the mean.
    np.testing.assert_allclose(m.rho_c[:, 0], AIR.density, rtol=0, atol=0)
    np.testing.assert_allclose(m.rho_c[:, 2], WATER.density, rtol=0, atol=0)
    np.testing.assert_allclose(m.rho_c[:, 1], 0.5 * (AIR.density + WATER.density), rtol=1e-15)
    np.testing.assert_allclose(m.mu_c[:, 1], 0.5 * (AIR.viscosity + WATER.viscosity), rtol=1e-15)


def test_staggered_means_shapes_and_values():
    grid = Grid(3, 2, 1.0, 1.0)
    rng = np.random.default_rng(1)
    fraction = rng.random((3, 2))
    m = mix(grid, fraction, AIR, WATER)
    assert m.rho_u.shape == (4, 2) and m.rho_v.shape == (3, 3) and m.mu_corner.shape == (4, 3)
    np.testing.assert_allclose(m.rho_u[1:-1], 0.5 * (m.rho_c[:-1] + m.rho_c[1:]), rtol=1e-15)
    np.testing.assert_array_equal(m.rho_u[0], m.rho_c[0])
    np.testing.assert_allclose(m.rho_v[:, 1:-1], 0.5 * (m.rho_c[:, :-1] + m.rho_c[:, 1:]), rtol=1e-15)
    np.testing.assert_allclose(m.mu_corner[1, 1], m.mu_c[:2, :2].mean(), rtol=1e-15)
    np.testing.assert_allclose(m.mu_corner[0, 0], m.mu_c[0, 0], rtol=1e-15)
    np.testing.assert_allclose(m.mu_corner[1, 0], m.mu_c[:2, 0].mean(), rtol=1e-15)


DENSE_DISC = """
name = "dense-disc"
[domain]
size = [1.0, 0.5]
cells = [50, 25]
[physics]
gravity = [0.0, 0.0]
[time]
end = 0.1
[[body]]
shape = "disc"
radius = 0.1
center = [{x}, {y}]
density = 2500.0
{other}
[output]
fields = false
"""
SECOND_DISC = """[[body]]
shape = "disc"
radius = 0.1
center = [{x2}, 0.25]
density = 2500.0"""
BLOCK = """[[obstacle]]
shape = "polygon"
vertices = [[0.2, 0.0], [0.8, 0.0], [0.8, 0.1], [0.2, 0.1]]"""


def _rigid_and_owner(x, y, other):
    """The rigid cells and their owners of a dense disc at (x, y) with ``other`` (a second
    body or an obstacle), as the time loop builds them."""
    sim = Simulation(Case.from_text(DENSE_DISC.format(x=x, y=y, other=other)), quiet=True)
    return sim.current_materials.rigid, sim.solid.owner, sim.solid.obstacle > 0.0


def _touching(mask):
    """Cells sharing a side or a corner with a cell of ``mask`` (mask itself included)."""
    padded = np.pad(mask, 1)
    out = np.zeros_like(mask)
    for a in range(3):
        for b in range(3):
            out |= padded[a : a + mask.shape[0], b : b + mask.shape[1]]
    return out


def test_rigid_cells_of_two_bodies_never_touch():
    """Two dense discs 0.3 cells apart: every cell they cut is rigid by the mass rule, so their
    rigid cells would meet; a rigid cell touching (by a side or a corner) a rigid cell of the
    other disc is fluid instead, and only those: the rest is each disc's own rigid set (that
    of the discs 10 cells apart, shifted)."""
    rigid, owner, _ = _rigid_and_owner(0.3, 0.25, SECOND_DISC.format(x2=0.3 + 0.2 + 0.3 * 0.02))
    one, two = rigid & (owner == 1), rigid & (owner == 2)
    assert one.any() and two.any()
    assert not (_touching(one) & two).any()
    far_rigid, far_owner, _ = _rigid_and_owner(0.3, 0.25, SECOND_DISC.format(x2=0.3 + 0.2 + 10.3 * 0.02))
    alone_one = far_rigid & (far_owner == 1)  # disc 1 did not move
    alone_two = np.roll(far_rigid & (far_owner == 2), -10, axis=0)  # disc 2 shifted back by 10 cells
    demoted = (alone_one & _touching(alone_two)) | (alone_two & _touching(alone_one))
    np.testing.assert_array_equal(rigid, (alone_one | alone_two) & ~demoted)


def test_rigid_cells_of_a_body_never_touch_an_obstacle():
    """A dense disc 0.3 cells above a fixed block: its rigid cells keep one cell (a side or a
    corner) away from every cell the block cuts, and only the cells next to it are fluid."""
    rigid, _, obstacle = _rigid_and_owner(0.5, 0.1 + 0.1 + 0.3 * 0.02, BLOCK)
    assert rigid.any() and not (_touching(obstacle) & rigid).any()
    far, _, _ = _rigid_and_owner(0.5, 0.1 + 0.1 + 5.3 * 0.02, BLOCK)
    alone = np.roll(far, -5, axis=1)  # the disc 5 cells higher, shifted back
    np.testing.assert_array_equal(rigid, alone & ~_touching(obstacle))


def test_no_cell_along_a_wall_is_rigid():
    """A dense disc 0.3 cells above the no-slip floor: the cells of the bottom row it cuts are
    fluid (a rigid cell there would lock to the wall), and only those: the rest is its rigid
    set 5 cells higher, shifted back."""
    rigid, _, _ = _rigid_and_owner(0.5, 0.1 + 0.3 * 0.02, "")
    assert rigid.any() and not rigid[:, 0].any()
    far, _, _ = _rigid_and_owner(0.5, 0.1 + 5.3 * 0.02, "")
    alone = np.roll(far, -5, axis=1)
    alone[:, 0] = False
    np.testing.assert_array_equal(rigid, alone)


def test_a_body_holds_no_mass_along_a_wall():
    """The dense disc 0.3 cells above the no-slip floor: its cells of the bottom row hold the
    air alone (they are fluid, and the body's mass there would be dense fluid outside its rigid
    motion); every other cell holds the volume blend φ ρ_s + (1 − φ) ρ_a. Both are a few
    floating-point operations on the same numbers: 1e-14 is round-off's bound."""
    sim = Simulation(Case.from_text(DENSE_DISC.format(x=0.5, y=0.1 + 0.3 * 0.02, other="")), quiet=True)
    rho, phi, air = sim.current_materials.rho_c, sim.solid.bodies, sim.air.density
    assert phi[:, 0].max() > 0.5
    np.testing.assert_allclose(rho[:, 0], air, rtol=1e-14)
    np.testing.assert_allclose(rho[:, 1:], (phi * 2500.0 + (1.0 - phi) * air)[:, 1:], rtol=1e-14)


def test_a_held_body_keeps_its_mass_along_a_wall():
    """The same disc held in place: it does not move, so nothing pumps its bottom row, and its
    load is its whole weight: every cell holds the volume blend (round-off as above)."""
    text = DENSE_DISC.format(x=0.5, y=0.1 + 0.3 * 0.02, other='motion = "held"')
    sim = Simulation(Case.from_text(text), quiet=True)
    rho, phi, air = sim.current_materials.rho_c, sim.solid.bodies, sim.air.density
    np.testing.assert_allclose(rho, phi * 2500.0 + (1.0 - phi) * air, rtol=1e-14)


SPINNING_ON_THE_FLOOR = """
name = "spinning-disc-on-the-floor"
[domain]
size = [1.0, 0.3]
cells = [100, 30]
[physics]
gravity = [0.0, -9.81]
[time]
end = 0.1
dt_max = 0.002
[solver]
scheme = "{scheme}"
[collision]
restitution = 0.0
friction = 0.0
[[body]]
shape = "disc"
radius = 0.05
center = [0.5, 0.0505]
spin = 15.0
density = 2500.0
[output]
fields = false
"""


@pytest.mark.parametrize("scheme", ["projection", "augmented-lagrangian"])
def test_a_frictionless_disc_resting_on_the_floor_keeps_its_spin(scheme):
    """A disc at 15 rad/s resting on the floor (0.05 cells off it, 5 cells per radius) with no
    friction: nothing but the air's viscous torque, 4 π μ_a R² ω, a relative rate of 2e-5 /s,
    acts on its spin. From the first step (whose rigid fit of the staircase takes 3.6e-4 of the
    case's spin, 2.3e-4 far from walls: the discrete inertia, once) to 0.1 s it may lose 1e-4
    of it (a rate of 1e-3 /s, five times the 1.9e-4 /s the staircase rim takes from a disc far
    from walls; measured 4.2e-5 and 3.6e-5 of it). It stays at rest: its centre moves less than
    0.01 cell (measured 9e-4 cell)."""
    sim = Simulation(Case.from_text(SPINNING_ON_THE_FLOOR.format(scheme=scheme)), quiet=True)
    state = sim.ensemble.state
    start = state.X[0].copy()
    sim.advance(sim.next_dt())
    first = state.omega[0]
    while sim.state.t < sim.case.time.end - 1e-12:
        sim.advance(sim.next_dt())
    assert state.omega[0] == pytest.approx(first, rel=1e-4)
    assert np.abs(state.X[0] - start).max() < 0.01 * 0.01


def test_a_body_overlapping_an_obstacle_gives_its_fluid_no_more_than_the_cell():
    """A cell a body holds all but 1e-8 of, overlapped by 1 % of an obstacle (a block resting on
    a slope), parted from the body's rigid cells by the obstacle next to it: its fluid is at most
    its room, so its viscosity is the water's (0.01 μ_w / 1e-8 = 1e3 Pa s without the cap)."""
    grid = Grid(4, 4, 0.4, 0.4)
    bodies, obstacle = np.zeros((4, 4)), np.zeros((4, 4))
    bodies[1, 1], obstacle[1, 1] = 1.0 - 1e-8, 0.01
    obstacle[2, :] = 1.0
    owner = np.where(bodies > 0.0, 1, 0).astype(np.int32)
    solid = SolidField(
        np.minimum(bodies + obstacle, 1.0), bodies, 2000.0 * bodies, 1e-3 * bodies, obstacle, owner, [], owner
    )
    materials = mix(grid, np.zeros((4, 4)), AIR, WATER, solid)
    assert not materials.rigid[1, 1]
    assert materials.mu_c[1, 1] == pytest.approx(WATER.viscosity, rel=1e-12)


def test_corner_viscosity_of_four_fluid_cells_is_the_rule_at_every_corner():
    """The fast path (an interior corner of four fluid cells) gives the general rule's
    value bit for bit, and the rule holds at the rigid, mixed and boundary corners."""
    rng = np.random.default_rng(3)
    cell = rng.uniform(1e-5, 1e3, (9, 7))
    rigid = rng.uniform(size=(9, 7)) < 0.3
    corners = corner_viscosity(cell, rigid)
    expected = [[corner_value(cell, rigid, i, j) for j in range(8)] for i in range(10)]
    np.testing.assert_array_equal(corners, np.array(expected))
    fluid = corner_viscosity(cell, np.zeros_like(rigid))
    np.testing.assert_array_equal(
        fluid[1:-1, 1:-1], (cell[:-1, :-1] + cell[:-1, 1:] + cell[1:, :-1] + cell[1:, 1:]) / 4
    )


@pytest.mark.usefixtures("threads")
def test_the_mixing_kernels_on_the_threads_are_their_serial_loops():
    """On 163 x 127 cells (above PARALLEL_CELLS: a row per thread) every mixing kernel gives what
    its row loop gives over all rows in one pass, bit for bit: each cell is the same
    expression whichever thread holds its row (blockwave.threads)."""
    from blockwave import materials as m

    random = np.random.default_rng(21)
    nx, ny = 163, 127
    water, bodies, obstacle = (random.uniform(0.0, 1.0, (nx, ny)) * f for f in (0.5, 0.4, 0.1))
    bodies[::5] = 0.0
    body_sum, held = bodies * random.uniform(500.0, 3000.0, (nx, ny)), random.random((nx, ny)) < 0.2
    walls = np.array([True, True, True, False])
    rigid = m.rigid_by_mass(water, bodies, obstacle, body_sum, 1.2, 1000.0)
    serial = np.zeros_like(rigid)
    m._rigid_rows(water, bodies, obstacle, body_sum, 1.2, 1000.0, serial, 0, nx)
    np.testing.assert_array_equal(rigid, serial)
    assert rigid.any() and not rigid.all()
    cases = [
        (m._blend(water, 1.2, 1000.0), m._blend_rows, (water, 1.2, 1000.0)),
        (
            m._blend_solid(water, bodies, obstacle, body_sum, 1.2, 1000.0, walls, held),
            m._blend_solid_rows,
            (water, bodies, obstacle, body_sum, (1.2, 1000.0), walls, held),
        ),
        (
            m._rigid_or_fluid_viscosity(water, bodies, obstacle, body_sum, rigid, 1.8e-5, 1e-3),
            m._viscosity_rows,
            (water, bodies, obstacle, body_sum, rigid, 1.8e-5, 1e-3),
        ),
    ]
    for parallel, rows, arguments in cases:
        expected = np.full((nx, ny), np.nan)
        rows(*arguments, expected, 0, nx)
        np.testing.assert_array_equal(parallel, expected)
    mu = cases[2][0]
    for axis, shape in ((0, (nx + 1, ny)), (1, (nx, ny + 1))):
        expected = np.full(shape, np.nan)
        m._face_mean_rows(mu, axis, expected, 0, shape[0])
        np.testing.assert_array_equal(m.face_mean(mu, axis), expected)
    corners = m.corner_viscosity(mu, rigid)
    expected = corners.copy()
    expected[1:-1, 1:-1] = np.nan
    m._inner_corner_rows(mu, rigid, expected, 1, nx)
    np.testing.assert_array_equal(corners, expected)
