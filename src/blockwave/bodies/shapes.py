"""Rigid-body shapes and their exact solid fractions on the MAC grid.

A shape lives in its body frame, centred on its centroid. A body places it with a centre
``c`` (the centroid, world coordinates) and an angle ``theta`` (counter-clockwise, radians):
``x_world = c + R(theta) x_body`` with ``R = [[cos, -sin], [sin, cos]]``.

Geometry (``A`` area, ``J`` polar second moment of area about the centroid, so that a body of
density rho has mass ``rho A`` and moment of inertia ``rho J``):

* disc of radius R: ``A = pi R^2``, ``J = pi R^4 / 2``;
* convex polygon, counter-clockwise vertices ``p_k = (x_k, y_k)``, with
  ``c_k = x_k y_{k+1} - x_{k+1} y_k`` (Green's theorem; Steger 1996, "On the calculation of
  arbitrary moments of polygons", TU Munich report FGBV-96-05):
  ``A = 1/2 sum c_k``, ``centroid = sum (p_k + p_{k+1}) c_k / (6 A)``,
  ``J_O = 1/12 sum c_k (x_k^2 + x_k x_{k+1} + x_{k+1}^2 + y_k^2 + y_k y_{k+1} + y_{k+1}^2)``
  about the origin and ``J = J_O - A |centroid|^2`` (parallel axes).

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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np
from numba import njit

from blockwave.grid import Grid

from .footprint import Footprint

__all__ = [
    "Disc",
    "Polygon",
    "Placement",
    "IDENT_RULES",
    "solid_fraction",
    "accumulate_fraction",
    "rasterise",
]

IDENT_RULES = ("fraction", "centre")
_INSIDE, _OUTSIDE, _CUT = 1, -1, 0


class Placement(NamedTuple):
    """A shape at a pose; any object with these three attributes can be rasterised."""

    shape: "Disc | Polygon"
    center: tuple[float, float] | np.ndarray
    angle: float = 0.0


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _to_body_frame(x, y, center, angle) -> tuple[np.ndarray, np.ndarray]:
    """World points -> body-frame coordinates (broadcast arrays)."""
    rel_x = np.asarray(x, dtype=float) - center[0]
    rel_y = np.asarray(y, dtype=float) - center[1]
    c, s = math.cos(angle), math.sin(angle)
    return c * rel_x + s * rel_y, -s * rel_x + c * rel_y


def _to_world_frame(u, v, center, angle) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(angle), math.sin(angle)
    return center[0] + c * u - s * v, center[1] + s * u + c * v


def _cell_range(lo: float, hi: float, h: float, n: int) -> tuple[int, int]:
    """Cells [first, last) of a 1-D grid of spacing h overlapping [lo, hi], padded by one."""
    first = min(max(math.floor(lo / h) - 1, 0), n)
    last = min(max(math.ceil(hi / h) + 1, first), n)
    return first, last


@dataclass(frozen=True)
class Disc:
    """A disc of radius ``radius`` centred on the body's centre."""

    radius: float

    def __post_init__(self) -> None:
        if not self.radius > 0.0:
            raise ValueError(f"disc radius must be > 0, got {self.radius}")

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    @property
    def centroid(self) -> np.ndarray:
        """Centroid in the body frame: the origin."""
        return np.zeros(2)

    @property
    def polar_moment(self) -> float:
        """Polar second moment of area about the centroid, pi R^4 / 2."""
        return 0.5 * math.pi * self.radius**4

    @property
    def bounding_radius(self) -> float:
        return self.radius

    def contains(self, x, y, center, angle: float = 0.0) -> np.ndarray:
        """True where the world points (x, y) lie in the closed disc."""
        u, v = _to_body_frame(x, y, center, angle)
        return u * u + v * v <= self.radius**2

    def signed_distance(self, x, y, center, angle: float = 0.0) -> np.ndarray:
        """Distance from (x, y) to the circle, negative inside."""
        u, v = _to_body_frame(x, y, center, angle)
        return np.hypot(u, v) - self.radius

    def closest_point(self, x, y, center, angle: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Closest point of the circle to (x, y), world coordinates; for the centre itself,
        the point on the body's +x axis."""
        u, v = _to_body_frame(x, y, center, angle)
        r = np.hypot(u, v)
        safe = np.where(r > 0.0, r, 1.0)
        scale = self.radius / safe
        return _to_world_frame(np.where(r > 0.0, u * scale, self.radius), v * scale, center, angle)

    def _footprint(self, center, angle: float, grid: Grid) -> Footprint:
        cx, cy, r = float(center[0]), float(center[1]), self.radius
        i0, i1 = _cell_range(cx - r, cx + r, grid.dx, grid.nx)
        j0, j1 = _cell_range(cy - r, cy + r, grid.dy, grid.ny)
        values = _disc_block(cx, cy, r, grid.dx, grid.dy, i0, j0, i1 - i0, j1 - j0)
        return Footprint(i0, j0, values)


@dataclass(frozen=True, eq=False)
class Polygon:
    """A convex polygon; ``vertices`` (n, 2) counter-clockwise, relative to its centroid.

    Build one from world coordinates with :meth:`from_world`, which re-centres it.
    """

    vertices: np.ndarray

    def __post_init__(self) -> None:
        vertices = np.array(self.vertices, dtype=float)
        if vertices.ndim != 2 or vertices.shape[1] != 2 or len(vertices) < 3:
            raise ValueError(f"polygon vertices must be (n >= 3, 2), got shape {vertices.shape}")
        vertices.setflags(write=False)
        object.__setattr__(self, "vertices", vertices)
        scale = self.bounding_radius
        edges = np.roll(vertices, -1, axis=0) - vertices
        if np.any(np.all(edges == 0.0, axis=1)):
            raise ValueError("polygon vertices must be distinct")
        if self.area <= 0.0 or np.any(_edge_turns(edges) < -1e-12 * scale**2):
            raise ValueError("polygon vertices must be convex and counter-clockwise")
        if np.hypot(*self.centroid) > 1e-9 * scale:
            raise ValueError(
                f"polygon vertices must be relative to the centroid (it is at {self.centroid}); "
                "use Polygon.from_world"
            )

    @classmethod
    def from_world(cls, vertices) -> tuple["Polygon", np.ndarray]:
        """The polygon with these world vertices (either orientation) and its world centroid."""
        vertices = np.array(vertices, dtype=float)
        origin = vertices[0].copy()
        local = vertices - origin  # moments from small coordinates: no cancellation
        if _shoelace_terms(local).sum() < 0.0:
            local = local[::-1]
        centroid = _polygon_centroid(local)
        return cls(local - centroid), origin + centroid

    @classmethod
    def rectangle(cls, width: float, height: float) -> "Polygon":
        """An axis-aligned ``width`` x ``height`` rectangle centred on the origin."""
        half_w, half_h = 0.5 * width, 0.5 * height
        return cls([[-half_w, -half_h], [half_w, -half_h], [half_w, half_h], [-half_w, half_h]])

    @property
    def area(self) -> float:
        return 0.5 * float(_shoelace_terms(self.vertices).sum())

    @property
    def centroid(self) -> np.ndarray:
        """Centroid in the body frame (the origin, to round-off)."""
        return _polygon_centroid(self.vertices)

    @property
    def polar_moment(self) -> float:
        """Polar second moment of area about the centroid (Steger 1996, parallel axes)."""
        p, q = self.vertices, np.roll(self.vertices, -1, axis=0)
        squares = (p[:, 0] ** 2 + p[:, 0] * q[:, 0] + q[:, 0] ** 2
                   + p[:, 1] ** 2 + p[:, 1] * q[:, 1] + q[:, 1] ** 2)
        about_origin = float((_shoelace_terms(p) * squares).sum()) / 12.0
        return about_origin - self.area * float(self.centroid @ self.centroid)

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(self.vertices[:, 0], self.vertices[:, 1]).max())

    def world_vertices(self, center, angle: float = 0.0) -> np.ndarray:
        """Vertices (n, 2) in world coordinates."""
        return np.asarray(center, dtype=float) + self._rotated(angle)

    def contains(self, x, y, center, angle: float = 0.0) -> np.ndarray:
        """True where the world points (x, y) lie in the closed polygon."""
        u, v = _to_body_frame(x, y, center, angle)
        inside = np.ones(np.broadcast(u, v).shape, dtype=bool)
        for (ax, ay), (bx, by) in self._edges():
            inside &= (bx - ax) * (v - ay) - (by - ay) * (u - ax) >= 0.0
        return inside

    def signed_distance(self, x, y, center, angle: float = 0.0) -> np.ndarray:
        """Distance from (x, y) to the polygon's boundary, negative inside."""
        u, v = _to_body_frame(x, y, center, angle)
        qu, qv = self._closest_boundary_point(u, v)
        distance = np.hypot(u - qu, v - qv)
        return np.where(self.contains(x, y, center, angle), -distance, distance)

    def closest_point(self, x, y, center, angle: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Closest point of the polygon's boundary to (x, y), world coordinates."""
        u, v = _to_body_frame(x, y, center, angle)
        return _to_world_frame(*self._closest_boundary_point(u, v), center, angle)

    def _edges(self):
        return zip(self.vertices, np.roll(self.vertices, -1, axis=0))

    def _closest_boundary_point(self, u, v) -> tuple[np.ndarray, np.ndarray]:
        """Closest boundary point to body-frame points (u, v), body frame."""
        best = np.full(np.broadcast(u, v).shape, np.inf)
        best_u, best_v = np.zeros_like(best), np.zeros_like(best)
        for (ax, ay), (bx, by) in self._edges():
            ex, ey = bx - ax, by - ay
            t = np.clip(((u - ax) * ex + (v - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
            qu, qv = ax + t * ex, ay + t * ey
            d2 = (u - qu) ** 2 + (v - qv) ** 2
            closer = d2 < best
            best = np.where(closer, d2, best)
            best_u, best_v = np.where(closer, qu, best_u), np.where(closer, qv, best_v)
        return best_u, best_v

    def _rotated(self, angle: float) -> np.ndarray:
        """Vertices rotated by ``angle``, still relative to the centroid."""
        return self.vertices @ _rotation(angle).T

    def _footprint(self, center, angle: float, grid: Grid) -> Footprint:
        cx, cy = float(center[0]), float(center[1])
        rotated = np.ascontiguousarray(self._rotated(angle))
        lo, hi = rotated.min(axis=0), rotated.max(axis=0)
        i0, i1 = _cell_range(cx + lo[0], cx + hi[0], grid.dx, grid.nx)
        j0, j1 = _cell_range(cy + lo[1], cy + hi[1], grid.dy, grid.ny)
        values = _polygon_block(rotated, cx, cy, grid.dx, grid.dy, i0, j0, i1 - i0, j1 - j0)
        return Footprint(i0, j0, values)


def _shoelace_terms(vertices: np.ndarray) -> np.ndarray:
    """c_k = x_k y_{k+1} - x_{k+1} y_k."""
    q = np.roll(vertices, -1, axis=0)
    return vertices[:, 0] * q[:, 1] - q[:, 0] * vertices[:, 1]


def _polygon_centroid(vertices: np.ndarray) -> np.ndarray:
    terms = _shoelace_terms(vertices)
    q = np.roll(vertices, -1, axis=0)
    return ((vertices + q) * terms[:, None]).sum(axis=0) / (3.0 * terms.sum())


def _edge_turns(edges: np.ndarray) -> np.ndarray:
    """Cross product of each edge with the next (all >= 0 for a convex CCW polygon)."""
    following = np.roll(edges, -1, axis=0)
    return edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]


# ----------------------------------------------------------------------------- kernels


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
    area = (_quadrant_area(x1, y1, radius) - _quadrant_area(x0, y1, radius)
            - _quadrant_area(x1, y0, radius) + _quadrant_area(x0, y0, radius))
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


# ----------------------------------------------------------------------------- public API


def solid_fraction(shape: Disc | Polygon, center, angle: float, grid: Grid) -> Footprint:
    """Exact solid fractions of ``shape`` at (center, angle) on its bounding-box cells."""
    return shape._footprint(center, float(angle), grid)


def accumulate_fraction(
    out: np.ndarray, shape: Disc | Polygon, center, angle: float, grid: Grid
) -> Footprint:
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
        return footprint.values >= 0.5
    window_x, window_y = footprint.window
    return body.shape.contains(grid.xc[window_x, None], grid.yc[None, window_y], body.center, body.angle)


def _claim(ident, owner_fraction, footprint: Footprint, eligible, body_id: int) -> None:
    """Give the eligible cells where this body's fraction beats the current owner's to it."""
    window = footprint.window
    wins = eligible & (footprint.values > owner_fraction[window])
    ident[window][wins] = body_id
    owner_fraction[window][wins] = footprint.values[wins]
