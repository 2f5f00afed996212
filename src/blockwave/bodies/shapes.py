"""Rigid-body shapes: discs and convex polygons, their area, moments and distances.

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

Each shape answers, for world points, whether they are inside (closed set), their signed
distance to its boundary (negative inside) and the closest point of its boundary. Its exact
cell fractions on the grid are :mod:`.rasterise`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["Disc", "Polygon", "Placement"]


class Placement(NamedTuple):
    """A shape at a pose; any object with these three attributes can be rasterised."""

    shape: Disc | Polygon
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
                f"polygon vertices must be relative to the centroid (it is at {self.centroid}); use Polygon.from_world"
            )

    @classmethod
    def from_world(cls, vertices) -> tuple[Polygon, np.ndarray]:
        """The polygon with these world vertices (either orientation) and its world centroid."""
        vertices = np.array(vertices, dtype=float)
        origin = vertices[0].copy()
        local = vertices - origin  # moments from small coordinates: no cancellation
        if _shoelace_terms(local).sum() < 0.0:
            local = local[::-1]
        centroid = _polygon_centroid(local)
        return cls(local - centroid), origin + centroid

    @classmethod
    def rectangle(cls, width: float, height: float) -> Polygon:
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
        squares = p[:, 0] ** 2 + p[:, 0] * q[:, 0] + q[:, 0] ** 2 + p[:, 1] ** 2 + p[:, 1] * q[:, 1] + q[:, 1] ** 2
        about_origin = float((_shoelace_terms(p) * squares).sum()) / 12.0
        return about_origin - self.area * float(self.centroid @ self.centroid)

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(self.vertices[:, 0], self.vertices[:, 1]).max())

    def world_vertices(self, center, angle: float = 0.0) -> np.ndarray:
        """Vertices (n, 2) in world coordinates."""
        return np.asarray(center, dtype=float) + self.rotated_vertices(angle)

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
        qu, qv, inside = self._closest_boundary_point(u, v)
        distance = np.hypot(u - qu, v - qv)
        return np.where(inside, -distance, distance)

    def closest_point(self, x, y, center, angle: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Closest point of the polygon's boundary to (x, y), world coordinates."""
        u, v = _to_body_frame(x, y, center, angle)
        return _to_world_frame(*self._closest_boundary_point(u, v)[:2], center, angle)

    def _edges(self):
        return zip(self.vertices, np.roll(self.vertices, -1, axis=0), strict=True)

    def _closest_boundary_point(self, u, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closest boundary point to body-frame points (u, v), body frame, and whether each point
        lies in the closed polygon (:func:`_boundary_points`)."""
        shape = np.broadcast(u, v).shape
        flat_u, flat_v = (np.ascontiguousarray(np.broadcast_to(a, shape), dtype=np.float64).ravel() for a in (u, v))
        qu, qv, inside = _boundary_points(np.ascontiguousarray(self.vertices, dtype=np.float64), flat_u, flat_v)
        return qu.reshape(shape), qv.reshape(shape), inside.reshape(shape)

    def rotated_vertices(self, angle: float) -> np.ndarray:
        """Vertices (n, 2) rotated by ``angle``, still relative to the centroid."""
        return self.vertices @ _rotation(angle).T


@njit(cache=True)
def _boundary_points(vertices, u, v):
    """Per point (u[k], v[k]) (body frame): the closest point of the boundary of the convex
    counter-clockwise polygon ``vertices`` (n, 2), the foot of the perpendicular on each edge,
    ``t = clip(((p - a).e) / (e.e), 0, 1)``, the nearest of them, the first edge's on a tie; and
    whether the point is on the inner side of every edge, ``e x (p - a) >= 0`` (the closed
    polygon). A loop over the points and edges: a contact query asks for a few points, where
    array operations per edge cost microseconds each."""
    n = vertices.shape[0]
    qu, qv, inside = np.zeros(u.size), np.zeros(u.size), np.ones(u.size, dtype=np.bool_)
    for k in range(u.size):
        best = np.inf
        for e in range(n):
            ax, ay = vertices[e, 0], vertices[e, 1]
            bx, by = vertices[(e + 1) % n, 0], vertices[(e + 1) % n, 1]
            ex, ey = bx - ax, by - ay
            t = min(max(((u[k] - ax) * ex + (v[k] - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
            cu, cv = ax + t * ex, ay + t * ey
            d2 = (u[k] - cu) ** 2 + (v[k] - cv) ** 2
            if d2 < best:
                best, qu[k], qv[k] = d2, cu, cv
            inside[k] &= ex * (v[k] - ay) - ey * (u[k] - ax) >= 0.0
    return qu, qv, inside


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
