"""Redistribution of water over a cell's capacity 1 - Cs: conservation, bounds, locality."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.bodies.rasterise import solid_fraction
from blockwave.bodies.shapes import Disc
from blockwave.grid import Grid
from blockwave.vof import advect, excess_volume, redistribute_excess, water_volume

GRID = Grid(48, 48, 1.0, 1.0)
SURFACE = 0.6  # still water level, mid-row: 0.6 / (1/48) = 28.8 rows


def solid(center, grid=GRID, radius=0.12):
    cs = np.zeros((grid.nx, grid.ny))
    footprint = solid_fraction(Disc(radius), center, 0.0, grid)
    cs[footprint.window] += footprint.values
    return np.minimum(cs, 1.0)


def still_water(cs, grid=GRID, level=SURFACE):
    """Water up to y = level in the fluid part of each cell (a flat surface, exact per row)."""
    rows = np.clip(level / grid.dy - np.arange(grid.ny), 0.0, 1.0)  # water fraction of row j
    return np.minimum(rows[None, :] * np.ones((grid.nx, 1)), 1.0 - cs)


@pytest.mark.parametrize("shift", [(0.0, -1.0), (1.0, 0.0), (0.7, -0.4)])
def test_disc_moved_one_cell_into_water(shift):
    """A half-submerged disc moves one cell down (or sideways) into still water: the water
    its new position covers is put into cells with room, none is lost, and C <= 1 - Cs."""
    start = np.array([0.5, SURFACE - 0.02])
    end = start + np.array(shift) * GRID.dx
    C = still_water(solid(start))
    kappa = 1.0 - solid(end)
    overlap = excess_volume(C, kappa, GRID)
    assert overlap > 0.3 * GRID.cell_area  # a real overlap, not round-off
    new, moved = redistribute_excess(C, kappa, GRID)
    assert abs(new.sum() - C.sum()) <= 1e-14 * C.sum()
    assert new.max() >= 0.0 and (new - kappa).max() <= 1e-15 and new.min() >= 0.0
    assert moved == pytest.approx(overlap, rel=1e-12)
    assert excess_volume(new, kappa, GRID) <= 1e-15
    # nearest room first: the deepest overlap cell lies `depth` rows under the surface, where
    # the first room is, so no receiver is further than that (Chebyshev) from an overlap cell
    donors = np.argwhere(C > kappa)
    depth = int(np.ceil(SURFACE / GRID.dy)) - donors[:, 1].min()
    for i, j in np.argwhere(new > C):
        assert np.abs(donors - [i, j]).max(axis=1).min() <= depth
    # and only into cells that had room
    received = new > C
    assert np.all(C[received] < kappa[received])


def test_submerged_disc_finds_far_room():
    """Deep under water the nearest room is the body's vacated cells: reached by growing the
    neighbourhood; with a small max_radius the excess stays (never deleted) and is reported."""
    start = np.array([0.4, 0.3])
    end = start + np.array([GRID.dx, 0.0])
    C = still_water(solid(start))
    kappa = 1.0 - solid(end)
    overlap = excess_volume(C, kappa, GRID)
    new, moved = redistribute_excess(C, kappa, GRID)
    assert moved == pytest.approx(overlap, rel=1e-12)
    assert (new - kappa).max() <= 1e-15 and new.min() >= 0.0
    assert abs(new.sum() - C.sum()) <= 1e-14 * C.sum()
    stuck, moved_small = redistribute_excess(C, kappa, GRID, max_radius=1)
    assert abs(stuck.sum() - C.sum()) <= 1e-14 * C.sum()
    assert moved_small + excess_volume(stuck, kappa, GRID) == pytest.approx(overlap, rel=1e-12)
    assert excess_volume(stuck, kappa, GRID) > 0.5 * overlap


def test_still_body_under_still_water_changes_nothing():
    """A body at rest under a flat surface, no flow: one step of advection with the capacity
    and the redistribution give back the very same array."""
    cs = solid((0.5, 0.3))
    C = still_water(cs)
    kappa = 1.0 - cs
    zero_u, zero_v = np.zeros((GRID.nx + 1, GRID.ny)), np.zeros((GRID.nx, GRID.ny + 1))
    stepped = advect(C, zero_u, zero_v, 0.01, GRID, [0] * 4, 0, capacity=kappa)
    assert np.array_equal(stepped, C)
    new, moved = redistribute_excess(stepped, kappa, GRID)
    assert np.array_equal(new, C) and moved == 0.0


def test_negative_round_off_is_filled_from_neighbours():
    C = still_water(np.zeros((GRID.nx, GRID.ny)))
    C[10, 40] = -3e-17  # air region: its nearest water is the surface, rows below
    C[20, 5] = -1e-16  # deep water
    new, moved = redistribute_excess(C, np.ones_like(C), GRID)
    assert new.min() >= 0.0 and new.max() <= 1.0 and moved == 0.0
    assert abs(new.sum() - C.sum()) <= 1e-14 * C.sum()


def test_sealed_cells_take_no_water():
    """A disc floating at its equator, the surface on a grid line, moves a tenth of a cell
    sideways: the water it displaces goes to the fluid cells beside it, none into the free
    room of its sealed (rigid, Cs >= 1/2) cells, whose water weighs on the body. The cells
    above the surface start dry and stay exactly dry (without ``sealed`` they take water)."""
    level = 24 * GRID.dy  # on a grid line
    start = np.array([0.5, level])
    end = start + np.array([0.1 * GRID.dx, 0.0])
    C = still_water(solid(start), level=level)
    cs = solid(end)
    kappa, sealed = 1.0 - cs, cs >= 0.5
    assert excess_volume(C, kappa, GRID) > 1e-3 * GRID.cell_area  # a real overlap
    new, moved = redistribute_excess(C, kappa, GRID, sealed=sealed)
    assert abs(new.sum() - C.sum()) <= 1e-14 * C.sum()
    assert (new - kappa).max() <= 1e-15 and new.min() >= 0.0
    assert np.all(new[sealed] <= C[sealed])  # they give, never take
    dry = sealed & (np.arange(GRID.ny)[None, :] >= 24) & (kappa > 0.0)  # sealed, with room, above the surface
    assert dry.any() and np.all(new[dry] == 0.0)
    unsealed, _ = redistribute_excess(C, kappa, GRID)
    assert unsealed[dry].sum() > 0.0


def test_a_cell_as_near_to_two_clusters_is_left_to_the_next_scan():
    """Four overfull cells in a row, a pair between two singles, a cell of room between each
    single and the pair: that room is as near to the pair as to the single. The field is
    mirror-symmetric about the middle grid line; so is the answer. The singles fill the room on
    their other side; the pair, walled in by the cells it ties for, gets them in the next scan (a
    tie given to the cluster the search reaches first fills the room between the left single and
    the pair from the single, 1/3 of it, and the right one from the pair, all of it)."""
    grid = Grid(10, 3, 1.0, 0.3)
    kappa = np.ones((10, 3))
    C = kappa.copy()  # rows 0 and 2 full: the only room is in row 1
    kappa[[2, 4, 5, 7], 1] = 0.5
    C[[2, 4, 5, 7], 1] = 0.55  # excess 0.05 each: 0.2 in all
    C[[3, 6], 1] = 0.9  # the tie cells: room 0.1 each
    C[[1, 8], 1] = 0.95  # room 0.05 each: the singles' other side
    new, moved = redistribute_excess(C, kappa, grid)
    assert np.abs(new - new[::-1]).max() <= 1e-15
    assert moved == pytest.approx(0.2 * grid.cell_area, rel=1e-12)
    assert np.allclose(new[[1, 3, 6, 8], 1], C[[1, 3, 6, 8], 1] + 0.05, rtol=0.0, atol=1e-15)


def test_round_off_excess_moves_only_itself():
    """A field mirror-symmetric but for a cell full to its room on one side that round-off put
    1e-14 over it, next to a real donor: left among the donors, it would start the cluster's
    rings from itself and bring room two cells away as near as the room next to the donor, so
    the two sides would pour differently (a difference of 0.025 of a cell here); moved after the
    others, it changes the answer by its own 1e-14."""
    grid = Grid(10, 4, 1.0, 0.4)
    kappa = np.ones((10, 4))
    C = kappa.copy()
    kappa[[2, 7], 1] = 0.5
    C[[2, 7], 1] = 0.55  # the donors: excess 0.05 each
    kappa[[3, 6], 2] = 0.5
    C[[3, 6], 2] = 0.5  # full to their room, diagonal to the donors
    C[3, 2] += 1e-14  # ... but one side over it by round-off
    C[[1, 8], 1] = 0.95  # room 0.05 next to each donor
    C[[4, 5], 2] = 0.95  # and room 0.05 next to the full cells
    new, _ = redistribute_excess(C, kappa, grid)
    assert np.abs(new - new[::-1]).max() <= 3e-14
    assert new[[1, 8], 1] == pytest.approx([1.0, 1.0], abs=1e-13)  # the donors' excess fills the room next door


def test_a_sealed_cells_round_off_trace_does_not_open_it():
    """A donor with two ways to room two cells away: up through a full cell, or sideways through a
    sealed cell, which is crossed only while it holds water. With 1e-13 of water in it (round-off of
    the advection, on one side of a disc and not on the other) it must stay shut: the excess all goes
    up, as with the sealed cell dry (crossed, it would split the excess between the two rooms)."""
    grid = Grid(3, 3, 0.3, 0.3)
    kappa = np.zeros((3, 3))
    C = np.zeros((3, 3))
    kappa[0, 0], C[0, 0] = 0.5, 0.6  # the donor: excess 0.1
    kappa[1, 0] = 0.5  # the sealed cell
    kappa[2, 0] = 1.0  # room beyond it
    kappa[0, 1], C[0, 1] = 1.0, 1.0  # a full cell above the donor
    kappa[0, 2] = 1.0  # room above that
    sealed = np.zeros((3, 3), dtype=bool)
    sealed[1, 0] = True
    dry, _ = redistribute_excess(C, kappa, grid, sealed=sealed)
    C[1, 0] = 1e-13
    trace, _ = redistribute_excess(C, kappa, grid, sealed=sealed)
    assert dry[0, 2] == pytest.approx(0.1, abs=1e-15) and dry[2, 0] == 0.0
    assert trace[0, 2] == pytest.approx(0.1, abs=1e-12) and trace[2, 0] <= 1e-12


def test_input_is_untouched_and_shapes_checked():
    C = np.full((GRID.nx, GRID.ny), 0.5)
    kappa = np.full_like(C, 0.25)
    before = C.copy()
    redistribute_excess(C, kappa, GRID)
    assert np.array_equal(C, before)
    with pytest.raises(ValueError, match="must both be"):
        redistribute_excess(C[:, :-1], kappa[:, :-1], GRID)


@st.composite
def fields(draw):
    """Random capacities (some pure fluid, optionally some pure solid cells), water within
    them, then overfilled cells (up to +1) and negative ones (-1e-3 .. round-off)."""
    nx = draw(st.integers(2, 24))
    ny = draw(st.integers(2, 24))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kappa = rng.uniform(0.0, 1.0, (nx, ny))
    solids = draw(st.booleans())
    if solids:
        kappa[rng.random((nx, ny)) < draw(st.floats(0.0, 0.5))] = 0.0
    kappa[rng.random((nx, ny)) < draw(st.floats(0.0, 0.5))] = 1.0
    C = kappa * rng.uniform(0.0, 1.0, (nx, ny))
    over = rng.random((nx, ny)) < draw(st.floats(0.0, 0.3))
    C[over] += rng.uniform(0.0, draw(st.floats(1e-16, 1.0)), over.sum())
    under = rng.random((nx, ny)) < draw(st.floats(0.0, 0.3))
    C[under] = -rng.uniform(0.0, draw(st.floats(1e-17, 1e-3)), under.sum())
    return Grid(nx, ny, 1.0, ny / nx), C, kappa, solids


@settings(max_examples=400, deadline=None)
@given(fields())
def test_conserves_and_bounds_random_fields(case):
    """Always: sum C kept to 1e-14 relative, the moved volume is what left the overfull
    cells. Without pure-solid cells (every cell is reachable through the fluid): all excess
    is placed when the domain has room for it, and all deficits filled when it has water.
    With them, cells walled in by solid may keep theirs (nothing crosses a body)."""
    grid, C, kappa, solids = case
    new, moved = redistribute_excess(C, kappa, grid)
    assert abs(new.sum() - C.sum()) <= 1e-14 * np.abs(C).sum()
    assert water_volume(new, grid) == pytest.approx(water_volume(C, grid), rel=1e-14, abs=1e-15)
    overlap = excess_volume(C, kappa, grid)
    left = excess_volume(new, kappa, grid)
    assert moved == pytest.approx(overlap - left, rel=1e-12, abs=1e-15)
    assert left <= overlap * (1.0 + 1e-12) + 1e-15  # never more excess than before
    if solids:
        return
    room = np.maximum(kappa - np.maximum(C, 0.0), 0.0).sum()
    excess = np.maximum(C - kappa, 0.0).sum()
    if room >= excess * (1.0 + 1e-9) + 1e-12:
        assert (new - kappa).max() <= 1e-15
    else:  # the domain is full: no cell keeps room while excess remains
        assert (kappa - new).max() <= 1e-12
    water = np.maximum(C, 0.0).sum()
    if water >= np.maximum(-C, 0.0).sum() * (1.0 + 1e-9) + 1e-12:
        assert new.min() >= -1e-16
