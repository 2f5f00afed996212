"""Cell fractions of a region: the part of each cell where a condition in x, y holds.

A region is a boolean :class:`~blockwave.case.expressions.Expression` in the variables
:data:`REGION_VARIABLES` (``water.region = "x < 0.1 and y < 0.2"``). The fraction of cell
``(i, j)`` is the mean of the condition over ``n × n`` midpoint samples,

    F_ij = (1 / n²) Σ_{a, b < n} [region holds at ((i + (a + ½)/n) dx, (j + (b + ½)/n) dy)],

first with ``n = COARSE_SAMPLES`` (4) in every cell, then with ``n = FINE_SAMPLES`` (32) in
the cells whose 3 × 3 neighbourhood holds different coarse fractions: the region's edge
may cross them between the coarse samples, and nowhere else. A straight edge along cell
faces, or at a multiple of 1/32 of a cell, is exact; a curved one is resolved to the fine
samples' spacing ``dx / 32``. The samples are evaluated in chunks of at most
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


def region_fraction(region: Expression, grid: Grid) -> np.ndarray:
    """Fraction of each cell where the boolean ``region(x, y)`` holds (4×4 samples,
    then 32×32 near the region's edge)."""
    i, j = _all_cells(grid)
    fraction = _sampled_fraction(region, grid, i, j, COARSE_SAMPLES)
    refine = np.flatnonzero(_not_uniform_around(fraction.reshape(grid.nx, grid.ny)))
    fraction[refine] = _sampled_fraction(region, grid, i[refine], j[refine], FINE_SAMPLES)
    return fraction.reshape(grid.nx, grid.ny)


def region_holds_any(region: Expression, grid: Grid) -> bool:
    """Whether some of the 4×4 samples of some cell lie in the region."""
    i, j = _all_cells(grid)
    return bool(_sampled_fraction(region, grid, i, j, COARSE_SAMPLES).any())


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


def _sampled_fraction(region: Expression, grid: Grid, i: np.ndarray, j: np.ndarray, samples: int) -> np.ndarray:
    offsets = (np.arange(samples) + 0.5) / samples
    fraction = np.empty(i.size)
    chunk = max(1, SAMPLE_POINTS_PER_CHUNK // samples**2)
    for start in range(0, i.size, chunk):
        cells = slice(start, start + chunk)
        x = (i[cells, None, None] + offsets[None, :, None]) * grid.dx
        y = (j[cells, None, None] + offsets[None, None, :]) * grid.dy
        fraction[cells] = region(x=x, y=y).astype(bool).mean(axis=(1, 2))
    return fraction
