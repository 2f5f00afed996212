"""Cell fractions of a region: the part of each cell where a condition in x, y holds.

A region is a boolean :class:`~blockwave.case.expressions.Expression` in the variables
:data:`REGION_VARIABLES` (``water.region = "x < 0.1 and y < 0.2"``). The fraction of cell
``(i, j)`` is the mean of the condition over ``n × n`` midpoint samples,

    F_ij = (1 / n²) Σ_{a, b < n} [region holds at x_ab],      x_ab = ((i + (a + ½)/n) dx, (j + (b + ½)/n) dy),

first with ``n = COARSE_SAMPLES`` (4) in every cell, then with ``n = FINE_SAMPLES`` (32) in
the cells whose 3 × 3 neighbourhood holds different coarse fractions: the region's edge
may cross them between the coarse samples, and nowhere else. A straight edge along cell
faces, or at a multiple of 1/32 of a cell, is exact; a curved one is resolved to the fine
samples' spacing ``dx / 32``.

Solids (bodies and obstacles, as :class:`~blockwave.bodies.shapes.Placement`) displace the
region where they lie: with them, a cell's fraction is the region's share of the samples no
solid contains, times the cell's room ``κ`` (the exact rasterised ``1 − Cs``, or the samples'),

    F_ij = κ_ij Σ [region holds at x_ab, no solid contains x_ab] / Σ [no solid contains x_ab],

so that a cut cell under the region is full to its room to the bit (its sampled room may differ
from the exact one by the samples' resolution; the difference would be air under water; a cell
whose samples all lie in a solid takes the region's share of the whole cell). Water
up to y = h beside a body's edge in a cell that body half fills is then the lower part of the free
half, about half of the cell's share below h; that share, held within the room, would stand
above h against the body, a column the pressure cannot hold.
The samples are evaluated in chunks of at most
:data:`SAMPLE_POINTS_PER_CHUNK` points, which bounds the memory of a fine grid.
"""

from __future__ import annotations

import numpy as np

from ..grid import Grid
from .expressions import Expression

REGION_VARIABLES = ("x", "y")
COARSE_SAMPLES = 4
FINE_SAMPLES = 32
SAMPLE_POINTS_PER_CHUNK = 2**21


def region_fraction(region: Expression, grid: Grid, solids=(), room=None) -> np.ndarray:
    """Fraction of each cell where the boolean ``region(x, y)`` holds, outside ``solids``
    (placements of shapes) as the region's share of the cell's ``room`` (nx, ny; default: the
    samples' own), module docstring; 4×4 samples, then 32×32 near an edge of the region or a solid."""
    i, j = _all_cells(grid)
    counts = _sampled_counts(region, grid, i, j, COARSE_SAMPLES, solids)
    refine = np.flatnonzero(_not_uniform_around((counts[1] / COARSE_SAMPLES**2).reshape(grid.nx, grid.ny)))
    fine = _sampled_counts(region, grid, i[refine], j[refine], FINE_SAMPLES, solids)
    for count, fine_count in zip(counts, fine):
        count[refine] = fine_count * (COARSE_SAMPLES / FINE_SAMPLES) ** 2  # in coarse samples
    inside, held, free = (count / COARSE_SAMPLES**2 for count in counts)
    if not solids:
        return inside.reshape(grid.nx, grid.ny)
    # a cell whose samples all lie in a solid keeps the region's share of the whole cell
    share = np.divide(held, free, out=inside.copy(), where=free > 0)
    room = free if room is None else np.asarray(room, dtype=np.float64).ravel()
    return (share * room).reshape(grid.nx, grid.ny)


def region_holds_any(region: Expression, grid: Grid) -> bool:
    """Whether some of the 4×4 samples of some cell lie in the region."""
    i, j = _all_cells(grid)
    return bool(_sampled_counts(region, grid, i, j, COARSE_SAMPLES)[0].any())


def _all_cells(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Indices i, j of every cell, flattened in C order of (nx, ny)."""
    return tuple(index.ravel() for index in np.meshgrid(np.arange(grid.nx), np.arange(grid.ny), indexing="ij"))


def _not_uniform_around(fraction: np.ndarray) -> np.ndarray:
    """Cells whose 3×3 neighbourhood holds different sampled fractions (flattened):
    the region's edge may cross them between the coarse samples."""
    nx, ny = fraction.shape
    padded = np.pad(fraction, 1, mode="edge")
    around = np.stack([padded[a : a + nx, b : b + ny] for a in range(3) for b in range(3)])
    return (around.max(axis=0) > around.min(axis=0)).ravel()


def _sampled_counts(region: Expression, grid: Grid, i: np.ndarray, j: np.ndarray, samples: int, solids=()):
    """Per cell (i, j), how many of its samples lie in the region, in the region outside every
    solid, and outside every solid."""
    offsets = (np.arange(samples) + 0.5) / samples
    inside, held, free = np.empty(i.size), np.empty(i.size), np.empty(i.size)
    chunk = max(1, SAMPLE_POINTS_PER_CHUNK // samples**2)
    for start in range(0, i.size, chunk):
        cells = slice(start, start + chunk)
        x = (i[cells, None, None] + offsets[None, :, None]) * grid.dx
        y = (j[cells, None, None] + offsets[None, None, :]) * grid.dy
        x, y = np.broadcast_arrays(x, y)
        holds = region(x=x, y=y).astype(bool)
        outside = ~_inside_any(solids, x, y)
        inside[cells] = holds.sum(axis=(1, 2))
        held[cells] = (holds & outside).sum(axis=(1, 2))
        free[cells] = outside.sum(axis=(1, 2))
    return inside, held, free


def _inside_any(solids, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Whether some placement of ``solids`` contains each point (each shape tested only on the
    points within its bounding circle)."""
    inside = np.zeros(x.shape, dtype=bool)
    for placement in solids:
        (cx, cy), reach = placement.center, placement.shape.bounding_radius
        near = (x - cx) ** 2 + (y - cy) ** 2 <= reach**2
        if near.any():
            inside[near] |= placement.shape.contains(x[near], y[near], placement.center, placement.angle)
    return inside
