"""Split geometric VOF advection: exactness, boundaries, and the two classic benchmarks.

Error measure of both benchmarks: E = sum |C(T) - C(0)| dx dy, the L1 error of Rider &
Kothe (1998) (Xie & Xiao 2017, JCP 349, eq. (34)); for Zalesak's disc it is divided by
the initial water volume, as Rudman (1997) does, to compare with his table.
"""

import time

import numpy as np
import pytest

from blockwave.constants import PARALLEL_CELLS
from blockwave.grid import INFLOW, NO_SLIP, OPEN, Grid
from blockwave.vof import advect, max_cfl, reconstruction_fraction, water_volume

SUB = 16  # sub-samples per cell and direction for the initial fractions


def sampled_fractions(grid, inside):
    """Cell fractions of the region inside(x, y) from SUB x SUB midpoint samples per cell."""
    X, Y = grid.centres()
    offsets = (np.arange(SUB) + 0.5) / SUB - 0.5
    C = np.zeros((grid.nx, grid.ny))
    for a in offsets:
        for b in offsets:
            C += inside(X + a * grid.dx, Y + b * grid.dy)
    return C / SUB**2


def face_velocities(psi, grid):
    """(u, v) = (dpsi/dy, -dpsi/dx) on the MAC faces from psi at the corners:
    divergence free to round-off, cell by cell."""
    u = (psi[:, 1:] - psi[:, :-1]) / grid.dy
    v = -(psi[1:, :] - psi[:-1, :]) / grid.dx
    return u, v


def corners(grid):
    return np.meshgrid(grid.xf, grid.yf, indexing="ij")


def divergence(u, v, grid):
    return (u[1:] - u[:-1]) / grid.dx + (v[:, 1:] - v[:, :-1]) / grid.dy


def test_max_cfl_and_refusal():
    grid = Grid(8, 4, 2.0, 1.0)  # dx = dy = 0.25
    u = np.zeros((9, 4))
    v = np.zeros((8, 5))
    u[3, 2] = -2.0
    v[1, 1] = 1.0
    assert max_cfl(u, v, 0.05, grid) == pytest.approx(0.4, rel=1e-15)  # 2 * 0.05 / 0.25
    C = np.zeros((8, 4))
    with pytest.raises(ValueError, match="CFL"):
        advect(C, u, v, 0.07, grid, [OPEN] * 4, 0)
    with pytest.raises(ValueError, match="shape"):
        advect(C[:, :3], u, v, 0.05, grid, [OPEN] * 4, 0)


def test_input_is_untouched():
    grid = Grid(16, 16, 1.0, 1.0)
    C = sampled_fractions(grid, lambda x, y: (x - 0.5) ** 2 + (y - 0.5) ** 2 < 0.09)
    X, Y = corners(grid)
    u, v = face_velocities(np.sin(np.pi * X) ** 2 * np.sin(np.pi * Y) ** 2, grid)
    before = C.copy()
    advect(C, u, v, 0.4 * grid.dx / max(np.abs(u).max(), np.abs(v).max()), grid, [NO_SLIP] * 4, 0)
    assert np.array_equal(C, before)


def test_bands_translate_by_whole_cells():
    """At CFL 1/2 two steps move a band by exactly one cell: its edges are straight lines,
    which PLIC reconstructs exactly (a corner would not be)."""
    grid = Grid(20, 16, 1.0, 0.8)
    dt = 0.5 * grid.dx  # |u| = |v| = 1: CFL 1/2 in both directions
    still_u, still_v = np.zeros((21, 16)), np.zeros((20, 17))
    for axis, (u, v) in enumerate([(np.ones((21, 16)), still_v), (still_u, -np.ones((20, 17)))]):
        C = np.zeros((20, 16))
        band = np.s_[4:9, :] if axis == 0 else np.s_[:, 6:10]
        C[band] = 1.0
        for k in range(4):
            C = advect(C, u, v, dt, grid, [OPEN] * 4, k)
        expected = np.zeros((20, 16))
        expected[np.s_[6:11, :] if axis == 0 else np.s_[:, 4:8]] = 1.0  # two cells on
        # axis-aligned lines: fluxes are products of exact fractions
        assert np.abs(C - expected).max() <= 1e-14


def test_sweep_order_alternates():
    """Even steps sweep x first, odd steps y first: swapping the axes of the problem and
    the parity of the step gives the transposed result."""
    grid = Grid(24, 24, 1.0, 1.0)
    C = sampled_fractions(grid, lambda x, y: (x - 0.4) ** 2 + (y - 0.6) ** 2 < 0.04)
    X, Y = corners(grid)
    u, v = face_velocities(np.sin(np.pi * X) ** 2 * np.sin(np.pi * Y) ** 2 / np.pi, grid)
    dt = 0.45 * grid.dx / max(np.abs(u).max(), np.abs(v).max())
    even = advect(C, u, v, dt, grid, [NO_SLIP] * 4, 0)
    odd_transposed = advect(C.T, v.T, u.T, dt, grid, [NO_SLIP] * 4, 1).T
    # the same arithmetic in the same order: equal to round-off of the MYC choice
    assert np.abs(even - odd_transposed).max() <= 1e-14
    assert np.abs(even - advect(C, u, v, dt, grid, [NO_SLIP] * 4, 1)).max() > 1e-6


@pytest.mark.parametrize(
    "sides",
    [(False, False, False, False), (True, True, False, False), (True, True, True, False), (False, True, False, True)],
)
def test_row_and_line_sweeps_give_the_same_numbers(sides):
    """The x sweep's loop (row by row) and the y sweep's (line by line) are two memory
    orders of one update: on the same arrays, in either layout, the same bits, with F
    aliasing C (no solids) or not."""
    from blockwave.vof.advect import _frozen_indicator, _sweep_lines, _sweep_rows
    from blockwave.vof.plic import fill_lines

    rng = np.random.default_rng(3)
    C = np.clip(rng.uniform(-0.3, 1.3, (11, 7)), 0.0, 1.0)
    uf = rng.uniform(-0.4, 0.4, (12, 7))
    lines = [np.empty_like(C) for _ in range(3)]
    fill_lines(C, 1.0, 1.0, *lines, True)
    cc = _frozen_indicator(C, None)
    for layout in (np.ascontiguousarray, np.asfortranarray):
        args = [layout(a) for a in (C, *lines, uf, cc)]
        results = []
        for sweep, aliased in ((_sweep_rows, True), (_sweep_lines, True), (_sweep_rows, False), (_sweep_lines, False)):
            c, edge = args[0].copy(order="A"), np.empty((2, 7))
            sweep(c, c if aliased else args[0], *args[1:4], args[4], args[5], 1.0, 1.0, 1.0, *sides, edge)
            results.append((c, edge))
        for c, edge in results[1:]:
            assert np.array_equal(c, results[0][0]) and np.array_equal(edge, results[0][1])


def test_open_sides_let_water_out_and_air_in_inflow_sides_let_water_in():
    """Uniform flow to the right. An inflow left side brings in the fraction of its interior cell,
    an open left side (the atmosphere) only air; the open right side lets the donor cells' water
    out. Exact: the volume changes by what crossed the sides, full cells move whole cells' fluxes."""
    grid = Grid(10, 4, 1.0, 0.4)
    U = 2.0
    u, v = np.full((11, 4), U), np.zeros((10, 5))
    dt = 0.25 * grid.dx / U
    step_volume = U * dt * grid.ly
    for left, entered in ((INFLOW, 4 * step_volume), (OPEN, 0.0)):
        C = np.zeros((10, 4))
        C[0] = 1.0  # next to the left side
        C[8:] = 1.0  # leaves through the right side
        volume = water_volume(C, grid)
        for k in range(4):
            C = advect(C, u, v, dt, grid, [left, OPEN, NO_SLIP, NO_SLIP], k)
        assert water_volume(C, grid) == pytest.approx(volume + entered - 4 * step_volume, abs=1e-15)
        assert C[9].min() == 1.0  # full cells fed by full neighbours stay exactly full
        if left == INFLOW:
            assert C[0].min() == 1.0


def test_closed_sides_pass_no_water():
    grid = Grid(8, 4, 1.0, 0.5)
    C = np.zeros((8, 4))
    C[7] = 1.0  # against the right wall
    u, v = np.full((9, 4), 1.0), np.zeros((8, 5))  # the wall face velocity is ignored
    C = advect(C, u, v, 0.25 * grid.dx, grid, [NO_SLIP] * 4, 0)
    # nothing leaves through the wall and nothing is fluxed from empty cells: exact
    assert C[7].min() == 1.0 and np.abs(C[:6]).max() == 0.0


def run(C0, velocity, dt, steps, grid, kinds):
    """Advance C0 through the steps; velocity(t) gives the faces at the step's middle."""
    C = C0
    cfl = 0.0
    start = time.perf_counter()
    for k in range(steps):
        u, v = velocity((k + 0.5) * dt)
        cfl = max(cfl, max_cfl(u, v, dt, grid))
        C = advect(C, u, v, dt, grid, kinds, k)
    return C, cfl, time.perf_counter() - start


def check_conservative_and_bounded(C0, C, grid):
    volume_error = abs(water_volume(C, grid) - water_volume(C0, grid)) / water_volume(C0, grid)
    # divergence free to round-off and telescoping fluxes: volume kept to round-off of the
    # sum over 16384 cells through ~1000 steps (observed ~1e-16)
    assert volume_error <= 1e-12
    # Weymouth & Yue: bounded without clipping for CFL <= 1/2, up to round-off
    assert C.min() >= -1e-12 and C.max() <= 1.0 + 1e-12
    return volume_error


@pytest.mark.slow
def test_zalesak_slotted_disc():
    """Zalesak's slotted disc: unit square, radius 0.15 at (0.5, 0.75), slot 0.05 wide
    reaching 0.25 up from the bottom of the disc, one rigid revolution about (0.5, 0.5),
    128^2, CFL 0.499. The velocity crosses the walls, so all sides are open (the disc never
    comes near them).

    Published PLIC value (same test in Rudman's set-up, error normalised by the initial
    volume): Youngs' PLIC, split advection, E = 1.09e-2 on 200^2 (Rudman 1997, IJNMF 24,
    671-691, as tabulated by Xie & Xiao 2017, JCP 349, Table 8; there ELVIRA, Aulisa et al.
    2003, gives 1.00e-2). That disc spans 25 cells in radius, ours 19.2 (slot about 6 cells
    wide in both), so the 2x margin also covers the coarser grid. The CFL number of those
    runs is not restated in the table. For this very geometry the same paper (Table 7,
    CFL 0.25) gives only algebraic THINC values: 3.22e-2 on 100^2, 1.67e-2 on 200^2.
    """
    n = 128
    grid = Grid(n, n, 1.0, 1.0)

    def disc(x, y):
        in_slot = (np.abs(x - 0.5) <= 0.025) & (y <= 0.85)
        return ((x - 0.5) ** 2 + (y - 0.75) ** 2 <= 0.15**2) & ~in_slot

    C0 = sampled_fractions(grid, disc)
    X, Y = corners(grid)
    omega = 2.0 * np.pi  # one revolution in unit time
    u, v = face_velocities(-0.5 * omega * ((X - 0.5) ** 2 + (Y - 0.5) ** 2), grid)
    assert np.abs(divergence(u, v, grid)).max() <= 1e-12  # exactly zero in practice
    steps = 800
    C, cfl, seconds = run(C0, lambda t: (u, v), 1.0 / steps, steps, grid, [OPEN] * 4)
    volume_error = check_conservative_and_bounded(C0, C, grid)
    E = np.abs(C - C0).sum() * grid.cell_area / water_volume(C0, grid)
    print(
        f"\nZalesak 128^2: CFL {cfl:.3f}, {steps} steps in {seconds:.2f} s, "
        f"volume error {volume_error:.2e}, E/V0 {E:.3e} (Rudman Youngs 1.09e-2)"
    )
    assert E <= 2.0 * 1.09e-2


@pytest.mark.slow
def test_rider_kothe_single_vortex():
    """Rider & Kothe's single vortex: circle radius 0.15 at (0.5, 0.75) in the unit square,
    psi = sin^2(pi x) sin^2(pi y) / pi * cos(pi t / T), T = 8, run to t = T (the flow
    reverses at T/2), 128^2, peak CFL 0.4998, closed walls.

    Published PLIC value, same test and error: E = 1.44e-3 on 128^2 (Rider & Kothe 1998,
    JCP 141, 112-152, unsplit advection with Puckett's reconstruction; tabulated by Xie &
    Xiao 2017, JCP 349, Table 9, where split Stream/Youngs, Harvie & Fletcher 2000, gives
    2.16e-3). The CFL number of those runs is not restated in the table.
    """
    n = 128
    grid = Grid(n, n, 1.0, 1.0)
    C0 = sampled_fractions(grid, lambda x, y: (x - 0.5) ** 2 + (y - 0.75) ** 2 <= 0.15**2)
    X, Y = corners(grid)
    period = 8.0
    u0, v0 = face_velocities(np.sin(np.pi * X) ** 2 * np.sin(np.pi * Y) ** 2 / np.pi, grid)
    steps = 2048  # dt = 1/256: peak |u| dt / dx just below 1/2
    C, cfl, seconds = run(
        C0,
        lambda t: (np.cos(np.pi * t / period) * u0, np.cos(np.pi * t / period) * v0),
        period / steps,
        steps,
        grid,
        [NO_SLIP] * 4,
    )
    volume_error = check_conservative_and_bounded(C0, C, grid)
    E = np.abs(C - C0).sum() * grid.cell_area
    print(
        f"\nRider-Kothe vortex 128^2, T = 8: CFL {cfl:.4f}, {steps} steps in {seconds:.2f} s, "
        f"volume error {volume_error:.2e}, E {E:.3e} (Rider & Kothe 1.44e-3)"
    )
    assert E <= 2.0 * 1.44e-3


def test_unit_capacity_reproduces_the_plain_scheme_bit_for_bit():
    """capacity = 1 everywhere: F = C / 1 = C and c_c = (C >= 1/2) exactly, so every step is
    the same arithmetic as without solids (single vortex, walls, both sweep orders)."""
    grid = Grid(32, 32, 1.0, 1.0)
    C0 = sampled_fractions(grid, lambda x, y: (x - 0.5) ** 2 + (y - 0.75) ** 2 <= 0.15**2)
    X, Y = corners(grid)
    u, v = face_velocities(np.sin(np.pi * X) ** 2 * np.sin(np.pi * Y) ** 2 / np.pi, grid)
    dt = 0.45 * grid.dx / max(np.abs(u).max(), np.abs(v).max())
    plain, unit = C0, C0
    ones = np.ones_like(C0)
    for k in range(40):
        plain = advect(plain, u, v, dt, grid, [NO_SLIP] * 4, k)
        unit = advect(unit, u, v, dt, grid, [NO_SLIP] * 4, k, capacity=ones)
        assert np.array_equal(plain, unit)
    assert np.abs(plain - C0).max() > 0.1  # it did move
    with pytest.raises(ValueError, match="capacity"):
        advect(C0, u, v, dt, grid, [NO_SLIP] * 4, 0, capacity=ones[:, :-1])


def _blocked_rotation(grid, block, width):
    """Rigid rotation about the centre of the unit square (psi0 = -pi r^2, one revolution per
    unit time), made to go round a static solid: psi = psi_b + (psi0 - psi_b) m(d), with d the
    distance of a corner from the solid and m = min(d / width, 1)^2. psi is constant (psi_b) on
    every corner inside or on the solid, so each face with both corners there has velocity
    zero: the flow does not cross the solid, and (from psi) is divergence free to round-off."""
    X, Y = corners(grid)
    psi0 = -np.pi * ((X - 0.5) ** 2 + (Y - 0.5) ** 2)
    (x0, x1), (y0, y1) = block
    d = np.hypot(np.maximum(np.maximum(x0 - X, X - x1), 0.0), np.maximum(np.maximum(y0 - Y, Y - y1), 0.0))
    psi_b = -np.pi * (0.5 * (x0 + x1) - 0.5) ** 2 - np.pi * (0.5 * (y0 + y1) - 0.5) ** 2
    return face_velocities(psi_b + (psi0 - psi_b) * np.minimum(d / width, 1.0) ** 2, grid)


def test_static_solid_keeps_water_out():
    """A disc of water rotates into a static rectangular solid that does not line up with the
    cells (cut cells on its edges). The flow goes round the solid with zero velocity on the
    faces inside it, and reaches the cut cells (m ramps up over 0.02, about 1.3 cells). After
    each step the overshoot is redistributed. Measured: pure-solid cells stay exactly dry
    (no flux, no correction there), cut cells do overfill (a few 1e-2) and are brought back
    to C <= 1 - Cs to round-off, and the water volume is conserved to round-off."""
    from blockwave.bodies.rasterise import solid_fraction
    from blockwave.bodies.shapes import Polygon
    from blockwave.vof import redistribute_excess

    n = 64
    grid = Grid(n, n, 1.0, 1.0)
    block = ((0.40 + 0.3 * grid.dx, 0.60 + 0.4 * grid.dx), (0.17 + 0.6 * grid.dy, 0.27 + 0.3 * grid.dy))
    (x0, x1), (y0, y1) = block
    rect = Polygon.rectangle(x1 - x0, y1 - y0)
    footprint = solid_fraction(rect, ((x0 + x1) / 2, (y0 + y1) / 2), 0.0, grid)
    cs = np.zeros((n, n))
    cs[footprint.window] += footprint.values
    kappa = 1.0 - cs
    assert (kappa == 0.0).sum() > 30 and ((kappa > 0.0) & (kappa < 1.0)).sum() > 30
    u, v = _blocked_rotation(grid, block, width=0.02)
    assert np.abs(divergence(u, v, grid)).max() * grid.dx <= 1e-13
    C0 = sampled_fractions(grid, lambda x, y: (x - 0.5) ** 2 + (y - 0.75) ** 2 <= 0.15**2)
    C0 = np.minimum(C0, kappa)
    volume0 = water_volume(C0, grid)
    dt = 0.45 * grid.dx / max(np.abs(u).max(), np.abs(v).max())
    steps = int(0.6 / dt)  # a bit over half a revolution: the disc has run into the solid
    C, overshoot, moved = C0, 0.0, 0.0
    for k in range(steps):
        C = advect(C, u, v, dt, grid, [OPEN] * 4, k, capacity=kappa)
        assert np.all(C[kappa == 0.0] == 0.0)  # no flux into the solid, no correction there
        overshoot = max(overshoot, (C - kappa).max(), -C.min())
        C, m = redistribute_excess(C, kappa, grid)
        moved += m
        assert (C - kappa).max() <= 1e-15 and C.min() >= 0.0
    # the water did reach the solid: the cut cells hold some
    cut = (kappa > 0.0) & (kappa < 1.0)
    assert C[cut].sum() > 2.0 and (C[cut] > 0.01).sum() > 10
    assert overshoot > 1e-3  # cut cells did overfill (effective CFL |u| dt / (kappa dx)) ...
    assert moved > 0.0  # ... and the redistribution put it back
    volume_error = abs(water_volume(C, grid) - volume0) / volume0
    print(
        f"\nstatic solid 64^2, {steps} steps: volume error {volume_error:.2e}, "
        f"max overshoot before redistribution {overshoot:.2e}, moved {moved:.2e}"
    )
    assert volume_error <= 1e-13


def test_boundary_inflow_balances_an_open_domain():
    """Water leaving through an open side: Σ C changes by exactly the reported boundary
    flux (round-off, 1e-14 relative), so the run can tell outflow from loss."""
    grid = Grid(32, 16, 1.0, 0.5)
    X, Y = grid.centres()
    C = ((X > 0.6) & (Y < 0.3)).astype(float)
    u = np.full((33, 16), 0.4)  # uniform, divergence-free, out through the right side
    v = np.zeros((32, 17))
    kinds = np.array([OPEN, OPEN, NO_SLIP, NO_SLIP])
    inflow = np.zeros(1)
    before = water_volume(C, grid)
    for step in range(20):
        C = advect(C, u, v, 0.02, grid, kinds, step, boundary_inflow=inflow)
    assert inflow[0] < -0.01  # water did leave
    assert abs(water_volume(C, grid) - before - inflow[0]) <= 1e-14 * before


@pytest.mark.parametrize("sides", [(False, False, False, False), (True, True, True, False)])
def test_the_parallel_sweeps_and_lines_give_the_serial_numbers(sides):
    """The parallel forms (blocks of columns, a line per thread, a row of lines per thread) give
    the serial sweeps' bits on every thread count (blockwave.threads); the grid is wider than
    two column blocks and ends in a partial one."""
    import numba

    from blockwave.vof.advect import (
        COLUMN_BLOCK,
        _frozen_indicator,
        _sweep_lines,
        _sweep_lines_parallel,
        _sweep_rows,
        _sweep_rows_parallel,
    )
    from blockwave.vof.plic import fill_lines

    rng = np.random.default_rng(5)
    n, m = 23, 2 * COLUMN_BLOCK + 5
    C = np.clip(rng.uniform(-0.3, 1.3, (n, m)), 0.0, 1.0)
    uf = rng.uniform(-0.4, 0.4, (n + 1, m))
    lines = [np.empty_like(C) for _ in range(3)]
    fill_lines(C, 1.0, 1.0, *lines, True)
    parallel_lines = [np.empty_like(C) for _ in range(3)]
    for a, b in zip(lines, parallel_lines):
        b[:] = a
    before = numba.get_num_threads()
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(threads)
        fill_lines(C, 1.0, 1.0, *parallel_lines, False, True)
        serial_lines = [np.empty_like(C) for _ in range(3)]
        fill_lines(C, 1.0, 1.0, *serial_lines, False)
        assert all(np.array_equal(a, b) for a, b in zip(serial_lines, parallel_lines))
        cc = _frozen_indicator(C, None)
        for serial, parallel, layout in (
            (_sweep_rows, _sweep_rows_parallel, np.ascontiguousarray),
            (_sweep_lines, _sweep_lines_parallel, np.asfortranarray),
        ):
            args = [layout(a) for a in (C, *lines, uf, cc)]
            out = []
            for sweep in (serial, parallel):
                c, edge = args[0].copy(order="A"), np.empty((2, m))
                sweep(c, c, *args[1:4], args[4], args[5], 1.0, 1.0, 1.0, *sides, edge)
                out.append((c, edge))
            assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
            assert not np.array_equal(out[0][0], C)  # it did advect
    numba.set_num_threads(before)


def test_the_cell_passes_on_the_threads_are_numpys():
    """The frozen indicator and the reconstruction fraction, a row per thread on 163 x 127 cells
    (above PARALLEL_CELLS), bit for bit the NumPy expressions of the module's rules, on 1 and on
    every thread Numba may use."""
    import numba

    from blockwave.vof.advect import _fill_fraction, _frozen_indicator

    random = np.random.default_rng(12)
    C, kappa = random.uniform(0.0, 1.0, (163, 127)), random.uniform(0.0, 1.0, (163, 127))
    kappa[::7] = 0.0
    assert C.size >= PARALLEL_CELLS
    before = numba.get_num_threads()
    for count in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(count)
        np.testing.assert_array_equal(_frozen_indicator(C, None), C >= 0.5)
        np.testing.assert_array_equal(_frozen_indicator(C, kappa), (C >= 0.5 * kappa) & (kappa > 0.0))
        F = np.full_like(C, np.nan)
        _fill_fraction(C, kappa, F)
        np.testing.assert_array_equal(F, reconstruction_fraction(C, kappa))
    numba.set_num_threads(before)
