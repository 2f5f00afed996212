"""The collision step of the CFD loop: contacts predicted, resolved and driven by a volume force.

Penalised bodies that touch merge (paper §2.1.4): the huge viscosity of their cells couples
them as one body. The paper's subroutine (§2.2) prevents it by predicting each contact before
it happens, computing the post-collision velocities of the rigid-body impact and driving the
bodies to them with a volume force ``b`` for a few steps. :class:`ContactModel` does this in
the time loop (DESIGN.md's "collisions" box), with the pieces of
:mod:`blockwave.bodies.collide` (neighbours, contact prediction, sequential impacts and the
resting LCP) and :class:`blockwave.bodies.forcing.VolumeForcing` (eq. 21 and its stopping
rule). Per step:

``forces(solid, dt, t)`` — before the flow solve, with the bodies' state ``X``, ``V``, ``omega``
at ``t`` and the solid rasterised there:

1. *Predicted motion.* The flow solve will take each body to ``V* = V + a dt`` if no contact
   force acts, ``a = g (1 - rho_f / rho_s)`` (gravity less buoyancy, ``rho_f`` the fluid
   around the body: air, or the water-weighted mean over the cells around the body when
   ``water`` is given; hydrodynamic drag is not predicted). The implicit step moves a body
   with its *new* velocity (``X += V^{n+1} dt``), so ``V*`` is the velocity over the step,
   exactly as the rigid path's velocity after its gravity kick
   (:mod:`blockwave.bodies.rigidsim`). Contacts are predicted and resolved with ``V*``, the
   drive force is ``b = rho_s (V_target - V*) / dt``: a body free of other forces gets its
   target in one step, and a disc resting on the floor is held there exactly (with ``V``
   alone, gravity would undo the drive every step and the disc would sink by ``g dt`` per
   step).
2. *Neighbours* (§2.2.1) by ``case.collision.detection``: ``"array"``, the identification
   array scanned ``zone_cells`` cells around every body cell; ``"distance"``, the cells within
   ``R + delta`` of every disc centre, ``delta = collision.distance_margin`` or ``zone_cells``
   cells when that is 0; walls (closed sides: no-slip and free-slip) and obstacles by their
   distance, ``delta``. Both reaches are widened, when the case asks for less, to what the
   acting gap below needs (a pair must be seen before it is due): ``delta >= act_gap + 2.5
   h`` and ``zone_cells >= act_gap / h + 3.75`` (a body's identification cells lie up to 1.71
   cells inside its edge, a square zone reaches sqrt(2) less along a diagonal, the pair closes
   up to half a cell per step); with the defaults, 7.25 and 9 cells. Pairs being driven
   (below) are left out: a contact is never predicted twice.
3. *Contact prediction* with the corrected eqs. (9)-(10) and the normal ``N`` at the contact
   instant ``t_c``. With the approach speed ``v_n`` along ``N``, ``v_n t_c`` is the gap measured
   along the normal (the relative position's ``N`` component is ``r1 + r2 + v_n t_c``). A
   contact is acted on now when that gap is at most ``act_gap = skin + (1 + margin_steps)
   h / 4`` (``h`` the larger cell side): the clearance ``skin`` the pair must keep, plus the
   travel over the horizon ``H = (1 + margin_steps) dt`` (this step and two more; DESIGN.md:
   bodies that would touch in mid-step must be driven before their penalised cells meet) of a
   body at the time loop's speed limit (a quarter cell per step); or when ``t_c <= H`` (a body
   faster than that limit).

   The clearance is set by how far penalised bodies reach in this solver, measured (disc of
   radius 6 and 10 cells, density 2000, at 1 m/s in air, no contact model): a disc locks to a
   wall when its gap falls to 0.91-0.97 cells (in air such a disc is rigid in every cell it
   cuts, its solid carrying most of the cell's mass, :mod:`blockwave.materials`, and a rigid
   region about one free cell from a wall cannot squeeze out the fluid between). Two bodies
   no longer lock (their rigid cells are kept a cell apart, :mod:`blockwave.materials`; they
   locked at 1.9 cells before), but the impact must still be driven before their cells meet.
   Hence ``skin = halo`` per moving body of the pair, ``halo = 2`` cells by default: 4 cells
   between two bodies, 2 between a body and a wall or obstacle (the acting gaps 4.75 and 2.75
   cells), twice the wall's locking range. ``[collision] clearance`` (m) replaces the two cells
   per body by a length, so that a refined grid keeps the contacts' geometry (a pile resting
   4.75 cells apart is twice as tight at twice the resolution); it must be at least 1.5 cells.

   Pairs within their acting gap that approach slower than the rest speed under ``V*`` (or
   not at all) join the acted contacts with time 0 (``_resting_neighbours``): in a stack each
   contact is at rest under ``V*`` and closes only once the one below is held, so the stack is
   resolved as one (the top disc of two on the floor fell ``a dt`` every other step before).

   A fixed distance rather than ``v_n H``: a threshold growing with the speed makes slower
   bounces turn round lower, and gravity then feeds every small bounce (a disc dropped on the
   floor kept bouncing at ~``6 g dt / (1 + e)``, never reaching the resting threshold). Taking
   the contact early leaves the impact itself unchanged: the normal and the velocities are
   those of the true contact (``|d| = r1 + r2``), and after the impulse the normal component
   of the relative position, ``r1 + r2 + v_n (t_c - t) + e v_n t``, only grows, so the surfaces
   never come closer than the gap ``v_n t_c`` they had when acted on, while an inflated contact
   radius would tilt the normal (a 20 % error on a grazing impact).
4. *Post-collision velocities* by :func:`~blockwave.bodies.collide.resolve_contacts`: frictionless
   Newton impacts, sequential two-body collisions fastest first (eqs. 16-20), walls and
   obstacles of infinite mass, restitution ``min(e_a, e_b)`` per pair (bodies take
   ``case.body[k].restitution`` or ``collision.restitution``; walls and obstacles 1, so a body
   meets them with its own), then contacts that still approach slower than ``rest_speed =
   2 |g| dt`` are resting and solved together with ``e = 0`` (the rigid path's rule: no micro
   bounce, no sinking). Bodies already being driven enter with their current target, and the
   pairs being driven enter as contacts too (they take an impulse only if the new one would
   make them approach).
5. *Drives*: each body whose velocity changed gets a :class:`VolumeForcing` drive to its target
   (a running drive is restarted with the new target). The returned face force densities
   (N/m³, ``(nx+1, ny)`` and ``(nx, ny+1)``) hold every active drive; the caller adds them
   to ``rho g``.

``after_step(dt, t)`` — after the bodies took the motion of the new flow: every active drive
counts the step, then ends when ``|V - V_target|`` (with the spin error at the rim) is within
1 % of the change it asked for, or after 10 forced steps (eq. 21's rule), and the log rows of
its contacts get their step counts. A drive that follows an impact then moves its target by
``a dt``: after the impact the body's free motion is ballistic, ``V+ + a (t - t_impact)``,
and a target held fixed for the several steps a body in water takes to respond (added mass)
would lift it against gravity every bounce (measured: a disc on the floor in water kept
bouncing at 2.2 cm/s, 2.2 g dt, for ever). Once that motion would close the pair again the
drive ends, and the pair is a new contact for the next step (resting, when that slow). A
resting contact's target (no normal motion) stays fixed.

Calling ``forces`` again for the same ``t`` (a step retried with a smaller ``dt``) recomputes
the force for the new ``dt`` without detecting again.

From cells to faces. Body ``k``'s force density at a cell is its solid fraction times the
rigid field of the drive, ``phi_k (b_k + beta_k e_z x (x - X_k))`` with ``b_k = rho_s (V_target
- V*) / dt`` and ``beta_k = rho_s (omega_target - omega*) / dt``; a face takes the mean of its
two cells (a domain face half of its one cell). This is the solid part of the face density of
:mod:`blockwave.materials` (the mean of the two cells) times the drive's acceleration, so every
face of the body, rim faces included, is pushed at the same rate; it is non-zero only on the
faces of the body's cells; and, since each cell's force is split in halves over its own two
faces at the cell's own lever arm (a u face shares its cells' y, a v face their x), the face
forces sum to exactly ``sum phi_k f dV``: the force ``m_k (V_target - V*) / dt`` (the exact
fractions sum to the body's area to round-off) and the torque ``beta_k sum phi_k |r|^2 dV``
about ``X_k`` (``I_k (omega_target - omega*) / dt`` to O(h²): the cells' lever arms are
their centres'). The velocity on a wall's faces is prescribed, so the half cells there do
nothing; bodies are kept two cells away from walls, where it cannot happen.

Log (``log``; ``drain`` for writing ``collisions.csv`` as rows become final, columns
:data:`COLLISION_COLUMNS`): one row per impact (resting contacts are not logged, as in the
rigid path): ``t`` the predicted contact instant, ids ``a`` (a body) and ``b`` (a body, an
obstacle ``n + 1 ...``, a wall ``-1`` left, ``-2`` right, ``-3`` bottom, ``-4`` top), the normal
from ``a`` to ``b``, both velocities before and after the impact (zero for walls and
obstacles; after = the drive targets when the contact is the only one of its bodies), the
forced steps of its drives (the largest of the two; ``-1`` until they end), and ``t_detect``,
the start of the step that detected it.

Limitations: two moving bodies meet as discs of their bounding radii (a polygon body meets
walls and obstacles by its outline, collide.py's :class:`Outlines`, with the impulse through
its centre); spins are not driven by contacts
(frictionless discs: none is needed); drag is not in ``V*``, so a resting body in a moving
fluid is held by the drives' iterations rather than in one step. Bodies in contact keep the
clearance: a stack or a disc on the floor rests 4.75 (2.75) cells apart. Bodies whose paths
miss each other narrowly are not acted on; they pass without exchanging momentum through
their cells (the two-disc sweep's tangent case, y = 2R: D2 stays at rest to 1e-3 m/s), since
the materials keep two bodies' rigid cells apart. Near-grazing contacts are seen only
within the scan's reach (7.25 cells of centre distance), so they are acted on at a smaller
normal gap (4.05 cells at sin(theta) = 0.95).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..grid import Grid
from .collision.impulses import normal_speeds, resolve_contacts
from .collision.neighbours import find_neighbours
from .collision.partners import Box, DiscObstacle, Obstacle, Outlines
from .collision.prediction import Contacts, contact_gaps, predict_contacts, touching_contacts
from .forcing import VolumeForcing

__all__ = ["ContactModel", "CollisionRow", "COLLISION_COLUMNS", "face_forces"]

COLLISION_COLUMNS = (
    "t", "id_a", "id_b", "nx", "ny", "ua", "va", "ub", "vb",
    "ua_plus", "va_plus", "ub_plus", "vb_plus", "steps", "t_detect",
)

MARGIN_STEPS = 2  # horizon: this step and two more
BODY_CELL_FRACTION = 0.25  # the time loop moves a body at most a quarter cell per step
HALO_CELLS = 2.0  # clearance per moving body (a body locks to a wall at 0.9-1.0 cells, see 3.)
REST_FACTOR = 2.0  # resting below 2 |g| dt, the rigid path's rule
# Closing speeds below 1e-6 of the case's speed scale are round-off of the flow solve, not
# an approach; below 1e-3 of it they are too slow to be an impact worth a log row and are
# resting (driven to zero normal speed) even without gravity.
SPEED_TOL = 1e-6
REST_FLOOR = 1e-3


@dataclass
class CollisionRow:
    """One impact (see the module docstring for the fields)."""

    t: float
    id_a: int
    id_b: int
    normal: np.ndarray
    va: np.ndarray
    vb: np.ndarray
    va_plus: np.ndarray
    vb_plus: np.ndarray
    t_detect: float
    steps: int = -1
    pending: set = field(default_factory=set)  # body ids whose drives have not ended

    @property
    def finished(self) -> bool:
        return not self.pending

    def values(self) -> list:
        """The row in the order of :data:`COLLISION_COLUMNS`."""
        return [self.t, self.id_a, self.id_b, *map(float, self.normal), *map(float, self.va), *map(float, self.vb),
                *map(float, self.va_plus), *map(float, self.vb_plus), self.steps, self.t_detect]

    def as_dict(self) -> dict:
        return dict(zip(COLLISION_COLUMNS, self.values()))


@njit(cache=True)
def _spread_body(fu, fv, values, i0, j0, dx, dy, cx, cy, bx, by, beta):
    """Add ``phi (b + beta e_z x r)`` of one body's cells to the faces, half to each of a
    cell's two faces per component; returns the force and torque added (cells' sums times dV)."""
    ni, nj = values.shape
    dv = dx * dy
    total = np.zeros(3)
    for a in range(ni):
        i = i0 + a
        rx = (i + 0.5) * dx - cx
        for c in range(nj):
            w = values[a, c]
            if w == 0.0:
                continue
            j = j0 + c
            ry = (j + 0.5) * dy - cy
            gx = w * (bx - beta * ry)
            gy = w * (by + beta * rx)
            fu[i, j] += 0.5 * gx
            fu[i + 1, j] += 0.5 * gx
            fv[i, j] += 0.5 * gy
            fv[i, j + 1] += 0.5 * gy
            total[0] += gx * dv
            total[1] += gy * dv
            total[2] += (rx * gy - ry * gx) * dv
    return total


def face_forces(grid: Grid, footprints, centres, linear, angular):
    """Face force densities (force_u (nx+1, ny), force_v (nx, ny+1)) of bodies with force
    densities ``linear`` (n, 2) and ``angular`` (n,) per unit solid volume (module
    docstring, "From cells to faces"), and what they integrate to per body: force (n, 2)
    and torque about the centres (n,)."""
    fu = np.zeros((grid.nx + 1, grid.ny))
    fv = np.zeros((grid.nx, grid.ny + 1))
    n = len(footprints)
    force, torque = np.zeros((n, 2)), np.zeros(n)
    for k, fp in enumerate(footprints):
        if linear[k, 0] == 0.0 and linear[k, 1] == 0.0 and angular[k] == 0.0:
            continue
        total = _spread_body(fu, fv, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0,
                             grid.dx, grid.dy, float(centres[k, 0]), float(centres[k, 1]),
                             float(linear[k, 0]), float(linear[k, 1]), float(angular[k]))
        force[k], torque[k] = total[:2], total[2]
    return fu, fv, force, torque


def _obstacles_of(case) -> list:
    """The case's ``[[obstacle]]`` entries as collide.py partners, ids n+1.. in order."""
    out = []
    for entry in case.obstacle:
        if entry.shape == "disc":
            out.append(DiscObstacle(entry.center, entry.radius))
        else:
            out.append(Obstacle(entry.placed_vertices()))
    return out


ROW_VECTORS = ("normal", "va", "vb", "va_plus", "vb_plus")


def _rows_state(rows: list[CollisionRow]) -> dict:
    """Impact rows as arrays (m,) / (m, 2); ``pending`` holds id_a, id_b where their drive
    still runs, else 0."""
    state = {"t": np.array([row.t for row in rows], dtype=np.float64),
             "ids": np.array([(row.id_a, row.id_b) for row in rows], dtype=np.int64).reshape(-1, 2),
             "t_detect": np.array([row.t_detect for row in rows], dtype=np.float64),
             "steps": np.array([row.steps for row in rows], dtype=np.int64),
             "pending": np.array([[k if k in row.pending else 0 for k in (row.id_a, row.id_b)] for row in rows],
                                 dtype=np.int64).reshape(-1, 2)}
    for name in ROW_VECTORS:
        state[name] = np.array([getattr(row, name) for row in rows], dtype=np.float64).reshape(-1, 2)
    return state


def _rows_from_state(state: dict) -> list[CollisionRow]:
    vectors = [np.reshape(state[name], (-1, 2)) for name in ROW_VECTORS]
    ids, pending = np.reshape(state["ids"], (-1, 2)), np.reshape(state["pending"], (-1, 2))
    return [CollisionRow(float(state["t"][m]), int(ids[m, 0]), int(ids[m, 1]), *(v[m].copy() for v in vectors),
                         float(state["t_detect"][m]), int(state["steps"][m]),
                         {int(k) for k in pending[m] if k != 0})
            for m in range(ids.shape[0])]


def _subset(contacts: Contacts, keep) -> Contacts:
    return Contacts(contacts.a[keep], contacts.b[keep], contacts.time[keep], contacts.normal[keep],
                    contacts.restitution[keep])


def _concat(first: Contacts, second: Contacts) -> Contacts:
    return Contacts(*(np.concatenate((getattr(first, f), getattr(second, f)))
                      for f in ("a", "b", "time", "normal", "restitution")))


class ContactModel:
    """Contact prediction, resolution and volume-force driving for the bodies of a case."""

    def __init__(self, case, grid: Grid, ensemble, *, margin_steps: int = MARGIN_STEPS, halo: float = HALO_CELLS,
                 tolerance: float = 0.01, max_steps: int = 10) -> None:
        """``halo``: cells of clearance per moving body of a pair, unless ``case.collision.clearance``
        gives it in metres; ``margin_steps``: steps of horizon beyond this one."""
        self.grid, self.ensemble = grid, ensemble
        settings = case.collision
        self.method = settings.detection
        h = max(grid.dx, grid.dy)
        self.margin_steps = int(margin_steps)
        travel = (1 + self.margin_steps) * BODY_CELL_FRACTION * h
        clearance = float(settings.clearance) if settings.clearance > 0 else halo * h
        self.skin_bodies = 2 * clearance  # between two moving bodies
        self.skin_static = clearance  # a body and a wall or obstacle
        self.act_gap_bodies, self.act_gap_static = self.skin_bodies + travel, self.skin_static + travel
        widest = max(self.act_gap_bodies, self.act_gap_static)
        self.zone_cells = max(int(settings.zone_cells), int(np.ceil(widest / h + 3.75)))
        asked = float(settings.distance_margin) if settings.distance_margin > 0 else settings.zone_cells * h
        self.delta = max(asked, widest + 2.5 * h)
        self.box = Box.from_boundary(grid, case.boundary_conditions(grid))
        self.obstacles = _obstacles_of(case)
        self.gravity = np.asarray(case.physics.gravity, dtype=np.float64)
        self.air_density = case.fluid_air.density
        self.water_density = case.fluid_water.density
        state = ensemble.state
        n = state.n
        self.density = np.asarray(ensemble.density, dtype=np.float64).reshape(n)
        self.forcing = VolumeForcing(self.density, state.radius, tolerance=tolerance, max_steps=max_steps)
        self.accel = self._acceleration(np.full(n, self.air_density))
        g = float(np.hypot(*self.gravity))
        speeds = np.hypot(state.V[:, 0], state.V[:, 1]) + np.abs(state.omega) * state.radius
        self.speed_scale = max(float(speeds.max(initial=0.0)), float(np.sqrt(g * state.radius.max(initial=0.0))), 1e-3)
        self.speed_tol = SPEED_TOL * self.speed_scale
        self.rest_floor = REST_FLOOR * self.speed_scale
        self.outlines = Outlines(ensemble.shapes)
        if self.outlines.polygon.any():
            warnings.warn("polygon bodies meet walls and obstacles by their outline, other bodies as discs of their"
                          " bounding radius; impulses act through the centre (no torque)", stacklevel=2)
        self._rows: list[CollisionRow] = []
        self._drained = 0
        self._drive_rows: dict[int, list[int]] = {}  # body id -> rows waiting for its drive
        self._active_pairs: set[tuple[int, int]] = set()
        self._pair_normal: dict[tuple[int, int], np.ndarray] = {}  # of the active pairs, from a to b
        self._ballistic = np.zeros(n, dtype=bool)  # driven after an impact (not a resting contact)
        self._step_t: float | None = None
        self.applied_force = np.zeros((n, 2))
        self.applied_torque = np.zeros(n)
        self.deepest_overlap = 0.0  # m, over the run: two bodies (as discs) into each other
        self.deepest_penetration = 0.0  # m, over the run: a body into a wall or an obstacle

    # ------------------------------------------------------------------ public
    @property
    def log(self) -> list[CollisionRow]:
        """Every impact so far, in the order detected (``steps`` is -1 while its drives run)."""
        return list(self._rows)

    def drain(self, final: bool = False) -> list[CollisionRow]:
        """Rows not returned before whose drives have all ended, in detection order up to the
        first unfinished one (so a CSV written from it is in time order); ``final=True``
        returns all the rest (unfinished rows keep the steps counted so far, or -1)."""
        out = []
        while self._drained < len(self._rows) and (final or self._rows[self._drained].finished):
            out.append(self._rows[self._drained])
            self._drained += 1
        return out

    def state_dict(self) -> dict:
        """What evolves between steps (for a checkpoint): the drives, the pairs they hold
        apart and their normals, which drives follow an impact, the predicted acceleration and
        the last applied loads, every impact row and how many were drained."""
        pairs = sorted(self._active_pairs)
        return {
            "forcing": self.forcing.state_dict(),
            "accel": self.accel.copy(), "ballistic": self._ballistic.copy(),
            "applied_force": self.applied_force.copy(), "applied_torque": self.applied_torque.copy(),
            "active_pairs": np.array(pairs, dtype=np.int64).reshape(-1, 2),
            "pair_normals": np.array([self._pair_normal[pair] for pair in pairs], dtype=np.float64).reshape(-1, 2),
            "drive_rows": np.array([(body, index) for body, rows in self._drive_rows.items() for index in rows],
                                   dtype=np.int64).reshape(-1, 2),
            "rows": _rows_state(self._rows), "drained": self._drained,
            "deepest": np.array([self.deepest_overlap, self.deepest_penetration]),
        }

    def load_state_dict(self, state: dict) -> None:
        n = self.ensemble.state.n
        self.forcing.load_state_dict(state["forcing"])
        self.accel = np.array(state["accel"], dtype=np.float64).reshape(n, 2)
        self._ballistic = np.array(state["ballistic"], dtype=bool).reshape(n)
        self.applied_force = np.array(state["applied_force"], dtype=np.float64).reshape(n, 2)
        self.applied_torque = np.array(state["applied_torque"], dtype=np.float64).reshape(n)
        pairs = [tuple(int(k) for k in pair) for pair in np.reshape(state["active_pairs"], (-1, 2))]
        self._active_pairs = set(pairs)
        self._pair_normal = {pair: np.array(normal, dtype=np.float64)
                             for pair, normal in zip(pairs, np.reshape(state["pair_normals"], (-1, 2)))}
        self._drive_rows = {}
        for body, index in np.reshape(state["drive_rows"], (-1, 2)).tolist():
            self._drive_rows.setdefault(body, []).append(index)
        self._rows = _rows_from_state(state["rows"])
        self._drained = int(state["drained"])
        self.deepest_overlap, self.deepest_penetration = (float(x) for x in state["deepest"])
        self._step_t = None

    @property
    def active_pairs(self) -> set[tuple[int, int]]:
        """Pairs whose drives still run."""
        return set(self._active_pairs)

    @property
    def driving(self) -> bool:
        return bool(self.forcing.active.any())

    def rest_speed(self, dt: float) -> float:
        """Closing speeds below this are resting: twice what gravity adds in a step."""
        return max(REST_FACTOR * float(np.hypot(*self.gravity)) * dt, self.rest_floor)

    def forces(self, solid, dt: float, t: float, water: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Face force densities (force_u, force_v) in N/m³ of the drives for the step
        ``t -> t + dt`` (module docstring); ``solid`` is the bodies' rasterisation at ``t``,
        ``water`` (optional) the water fraction, for the buoyancy in the predicted motion."""
        state = self.ensemble.state
        if state.n == 0:
            return np.zeros((self.grid.nx + 1, self.grid.ny)), np.zeros((self.grid.nx, self.grid.ny + 1))
        if self._step_t is None or t != self._step_t:  # a new step; else a retry with another dt
            self._step_t = t
            if water is not None:
                self.accel = self._acceleration(self._surrounding_density(solid, water))
            self._detect(solid, dt, t)
        linear, angular = self.forcing.force(state.V + self.accel * dt, state.omega, dt)
        fu, fv, self.applied_force, self.applied_torque = face_forces(
            self.grid, solid.footprints, state.X, linear, angular)
        return fu, fv

    def after_step(self, dt: float, t: float) -> None:
        """Count the step for the active drives and end those that are done, with the
        bodies' new motion (``ensemble.state.V``, ``omega``); ``t`` is the time after the step."""
        self._step_t = None
        forcing, state = self.forcing, self.ensemble.state
        if state.n == 0:
            return
        forcing.steps[forcing.active] += 1
        logged = len(forcing.log)
        forcing.finish(state.V, state.omega)
        self._follow_ballistic(dt)
        for record in forcing.log[logged:]:
            self._close_drive(record.body, record.steps)
        self._prune_pairs()
        overlap, penetration = self.overlaps()
        self.deepest_overlap = max(self.deepest_overlap, overlap)
        self.deepest_penetration = max(self.deepest_penetration, penetration)

    def overlaps(self) -> tuple[float, float]:
        """Deepest overlap (m, ≥ 0) between two bodies and deepest penetration of a body into
        a wall (closed side) or an obstacle, at the bodies' present poses, as the contact model
        sees them: two bodies as the discs of their bounding radii, a body and a wall or an
        obstacle by its outline."""
        state = self.ensemble.state
        X, r = state.X, state.radius
        gaps = [np.inf]
        if state.n > 1:
            a, b = np.triu_indices(state.n, k=1)
            gaps.append(float(np.min(np.hypot(*(X[b] - X[a]).T) - r[a] - r[b])))
        walls = [np.inf]
        bodies = np.arange(state.n)
        for _, point, normal in self.box.planes():
            walls.append(float(np.min((X - point) @ normal - self.outlines.support(state, bodies, -normal))))
        if self.obstacles:
            pairs = np.array([(k + 1, state.n + 1 + m) for m in range(len(self.obstacles)) for k in bodies], dtype=np.int64)
            walls.append(float(np.min(contact_gaps(state, pairs, None, self.obstacles, self.outlines))))
        return max(0.0, -min(gaps)), max(0.0, -min(walls))

    # ------------------------------------------------------------------ steps
    def _follow_ballistic(self, dt: float) -> None:
        """Move the targets of the drives that follow an impact by ``a dt`` (the body's free
        motion after it); end them once that motion would close a driven pair again, which is
        then a new (resting) contact for the next step."""
        forcing, state = self.forcing, self.ensemble.state
        moving = forcing.active & self._ballistic
        if not moving.any():
            return
        forcing.V_target[moving] += self.accel[moving] * dt
        forcing.V_before[moving] += self.accel[moving] * dt
        velocity = np.where(forcing.active[:, None], forcing.V_target, state.V)
        closing = set()
        for (a, b), normal in self._pair_normal.items():
            if not (moving[a - 1] or (1 <= b <= state.n and moving[b - 1])):
                continue
            vb = velocity[b - 1] if 1 <= b <= state.n else np.zeros(2)
            if (vb - velocity[a - 1]) @ normal < -self.speed_tol:
                closing.update(k for k in (a, b) if 1 <= k <= state.n and moving[k - 1])
        if closing:
            forcing.stop(sorted(closing))

    def _acceleration(self, fluid_density: np.ndarray) -> np.ndarray:
        return self.gravity[None, :] * (1.0 - fluid_density / self.density)[:, None]

    def _surrounding_density(self, solid, water: np.ndarray) -> np.ndarray:
        """Mean fluid density over each body's footprint window grown by two cells, weighted
        by the fluid volume of each cell (the fluid the body displaces and sits in)."""
        nx, ny = self.grid.nx, self.grid.ny
        fluid = np.clip(1.0 - solid.fraction, 0.0, 1.0)
        wet = np.clip(water, 0.0, None)
        out = np.full(len(solid.footprints), self.air_density)
        for k, fp in enumerate(solid.footprints):
            ni, nj = fp.values.shape
            window = (slice(max(fp.i0 - 2, 0), min(fp.i0 + ni + 2, nx)), slice(max(fp.j0 - 2, 0), min(fp.j0 + nj + 2, ny)))
            volume = float(fluid[window].sum())
            if volume > 0.0:
                water_part = float(np.minimum(wet[window], fluid[window]).sum()) / volume
                out[k] = water_part * self.water_density + (1.0 - water_part) * self.air_density
        return out

    def _detect(self, solid, dt: float, t: float) -> None:
        state = self.ensemble.state
        predicted = state.copy()
        predicted.V = state.V + self.accel * dt
        pairs = find_neighbours(predicted, solid.ident, self.grid, self.box, self.obstacles, self.method,
                                self.zone_cells, self.delta)
        if pairs.shape[0] == 0:
            return
        fresh = np.array([tuple(p) not in self._active_pairs for p in pairs.tolist()], dtype=bool)
        pairs = pairs[fresh]
        if pairs.shape[0] == 0:
            return
        contacts = predict_contacts(predicted, pairs, self.box, self.obstacles, np.inf, self.speed_tol, self.outlines)
        if len(contacts):
            approach = -normal_speeds(predicted.V, contacts)
            horizon = (1 + self.margin_steps) * dt
            static = (contacts.b < 0) | (contacts.b > state.n)
            act_gap = np.where(static, self.act_gap_static, self.act_gap_bodies)
            contacts = _subset(contacts, (contacts.time * approach <= act_gap) | (contacts.time <= horizon))
        contacts = _concat(contacts, self._resting_neighbours(predicted, pairs, contacts, dt))
        if len(contacts):
            self._resolve(predicted, contacts, dt, t)

    def _resting_neighbours(self, predicted, pairs: np.ndarray, acted: Contacts, dt: float) -> Contacts:
        """The pairs within their acting gap that are not acted on and approach slower than the
        rest speed under the predicted motion (or not at all), as contacts of time 0: a resting
        stack. Each of its contacts is at rest under ``V*`` (a disc on a disc on the floor: both
        fall at ``a dt``), and approaches only once the one below is held, so it must enter the
        resolution with the others (resolve_contacts then holds it with e = 0, or strikes it if
        an impulse makes it close fast). Without them the disc on top fell a step's ``a dt`` every
        other step, and a stacked pile on a slope came apart. Faster ones are left out: a pair
        passing on tangent paths comes within the acting gap at 0.6 m/s along the normal of the
        moment without ever touching."""
        taken = set(zip(acted.a.tolist(), acted.b.tolist()))
        rest = [pair for pair in pairs.tolist() if tuple(pair) not in taken]
        if not rest:
            return _subset(acted, np.zeros(len(acted), dtype=bool))
        rest = np.array(rest, dtype=np.int64)
        n = predicted.n
        static = (rest[:, 1] < 0) | (rest[:, 1] > n)
        found = [touching_contacts(predicted, rest[static == kind], self.box, self.obstacles, gap, self.outlines)
                 for kind, gap in ((True, self.act_gap_static), (False, self.act_gap_bodies)) if np.any(static == kind)]
        near = found[0] if len(found) == 1 else _concat(*found)
        slow = -normal_speeds(predicted.V, near) <= self.rest_speed(dt)
        return _subset(near, slow)

    def _resolve(self, predicted, contacts: Contacts, dt: float, t: float) -> None:
        """Post-collision targets of the new contacts (with the running drives as
        constraints), new drives, log rows."""
        forcing = self.forcing
        state = self.ensemble.state
        k_new = len(contacts)
        running = np.array(sorted(self._active_pairs), dtype=np.int64).reshape(-1, 2)
        if running.shape[0]:
            contacts = _concat(contacts, touching_contacts(predicted, running, self.box, self.obstacles, np.inf,
                                                           self.outlines))
        V_pre = predicted.V.copy()
        V_pre[forcing.active] = forcing.V_target[forcing.active]
        V_new, impacts = resolve_contacts(state.mass, V_pre, contacts, self.rest_speed(dt))
        scale = max(float(np.abs(V_pre).max(initial=0.0)), self.speed_scale)
        changed = np.flatnonzero(np.any(np.abs(V_new - V_pre) > 1e-12 * scale, axis=1))
        ids = changed + 1
        for body in ids:  # a restarted drive ends for the rows that wait for it
            if forcing.active[body - 1]:
                self._close_drive(int(body), int(forcing.steps[body - 1]))
        if ids.size:
            omega_target = np.where(forcing.active, forcing.omega_target, state.omega)[changed]
            forcing.drive(ids, predicted.V, state.omega, V_new[changed], omega_target)
            struck = np.zeros(state.n, dtype=bool)
            for impact in impacts:
                for body in (contacts.a[impact.contact], contacts.b[impact.contact]):
                    if 1 <= body <= state.n:
                        struck[body - 1] = True
            self._ballistic[changed] = struck[changed]
        for c in range(k_new):  # triggered pairs are not predicted again while driven
            pair = (int(contacts.a[c]), int(contacts.b[c]))
            if forcing.active[pair[0] - 1] or (1 <= pair[1] <= state.n and forcing.active[pair[1] - 1]):
                self._active_pairs.add(pair)
                self._pair_normal[pair] = contacts.normal[c].copy()
        for impact in impacts:
            c = impact.contact
            a, b = int(contacts.a[c]), int(contacts.b[c])
            when = t + float(contacts.time[c]) if c < k_new else t
            row = CollisionRow(when, a, b, contacts.normal[c].copy(), impact.va_before, impact.vb_before,
                               impact.va_after, impact.vb_after, t)
            for body in (a, b):
                if 1 <= body <= state.n and forcing.active[body - 1]:
                    row.pending.add(body)
            if not row.pending:
                row.steps = 0
            self._rows.append(row)
            for body in row.pending:
                self._drive_rows.setdefault(body, []).append(len(self._rows) - 1)

    def _close_drive(self, body: int, steps: int) -> None:
        """The drive of ``body`` ended (or is replaced) after ``steps`` forced steps."""
        for index in self._drive_rows.pop(body, []):
            row = self._rows[index]
            row.steps = max(row.steps, steps)
            row.pending.discard(body)

    def _prune_pairs(self) -> None:
        active, n = self.forcing.active, self.ensemble.state.n
        self._active_pairs = {
            (a, b) for a, b in self._active_pairs if active[a - 1] or (1 <= b <= n and active[b - 1])
        }
        self._pair_normal = {pair: self._pair_normal[pair] for pair in self._active_pairs}
