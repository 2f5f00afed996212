"""Rasterisation: the exact solid fractions of shapes on the MAC grid's cells and the
identification array.

Solid fraction of a cell = ``|shape ∩ cell| / (dx dy)``, exact to round-off (no sampling):

* disc ∩ rectangle, by inclusion-exclusion of signed quadrant areas. With the disc at the
  origin let ``G(x, y) = |disc ∩ [0, x] x [0, y]|``, odd in x and in y; then
  ``|disc ∩ [x0, x1] x [y0, y1]| = G(x1, y1) - G(x0, y1) - G(x1, y0) + G(x0, y0)``.
  For ``a = min(|x|, R)``, ``b = min(|y|, R)``: ``G = ab`` when ``a^2 + b^2 <= R^2``, else,
  with ``s = sqrt(R^2 - b^2)`` where the circle crosses ``v = b``,
  ``G = b s + P(a) - P(s)`` and the chord integral
  ``P(u) = int_0^u sqrt(R^2 - t^2) dt = (u sqrt(R^2 - u^2) + R^2 atan2(u, sqrt(R^2 - u^2))) / 2``.
  This is the 2D case of the exact sphere/mesh-cell overlap of Strobl, Formella & Poeschel
  (2016), J. Comput. Phys. 311, 158-172;
* convex polygon ∩ rectangle, by clipping the polygon with the four half-planes of the cell
  (Sutherland & Hodgman 1974, "Reentrant polygon clipping", Commun. ACM 17(1), 32-42) and
  taking the shoelace area of what is left.

Cell edges are computed in the frame centred on the body, as ``i dx - c_x``: two neighbouring
cells see the same edge, so the pieces tile the shape and the fractions sum, times
``dx dy``, to the shape's area to round-off. A cell whose four corners are inside gets
exactly 1, one separated from the shape gets exactly 0. Only the cells of the body's
bounding box (padded by one cell against round-off) are visited, and only cells of the grid:
the parts of a shape outside ``[0, lx] x [0, ly]`` are not counted.

Identification array (``ident``, int32, 0 = no body, body ``k`` of the list = ``k + 1``):

* rule ``"fraction"`` (default): a cell belongs to the body with the largest fraction there,
  provided that fraction is at least 1/2. It is derived from the same exact fractions as
  ``Cs``, so a marked cell is always at least half that body, and it does not depend on how
  a cell centre lying exactly on a body's edge is rounded;
* rule ``"centre"``: the paper's rule, a pressure point (cell centre) belongs to a body when
  it is inside the body (closed set); where several bodies contain it, the one with the
  largest fraction wins.

In both rules a tie goes to the lower id. ``Cs`` is the sum of the bodies' fractions,
capped at 1 where bodies overlap.

Lower halves (:func:`lower_halves`): the bodies' share of each cell's lower half
``[x_i, x_{i+1}] x [y_j, y_j + dy/2]``, the same exact fractions on a grid of twice the rows;
:mod:`blockwave.held_mass` gives each half of a cell a body cuts the room they leave it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import singledispatch

import numpy as np
from numba import njit

from ..grid import Grid
from ..materials import HELD_FRACTION
from .footprint import Footprint
from .shapes import Disc, Placement, Polygon

__all__ = ["IDENT_RULES", "solid_fraction", "accumulate_fraction", "rasterise", "lower_halves"]

IDENT_RULES = ("fraction", "centre")
_INSIDE, _OUTSIDE, _CUT = 1, -1, 0


def _cell_range(lo: float, hi: float, h: float, n: int) -> tuple[int, int]:
    """Cells [first, last) of a 1-D grid of spacing h overlapping [lo, hi], padded by one."""
    first = min(max(math.floor(lo / h) - 1, 0), n)
    last = min(max(math.ceil(hi / h) + 1, first), n)
    return first, last


@njit(cache=True)
def _chord_integral(u, radius):
    """P(u) = int_0^u sqrt(R^2 - t^2) dt for 0 <= u <= R."""
    h = math.sqrt(radius * radius - u * u)
    return 0.5 * (u * h + radius * radius * math.atan2(u, h))


@njit(cache=True)
def _quadrant_area(x, y, radius):
    """Signed area G(x, y) of disc(0, R) ∩ [0, x] x [0, y] (odd in x and in y)."""
    a, b = min(abs(x), radius), min(abs(y), radius)
    sign = math.copysign(1.0, x) * math.copysign(1.0, y)
    if a * a + b * b <= radius * radius:
        return sign * a * b
    crossing = math.sqrt(radius * radius - b * b)
    return sign * (b * crossing + _chord_integral(a, radius) - _chord_integral(crossing, radius))


@njit(cache=True)
def _disc_cell_fraction(x0, x1, y0, y1, radius):
    """Fraction of the rectangle [x0, x1] x [y0, y1] covered by disc(0, R)."""
    near_x = 0.0 if x0 <= 0.0 <= x1 else min(abs(x0), abs(x1))
    near_y = 0.0 if y0 <= 0.0 <= y1 else min(abs(y0), abs(y1))
    if near_x * near_x + near_y * near_y >= radius * radius:
        return 0.0
    far_x, far_y = max(abs(x0), abs(x1)), max(abs(y0), abs(y1))
    if far_x * far_x + far_y * far_y <= radius * radius:
        return 1.0
    area = (
        _quadrant_area(x1, y1, radius)
        - _quadrant_area(x0, y1, radius)
        - _quadrant_area(x1, y0, radius)
        + _quadrant_area(x0, y0, radius)
    )
    return min(max(area / ((x1 - x0) * (y1 - y0)), 0.0), 1.0)


@njit(cache=True)
def _disc_block(cx, cy, radius, dx, dy, i0, j0, ni, nj):
    """Fractions of the cells [i0, i0 + ni) x [j0, j0 + nj) covered by disc(c, R)."""
    out = np.empty((ni, nj))
    for a in range(ni):
        x0, x1 = (i0 + a) * dx - cx, (i0 + a + 1) * dx - cx
        for b in range(nj):
            y0, y1 = (j0 + b) * dy - cy, (j0 + b + 1) * dy - cy
            out[a, b] = _disc_cell_fraction(x0, x1, y0, y1, radius)
    return out


@njit(cache=True)
def _cell_side(vertices, x0, x1, y0, y1):
    """_INSIDE if the rectangle's 4 corners are in the convex polygon, _OUTSIDE if one edge
    leaves them all on its outer side, else _CUT."""
    n = vertices.shape[0]
    inside = True
    for k in range(n):
        ax, ay = vertices[k, 0], vertices[k, 1]
        ex, ey = vertices[(k + 1) % n, 0] - ax, vertices[(k + 1) % n, 1] - ay
        c00 = ex * (y0 - ay) - ey * (x0 - ax)
        c10 = ex * (y0 - ay) - ey * (x1 - ax)
        c01 = ex * (y1 - ay) - ey * (x0 - ax)
        c11 = ex * (y1 - ay) - ey * (x1 - ax)
        if max(max(c00, c10), max(c01, c11)) <= 0.0:
            return _OUTSIDE
        if min(min(c00, c10), min(c01, c11)) < 0.0:
            inside = False
    return _INSIDE if inside else _CUT


@njit(cache=True)
def _clip_half_plane(src, n, dst, axis, bound, sense):
    """One Sutherland-Hodgman pass: keep the part of polygon src[:n] where
    sense * (coordinate[axis] - bound) <= 0; write it to dst, return its vertex count."""
    m = 0
    prev = n - 1
    for cur in range(n):
        d_prev = sense * (src[prev, axis] - bound)
        d_cur = sense * (src[cur, axis] - bound)
        if (d_cur <= 0.0) != (d_prev <= 0.0):
            t = d_prev / (d_prev - d_cur)
            dst[m, 0] = src[prev, 0] + t * (src[cur, 0] - src[prev, 0])
            dst[m, 1] = src[prev, 1] + t * (src[cur, 1] - src[prev, 1])
            dst[m, axis] = bound
            m += 1
        if d_cur <= 0.0:
            dst[m, 0], dst[m, 1] = src[cur, 0], src[cur, 1]
            m += 1
        prev = cur
    return m


@njit(cache=True)
def _shoelace_area(points, m, ox, oy):
    """Area of the CCW polygon points[:m], computed relative to (ox, oy) for accuracy."""
    twice = 0.0
    for k in range(m):
        ax, ay = points[k, 0] - ox, points[k, 1] - oy
        bx, by = points[(k + 1) % m, 0] - ox, points[(k + 1) % m, 1] - oy
        twice += ax * by - bx * ay
    return 0.5 * twice


@njit(cache=True)
def _polygon_cell_fraction(vertices, x0, x1, y0, y1, first, second):
    """Fraction of the rectangle [x0, x1] x [y0, y1] covered by the convex polygon;
    first and second are scratch buffers of at least n + 4 rows."""
    side = _cell_side(vertices, x0, x1, y0, y1)
    if side != _CUT:
        return 1.0 if side == _INSIDE else 0.0
    n = vertices.shape[0]
    first[:n] = vertices
    n = _clip_half_plane(first, n, second, 0, x0, -1.0)
    n = _clip_half_plane(second, n, first, 0, x1, 1.0)
    n = _clip_half_plane(first, n, second, 1, y0, -1.0)
    n = _clip_half_plane(second, n, first, 1, y1, 1.0)
    if n < 3:
        return 0.0
    area = _shoelace_area(first, n, x0, y0)
    return min(max(area / ((x1 - x0) * (y1 - y0)), 0.0), 1.0)


@njit(cache=True)
def _polygon_block(vertices, cx, cy, dx, dy, i0, j0, ni, nj):
    """Fractions of the cells [i0, i0 + ni) x [j0, j0 + nj) covered by the convex polygon
    whose vertices, relative to its centre c, are ``vertices``."""
    out = np.empty((ni, nj))
    first = np.empty((vertices.shape[0] + 4, 2))
    second = np.empty_like(first)
    for a in range(ni):
        x0, x1 = (i0 + a) * dx - cx, (i0 + a + 1) * dx - cx
        for b in range(nj):
            y0, y1 = (j0 + b) * dy - cy, (j0 + b + 1) * dy - cy
            out[a, b] = _polygon_cell_fraction(vertices, x0, x1, y0, y1, first, second)
    return out


@singledispatch
def solid_fraction(shape, center, angle: float, grid: Grid) -> Footprint:
    """Exact solid fractions of ``shape`` at (center, angle) on its bounding-box cells (a new
    shape registers its own: ``@solid_fraction.register``)."""
    raise TypeError(f"no solid fraction for a {type(shape).__name__}")


@solid_fraction.register
def _(shape: Disc, center, angle: float, grid: Grid) -> Footprint:
    cx, cy, r = float(center[0]), float(center[1]), shape.radius
    i0, i1 = _cell_range(cx - r, cx + r, grid.dx, grid.nx)
    j0, j1 = _cell_range(cy - r, cy + r, grid.dy, grid.ny)
    return Footprint(i0, j0, _disc_block(cx, cy, r, grid.dx, grid.dy, i0, j0, i1 - i0, j1 - j0))


@solid_fraction.register
def _(shape: Polygon, center, angle: float, grid: Grid) -> Footprint:
    cx, cy = float(center[0]), float(center[1])
    rotated = np.ascontiguousarray(shape.rotated_vertices(float(angle)))
    lo, hi = rotated.min(axis=0), rotated.max(axis=0)
    i0, i1 = _cell_range(cx + lo[0], cx + hi[0], grid.dx, grid.nx)
    j0, j1 = _cell_range(cy + lo[1], cy + hi[1], grid.dy, grid.ny)
    return Footprint(i0, j0, _polygon_block(rotated, cx, cy, grid.dx, grid.dy, i0, j0, i1 - i0, j1 - j0))


def accumulate_fraction(out: np.ndarray, shape: Disc | Polygon, center, angle: float, grid: Grid) -> Footprint:
    """Add the body's fractions into the (nx, ny) array ``out``; return its footprint."""
    footprint = solid_fraction(shape, center, angle, grid)
    out[footprint.window] += footprint.values
    return footprint


def rasterise(
    bodies: Sequence[Placement], grid: Grid, rule: str = "fraction"
) -> tuple[np.ndarray, np.ndarray, list[Footprint]]:
    """Solid fraction ``Cs`` (nx, ny), identification array ``ident`` (nx, ny, int32, body
    ``k`` of ``bodies`` -> ``k + 1``, 0 = none; see the module docstring for ``rule``) and
    each body's :class:`Footprint`, in the order of ``bodies``."""
    if rule not in IDENT_RULES:
        raise ValueError(f"identification rule must be one of {IDENT_RULES}, got {rule!r}")
    cs = np.zeros((grid.nx, grid.ny))
    ident = np.zeros((grid.nx, grid.ny), dtype=np.int32)
    owner_fraction = np.zeros((grid.nx, grid.ny))
    footprints = []
    for body_id, body in enumerate(bodies, start=1):
        footprint = accumulate_fraction(cs, body.shape, body.center, body.angle, grid)
        eligible = _eligible_cells(body, footprint, grid, rule)
        _claim(ident, owner_fraction, footprint, eligible, body_id)
        footprints.append(footprint)
    np.minimum(cs, 1.0, out=cs)
    return cs, ident, footprints


def _eligible_cells(body: Placement, footprint: Footprint, grid: Grid, rule: str) -> np.ndarray:
    """Cells of the footprint that the body may own under ``rule``."""
    if rule == "fraction":
        return footprint.values >= HELD_FRACTION
    window_x, window_y = footprint.window
    return body.shape.contains(grid.xc[window_x, None], grid.yc[None, window_y], body.center, body.angle)


def _claim(ident, owner_fraction, footprint: Footprint, eligible, body_id: int) -> None:
    """Give the eligible cells where this body's fraction beats the current owner's to it."""
    window = footprint.window
    wins = eligible & (footprint.values > owner_fraction[window])
    ident[window][wins] = body_id
    owner_fraction[window][wins] = footprint.values[wins]


def lower_halves(bodies: Sequence[Placement], grid: Grid) -> np.ndarray:
    """(nx, ny) the bodies' summed fractions of each cell's lower half (module docstring), capped
    at 1."""
    halves = Grid(grid.nx, 2 * grid.ny, grid.lx, grid.ly)
    out = np.zeros((grid.nx, 2 * grid.ny))
    for body in bodies:
        accumulate_fraction(out, body.shape, body.center, body.angle, halves)
    return np.minimum(out[:, 0::2], 1.0)
