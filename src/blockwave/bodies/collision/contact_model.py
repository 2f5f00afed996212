"""The collision step of the CFD loop: contacts predicted, resolved and driven by a volume force.

Penalised bodies that touch merge (paper §2.1.4). :class:`ContactModel` runs the paper's
subroutine (§2.2) in the time loop: it predicts each contact before it happens, computes
the post-collision velocities of the rigid-body impact and drives the bodies to them with
a volume force ``b`` for a few steps, with the stages of :mod:`blockwave.bodies.collision`
(neighbours, prediction, sequential impacts and the resting LCP) and :class:`VolumeForcing`
(eq. 21 and its stopping rule). Per step:

``forces(solid, dt, t)`` — before the flow solve, with the bodies' state ``X``, ``V``, ``omega``
at ``t`` and the solid rasterised there; returns the drives' :class:`DriveForces`:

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
3. *Contact prediction* by the bodies' true outlines: the time to contact ``t_c`` of each
   pair (:func:`~blockwave.bodies.collision.time_of_impact.contact_times`: eqs. 9-10 where the
   relative motion is a translation, the rotation included where bodies spin) and the contact
   points there (:mod:`~blockwave.bodies.collision.outline`: up to two, edge on edge) with
   their normal ``N``; ``v_n t_c`` (``v_n`` the pair's fastest closing speed along ``N``) is
   the gap along the normal. When a pair is acted on is :mod:`.acting`'s rule: an impact
   within the acting gap ``skin + (1 + margin_steps) h / 4`` (or due within the horizon ``H
   = (1 + margin_steps) dt``: this step and two more), ``skin`` two cells per moving body
   (``[collision] clearance`` in metres instead, at least 1.5 cells); a pair closing slower
   than what its closing acceleration adds over the band down to the clearance at rest (a
   tenth of a cell per moving body) settles and meets there with ``e = 0``.

   The acting gap keeps an impact's penalised cells apart until it is driven: a body's rigid
   cells merge with what they touch (in air a disc is rigid in every cell it cuts, its solid
   carrying most of the cell's mass, :mod:`blockwave.materials`; two bodies whose rigid cells
   may touch lock at 1.9 cells). At rest the materials do it: two bodies' rigid cells are kept
   a cell apart, and no cell along a wall or next to an obstacle is rigid, so a pile rests a
   fifth of a cell apart and a tenth of a cell off the floor without locking, and it parts
   when struck. The acting gap stays a fixed distance for every bounce gravity could feed
   (with a threshold growing with the speed, slower bounces would turn round lower and never
   die out): a settling pair never bounces. Taking the contact early leaves the impact itself
   unchanged: the points, the normal and the arms are those of the true contact, and after the
   impulse the gap only grows, while an inflated contact radius would tilt the normal (a 20 %
   error on a grazing impact). The measurements behind these numbers: ``docs/measurements.md``.

   Pairs within their clearance at rest that approach slower than the rest speed under ``V*``
   (or not at all) join the acted contacts with time 0 (``_resting_neighbours``): in a stack
   each contact is at rest under ``V*`` and closes only once the one below is held, so the
   stack is resolved as one.
4. *Post-collision velocities and spins* by
   :func:`~blockwave.bodies.collision.friction.resolve_point_contacts`: impulses at the
   contact points, with torque and Coulomb friction (static and kinetic coefficients per pair,
   :mod:`blockwave.case.friction`), one pair at a time, fastest first (the paper's eqs. 16-20
   for frictionless discs), walls and obstacles of infinite mass, restitution ``min(e_a,
   e_b)`` per pair (walls and obstacles 1, so a body meets them with its own); then the
   points that still approach slower than ``rest_speed = 2 |g| dt`` are resting and solved
   together with ``e = 0`` and their friction cones (the rigid path's rule: no micro bounce,
   no sinking, a block held on a slope below its friction angle). Bodies already being driven
   enter with their current target, and the pairs being driven enter as contacts too. A resting
   point overlapping by ``-g`` separates at ``min(0.2 (-g) / dt, rest_speed)`` (:mod:`.friction`, "Overlap").
5. *Drives*: each body whose velocity or spin changed gets a :class:`VolumeForcing` drive to
   its target ``V``, ``omega`` (a running drive is restarted with the new target): the
   tangential part of a contact (friction) and its spin are driven as the normal part is. The
   returned face force densities (:mod:`.face_forces`) hold every active drive; the caller
   adds them to ``rho g`` and the loads they put on the bodies to the bodies' momentum
   balance. Each impact is a row of the model's :class:`CollisionLog` (:attr:`ContactModel.log`).

A held body (``motion = "held"``) is in pairs only as a fixed partner of infinite mass, ids after
the obstacles' (:func:`~.partners.held_partners`): a body rebounds off it as off an obstacle.

``after_step(dt, t)`` — after the bodies took the motion of the new flow: every active drive
counts the step, then ends when ``|V - V_target|`` (with the spin error at the rim) is within
1 % of the change it asked for, or after 10 forced steps (eq. 21's rule), and the log rows of
its contacts get their step counts. A drive that follows an impact then moves its target by
``a dt``: after the impact the body's free motion is ballistic, ``V+ + a (t - t_impact)``,
and a target held fixed for the several steps a body in water takes to respond (added mass)
would lift it against gravity every bounce. Once that motion would close the pair again the
drive ends, and the pair is a new contact for the next step (resting, when that slow). A
resting contact's drive lasts its step: the contact is solved again at the next one, from the
motion the flow gave the body (a sliding block's friction follows its speed).

Calling ``forces`` again for the same ``t`` (a step retried with a smaller ``dt``) recomputes
the force for the new ``dt`` without detecting again.

Limitations: drag is not in ``V*``, so a resting body in a moving fluid is held by the
drives' iterations rather than in one step. Impacts slower than what gravity adds over the
band between the two gaps (0.9 m/s for a disc falling on the floor at 60 cells per metre)
settle inelastically. Bodies whose paths miss each other narrowly are not acted on; they
pass without exchanging momentum through their cells, since the materials keep two bodies'
rigid cells apart. Near-grazing contacts are seen only within the scan's reach (7.25 cells of
centre distance), so they are acted on at a smaller normal gap.
"""

from __future__ import annotations

import numpy as np

from blockwave.bodies.collision.acting import (
    MARGIN_STEPS,
    ActingGaps,
    box_friction,
    joined,
    no_points,
    pair_approach,
    points_at_contact,
    resting_reach,
)
from blockwave.bodies.collision.face_forces import DriveForces, face_forces
from blockwave.bodies.collision.forcing import VolumeForcing
from blockwave.bodies.collision.free_motion import free_acceleration, surrounding_density
from blockwave.bodies.collision.friction import point_speeds, resolve_point_contacts, solve_points
from blockwave.bodies.collision.log import CollisionLog, CollisionRow
from blockwave.bodies.collision.neighbours import candidate_pairs, find_neighbours
from blockwave.bodies.collision.outline import PointContacts, SolidTable, outline_contacts, outline_gaps
from blockwave.bodies.collision.partners import Box, held_partners, obstacles_of_case, without_held
from blockwave.bodies.collision.time_of_impact import contact_times
from blockwave.case.friction import body_friction
from blockwave.grid import Grid

REST_FACTOR = 2.0  # resting below 2 |g| dt, the rigid path's rule
PUSH_OUT_RATE = 0.2  # the share of a resting contact's overlap removed in a step, at most at the rest speed (Baumgarte)
# Closing speeds below 1e-6 of the case's speed scale are round-off of the flow solve, not
# an approach; below 1e-3 of it they are too slow to be an impact worth a log row and are
# resting (driven to zero normal speed) even without gravity.
SPEED_TOL = 1e-6
REST_FLOOR = 1e-3
TOUCH_CELLS = 0.01  # the points of a predicted contact within this of touching at its instant
# The checkpoint's layout of the model's state (:meth:`ContactModel.state_dict`); layout 1
# also held the loads of the last step, which each step computes afresh.
STATE_VERSION = 2


class ContactModel:
    """Contact prediction, resolution and volume-force driving for the bodies of a case."""

    def __init__(
        self,
        case,
        grid: Grid,
        ensemble,
        *,
        margin_steps: int = MARGIN_STEPS,
        tolerance: float = 0.01,
        max_steps: int = 10,
    ) -> None:
        """``margin_steps``: steps of horizon beyond this one; the clearance per moving body at an
        impact is ``case.collision.clearance`` (m), or two cells (:mod:`.acting`)."""
        self.grid, self.ensemble = grid, ensemble
        settings = case.collision
        self.method = settings.detection
        h = max(grid.dx, grid.dy)
        self.margin_steps = int(margin_steps)
        self.gaps = ActingGaps.of(h, float(settings.clearance), self.margin_steps)
        widest = self.gaps.widest
        self.zone_cells = max(int(settings.zone_cells), int(np.ceil(widest / h + 3.75)))
        asked = float(settings.distance_margin) if settings.distance_margin > 0 else settings.zone_cells * h
        self.delta = max(asked, widest + 2.5 * h)
        self.touch = TOUCH_CELLS * h
        self.box = box_friction(Box.from_boundary(grid, case.boundary_conditions(grid)), case)
        self.held_ids = np.flatnonzero(ensemble.held) + 1
        self.obstacles = obstacles_of_case(case) + held_partners(case, ensemble.state.restitution)
        self.table = SolidTable.build(ensemble.shapes, self.obstacles)
        self.friction = body_friction(case)  # (n, 2) static, kinetic per body
        self.gravity = np.asarray(case.physics.gravity, dtype=np.float64)
        self.air_density = case.fluid_air.density
        self.water_density = case.fluid_water.density
        state = ensemble.state
        n = state.n
        self.density = np.asarray(ensemble.density, dtype=np.float64).reshape(n)
        self.forcing = VolumeForcing(self.density, state.radius, tolerance=tolerance, max_steps=max_steps)
        self.accel = free_acceleration(self.gravity, np.full(n, self.air_density), self.density, ensemble.held)
        g = float(np.hypot(*self.gravity))
        speeds = np.hypot(state.V[:, 0], state.V[:, 1]) + np.abs(state.omega) * state.radius
        self.speed_scale = max(float(speeds.max(initial=0.0)), float(np.sqrt(g * state.radius.max(initial=0.0))), 1e-3)
        self.speed_tol = SPEED_TOL * self.speed_scale
        self.rest_floor = REST_FLOOR * self.speed_scale
        self.log = CollisionLog()  # the impacts, for collisions.csv
        self._active_pairs: set[tuple[int, int]] = set()
        self._pair_normal: dict[tuple[int, int], np.ndarray] = {}  # of the active pairs, from a to b
        self._ballistic = np.zeros(n, dtype=bool)  # driven after an impact (not a resting contact)
        self._step_t: float | None = None
        self.deepest_overlap = 0.0  # m, over the run: two bodies into each other
        self.deepest_penetration = 0.0  # m, over the run: a body into a wall or an obstacle

    # ------------------------------------------------------------------ public
    def state_dict(self) -> dict:
        """What evolves between steps (for a checkpoint, layout :data:`STATE_VERSION`): the
        drives, the pairs they hold apart and their normals, which drives follow an impact,
        the predicted acceleration, the impact log (:meth:`CollisionLog.state_dict`) and the
        deepest overlaps."""
        pairs = sorted(self._active_pairs)
        return {
            "version": STATE_VERSION,
            "forcing": self.forcing.state_dict(),
            "accel": self.accel.copy(),
            "ballistic": self._ballistic.copy(),
            "active_pairs": np.array(pairs, dtype=np.int64).reshape(-1, 2),
            "pair_normals": np.array([self._pair_normal[pair] for pair in pairs], dtype=np.float64).reshape(-1, 2),
            **self.log.state_dict(),
            "deepest": np.array([self.deepest_overlap, self.deepest_penetration]),
        }

    def load_state_dict(self, state: dict) -> None:
        """Take the state of a checkpoint of layout 1 or 2 (the loads layout 1 holds are not read)."""
        version = int(state.get("version", 1))
        if version > STATE_VERSION:
            raise ValueError(f"contact model state of layout {version}; this blockwave reads up to {STATE_VERSION}")
        n = self.ensemble.state.n
        self.forcing.load_state_dict(state["forcing"])
        self.accel = np.array(state["accel"], dtype=np.float64).reshape(n, 2)
        self._ballistic = np.array(state["ballistic"], dtype=bool).reshape(n)
        pairs = [tuple(int(k) for k in pair) for pair in np.reshape(state["active_pairs"], (-1, 2))]
        self._active_pairs = set(pairs)
        self._pair_normal = {
            pair: np.array(normal, dtype=np.float64)
            for pair, normal in zip(pairs, np.reshape(state["pair_normals"], (-1, 2)), strict=True)
        }
        self.log.load_state_dict(state)
        self.deepest_overlap, self.deepest_penetration = (float(x) for x in state["deepest"])
        self._step_t = None

    @property
    def active_pairs(self) -> set[tuple[int, int]]:
        """Pairs whose drives still run."""
        return set(self._active_pairs)

    @property
    def driving(self) -> bool:
        """Whether any drive runs."""
        return self.forcing.driving

    def rest_speed(self, dt: float) -> float:
        """Closing speeds below this are resting: twice what gravity adds in a step."""
        return max(REST_FACTOR * float(np.hypot(*self.gravity)) * dt, self.rest_floor)

    def forces(self, solid, dt: float, t: float, water: np.ndarray | None = None) -> DriveForces:
        """The drives of the step ``t -> t + dt`` (module docstring): their face force
        densities and the loads they put on the bodies. ``solid`` is the bodies'
        rasterisation at ``t``, ``water`` (optional) the water fraction, for the buoyancy in
        the predicted motion."""
        state = self.ensemble.state
        if state.n == 0:
            return DriveForces(
                np.zeros((self.grid.nx + 1, self.grid.ny)),
                np.zeros((self.grid.nx, self.grid.ny + 1)),
                np.zeros((0, 2)),
                np.zeros(0),
            )
        if self._step_t is None or t != self._step_t:  # a new step; else a retry with another dt
            self._step_t = t
            if water is not None:
                fluid_density = surrounding_density(solid, water, self.air_density, self.water_density)
                self.accel = free_acceleration(self.gravity, fluid_density, self.density, self.ensemble.held)
            self._detect(solid, dt, t)
        linear, angular = self.forcing.force(state.V + self.accel * dt, state.omega, dt)
        return face_forces(self.grid, solid.footprints, state.X, linear, angular, self.box.walls)

    def after_step(self, dt: float, t: float) -> None:
        """Count the step for the active drives and end those that are done, with the
        bodies' new motion (``ensemble.state.V``, ``omega``); ``t`` is the time after the step."""
        self._step_t = None
        forcing, state = self.forcing, self.ensemble.state
        if state.n == 0:
            return
        forcing.count_step()
        mark = forcing.mark()
        forcing.finish(state.V, state.omega)
        self._follow_ballistic(dt)
        forcing.stop(np.flatnonzero(forcing.driven & ~self._ballistic) + 1)  # resting: solved again next step
        for record in forcing.records_since(mark):
            self.log.close_drive(record.body, record.steps)
        self._prune_pairs()
        overlap, penetration = self.overlaps()
        self.deepest_overlap = max(self.deepest_overlap, overlap)
        self.deepest_penetration = max(self.deepest_penetration, penetration)

    def overlaps(self) -> tuple[float, float]:
        """Deepest overlap (m, ≥ 0) between two bodies and deepest penetration of a body into
        a wall (closed side) or an obstacle, by their outlines at the bodies' present poses."""
        state = self.ensemble.state
        pairs = without_held(candidate_pairs(state.n, self.box, len(self.obstacles)), self.held_ids)
        if pairs.shape[0] == 0:
            return 0.0, 0.0
        gaps, _ = outline_gaps(state, self.table, pairs, self.box)
        static = (pairs[:, 1] < 0) | (pairs[:, 1] > state.n)
        deepest = [max(0.0, -float(gaps[mask].min(initial=np.inf))) for mask in (~static, static)]
        return deepest[0], deepest[1]

    # ------------------------------------------------------------------ steps
    def _follow_ballistic(self, dt: float) -> None:
        """Move the targets of the drives that follow an impact by ``a dt`` (the body's free
        motion after it); end them once that motion would close a driven pair again, which is
        then a new (resting) contact for the next step."""
        forcing, state = self.forcing, self.ensemble.state
        moving = forcing.driven & self._ballistic
        if not moving.any():
            return
        forcing.follow(moving, self.accel[moving] * dt)
        velocity, _ = forcing.driven_motion(state.V, state.omega)
        closing = set()
        for (a, b), normal in self._pair_normal.items():
            if not (moving[a - 1] or (1 <= b <= state.n and moving[b - 1])):
                continue
            vb = velocity[b - 1] if 1 <= b <= state.n else np.zeros(2)
            if (vb - velocity[a - 1]) @ normal < -self.speed_tol:
                closing.update(k for k in (a, b) if 1 <= k <= state.n and moving[k - 1])
        if closing:
            forcing.stop(sorted(closing))

    def _detect(self, solid, dt: float, t: float) -> None:
        state = self.ensemble.state
        predicted = state.copy()
        predicted.V = state.V + self.accel * dt
        pairs = find_neighbours(
            predicted, solid.ident, self.grid, self.box, self.obstacles, self.method, self.zone_cells, self.delta
        )
        pairs = without_held(pairs, self.held_ids)
        if pairs.shape[0] == 0:
            return
        fresh = np.array([tuple(p) not in self._active_pairs for p in pairs.tolist()], dtype=bool)
        pairs = pairs[fresh]
        if pairs.shape[0] == 0:
            return
        contacts = self._acted_now(predicted, pairs, dt)
        contacts = joined(contacts, self._resting_neighbours(predicted, pairs, contacts, dt))
        if len(contacts):
            self._resolve(predicted, contacts, dt, t)

    def _acted_now(self, predicted, pairs: np.ndarray, dt: float) -> PointContacts:
        """The points of the predicted contacts acted on in this step (:mod:`.acting`): impacts
        with their restitution, settling pairs at their clearance at rest with ``e = 0``."""
        # a pair is acted on within the acting gap, closing at least at the rest speed, or at rest
        horizon = max((1 + self.margin_steps) * dt, self.gaps.widest / max(self.rest_speed(dt), self.speed_tol))
        times = contact_times(predicted, self.table, pairs, self.box, horizon, self.speed_tol)
        coming = np.isfinite(times)
        if not coming.any():
            return no_points()
        points = points_at_contact(
            predicted, self.table, pairs[coming], times[coming], self.box, self.obstacles, self.friction, self.touch
        )
        approach = pair_approach(predicted.V, predicted.omega, points)
        reach = resting_reach(dt, self.rest_speed(dt), self.margin_steps)
        speed = self.gaps.held_speed(predicted, self.table, pairs, self.box, reach)
        impact, resting = self.gaps.acted(points, approach, self.accel, speed, predicted.n, dt, self.rest_speed(dt))
        points.restitution[resting] = 0.0
        return points.subset(impact | resting)

    def _resting_neighbours(self, predicted, pairs: np.ndarray, acted: PointContacts, dt: float) -> PointContacts:
        """The pairs within their clearance at rest (and the horizon's travel at the rest speed)
        that are not acted on and close slower than the rest speed under the predicted motion
        (or not at all), as contact points of time 0: a resting stack. Each of its contacts is
        at rest under ``V*`` (a disc on a disc on the floor: both fall at ``a dt``) and closes
        only once the one below is held, so it must enter the resolution with the others
        (the resolution then holds it with e = 0, or strikes it if an impulse makes it close
        fast)."""
        taken = set(zip(acted.a.tolist(), acted.b.tolist(), strict=True))
        rest = np.array([pair for pair in pairs.tolist() if tuple(pair) not in taken], dtype=np.int64).reshape(-1, 2)
        if rest.shape[0] == 0:
            return no_points()
        reach = resting_reach(dt, self.rest_speed(dt), self.margin_steps)
        near = outline_contacts(
            predicted, self.table, rest, self.box, self.obstacles, self.friction, self.gaps.rest_bodies + reach
        )
        _, rest_gap = self.gaps.of_pairs(near.b, predicted.n)
        near = near.subset(near.gap <= rest_gap + reach)
        vn, _ = point_speeds(predicted.V, predicted.omega, near)
        slow = np.ones(int(near.pair.max(initial=-1)) + 1, dtype=bool)
        np.logical_and.at(slow, near.pair, -vn <= self.rest_speed(dt))
        return near.subset(slow[near.pair])

    def _resolve(self, predicted, contacts: PointContacts, dt: float, t: float) -> None:
        """Post-collision targets of the new contacts (with the running drives as
        constraints), new drives, log rows."""
        forcing = self.forcing
        state = self.ensemble.state
        k_new = len(contacts)
        running = np.array(sorted(self._active_pairs), dtype=np.int64).reshape(-1, 2)
        if running.shape[0]:
            contacts = joined(
                contacts, outline_contacts(predicted, self.table, running, self.box, self.obstacles, self.friction)
            )
        V_pre, omega_pre = forcing.driven_motion(predicted.V, state.omega)
        V_new, omega_new, impacts = self._impulses(V_pre, omega_pre, contacts, dt)
        scale = max(float(np.abs(V_pre).max(initial=0.0)), self.speed_scale)
        spin_change = np.abs(omega_new - omega_pre) * state.radius
        changed = np.flatnonzero(np.any(np.abs(V_new - V_pre) > 1e-12 * scale, axis=1) | (spin_change > 1e-12 * scale))
        ids = changed + 1
        for body in ids:  # a restarted drive ends for the rows that wait for it
            if forcing.is_driven(body):
                self.log.close_drive(int(body), forcing.steps_of(body))
        if ids.size:
            forcing.drive(ids, predicted.V, state.omega, V_new[changed], omega_new[changed])
            struck = np.zeros(state.n, dtype=bool)
            for impact in impacts:
                for body in (contacts.a[impact.points[0]], contacts.b[impact.points[0]]):
                    if 1 <= body <= state.n:
                        struck[body - 1] = True
            self._ballistic[changed] = struck[changed]
        for c in range(k_new):  # triggered pairs are not predicted again while driven
            pair = (int(contacts.a[c]), int(contacts.b[c]))
            if forcing.is_driven(pair[0]) or (1 <= pair[1] <= state.n and forcing.is_driven(pair[1])):
                self._active_pairs.add(pair)
                self._pair_normal[pair] = contacts.normal[c].copy()
        for impact in impacts:
            c = int(impact.points[0])
            a, b = int(contacts.a[c]), int(contacts.b[c])
            when = t + float(contacts.time[c]) if c < k_new else t
            row = CollisionRow(
                when,
                a,
                b,
                contacts.normal[c].copy(),
                impact.va_before,
                impact.vb_before,
                impact.va_after,
                impact.vb_after,
                t,
            )
            self.log.add(row, [body for body in (a, b) if 1 <= body <= state.n and forcing.is_driven(body)])

    def _impulses(self, V, omega, contacts: PointContacts, dt: float):
        """:func:`~blockwave.bodies.collision.friction.resolve_point_contacts` (impacts, then resting
        contacts with their friction cones and overlaps' push-out). Where its exact LCP for frictionless
        discs fails (a pile with more contacts than freedoms), projected Gauss-Seidel on all points."""
        state, rest = self.ensemble.state, self.rest_speed(dt)
        push = np.minimum(PUSH_OUT_RATE * np.maximum(-contacts.gap, 0.0) / dt, rest)
        try:
            return resolve_point_contacts(state.mass, state.inertia, V, omega, contacts, rest, push_out=push)
        except RuntimeError:
            vn, _ = point_speeds(V, omega, contacts)
            target = np.where(vn < -rest, -contacts.restitution * vn, push)
            return solve_points(state.mass, state.inertia, V, omega, contacts, target)[:2] + ([],)

    def _prune_pairs(self) -> None:
        driven, n = self.forcing.driven, self.ensemble.state.n
        self._active_pairs = {(a, b) for a, b in self._active_pairs if driven[a - 1] or (1 <= b <= n and driven[b - 1])}
        self._pair_normal = {pair: self._pair_normal[pair] for pair in self._active_pairs}
