"""Free-surface gauges and the water front, from the water fraction C (cell array).

* :func:`surface_heights`: the free-surface elevation above ``y = 0`` at gauge positions
  (``gauges.csv``), per cell column

      eta = sum_j C_j dy + sum_{j < j_top} S_j dy,

  ``S`` the solid fraction (moving bodies and obstacles) and ``j_top`` the highest cell of
  the column at least half water: the water column height (OpenFOAM's ``interfaceHeight``,
  ``∫ alpha dl``) plus the solid submerged below the surface, which displaces the water
  upwards as the water would. Without solids it is the column height; over a block resting
  under water, or a slide passing under a gauge, it is still the surface's height, where the
  column height alone drops by the block's chord. It is exact for a single-valued surface
  without air pockets.

  Detached water is left out (:func:`attached_water`): a drop or a sheet of spray flying
  over a gauge is not the surface, but the column sum reads it as a crest as high as the
  water it holds (a drop of three cells over a splash raises it by three cells for as long
  as it passes, docs/measurements.md, "Drops over the near gauge"). A body of water is a
  component of the cells at least :data:`WET` water, joined through their eight neighbours; it
  is attached if it touches the bottom row, a side column or a cell holding solid (a body or an
  obstacle), as water resting on something does. The wet cells are joined together with the
  cells holding solid: a body of water touching one shares its component, so a component is
  attached if it touches the sides or holds solid. The attached components are found by one
  flood fill from those cells (:func:`_detached_water`, each cell visited once), the
  connected-component labelling ``scipy.ndimage.label`` would do with its 3 x 3 structure. An
  overturning crest or a jet still joined to the water counts, as on a wire gauge; where all
  the water is attached the heights are the column sums exactly.
* :func:`front_position`: ``front_x`` of ``series.csv``, where the water touching
  the bottom ends (for water spreading in +x, a dam-break front).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from blockwave.grid import Grid

WET = 0.01  # a cell at least this much water joins the body of water round it


@njit(cache=True)
def _submerged_solid(C, solid):
    """Per column, the solid fraction summed over the cells below the highest cell with
    ``C >= 1/2`` (0 where there is none)."""
    nx, ny = C.shape
    out = np.zeros(nx)
    for i in range(nx):
        top = -1
        for j in range(ny - 1, -1, -1):
            if C[i, j] >= 0.5:
                top = j
                break
        for j in range(top):
            out[i] += solid[i, j]
    return out


@njit(cache=True)
def _detached_water(C, solid, has_solid, wet):
    """The cells of the detached bodies of water (module docstring), and how many there are.

    A cell is a member when ``C >= wet`` or it holds solid; the members in the bottom row, the
    two side columns and those holding solid seed a flood fill through the eight neighbours;
    the members it does not reach are detached. Where every member above the bottom row and off
    the side columns has a member right below it, each stands on a column of members down to a
    seed, all are attached, and the fill is skipped (a surface without overhangs or drops)."""
    nx, ny = C.shape
    if _all_stacked(C, solid, has_solid, wet):
        return np.zeros((0, 0), dtype=np.bool_), 0
    reached = np.zeros((nx, ny), dtype=np.bool_)
    stack = np.empty(nx * ny, dtype=np.int64)
    top = 0
    for i in range(nx):
        for j in range(ny):
            holds_solid = has_solid and solid[i, j] > 0.0
            seed = holds_solid or j == 0 or i == 0 or i == nx - 1
            if seed and (holds_solid or C[i, j] >= wet):
                reached[i, j] = True
                stack[top] = i * ny + j
                top += 1
    while top > 0:
        top -= 1
        i, j = divmod(stack[top], ny)
        for ni in range(max(i - 1, 0), min(i + 2, nx)):
            for nj in range(max(j - 1, 0), min(j + 2, ny)):
                if not reached[ni, nj] and (C[ni, nj] >= wet or (has_solid and solid[ni, nj] > 0.0)):
                    reached[ni, nj] = True
                    stack[top] = ni * ny + nj
                    top += 1
    detached = np.zeros((nx, ny), dtype=np.bool_)
    count = 0
    for i in range(nx):
        for j in range(ny):
            if not reached[i, j] and C[i, j] >= wet:
                detached[i, j] = True
                count += 1
    return detached, count


@njit(cache=True)
def _all_stacked(C, solid, has_solid, wet):
    """Whether every member (``C >= wet`` or holding solid) off the bottom row and the side columns
    has a member right below it."""
    nx, ny = C.shape
    for i in range(1, nx - 1):
        for j in range(1, ny):
            if C[i, j] >= wet and not (C[i, j - 1] >= wet or (has_solid and solid[i, j - 1] > 0.0)):
                if not (has_solid and solid[i, j] > 0.0):
                    return False
    return True


def attached_water(C: np.ndarray, solid: np.ndarray | None = None) -> np.ndarray:
    """``C`` with the water of its detached bodies (module docstring) set to 0; ``C`` itself
    when every body of water is attached."""
    water = np.ascontiguousarray(C, dtype=np.float64)
    solids = water if solid is None else np.ascontiguousarray(solid, dtype=np.float64)
    detached, count = _detached_water(water, solids, solid is not None, WET)
    return C if count == 0 else np.where(detached, 0.0, C)


def column_heights(grid: Grid, C: np.ndarray, solid: np.ndarray | None = None) -> np.ndarray:
    """Surface elevation of each cell column (module docstring), shape (nx,); without
    ``solid`` the height ``sum_j C[i, j] dy`` of the attached water."""
    C = attached_water(C, solid)
    heights = C.sum(axis=1)
    if solid is not None:
        heights = heights + _submerged_solid(
            np.ascontiguousarray(C, dtype=np.float64), np.ascontiguousarray(solid, dtype=np.float64)
        )
    return heights * grid.dy


def surface_heights(grid: Grid, C: np.ndarray, xs, solid: np.ndarray | None = None) -> np.ndarray:
    """Surface elevations at the gauge positions ``xs`` (m), shape ``(len(xs),)``.

    The elevation is computed per cell column (:func:`column_heights`, with the solid
    fraction ``solid`` when given) and linearly interpolated in x between the two nearest
    cell-centre columns; a gauge closer to a wall than the first or last cell centre takes
    that column's value (clamped). A surface that is linear in x is reproduced exactly.
    """
    return np.interp(np.asarray(xs, dtype=float), grid.xc, column_heights(grid, C, solid))


def front_position(grid: Grid, C: np.ndarray) -> float:
    """Position of the water front along the bottom (m); 0.0 when there is none.

    Let ``k`` be the largest i with ``C[k, 0] >= 0.5`` in the bottom row of cells: the front
    cell, the last bottom cell at least half water. The front is located to sub-cell
    accuracy by the water lengths of that cell and of the next one:

        x_front = x_left_edge(k) + dx * (C[k, 0] + C[k + 1, 0])

    (no next cell at the right wall). For a vertical water face at ``x_f`` this is
    exactly ``x_f``, wherever it lies inside its cell: when the face cell is at
    least half full it is ``k`` and the next cell is dry; when it is less than
    half full ``k`` is the full cell before it. ``x_front`` lies between the
    centre of cell ``k`` and the right edge of cell ``k + 1``.
    """
    bottom = C[:, 0]
    wet = np.flatnonzero(bottom >= 0.5)
    if wet.size == 0:
        return 0.0
    k = int(wet[-1])
    beyond = float(bottom[k + 1]) if k + 1 < grid.nx else 0.0
    return float(grid.xf[k] + grid.dx * (bottom[k] + beyond))
