"""Contact geometry by the true outline: contact points, normal and gap of every pair at one instant.

Every solid is a convex core with a rounding radius: a disc is its centre (one vertex) with
its radius, a convex polygon its vertices with radius 0 (:class:`SolidTable`, bodies first,
then the fixed obstacles, ids ``1..n+m`` as in :mod:`.partners`). A placed solid has world
vertices ``x = X + R(θ) v``. For each pair (body ``a``, partner ``b``) the contact manifold
holds up to two points, each with the unit normal ``N`` from ``a`` to ``b`` (one per pair)
and its signed gap ``g`` (negative: penetration):

* disc–disc: ``d = X_b - X_a``, ``N = d / |d|``, ``g = |d| - r_a - r_b`` (one point);
* disc–polygon: the signed distance ``s(c)`` of the disc centre to the polygon (the largest
  edge separation ``max_i n_i.(c - p_i)`` inside, the distance to the closest boundary
  point outside) and the outward normal there, ``g = s - r`` (one point);
* polygon–polygon, the separating axis test with reference-face clipping (E. Catto,
  "Contact manifolds", GDC 2007; the Box2D ``b2CollidePolygons``): the largest separation
  ``s_A = max_i min_j n_i.(q_j - p_i)`` over the edge normals of A and ``s_B`` over B's;
  the face of the larger is the reference face (A on a tie), the most anti-parallel face of
  the other the incident face, clipped to the side planes of the reference face; each
  clipped incident point ``q`` gives ``g = n_ref.(q - p_ref)`` (two points for an edge–edge
  contact). ``max(s_A, s_B)`` is 0 exactly when the outlines touch (the separating axis
  theorem) and at most their distance;
* solid–wall: a wall is the half-plane of a closed side (point ``P``, normal ``n`` into the
  domain): ``g = (x - P).n - r`` at the lowest vertex and at its lower neighbour (the face
  that meets the wall), ``N = -n``.

The contact point is the midpoint between the two surfaces. Its moment arms
``(r x N, r x T)`` with ``r`` from a body's centre and ``T = (-N_y, N_x)`` are what an
impulse there needs (:mod:`.friction`): a disc's normal passes through its centre, so its
``r x N`` is 0 exactly and ``r x T`` is ``+r_a`` (``-r_b``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np
from numba import njit

from blockwave.bodies.collision.partners import Box, DiscObstacle, Obstacle
from blockwave.bodies.rigid import RigidBodies
from blockwave.bodies.shapes import Disc, Polygon

# Below this fraction of an edge's length from a corner, a point's direction from the corner is
# round-off: the normal is then the edge's, one of the corner's normal cone.
VERTEX_CONE = 1e-9

__all__ = ["SolidTable", "PointContacts", "outline_contacts", "outline_gaps", "pair_manifold", "point_signed_distance"]


@dataclass(frozen=True)
class SolidTable:
    """The outlines of the bodies (ids ``1..n``) then of the obstacles (``n+1..n+m``), packed for
    the kernels: body-frame ``vertices`` of solid ``k`` are rows ``start[k]:start[k+1]``, its
    rounding ``radius`` (disc radius, 0 for a polygon); the obstacles' fixed poses."""

    vertices: np.ndarray  # (total, 2)
    start: np.ndarray  # (n + m + 1,) int64
    radius: np.ndarray  # (n + m,)
    n_bodies: int
    obstacle_centre: np.ndarray  # (m, 2)

    @classmethod
    def build(cls, shapes: Sequence[Disc | Polygon], obstacles: Sequence = ()) -> SolidTable:
        """From the bodies' shapes (:mod:`blockwave.bodies.shapes`) and the partners' obstacles."""
        outlines = [_core(shape) for shape in shapes]
        centres = []
        for obstacle in obstacles:
            if isinstance(obstacle, DiscObstacle):
                outlines.append((np.zeros((1, 2)), obstacle.radius))
            else:
                outlines.append((np.asarray(obstacle.shape.vertices, dtype=np.float64), 0.0))
            centres.append(obstacle.centre)
        counts = [len(v) for v, _ in outlines]
        return cls(
            np.concatenate([v for v, _ in outlines]).reshape(-1, 2) if outlines else np.zeros((0, 2)),
            np.concatenate(([0], np.cumsum(counts))).astype(np.int64),
            np.array([r for _, r in outlines], dtype=np.float64),
            len(shapes),
            np.array(centres, dtype=np.float64).reshape(-1, 2),
        )

    def poses(self, bodies: RigidBodies) -> tuple[np.ndarray, ...]:
        """X, V, angle, omega of every solid: the bodies' state, the obstacles fixed."""
        m = len(self.radius) - self.n_bodies
        if m == 0:
            return bodies.X, bodies.V, bodies.angle, bodies.omega
        return (
            np.ascontiguousarray(np.vstack((bodies.X, self.obstacle_centre))),
            np.ascontiguousarray(np.vstack((bodies.V, np.zeros((m, 2))))),
            np.concatenate((bodies.angle, np.zeros(m))),
            np.concatenate((bodies.omega, np.zeros(m))),
        )


def _core(shape: Disc | Polygon) -> tuple[np.ndarray, float]:
    if isinstance(shape, Disc):
        return np.zeros((1, 2)), float(shape.radius)
    return np.asarray(shape.vertices, dtype=np.float64), 0.0


@dataclass
class PointContacts:
    """Contact points as arrays, one row per point: ids ``a`` (body) and ``b`` (body, obstacle or
    wall), the ``pair`` row they came from, the point, the unit normal from ``a`` to ``b``, the gap
    (negative: penetration), the moment arms ``(r x N, r x T)`` of ``a`` and ``b`` (zeros for a wall
    or an obstacle), the time to contact (0: now), Newton's restitution and the static and kinetic
    Coulomb coefficients of the pair."""

    a: np.ndarray  # (k,) int64
    b: np.ndarray  # (k,) int64
    pair: np.ndarray  # (k,) int64
    point: np.ndarray  # (k, 2)
    normal: np.ndarray  # (k, 2)
    gap: np.ndarray  # (k,)
    arm_a: np.ndarray  # (k, 2)
    arm_b: np.ndarray  # (k, 2)
    time: np.ndarray  # (k,)
    restitution: np.ndarray  # (k,)
    static_friction: np.ndarray  # (k,)
    kinetic_friction: np.ndarray  # (k,)

    def __len__(self) -> int:
        return self.a.shape[0]

    def subset(self, keep) -> PointContacts:
        """The points selected by ``keep`` (a mask or indices)."""
        return PointContacts(*(getattr(self, f.name)[keep] for f in fields(self)))


@njit(cache=True)
def _place(vertices, start, k, X, angle):
    """World vertices of solid k."""
    c, s = math.cos(angle[k]), math.sin(angle[k])
    v = vertices[start[k] : start[k + 1]]
    out = np.empty_like(v)
    for i in range(v.shape[0]):
        out[i, 0] = X[k, 0] + c * v[i, 0] - s * v[i, 1]
        out[i, 1] = X[k, 1] + s * v[i, 0] + c * v[i, 1]
    return out


@njit(cache=True)
def _edge_normal(P, i):
    """Outward unit normal of edge i of the counter-clockwise polygon P, and the edge's length."""
    j = (i + 1) % P.shape[0]
    ex, ey = P[j, 0] - P[i, 0], P[j, 1] - P[i, 1]
    length = math.hypot(ex, ey)
    return ey / length, -ex / length, length


@njit(cache=True)
def point_signed_distance(px, py, P):
    """Signed distance of (px, py) to the convex polygon P (world vertices, counter-clockwise; a
    single vertex: the distance to that point) and the unit outward normal at the closest point."""
    n = P.shape[0]
    if n == 1:
        dx, dy = px - P[0, 0], py - P[0, 1]
        d = math.hypot(dx, dy)
        if d > 0.0:
            return d, dx / d, dy / d
        return 0.0, 1.0, 0.0
    best, bx, by = -np.inf, 0.0, 0.0
    for i in range(n):
        nx, ny, _ = _edge_normal(P, i)
        s = nx * (px - P[i, 0]) + ny * (py - P[i, 1])
        if s > best:
            best, bx, by = s, nx, ny
    if best <= 0.0:
        return best, bx, by
    d2, qx, qy, edge, along = np.inf, 0.0, 0.0, 0, 0.0
    for i in range(n):
        j = (i + 1) % n
        ex, ey = P[j, 0] - P[i, 0], P[j, 1] - P[i, 1]
        t = min(max(((px - P[i, 0]) * ex + (py - P[i, 1]) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        cx, cy = P[i, 0] + t * ex, P[i, 1] + t * ey
        e2 = (px - cx) ** 2 + (py - cy) ** 2
        if e2 < d2:
            d2, qx, qy, edge, along = e2, cx, cy, i, t
    d = math.sqrt(d2)
    nx, ny, length = _edge_normal(P, edge)
    if 0.0 < along < 1.0 or d <= VERTEX_CONE * length:  # on an edge, or at a corner to round-off
        return d, nx, ny
    return d, (px - qx) / d, (py - qy) / d


@njit(cache=True)
def _max_separation(A, B):
    """Largest separation of B from A's edge lines, ``max_i min_j n_i.(q_j - p_i)``, and its edge."""
    best, edge = -np.inf, 0
    for i in range(A.shape[0]):
        nx, ny, _ = _edge_normal(A, i)
        s = np.inf
        for j in range(B.shape[0]):
            s = min(s, nx * (B[j, 0] - A[i, 0]) + ny * (B[j, 1] - A[i, 1]))
        if s > best:
            best, edge = s, i
    return best, edge


@njit(cache=True)
def _clip(points, count, dx, dy, offset):
    """Keep the part of the segment ``points[:count]`` (count 2, or 0: nothing) with ``d.p >= offset``."""
    out = np.empty((2, 2))
    kept = 0
    if count < 2:
        return out, 0
    d0 = dx * points[0, 0] + dy * points[0, 1] - offset
    d1 = dx * points[1, 0] + dy * points[1, 1] - offset
    if d0 >= 0.0:
        out[kept] = points[0]
        kept += 1
    if d1 >= 0.0:
        out[kept] = points[1]
        kept += 1
    if d0 * d1 < 0.0:
        w = d0 / (d0 - d1)
        out[kept, 0] = points[0, 0] + w * (points[1, 0] - points[0, 0])
        out[kept, 1] = points[0, 1] + w * (points[1, 1] - points[0, 1])
        kept += 1
    return out, kept


@njit(cache=True)
def _polygon_polygon(A, B, out_point, out_gap):
    """Manifold of two convex polygons: count, normal (A to B); points and gaps into the outputs."""
    sa, ea = _max_separation(A, B)
    sb, eb = _max_separation(B, A)
    scale = 0.0
    for i in range(A.shape[0]):
        scale = max(scale, abs(A[i, 0] - A[0, 0]) + abs(A[i, 1] - A[0, 1]))
    if sb > sa + 1e-12 * scale:
        ref, inc, edge, sign = B, A, eb, -1.0
    else:
        ref, inc, edge, sign = A, B, ea, 1.0
    nx, ny, length = _edge_normal(ref, edge)
    r1 = ref[edge]
    r2 = ref[(edge + 1) % ref.shape[0]]
    tx, ty = (r2[0] - r1[0]) / length, (r2[1] - r1[1]) / length
    k, most = 0, np.inf
    for i in range(inc.shape[0]):
        mx, my, _ = _edge_normal(inc, i)
        if mx * nx + my * ny < most:
            most, k = mx * nx + my * ny, i
    segment = np.empty((2, 2))
    segment[0] = inc[k]
    segment[1] = inc[(k + 1) % inc.shape[0]]
    clipped, count = _clip(segment, 2, tx, ty, tx * r1[0] + ty * r1[1])
    clipped, count = _clip(clipped, count, -tx, -ty, -(tx * r2[0] + ty * r2[1]))
    for i in range(count):
        s = nx * (clipped[i, 0] - r1[0]) + ny * (clipped[i, 1] - r1[1])
        out_point[i, 0] = clipped[i, 0] - 0.5 * s * nx
        out_point[i, 1] = clipped[i, 1] - 0.5 * s * ny
        out_gap[i] = s
    return count, sign * nx, sign * ny


@njit(cache=True)
def _round_pair(A, ra, B, rb, out_point, out_gap):
    """Manifold when A or B is a disc (a one-vertex core): one point, on the line of the normal
    through the disc's centre, midway between the surfaces."""
    if A.shape[0] == 1:
        d, mx, my = point_signed_distance(A[0, 0], A[0, 1], B)
        nx, ny = -mx, -my
    else:
        d, nx, ny = point_signed_distance(B[0, 0], B[0, 1], A)
    gap = d - (ra + rb)
    if A.shape[0] == 1:
        reach = ra + 0.5 * gap
        out_point[0, 0], out_point[0, 1] = A[0, 0] + nx * reach, A[0, 1] + ny * reach
    else:
        reach = rb + 0.5 * gap
        out_point[0, 0], out_point[0, 1] = B[0, 0] - nx * reach, B[0, 1] - ny * reach
    out_gap[0] = gap
    return 1, nx, ny


@njit(cache=True)
def _solid_wall(A, ra, wx, wy, wnx, wny, out_point, out_gap):
    """Manifold of a solid and the wall through (wx, wy) of normal (wnx, wny) into the domain."""
    n = A.shape[0]
    low, lowest = 0, np.inf
    for i in range(n):
        s = (A[i, 0] - wx) * wnx + (A[i, 1] - wy) * wny
        if s < lowest:
            low, lowest = i, s
    count = 1
    order = np.array([low, low])
    if n > 1:
        prev, nxt = (low - 1) % n, (low + 1) % n
        sp = (A[prev, 0] - wx) * wnx + (A[prev, 1] - wy) * wny
        sn = (A[nxt, 0] - wx) * wnx + (A[nxt, 1] - wy) * wny
        order[1] = prev if sp < sn else nxt
        count = 2
    for j in range(count):
        i = order[j]
        gap = (A[i, 0] - wx) * wnx + (A[i, 1] - wy) * wny - ra
        out_point[j, 0] = A[i, 0] - wnx * (ra + 0.5 * gap)
        out_point[j, 1] = A[i, 1] - wny * (ra + 0.5 * gap)
        out_gap[j] = gap
    return count, -wnx, -wny


@njit(cache=True)
def pair_manifold(a, b, X, angle, vertices, start, radius, wall_point, wall_normal, out_point, out_gap):
    """Manifold of solid index ``a`` and partner ``b`` (a solid index, or -1..-4: wall side + 1):
    the number of points, the normal (x, y) from a to b; points (2, 2) and gaps (2,) into the outputs."""
    A = _place(vertices, start, a, X, angle)
    if b < 0:
        side = -b - 1
        wx, wy = wall_point[side, 0], wall_point[side, 1]
        return _solid_wall(A, radius[a], wx, wy, wall_normal[side, 0], wall_normal[side, 1], out_point, out_gap)
    B = _place(vertices, start, b, X, angle)
    if A.shape[0] == 1 or B.shape[0] == 1:
        return _round_pair(A, radius[a], B, radius[b], out_point, out_gap)
    return _polygon_polygon(A, B, out_point, out_gap)


@njit(cache=True)
def _manifolds(pa, pb, X, angle, vertices, start, radius, wall_point, wall_normal):
    """Manifolds of pairs (solid index pa, partner pb as in :func:`pair_manifold`), and each pair's
    gap: the separating-axis one ``max(s_A, s_B)`` for two polygons, the least point gap otherwise."""
    k = pa.shape[0]
    count = np.zeros(k, dtype=np.int64)
    point = np.zeros((k, 2, 2))
    gap = np.full((k, 2), np.inf)
    normal = np.zeros((k, 2))
    separation = np.empty(k)
    for c in range(k):
        count[c], normal[c, 0], normal[c, 1] = pair_manifold(
            pa[c], pb[c], X, angle, vertices, start, radius, wall_point, wall_normal, point[c], gap[c]
        )
        separation[c] = np.minimum(gap[c, 0], gap[c, 1])  # not gap[c].min(): blockwave.kernel_cache
        if pb[c] >= 0 and start[pa[c] + 1] - start[pa[c]] > 1 and start[pb[c] + 1] - start[pb[c]] > 1:
            A, B = _place(vertices, start, pa[c], X, angle), _place(vertices, start, pb[c], X, angle)
            separation[c] = max(_max_separation(A, B)[0], _max_separation(B, A)[0])
    return count, point, normal, gap, separation


@lru_cache(maxsize=64)
def wall_planes(box: Box | None) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit normal into the domain of each side (rows LEFT..TOP), for the kernels
    (read-only arrays, one pair per box)."""
    point, normal = np.zeros((4, 2)), np.zeros((4, 2))
    for wid, p, n in box.planes() if box is not None else []:
        point[-wid - 1], normal[-wid - 1] = p, n
    point.setflags(write=False)
    normal.setflags(write=False)
    return point, normal


def partner_index(pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kernel indices of the pairs' ids: solids ``id - 1``, walls kept negative."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return pairs[:, 0] - 1, np.where(pairs[:, 1] > 0, pairs[:, 1] - 1, pairs[:, 1])


def _pair_surfaces(pairs, n, box, obstacles, restitution, friction):
    """Restitution min(e_a, e_b) and friction min(mu_a, mu_b) (static, kinetic) of each pair; a
    wall or obstacle without friction of its own takes the body's."""
    a, b = pairs[:, 0] - 1, pairs[:, 1]
    e = restitution[a].copy()
    mu = friction[a].copy()
    body = (b >= 1) & (b <= n)
    e[body] = np.minimum(e[body], restitution[b[body] - 1])
    mu[body] = np.minimum(mu[body], friction[b[body] - 1])
    for row in np.nonzero(~body)[0]:
        partner = int(b[row])
        surface = box if partner < 0 else obstacles[partner - n - 1]
        own = box.wall_friction(partner) if partner < 0 else surface.friction
        e[row] = min(e[row], surface.restitution)
        if own is not None:
            mu[row] = np.minimum(mu[row], own)
    return e, mu


def outline_contacts(
    bodies: RigidBodies,
    table: SolidTable,
    pairs,
    box: Box | None = None,
    obstacles: Sequence[Obstacle | DiscObstacle] = (),
    friction=None,
    gap_tol: float = np.inf,
) -> PointContacts:
    """The manifold points of ``pairs`` (k, 2) of ids whose gap is at most ``gap_tol`` (m).

    ``friction``: (n, 2) static and kinetic coefficients per body (default 0: frictionless).
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    n = bodies.n
    friction = np.zeros((n, 2)) if friction is None else np.asarray(friction, dtype=np.float64).reshape(n, 2)
    X, _, angle, _ = table.poses(bodies)
    pa, pb = partner_index(pairs)
    count, point, normal, gap, _ = _manifolds(
        pa, pb, X, angle, table.vertices, table.start, table.radius, *wall_planes(box)
    )
    row, slot = np.nonzero((np.arange(2)[None, :] < count[:, None]) & (gap <= gap_tol))
    e, mu = _pair_surfaces(pairs[row], n, box, obstacles, bodies.restitution, friction)
    P, N = point[row, slot], normal[row]
    tangent = np.column_stack((-N[:, 1], N[:, 0]))
    arm_a = _arms(P - X[pa[row]], N, tangent, table.radius[pa[row]], 1.0)
    arm_b = np.zeros_like(arm_a)
    moving = (pb[row] >= 0) & (pb[row] < n)
    arm_b[moving] = _arms(
        P[moving] - X[pb[row][moving]], N[moving], tangent[moving], table.radius[pb[row][moving]], -1.0
    )
    return PointContacts(
        pairs[row, 0],
        pairs[row, 1],
        row.astype(np.int64),
        P,
        N,
        gap[row, slot],
        arm_a,
        arm_b,
        np.zeros(len(row)),
        e,
        mu[:, 0],
        mu[:, 1],
    )


def _arms(r, normal, tangent, rounding, side):
    """Moment arms (r x N, r x T); a disc's (rounding > 0) are (0, side * radius) exactly."""
    arms = np.column_stack(
        (r[:, 0] * normal[:, 1] - r[:, 1] * normal[:, 0], r[:, 0] * tangent[:, 1] - r[:, 1] * tangent[:, 0])
    )
    disc = rounding > 0.0
    arms[disc, 0] = 0.0
    arms[disc, 1] = side * rounding[disc]
    return arms


def outline_gaps(
    bodies: RigidBodies, table: SolidTable, pairs, box: Box | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Per pair: the smallest gap of its manifold (k,) (negative: overlap; for two polygons apart,
    the separating-axis gap, at most their distance) and the normal (k, 2)."""
    X, _, angle, _ = table.poses(bodies)
    pa, pb = partner_index(pairs)
    _, _, normal, _, separation = _manifolds(
        pa, pb, X, angle, table.vertices, table.start, table.radius, *wall_planes(box)
    )
    return separation, normal
