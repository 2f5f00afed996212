"""Keep the water fraction within each cell's capacity, conserving the water volume.

A cell holds water (fraction C), solid (Cs, rasterised exactly from the bodies every step)
and air in the rest, so the room for water is the capacity ``kappa = 1 - Cs``. After a step
a moving body's new Cs can overlap the advected water, ``C > kappa`` (the body has moved into
cells whose water the advection left in place), and split advection through cut cells can
leave small overshoots or round-off negatives. :func:`redistribute_excess` restores

    0 <= C <= kappa

by moving water between cells, never creating or deleting it: what the receivers get and
what the donors give are made to add up to the same floating-point number (the last of each
takes the rest), so ``sum C`` is unchanged up to the rounding of the updates (~1e-16
relative). Cells on the way between donors and receivers are not touched at all.

Excess. Let ``e_a = max(C_a - kappa_a, 0)`` be the excess and ``r_b = max(kappa_b - C_b, 0)``
the free room. Each scan:

1. Clusters: the cells over capacity, grouped into 8-connected clusters (typically one per
   body overlap); cluster k pools its excess, ``E_k = sum_a e_a``.
2. Growing neighbourhood: a breadth-first search from all clusters at once, over the
   4-neighbour graph and through fluid cells (kappa > 0) only, gives each cell its step
   distance ``d`` to the nearest cluster and which one that is. A cell as near to two clusters
   (a tie) is left to the next scan: none pours into it or grows through it (below, "Ties").
   A pure-solid cell may be a donor but is never crossed: no water passes through a body.
   Ring ``d`` of cluster k is its neighbourhood at distance d; ``max_radius`` bounds d.
3. Pour, nearest first: cluster k fills the cells with room it reached ring by ring. With
   ``E`` left and the ring's room ``R = sum_b r_b``: if ``E >= R`` each cell of the ring is
   filled to its capacity (``t_b = r_b``) and the next ring follows; otherwise each gets a
   share in proportion to its free room,

       t_b = E r_b / R     (the ring's last cell: what is left, so that sum t_b = E),

   and the pour ends.
4. The donors give what was placed, ``P_k = sum_b t_b``, in proportion to their excess,
   ``g_a = P_k e_a / E_k`` (the last donor: the rest, so that ``sum g_a = P_k``).

Scans repeat while excess remains and some moves (at most ``MAX_SCANS``), first for the cells
more than :data:`ROUND_OFF_EXCESS` over their room, then for all ("Ties"): a further scan is
needed where a cluster's rings ran out of room before another cluster's (it then reaches
further), where a tie walled a cluster in, or to move the ulp a filled cell can end above kappa
(``C + (kappa - C)`` rounded). What finds no room stays in place (reported by :func:`excess_volume`).

Cost. The search grows one ring at a time, each poured before the next is grown, and stops
when no cluster that still has water to place has cells in the newest ring (it alone could
take the next ring's room): the rings it leaves out would change nothing, so the numbers are
those of growing the whole reachable region first, bit for bit. Only the first scan reads
every cell (to find the donors); a later scan's donors are among the cells the previous one
touched. A call thus costs a few passes over the cells plus the cells reached, typically the
donors and one or two rings: round-off deficits and cut-cell overshoots find room next door.
Where a cluster finds no room (a deficit walled in by solid, an excess in a full domain) the
search covers the whole region it can reach within ``max_radius``.

Direction. The excess takes room-proportional shares of the nearest room, along the
shortest path through the fluid, with no direction to estimate: the body's cells have no
room (kappa = 0) and the water beside it has none either (C = kappa); the only room is on
the air side of the free surface, in partly filled cut cells, and in the cells the body has
just vacated, so the excess goes "outward" of the body by itself, to the nearest such room;
within a ring the shares do not depend on the order of the cells.

Ties. Which of two clusters a cell at the same distance from both belongs to cannot be told
from the geometry. Given to either (the first the search reaches, say), the two pour into
different rooms, and a field symmetric about a line whose clusters face each other across it
(the cut cells under a body heaving at the middle of a tank) is poured asymmetrically; the
asymmetry seeds a sway the body would not have (docs/measurements.md, "Floating releases: the
mirror symmetry, the sway stiffness and the surface on a grid line"). So a tied cell is given to
neither: this scan's clusters pour elsewhere, and the next scan's, fewer, reach it. Round-off
makes the same kind of choice: a cut cell full to its room is over it by 1e-14 on one side of
the line and not on the other, and so a donor, a cluster's bridge or the start of its rings on
one side only. So the scans first move the excess of the cells more than
:data:`ROUND_OFF_EXCESS` over their room, then the rest: round-off's excess moves only itself.
A field mirror-symmetric about a grid line then stays so, to round-off, unless round-off
itself decides a branch (a ring's room within an ulp of what is left to pour, an excess within
an ulp of the floor) (``tests/test_capacity.py``).

Deficit. Negative C (round-off of the advection) is the same problem for ``D = -C`` with
capacity 0, searched through the same fluid cells: the deficit ``max(-C_a, 0)`` is taken
from the nearest cells holding water, in proportion to their water ``max(C_b, 0)``, which
lowers no cell below 0 and raises none above its capacity. It runs after the excess, which
may already have filled negative cells (a negative cell has room ``kappa - C > kappa``).

Sealed cells. A cell that moves with a body (its rigid cells, :mod:`blockwave.materials`)
carries what it holds with the body, its weight on the body's faces. A body that moves
sideways pushes out the water it displaces from its submerged cells, and the nearest room is
the free room of its rigid cells just above the waterline: water poured there is lifted out
of the water onto the body, on its leading side, where no water round it bears it; a floating
disc, neutral in sway and roll, then drifts sideways and rolls ever faster (docs/
measurements.md, "Floating at rest"). So with ``sealed`` such a cell has room
``min(kappa, C)``: it gives its excess, takes none, and the excess goes to the fluid beside
it, the free surface. One that holds no more than round-off's trace (:data:`ROUND_OFF_EXCESS`)
has none: the search crosses it only while it holds water, and 1e-13 of it on one side of a body
and none on the other would open a path on one side only ("Ties").

Sources. The same idea, a conservative hand-over of what a small or over-full cut cell
cannot hold to its neighbours, is the redistribution of Chern & Colella (1987, LLNL report
UCRL-97200) and Colella, Graves, Keen & Modiano (2006, J. Comput. Phys. 211, 347-366) for
embedded-boundary finite volumes; here it is applied to the VOF fraction, in its simplest,
room-weighted form, with a neighbourhood grown through the fluid instead of a fixed stencil.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..grid import Grid

MAX_SCANS = 64
ROUND_OFF_EXCESS = 1e-10  # of a cell: an excess this small is round-off's, moved after the others ("Ties")
FRESH, CONTESTED = 1, 2  # marks of a cell of the ring being grown: reached once, reached by two clusters
_NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1))
_NEIGHBOURS_8 = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))

# The kernels work on flat views of the (nx, ny) arrays: cell (i, j) is index i * ny + j.


@njit(cache=True)
def _first_over(C, kappa):
    """The first cell over capacity, C > kappa, or -1 if there is none."""
    for a in range(C.size):
        if C[a] > kappa[a]:
            return a
    return -1


@njit(cache=True)
def _over_capacity(C, kappa, cells, seeds, floor):
    """The cells more than ``floor`` over capacity among ``cells``, in place into seeds in flat
    order; returns how many."""
    k = 0
    for a in cells:
        if C[a] - kappa[a] > floor:
            seeds[k] = a
            k += 1
    seeds[:k].sort()
    return k


@njit(cache=True)
def _clusters(C, kappa, m, label, queue, seeds, pool, count, floor):
    """Step 1: label the 8-connected clusters of cells more than ``floor`` over capacity, pool
    their excess. ``seeds``: all those cells, in flat order (the clusters' numbering); label
    must be -1 everywhere. Leaves the donors at the head of queue; returns (clusters, donors)."""
    n = C.size // m
    clusters = 0
    tail = 0
    for start in seeds:
        if label[start] >= 0:
            continue
        pool[clusters] = 0.0
        count[clusters] = 0
        label[start] = clusters
        head = tail
        queue[tail] = start
        tail += 1
        while head < tail:
            a = queue[head]
            head += 1
            p, q = a // m, a % m
            pool[clusters] += C[a] - kappa[a]
            count[clusters] += 1
            for di, dj in _NEIGHBOURS_8:
                ni, nj = p + di, q + dj
                b = ni * m + nj
                if 0 <= ni < n and 0 <= nj < m and label[b] < 0 and C[b] - kappa[b] > floor:
                    label[b] = clusters
                    queue[tail] = b
                    tail += 1
        clusters += 1
    return clusters, tail


@njit(cache=True)
def _grow_ring(passable, m, label, queue, start, end, crossing_solid, mark):
    """Step 2, one ring: append the cells next to ring queue[start:end] not reached yet (the
    next ring), each labelled with the cluster it was reached from; returns the new end. A cell
    of the new ring another cluster reaches too is marked :data:`CONTESTED` (module docstring,
    "Ties"): no cluster pours into it or grows through it. A pure-solid cell is reached (it may
    be a donor) but crossed only in ring 0, as a donor."""
    n = passable.size // m
    tail = end
    for r in range(start, end):
        a = queue[r]
        if not (crossing_solid or passable[a]) or mark[a] == CONTESTED:
            continue
        i, j = a // m, a % m
        for di, dj in _NEIGHBOURS:
            ni, nj = i + di, j + dj
            b = ni * m + nj
            if not (0 <= ni < n and 0 <= nj < m):
                continue
            if label[b] < 0:
                label[b] = label[a]
                mark[b] = FRESH
                queue[tail] = b
                tail += 1
            elif mark[b] == FRESH and label[b] != label[a]:
                mark[b] = CONTESTED
    for r in range(end, tail):
        if mark[queue[r]] == FRESH:
            mark[queue[r]] = 0
    return tail


@njit(cache=True)
def _pour_ring(
    C, kappa, label, mark, queue, start, end, remaining, placed, ring_room, ring_start, ring_count, in_ring, left
):
    """Step 3, one ring queue[start:end]: each cluster fills its cells of the ring to capacity
    or, with too little left, in proportion to their room. Returns the volume still left and
    how many clusters with some left have cells in the ring (only they can reach further).
    in_ring must be False on entry, and is on return."""
    for r in range(start, end):
        a = queue[r]
        room = kappa[a] - C[a] if mark[a] != CONTESTED else 0.0
        if room > 0.0:
            c = label[a]
            if ring_count[c] == 0:
                ring_start[c] = remaining[c]
            ring_room[c] += room
            ring_count[c] += 1
    for r in range(start, end):
        a = queue[r]
        room = kappa[a] - C[a] if mark[a] != CONTESTED else 0.0
        if room <= 0.0:
            continue
        c = label[a]
        ring_count[c] -= 1
        if remaining[c] <= 0.0:
            continue
        if ring_start[c] >= ring_room[c]:
            t = room  # enough for the whole ring: fill to capacity
        elif ring_count[c] > 0:
            t = ring_start[c] * (room / ring_room[c])  # room-proportional
        else:
            t = remaining[c]  # the last cell of the ring takes the rest
        t = min(t, remaining[c])
        C[a] += t
        remaining[c] -= t
        placed[c] += t
        left -= t
    live = 0
    for r in range(start, end):
        c = label[queue[r]]
        ring_room[c] = 0.0
        ring_count[c] = 0
        if remaining[c] > 0.0 and not in_ring[c]:
            in_ring[c] = True
            live += 1
    for r in range(start, end):
        in_ring[label[queue[r]]] = False
    return left, live


@njit(cache=True)
def _give(C, kappa, label, queue, donors, pool, count, placed, given):
    """Step 4: the donors give what their cluster placed, in proportion to their excess
    (the last donor of a cluster gives the rest); given must be zero."""
    for r in range(donors):
        a = queue[r]
        c = label[a]
        count[c] -= 1
        if placed[c] <= 0.0:
            continue
        if count[c] > 0:
            g = placed[c] * ((C[a] - kappa[a]) / pool[c])
        else:
            g = placed[c] - given[c]  # the last donor gives the rest: sums match
        C[a] -= g
        given[c] += g


@njit(cache=True)
def _scan(C, kappa, passable, m, max_radius, label, mark, queue, seeds, seeded, pool, count, floor):
    """One scan (module docstring, steps 1-4), in place on the flat C, from the cells over
    capacity seeds[:seeded]. Returns the volume placed and the next scan's seeds in place (a
    cell the scan has not touched was not over capacity and still is not). label is -1
    everywhere on entry and on return."""
    clusters, donors = _clusters(C, kappa, m, label, queue, seeds[:seeded], pool, count, floor)
    if clusters == 0:
        return 0.0, 0
    remaining = pool[:clusters].copy()
    placed = np.zeros(clusters)
    ring_room = np.zeros(clusters)
    ring_start = np.empty(clusters)
    ring_count = np.zeros(clusters, dtype=np.int64)
    in_ring = np.zeros(clusters, dtype=np.bool_)
    left = 0.0
    for c in range(clusters):
        left += pool[c]
    live = clusters  # clusters with some left in the last ring: the next ring's only takers
    start, end = 0, donors  # ring 0: the donors
    for d in range(max_radius):
        if not left > 0.0 or live == 0:
            break
        tail = _grow_ring(passable, m, label, queue, start, end, d == 0, mark)
        if tail == end:
            break
        start, end = end, tail
        left, live = _pour_ring(
            C,
            kappa,
            label,
            mark,
            queue,
            start,
            end,
            remaining,
            placed,
            ring_room,
            ring_start,
            ring_count,
            in_ring,
            left,
        )
    _give(C, kappa, label, queue, donors, pool, count, placed, ring_room)  # ring_room: zero here
    touched = queue[:end]
    label[touched] = -1
    mark[touched] = 0
    total = 0.0
    for c in range(clusters):
        total += placed[c]
    return total, _over_capacity(C, kappa, touched, seeds, floor)


@njit(cache=True)
def _spread(C, kappa, passable, max_radius, max_scans):
    """Scan until no excess over kappa is left or none moves; in place on C; returns the
    volume (fraction units) placed into cells with room."""
    m = C.shape[1]
    flat_C, flat_kappa, flat_passable = C.reshape(C.size), kappa.reshape(C.size), passable.reshape(C.size)
    first = _first_over(flat_C, flat_kappa)
    if first < 0:
        return 0.0
    label = np.full(C.size, -1, dtype=np.int64)
    mark = np.zeros(C.size, dtype=np.int8)
    queue = np.arange(C.size)  # before the first scan: the cells to look at, all of them
    seeds = np.empty(C.size, dtype=np.int64)
    pool = np.empty(C.size)
    count = np.empty(C.size, dtype=np.int64)
    moved = 0.0
    for floor in (ROUND_OFF_EXCESS, 0.0):  # the excess above round-off's first, then the rest
        seeded = _over_capacity(flat_C, flat_kappa, queue[first:] if floor > 0.0 else queue, seeds, floor)
        for _ in range(max_scans):
            step, seeded = _scan(
                flat_C, flat_kappa, flat_passable, m, max_radius, label, mark, queue, seeds, seeded, pool, count, floor
            )
            moved += step
            if step <= 0.0:
                break
        queue[:] = np.arange(C.size)  # the next pass looks at every cell again
    return moved


@njit(cache=True)
def _has_negative(C):
    """Whether a value of C is below 0 (a loop, not ``np.any``, which makes Numba load
    ``scipy.linalg`` with the kernel: :mod:`blockwave.kernel_cache`)."""
    for value in C.ravel():
        if value < 0.0:
            return True
    return False


@njit(cache=True)
def _redistribute(C, kappa, max_radius, max_scans):
    """The excess, then the deficits, in place on C; returns the volume of the excess placed."""
    passable = kappa > 0.0
    moved = _spread(C, kappa, passable, max_radius, max_scans)
    if _has_negative(C):  # the same problem for -C with capacity 0, through the same fluid cells
        C *= -1.0
        _spread(C, np.zeros_like(kappa), passable, max_radius, max_scans)
        C *= -1.0
    return moved


def excess_volume(C: np.ndarray, capacity: np.ndarray, grid: Grid) -> float:
    """Water volume above the capacity, ``sum max(C - capacity, 0) dx dy``."""
    kappa = np.clip(np.asarray(capacity, dtype=np.float64), 0.0, 1.0)
    return float(np.sum(np.maximum(np.asarray(C, dtype=np.float64) - kappa, 0.0)) * grid.cell_area)


def redistribute_excess(
    C: np.ndarray,
    capacity: np.ndarray,
    grid: Grid,
    *,
    max_radius: int | None = None,
    sealed: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    """Bring C within ``0 <= C <= capacity`` by moving water between cells (module docstring).

    ``capacity`` is ``1 - Cs`` of the bodies' current position (clipped to [0, 1]). Returns
    ``(C_new, moved_volume)``: a new array (C is not modified) and the water volume (area in
    2D, like :func:`blockwave.vof.water_volume`) moved out of cells over their capacity.
    ``sum C_new`` equals ``sum C`` to round-off. The excess goes to the nearest room, at most
    ``max_radius`` steps away through the fluid (default ``max(nx, ny)``); what finds no room
    stays, see :func:`excess_volume`. Deficits (C < 0) are filled from neighbours
    holding water and are not counted in ``moved_volume``. The free room of the ``sealed`` cells
    (a mask, e.g. the bodies' rigid cells) takes no water: they give their excess and are
    crossed only while they hold more than round-off's trace (module docstring, "Sealed cells").
    """
    C = np.asarray(C, dtype=np.float64)
    kappa = np.clip(np.asarray(capacity, dtype=np.float64), 0.0, 1.0)
    if sealed is not None:  # round-off's trace of water does not open a sealed cell ("Ties")
        kappa = np.where(sealed, np.where(C > ROUND_OFF_EXCESS, np.minimum(kappa, C), 0.0), kappa)
    if C.shape != (grid.nx, grid.ny) or kappa.shape != C.shape:
        raise ValueError(f"C {C.shape} and capacity {kappa.shape} must both be {(grid.nx, grid.ny)}")
    if max_radius is None:
        max_radius = max(grid.nx, grid.ny)
    if max_radius < 1:
        raise ValueError(f"max_radius must be at least 1, got {max_radius}")
    c = np.array(C, order="C")
    moved = _redistribute(c, np.ascontiguousarray(kappa), int(max_radius), MAX_SCANS)
    return c, float(moved * grid.cell_area)
