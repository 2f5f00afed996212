"""Candidate pairs of the collision subroutine: which bodies are near enough to test (§2.2.1).

Two scans of the identification array ``ident`` (a cell holds the id of the body or
obstacle whose solid covers it, 0 for fluid; ids as in :mod:`.partners`), both Numba
kernels over cells:

* ``"array"`` (the paper's Fig. 2): for every cell of a body, the ``zone_cells`` cells in
  every direction (a square) are read in ``ident``; another non-zero id is a neighbour.
* ``"distance"`` (Fig. 3): for every cell centre ``x`` with ``|x - X_k| <= R_k + delta``
  of a disc centre ``X_k``, ``ident`` is read; an id other than 0 and the disc's own is a
  neighbour. The paper reads the annulus ``R < d <= R + delta``; the whole disc
  ``d <= R + delta`` is read here so that an already merged neighbour is found too.

Walls and obstacles are neighbours when their distance to the disc, ``(X - P).n - R`` or
``d(X) - R``, is at most ``delta``. With few bodies and no grid, :func:`candidate_pairs`
lists every pair instead.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from blockwave.bodies.collision.partners import Box, Obstacle
from blockwave.bodies.rigid import RigidBodies
from blockwave.grid import Grid


@njit(cache=True)
def _largest_id(ident):
    """The largest body id in the identification array (a loop, not ``ident.max()``, which makes
    Numba load ``scipy.linalg`` with the kernel: :mod:`blockwave.kernel_cache`)."""
    top = 0
    for value in ident.ravel():
        top = max(top, value)
    return top


@njit(cache=True)
def _marks_by_array(ident, zone_cells):
    """marks[a, b] (a < b): cells of a and b within zone_cells cells in i and j."""
    nx, ny = ident.shape
    top = _largest_id(ident)
    marks = np.zeros((top + 1, top + 1), dtype=np.bool_)
    for i in range(nx):
        for j in range(ny):
            a = ident[i, j]
            if a == 0:
                continue
            for ii in range(max(i - zone_cells, 0), min(i + zone_cells + 1, nx)):
                for jj in range(max(j - zone_cells, 0), min(j + zone_cells + 1, ny)):
                    b = ident[ii, jj]
                    if b != 0 and b != a:
                        marks[min(a, b), max(a, b)] = True
    return marks


@njit(cache=True)
def _cell_span(centre, reach, h, n):
    """First and last cell (of ``n``, size ``h``) along one axis whose centre may lie within
    ``reach`` of ``centre``."""
    first = max(int(np.floor((centre - reach) / h - 0.5)), 0)
    last = min(int(np.ceil((centre + reach) / h - 0.5)), n - 1)
    return first, last


@njit(cache=True)
def _marks_by_distance(ident, dx, dy, centres, radii, delta):
    """marks[min(k, b), max(k, b)] for each disc id k and each id b (not 0, not k) held by
    a cell whose centre lies within R_k + delta of disc k's centre."""
    nx, ny = ident.shape
    top = max(_largest_id(ident), centres.shape[0])
    marks = np.zeros((top + 1, top + 1), dtype=np.bool_)
    for k in range(centres.shape[0]):
        cx, cy = centres[k, 0], centres[k, 1]
        reach = radii[k] + delta
        i0, i1 = _cell_span(cx, reach, dx, nx)
        j0, j1 = _cell_span(cy, reach, dy, ny)
        for i in range(i0, i1 + 1):
            x = (i + 0.5) * dx - cx
            for j in range(j0, j1 + 1):
                y = (j + 0.5) * dy - cy
                b = ident[i, j]
                if x * x + y * y <= reach * reach and b != 0 and b != k + 1:
                    marks[min(k + 1, b), max(k + 1, b)] = True
    return marks


def neighbours_array(ident: np.ndarray, zone_cells: int) -> np.ndarray:
    """Unique id pairs (k, 2), first < second, found by the identification array (Fig. 2)."""
    return np.argwhere(_marks_by_array(np.ascontiguousarray(ident, dtype=np.int32), int(zone_cells)))


def neighbours_distance(ident: np.ndarray, grid: Grid, centres, radii, delta: float) -> np.ndarray:
    """Unique id pairs (k, 2), first < second, found within ``R + delta`` of the disc centres (Fig. 3)."""
    marks = _marks_by_distance(
        np.ascontiguousarray(ident, dtype=np.int32),
        grid.dx,
        grid.dy,
        np.ascontiguousarray(centres, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(radii, dtype=np.float64),
        float(delta),
    )
    return np.argwhere(marks)


def _close_pairs(close: np.ndarray, other_id: int) -> np.ndarray:
    """(body id, other id) rows for the bodies flagged in ``close``."""
    ids = np.flatnonzero(close) + 1
    return np.column_stack((ids, np.full(ids.shape[0], other_id))).astype(np.int64)


def wall_neighbours(centres, radii, box: Box, delta: float) -> np.ndarray:
    """(body id, wall id) pairs whose gap is at most ``delta``."""
    centres, radii = np.atleast_2d(centres), np.asarray(radii)
    found = [_close_pairs((centres - p) @ n - radii <= delta, wid) for wid, p, n in box.planes()]
    return np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)


def obstacle_neighbours(centres, radii, obstacles: Sequence[Obstacle], delta: float) -> np.ndarray:
    """(body id, obstacle id) pairs whose gap is at most ``delta``; obstacle ids follow the bodies'."""
    centres, radii = np.atleast_2d(centres), np.asarray(radii)
    n = centres.shape[0]
    found = [
        _close_pairs(obstacle.signed_distance(centres)[0] - radii <= delta, n + 1 + k)
        for k, obstacle in enumerate(obstacles)
    ]
    return np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)


def find_neighbours(
    bodies: RigidBodies,
    ident: np.ndarray,
    grid: Grid,
    box: Box | None = None,
    obstacles: Sequence[Obstacle] = (),
    method: str = "distance",
    zone_cells: int = 2,
    delta: float | None = None,
) -> np.ndarray:
    """Candidate pairs (k, 2) for :func:`predict_contacts`: bodies (and obstacles drawn in
    ``ident``) by the chosen ident scan, walls and obstacles by distance.

    ``delta`` defaults to ``zone_cells * max(dx, dy)``, the reach of the array scan.
    """
    delta = zone_cells * max(grid.dx, grid.dy) if delta is None else delta
    if method == "array":
        scanned = neighbours_array(ident, zone_cells)
    elif method == "distance":
        scanned = neighbours_distance(ident, grid, bodies.X, bodies.radius, delta)
    else:
        raise ValueError(f"collision.detection must be 'array' or 'distance'; got {method!r}")
    parts = [scanned[scanned[:, 0] <= bodies.n], obstacle_neighbours(bodies.X, bodies.radius, obstacles, delta)]
    if box is not None:
        parts.append(wall_neighbours(bodies.X, bodies.radius, box, delta))
    return np.unique(np.concatenate(parts).astype(np.int64), axis=0)


def candidate_pairs(n_bodies: int, box: Box | None = None, n_obstacles: int = 0) -> np.ndarray:
    """Every pair (k, 2): body-body, body-obstacle, body-wall (for few bodies, no grid)."""
    a, b = np.triu_indices(n_bodies, k=1)
    ids = np.arange(1, n_bodies + 1)
    others = list(range(n_bodies + 1, n_bodies + 1 + n_obstacles))
    if box is not None:
        others += [wid for wid, _, _ in box.planes()]
    static = np.array([(i, o) for o in others for i in ids], dtype=np.int64).reshape(-1, 2)
    return np.concatenate((np.column_stack((a + 1, b + 1)), static)).astype(np.int64)
