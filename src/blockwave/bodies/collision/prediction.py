"""Contact prediction: when, and along which normal, a pair of partners first touches.

Motion is linear over the horizon. Two discs of centres ``X1``, ``X2``, velocities ``V1``,
``V2`` and radii ``r1``, ``r2`` (the paper's eqs. 9-10, with the relative velocity: eq. (9)
prints the sum ``V2 + V1``, but the gap of two moving centres changes with ``V2 - V1``):

    d(t) = X2 - X1 + (V2 - V1) t,                                    (9)
    |d(t)| = r1 + r2  <=>  a t**2 + 2 b t + c = 0,                   (10)

``a = |V2 - V1|**2``, ``b = (X2 - X1).(V2 - V1)``, ``c = |X2 - X1|**2 - (r1 + r2)**2``.
They touch only when approaching, ``b < 0``, and ``Delta = b**2 - a c >= 0``; then
``t_c = (-b - sqrt(Delta)) / a``, evaluated as ``c / (-b + sqrt(Delta))`` (the same root,
without cancellation when ``c`` is small); ``c <= 0`` while approaching is a contact now
(``t_c = 0``). The normal is taken at the contact instant, ``N = d(t_c) / |d(t_c)|``. A
fixed disc is the same quadratic with ``V2 = 0``, a polygon corner with ``r2 = 0``.

A wall or a polygon edge is a plane with unit normal ``n`` (pointing away from the solid):
signed gap ``s = (X - P).n - r``, approach speed ``-V.n``, ``t_c = s / (-V.n)``, kept for an
edge only when the contact point lies on the edge. Against a convex polygon the first
contact is the earliest of its edge and corner contacts. A polygon body (:class:`Outlines`)
meets a plane by its support distance ``r(n)``, a polygon obstacle by the exact distance
between the two convex outlines for the gap now, and an obstacle corner by its support
circle towards it; its motion over the horizon is the centre's (rotation is not predicted).

Restitution of a pair: ``min(e_a, e_b)``; walls and obstacles carry their own value, 1 by
default, so a body meets them with its own ``e``. With one restitution for all bodies every
pair gets exactly that value (the product rule would give ``e**2`` between bodies and ``e``
against walls).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from blockwave.bodies.collision.partners import (
    Box,
    DiscObstacle,
    Obstacle,
    Outlines,
    unit_vectors,
)
from blockwave.bodies.rigid import RigidBodies
from blockwave.bodies.shapes import Polygon


@dataclass
class Contacts:
    """Contacts as arrays: ids ``a`` (body) and ``b``, time to contact, unit normal from
    ``a`` to ``b`` at that instant, and the pair's restitution."""

    a: np.ndarray  # (k,) int64
    b: np.ndarray  # (k,) int64
    time: np.ndarray  # (k,)
    normal: np.ndarray  # (k, 2)
    restitution: np.ndarray  # (k,)

    def __len__(self) -> int:
        return self.a.shape[0]

    def subset(self, keep) -> Contacts:
        """The contacts selected by ``keep`` (a mask or indices)."""
        return Contacts(self.a[keep], self.b[keep], self.time[keep], self.normal[keep], self.restitution[keep])

    def joined(self, other: Contacts) -> Contacts:
        """These contacts followed by ``other``'s."""
        return Contacts(
            *(
                np.concatenate((getattr(self, f), getattr(other, f)))
                for f in ("a", "b", "time", "normal", "restitution")
            )
        )


def contact_time_quadratic(dX, dV, reach, speed_tol: float = 0.0) -> np.ndarray:
    """Time to contact of centres ``dX = X2 - X1`` closing at ``dV = V2 - V1`` (k, 2) down to
    the distance ``reach = r1 + r2`` (eqs. 9-10); ``inf`` where they do not touch.
    Approaching means a closing speed ``-b / |dX|`` above ``speed_tol``."""
    dX, dV = np.atleast_2d(dX), np.atleast_2d(dV)
    distance2 = np.einsum("kd,kd->k", dX, dX)
    a = np.einsum("kd,kd->k", dV, dV)
    b = np.einsum("kd,kd->k", dX, dV)
    c = distance2 - np.asarray(reach) ** 2
    delta = b * b - a * c
    hit = (b < -speed_tol * np.sqrt(distance2)) & (delta >= 0.0)
    root = np.sqrt(np.where(hit, delta, 0.0))
    t = np.full(dX.shape[0], np.inf)
    with np.errstate(over="ignore"):  # a closing speed near 0: contact at t = inf, none
        t[hit] = np.where(c[hit] <= 0.0, 0.0, c[hit] / (-b[hit] + root[hit]))
    return t


def _plane_contact(X, V, r, point, normal, speed_tol):
    """Gap and time to contact of discs with the plane through ``point`` of outward ``normal``."""
    gap = (X - point) @ normal - r
    approach = -(V @ normal)
    hit = approach > speed_tol
    t = np.full(X.shape[0], np.inf)
    with np.errstate(over="ignore"):  # a closing speed near 0: contact at t = inf, none
        t[hit] = np.maximum(gap[hit], 0.0) / approach[hit]
    return gap, t


def _disc_disc(bodies, ia, ib, speed_tol):
    """Gap, normal, time to contact, normal then, for disc pairs (body indices ia, ib)."""
    dX, dV = bodies.X[ib] - bodies.X[ia], bodies.V[ib] - bodies.V[ia]
    reach = bodies.radius[ia] + bodies.radius[ib]
    t = contact_time_quadratic(dX, dV, reach, speed_tol)
    gap = np.hypot(dX[:, 0], dX[:, 1]) - reach
    at_contact = dX + dV * np.where(np.isfinite(t), t, 0.0)[:, None]
    return gap, unit_vectors(dX), t, unit_vectors(at_contact)


def _disc_obstacle(X, V, r, obstacle: DiscObstacle, speed_tol):
    """Gap, normal now, time to contact and normal then (from the discs towards the
    obstacle) for discs at ``X`` moving at ``V`` with radii ``r`` against a fixed disc."""
    dX = obstacle.centre - np.atleast_2d(X)
    dV = -np.atleast_2d(V)
    reach = np.asarray(r) + obstacle.radius
    t = contact_time_quadratic(dX, dV, reach, speed_tol)
    gap = np.hypot(dX[:, 0], dX[:, 1]) - reach
    at_contact = dX + dV * np.where(np.isfinite(t), t, 0.0)[:, None]
    return gap, unit_vectors(dX), t, unit_vectors(at_contact)


def _disc_wall(bodies, ia, wall_ids, box, speed_tol, outlines=None):
    """Gap, normal, time to contact, normal then, for discs (or outlines) against the walls ``wall_ids``."""
    k = ia.shape[0]
    gap, t, normal = np.empty(k), np.full(k, np.inf), np.empty((k, 2))
    for wid, point, n in box.planes():
        sel = wall_ids == wid
        X, V = bodies.X[ia[sel]], bodies.V[ia[sel]]
        r = bodies.radius[ia[sel]] if outlines is None else outlines.support(bodies, ia[sel], -n)
        gap[sel], t[sel] = _plane_contact(X, V, r, point, n, speed_tol)
        normal[sel] = -n
    return gap, normal, t, normal.copy()


def _disc_polygon(X, V, r, obstacle: Obstacle, speed_tol):
    """Gap, current normal, time to first contact and normal then, for discs against one polygon."""
    d, outward = obstacle.signed_distance(X)
    gap = d - r
    now = (gap <= 0.0) & (-np.einsum("kd,kd->k", V, outward) > speed_tol)
    t = np.where(now, 0.0, np.inf)
    normal = -outward
    ahead = gap > 0.0
    for P, tangent, n, length in zip(
        obstacle.vertices, obstacle.tangents, obstacle.normals, obstacle.lengths, strict=True
    ):
        plane_gap, te = _plane_contact(X, V, r, P, n, speed_tol)
        s = (X + V * np.where(np.isfinite(te), te, 0.0)[:, None] - P) @ tangent
        outside = plane_gap > -r  # centre beyond the edge's line
        better = ahead & outside & (te < t) & (s >= 0.0) & (s <= length)
        t[better], normal[better] = te[better], -n
    for P in obstacle.vertices:
        tv = contact_time_quadratic(P - X, -V, r, speed_tol)  # the point: r2 = 0
        better = ahead & (tv < t)
        t[better] = tv[better]
        normal[better] = unit_vectors(P - X[better] - V[better] * tv[better, None])
    return gap, -outward, t, normal


def _outline_polygon(bodies, index, obstacle: Obstacle, outlines: Outlines, speed_tol):
    """:func:`_disc_polygon` for polygon bodies ``index`` (k,): the exact gap and normal now from
    the two outlines, and the first contact of the body's support point with each edge's plane
    (kept when it lands on the edge) or of each obstacle corner with the body's support circle
    towards it; the motion is the centre's (rotation over the horizon is not predicted)."""
    X, V = bodies.X[index], bodies.V[index]
    k = index.shape[0]
    gap, towards = np.empty(k), np.empty((k, 2))
    for j, b in enumerate(index):
        gap[j], towards[j] = _outline_gap(outlines.shapes[b], X[j], bodies.angle[b], obstacle)
    now = (gap <= 0.0) & (np.einsum("kd,kd->k", V, towards) > speed_tol)
    t = np.where(now, 0.0, np.inf)
    normal = towards.copy()
    ahead = gap > 0.0
    for P, tangent, n, length in zip(
        obstacle.vertices, obstacle.tangents, obstacle.normals, obstacle.lengths, strict=True
    ):
        r = outlines.support(bodies, index, -n)
        plane_gap, te = _plane_contact(X, V, r, P, n, speed_tol)
        hit_point = outlines.support_points(bodies, index, -n) + V * np.where(np.isfinite(te), te, 0.0)[:, None]
        along = (hit_point - P) @ tangent
        outside = (X - P) @ n > 0.0  # centre beyond the edge's line
        better = ahead & outside & (te < t) & (along >= 0.0) & (along <= length)
        t[better], normal[better] = te[better], -n
    for P in obstacle.vertices:
        r = outlines.support(bodies, index, unit_vectors(P - X))
        tv = contact_time_quadratic(P - X, -V, r, speed_tol)
        better = ahead & (tv < t)
        t[better] = tv[better]
        normal[better] = unit_vectors(P - X[better] - V[better] * tv[better, None])
    return gap, towards, t, normal


def _outline_gap(shape: Polygon, centre, angle: float, obstacle: Obstacle) -> tuple[float, np.ndarray]:
    """Distance between a placed convex polygon and a convex obstacle (negative: overlap depth
    of the deepest vertex) and the unit normal from the body towards the obstacle."""
    corners = shape.world_vertices(centre, angle)
    d, outward = obstacle.signed_distance(corners)
    i = int(np.argmin(d))
    best, towards = float(d[i]), -outward[i]
    P = obstacle.vertices
    dp = shape.signed_distance(P[:, 0], P[:, 1], centre, angle)
    m = int(np.argmin(dp))
    if dp[m] < best:
        closest = np.array(shape.closest_point(P[m, 0], P[m, 1], centre, angle), dtype=np.float64)
        offset = P[m] - closest
        length = float(np.hypot(*offset))
        direction = offset / length if length > 0.0 else unit_vectors(P[m] - np.asarray(centre, dtype=np.float64))
        best, towards = float(dp[m]), direction if dp[m] >= 0.0 else -direction
    return best, towards


def _check_pairs(pairs: np.ndarray, n: int, box: Box | None, n_obstacles: int) -> None:
    walls = [wid for wid, _, _ in box.planes()] if box is not None else []
    a, b = pairs[:, 0], pairs[:, 1]
    known = ((b >= 1) & (b <= n + n_obstacles) & (b != a)) | np.isin(b, walls)
    if np.any((a < 1) | (a > n)) or not known.all():
        raise ValueError(
            f"pairs must be (body 1..{n}, other body, obstacle {n + 1}..{n + n_obstacles} "
            f"or solid wall {walls}); got {pairs[~known | (a < 1) | (a > n)].tolist()}"
        )


def _evaluate(bodies, pairs, box, obstacles, speed_tol, outlines=None):
    """Per pair: gap now, normal now, time to contact, normal at contact; and restitution.
    ``outlines`` (:class:`Outlines`): polygon bodies meet walls and obstacles by their shapes."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    n = bodies.n
    _check_pairs(pairs, n, box, len(obstacles))
    k = pairs.shape[0]
    ia, b = pairs[:, 0] - 1, pairs[:, 1]
    gap, t = np.empty(k), np.empty(k)
    normal_now, normal_hit = np.empty((k, 2)), np.empty((k, 2))
    e_other = np.empty(k)
    body = (b >= 1) & (b <= n)
    gap[body], normal_now[body], t[body], normal_hit[body] = _disc_disc(bodies, ia[body], b[body] - 1, speed_tol)
    e_other[body] = bodies.restitution[b[body] - 1]
    wall = b < 0
    if wall.any():
        gap[wall], normal_now[wall], t[wall], normal_hit[wall] = _disc_wall(
            bodies, ia[wall], b[wall], box, speed_tol, outlines
        )
        e_other[wall] = box.restitution
    polygon = np.zeros(n, dtype=bool) if outlines is None else outlines.polygon
    for m, obstacle in enumerate(obstacles):
        sel = b == n + 1 + m
        e_other[sel] = obstacle.restitution
        outline = sel & polygon[ia]
        if isinstance(obstacle, DiscObstacle):
            X, V = bodies.X[ia[sel]], bodies.V[ia[sel]]
            r = (
                bodies.radius[ia[sel]]
                if outlines is None
                else outlines.support(bodies, ia[sel], unit_vectors(obstacle.centre - X))
            )
            gap[sel], normal_now[sel], t[sel], normal_hit[sel] = _disc_obstacle(X, V, r, obstacle, speed_tol)
            continue
        disc = sel & ~outline
        X, V, r = bodies.X[ia[disc]], bodies.V[ia[disc]], bodies.radius[ia[disc]]
        gap[disc], normal_now[disc], t[disc], normal_hit[disc] = _disc_polygon(X, V, r, obstacle, speed_tol)
        if outline.any():
            gap[outline], normal_now[outline], t[outline], normal_hit[outline] = _outline_polygon(
                bodies, ia[outline], obstacle, outlines, speed_tol
            )
    restitution = np.minimum(bodies.restitution[ia], e_other)
    return pairs, gap, normal_now, t, normal_hit, restitution


def predict_contacts(
    bodies: RigidBodies,
    pairs,
    box: Box | None = None,
    obstacles: Sequence[Obstacle] = (),
    horizon: float = np.inf,
    speed_tol: float = 0.0,
    outlines: Outlines | None = None,
) -> Contacts:
    """Contacts of the candidate pairs predicted within ``horizon`` (s), with linear motion.

    ``speed_tol``: closing speeds at or below it count as not approaching.
    """
    pairs, _, _, t, normal, e = _evaluate(bodies, pairs, box, obstacles, speed_tol, outlines)
    hit = np.isfinite(t) & (t <= horizon)
    return Contacts(pairs[hit, 0], pairs[hit, 1], t[hit], normal[hit], e[hit])


def contact_gaps(
    bodies: RigidBodies,
    pairs,
    box: Box | None = None,
    obstacles: Sequence[Obstacle] = (),
    outlines: Outlines | None = None,
) -> np.ndarray:
    """The gaps (k,) of the pairs now, negative where they overlap."""
    return _evaluate(bodies, pairs, box, obstacles, 0.0, outlines)[1]


def touching_contacts(
    bodies: RigidBodies,
    pairs,
    box: Box | None = None,
    obstacles: Sequence[Obstacle] = (),
    gap_tol: float = 0.0,
    outlines: Outlines | None = None,
) -> Contacts:
    """Pairs whose gap is at most ``gap_tol`` now, approaching or not (time 0, normal now)."""
    pairs, gap, normal, _, _, e = _evaluate(bodies, pairs, box, obstacles, 0.0, outlines)
    close = gap <= gap_tol
    return Contacts(pairs[close, 0], pairs[close, 1], np.zeros(np.count_nonzero(close)), normal[close], e[close])
