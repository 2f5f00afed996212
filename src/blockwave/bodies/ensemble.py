"""The bodies and obstacles of a case, between their rigid state and the grid.

Each step, the ensemble

* rasterises (:meth:`Ensemble.rasterise`): every body's exact solid fraction φ_k at its
  current pose (:mod:`.rasterise`), the identification array (body ids 1..n, obstacle ids
  after them) and the mixing input ``Σφ_k ρ_k``, ``Σφ_k μ_k`` with μ_k the body's current
  penalty viscosity (:mod:`.solids`, :mod:`.penalty`);
* advances (:meth:`Ensemble.advance`), after the flow solve: each body's velocity U_k and
  spin ω_k are the rigid fit of the new flow over the cells that move with it
  (:func:`.footprint.rigid_motion`; Patankar 2001); its centre and angle move by
  ``X += U Δt``, ``θ += ω Δt`` (with the new velocity: implicit Euler, as the flow); the
  hydrodynamic force and torque follow from its momentum balance
  ``F = m(Uⁿ⁺¹ − Uⁿ)/Δt − m g − B``, ``T = I(ωⁿ⁺¹ − ωⁿ)/Δt − T_B`` (:mod:`.loads`); and
  the deformation criterion raises the penalty viscosity of a body that deforms more
  than the tolerance relative to its rigid motion (:mod:`.deformation`; Ducassou 2016).
* carries (:meth:`Ensemble.carry_motion`, called by the time loop once the bodies are
  rasterised at their new poses): the sides of each body's rigid
  cells take its rigid motion ``U + ω e_z × (x − X)`` about the moved centre, by the body's
  mass share of each face, the Lagrangian transport of the momentum the flow step gave it
  (its faces carry no convection, :mod:`blockwave.flow.convection`; a held body's are convected
  as an obstacle's: its cells do not move, and the Brinkman term holds them as it holds an
  obstacle's).

Fixed obstacles are held at rest by an implicit Brinkman term λ_f u on the faces the solid
reaches (Angot, Bruneau & Fabrie 1999; the face rule is in
:func:`.brinkman.brinkman_coefficients`); the force on them is ``Σ λ_f u_f dV``.

A held body (``motion = "held"``) is a body whose velocity and spin are prescribed to zero:
it keeps its density and (in a penalising scheme) its penalty viscosity, and the Brinkman
term of its fixed fractions holds its faces at rest as an obstacle's are. Its momentum never
changes, so the fluid's force on it balances the holding and its weight,
``F = Σ λ_f u_f dV − m g − B``, ``T = Σ r × λ_f u_f dV − T_B``; it is left out of the rigid
motion a scheme imposes on the free bodies (:meth:`Ensemble.free_bodies`).
"""

from __future__ import annotations

import numpy as np

from ..grid import Grid
from ..materials import rigid_faces
from .brinkman import brinkman_coefficients, brinkman_force, brinkman_torque
from .deformation import deformation
from .footprint import Footprint, face_fractions, rigid_motion
from .loads import momentum_balance_force
from .penalty import DEFORMATION_TOLERANCE, START_RATIO, PenaltyViscosity
from .rasterise import lower_halves, rasterise
from .rigid import RigidBodies
from .shapes import Disc, Placement, Polygon
from .solids import SolidField, obstacle_fraction, owners, solid_properties

VELOCITY_FLOOR = 1e-2  # of the free-fall speed √(gR): the motion scale of a body at rest


def _shape_of(entry) -> tuple[Disc | Polygon, np.ndarray]:
    """The shape of a case's ``[[body]]`` or ``[[obstacle]]`` entry and its world centre."""
    if entry.shape == "disc":
        return Disc(entry.radius), np.asarray(entry.center, dtype=float)
    return Polygon.from_world(entry.vertices)


class Ensemble:
    """Moving bodies (rigid state + penalty) and fixed obstacles of a case."""

    def __init__(self, case, grid: Grid, fluid_viscosity: float, first_dt: float, penalised: bool = True):
        self.grid = grid
        shaped = [_shape_of(body) for body in case.body]
        self.shapes = [shape for shape, _ in shaped]
        self.density = np.array([body.density for body in case.body], dtype=float)
        area = np.array([shape.area for shape in self.shapes])
        polar = np.array([shape.polar_moment for shape in self.shapes])
        default_e = case.collision.restitution
        self.state = RigidBodies(
            X=np.array([centre for _, centre in shaped], dtype=float).reshape(-1, 2),
            V=np.array([body.velocity for body in case.body], dtype=float).reshape(-1, 2),
            angle=np.array([body.angle for body in case.body], dtype=float),
            omega=np.array([body.spin for body in case.body], dtype=float),
            radius=np.array([shape.bounding_radius for shape in self.shapes]),
            mass=self.density * area,
            inertia=self.density * polar,
            restitution=np.array(
                [default_e if b.restitution is None else b.restitution for b in case.body], dtype=float
            ),
        )
        # a scheme that holds the bodies rigid itself (FlowScheme.penalises_bodies false) needs no penalty
        self.penalised = penalised
        mu_start = self._start_viscosity(fluid_viscosity, first_dt) if self.penalised else fluid_viscosity
        self.penalty = PenaltyViscosity(
            fluid_viscosity, n_bodies=self.count, tolerance=DEFORMATION_TOLERANCE, mu_start=mu_start
        )
        self.held = np.array([body.held for body in case.body], dtype=bool)
        held = [placement for placement, held in zip(self.placements(), self.held, strict=True) if held]
        self._held_fractions = self._fixed_fractions(held)
        self.obstacles = obstacles = [Placement(*_shape_of(entry), entry.angle) for entry in case.obstacle]
        self.obstacle_count = len(obstacles)
        self.obstacle_centres = np.array([placement.center for placement in obstacles], dtype=float).reshape(-1, 2)
        no_ident = np.zeros((grid.nx, grid.ny), dtype=np.int32)
        if obstacles:
            _, obstacle_ident, prints = rasterise(obstacles, grid)
        else:
            obstacle_ident, prints = no_ident, []
        self._obstacle_fractions = [obstacle_fraction(grid, [footprint]) for footprint in prints]
        self._obstacle_fraction = obstacle_fraction(grid, prints)
        self._obstacle_cells = obstacle_ident > 0
        self._obstacle_ids = (obstacle_ident + self.count).astype(np.int32)  # after the bodies' ids
        # nothing moves in a case without bodies: its solids are rasterised once
        self._fixed_solids = None if self.count else self._solid_field(no_ident, [])
        self.last_force = np.zeros((self.count + self.obstacle_count, 2))
        self.last_torque = np.zeros(self.count + self.obstacle_count)
        self.last_deformation = np.zeros(self.count)

    def _fixed_fractions(self, placements: list[Placement]) -> list[np.ndarray]:
        """The cell fractions (nx, ny) of each of the solids that never move."""
        if not placements:
            return []
        _, _, prints = rasterise(placements, self.grid)
        return [obstacle_fraction(self.grid, [footprint]) for footprint in prints]

    def _start_viscosity(self, fluid_viscosity: float, dt: float) -> float:
        if self.count == 0:
            return START_RATIO * fluid_viscosity
        size = float(np.max(self.state.radius))
        return max(START_RATIO * fluid_viscosity, float(np.max(self.density)) * size * size / dt)

    @property
    def count(self) -> int:
        return len(self.shapes)

    def state_dict(self) -> dict:
        """What evolves (for a checkpoint): the bodies' poses and motion, the penalty's
        adaptive state, and the last measured loads (logged in bodies.csv)."""
        state = self.state
        return {
            "X": state.X.copy(),
            "V": state.V.copy(),
            "angle": state.angle.copy(),
            "omega": state.omega.copy(),
            "penalty": self.penalty.state_dict(),
            "last_force": self.last_force.copy(),
            "last_torque": self.last_torque.copy(),
            "last_deformation": self.last_deformation.copy(),
        }

    def load_state_dict(self, saved: dict) -> None:
        state = self.state
        for name in ("X", "V", "angle", "omega"):
            setattr(state, name, np.array(saved[name], dtype=np.float64).reshape(getattr(state, name).shape))
        self.penalty.load_state_dict(saved["penalty"])
        self.last_force = np.array(saved["last_force"], dtype=np.float64).reshape(self.last_force.shape)
        self.last_torque = np.array(saved["last_torque"], dtype=np.float64)
        self.last_deformation = np.array(saved["last_deformation"], dtype=np.float64)

    def placements(self) -> list[Placement]:
        return [Placement(shape, self.state.X[k], float(self.state.angle[k])) for k, shape in enumerate(self.shapes)]

    def rasterise(self) -> SolidField:
        """The bodies at their current poses and the obstacles (without bodies, the same
        field every call: its arrays are shared, read them only)."""
        if not self.count:
            return self._fixed_solids
        placements = self.placements()
        _, ident, footprints = rasterise(placements, self.grid)
        return self._solid_field(ident, footprints, lower_halves(placements, self.grid))

    def _solid_field(self, body_ident: np.ndarray, footprints: list[Footprint], lower=None) -> SolidField:
        """The bodies' ``footprints`` and identification array combined with the obstacles."""
        cs, rho_sum, mu_sum = solid_properties(self.grid, footprints, self.density, self.penalty.viscosity)
        ident = np.where(self._obstacle_cells, self._obstacle_ids, body_ident)
        fraction = np.minimum(cs + self._obstacle_fraction, 1.0)
        owner = owners(cs.shape, footprints)
        return SolidField(
            fraction, cs, rho_sum, mu_sum, self._obstacle_fraction, ident, footprints, owner, self.held, lower
        )

    def give_motion_to_faces(self, u: np.ndarray, v: np.ndarray, solid: SolidField, rho_u, rho_v, rigid=None) -> None:
        """Give each body's velocity and spin to its mass on every face it touches, in place:
        a face whose density rho_f holds the body mass m_k = f_k rho_k (f_k the body's face
        fraction, the mean of the two cells', as in the face density) takes the mass-weighted
        mean ``(m_k U_k + (rho_f - m_k) u_fluid) / rho_f``, so that the faces carry exactly each
        body's momentum M U and the fluid's, rim faces included (the rigid cells,
        :mod:`blockwave.materials`, then take the momentum-weighted mean). With ``rigid``
        (nx, ny), only the sides of each body's rigid cells (those it owns) take it."""
        state, grid = self.state, self.grid
        (_, yu), (xv, _) = grid.u_points(), grid.v_points()
        for k, footprint in enumerate(solid.footprints):
            fraction = np.zeros((grid.nx, grid.ny))
            fraction[footprint.window] = footprint.values
            chi_u, chi_v = face_fractions(fraction)
            if rigid is not None:
                held_u, held_v = rigid_faces(rigid & (solid.owner == k + 1))
                chi_u, chi_v = np.where(held_u, chi_u, 0.0), np.where(held_v, chi_v, 0.0)
            share_u = np.minimum(chi_u * self.density[k] / rho_u, 1.0)
            share_v = np.minimum(chi_v * self.density[k] / rho_v, 1.0)
            (cx, cy), (bu, bv), spin = state.X[k], state.V[k], state.omega[k]
            u += share_u * (bu - spin * (yu - cy) - u)
            v += share_v * (bv + spin * (xv - cx) - v)

    def carry_motion(self, u: np.ndarray, v: np.ndarray, solid: SolidField, materials) -> None:
        """Each body's rigid motion about its moved centre on the sides of its rigid cells of
        ``materials`` (:class:`~blockwave.materials.Materials` of the new poses), in place: the
        transport of the momentum the flow step gave it (module docstring). A held body's are
        left to the Brinkman term, as an obstacle's (``materials.moving``)."""
        if self.count:
            self.give_motion_to_faces(u, v, solid, materials.rho_u, materials.rho_v, materials.moving)

    def brinkman(self, rho_u: np.ndarray, rho_v: np.ndarray, dt: float) -> list[tuple[np.ndarray, np.ndarray]]:
        """Face coefficients (λ_u, λ_v) of each obstacle, then of each held body; their sum
        holds all of them at rest."""
        fractions = self._obstacle_fractions + self._held_fractions
        return [brinkman_coefficients(self.grid, chi, rho_u, rho_v, dt) for chi in fractions]

    def free_bodies(self, footprints: list[Footprint]) -> tuple[list[Footprint], np.ndarray]:
        """The footprints and centres of the free bodies, whose rigid motion the flow gives."""
        if not self.held.any():
            return footprints, self.state.X
        free = np.flatnonzero(~self.held)
        return [footprints[k] for k in free], self.state.X[free]

    def _held_loads(self, brinkman, u: np.ndarray, v: np.ndarray, centres: np.ndarray):
        """Force Σ λ u dV and torque Σ r × λ u dV of each Brinkman term in ``brinkman`` about
        its solid's centre (rows of ``centres``)."""
        force = np.array([brinkman_force(self.grid, lam_u, lam_v, u, v) for lam_u, lam_v in brinkman]).reshape(-1, 2)
        torque = np.array(
            [
                brinkman_torque(self.grid, lam_u, lam_v, u, v, centre)
                for (lam_u, lam_v), centre in zip(brinkman, centres, strict=True)
            ]
        )
        return force, torque

    def _obstacle_loads(self, brinkman, u: np.ndarray, v: np.ndarray) -> None:
        """Force Σ λ u dV and torque Σ r × λ u dV about each obstacle's centroid."""
        if self.obstacle_count:
            force, torque = self._held_loads(brinkman[: self.obstacle_count], u, v, self.obstacle_centres)
            self.last_force[self.count :], self.last_torque[self.count :] = force, torque

    def _hold(self, brinkman, u, v, gravity, applied, force: np.ndarray, torque: np.ndarray):
        """``force``, ``torque`` with the held bodies' rows the fluid's load on them (module
        docstring): the holding Brinkman term's take, less their weight and the drives'."""
        held = np.flatnonzero(self.held)
        holding, holding_torque = self._held_loads(brinkman, u, v, self.state.X[held])
        force, torque = force.copy(), torque.copy()
        force[held] = holding - self.state.mass[held, None] * np.asarray(gravity, dtype=np.float64)
        torque[held] = holding_torque
        if applied is not None and applied[0] is not None:
            force[held] -= applied[0][held]
            torque[held] -= applied[1][held]
        return force, torque

    def advance(
        self,
        solid: SolidField,
        u: np.ndarray,
        v: np.ndarray,
        dt: float,
        gravity: np.ndarray,
        brinkman: list[tuple[np.ndarray, np.ndarray]],
        applied=None,
        *,
        rigid: np.ndarray,
    ) -> None:
        """Take the bodies' motion from the new flow, move them, measure forces and deformation.

        ``applied``: (force (n, 2), torque (n,)) of the collision drives during the step,
        taken out of the momentum balance so that the logged force is the fluid's alone;
        ``rigid`` (nx, ny): the cells that moved with the bodies in the step (``Materials.rigid``).

        Motion and deformation are measured on each body's fractions in those cells only: a
        cell the body only clips is fluid, moving with the fluid's slip past the body, and
        its strain is the fluid's shear, which no penalty viscosity removes."""
        state = self.state
        if self.count:
            cores = [footprint.within(rigid) for footprint in solid.footprints]
            U, omega = rigid_motion(self.grid, u, v, cores, state.X)
            applied_force, applied_torque = (None, None) if applied is None else applied
            force, torque = momentum_balance_force(
                state.mass, state.inertia, state.V, U, state.omega, omega, dt, gravity, applied_force, applied_torque
            )
            floor = VELOCITY_FLOOR * np.sqrt(np.linalg.norm(gravity) * state.radius) + 1e-12
            _, relative = deformation(self.grid, u, v, cores, U, omega, state.radius, velocity_floor=floor)
            if self.held.any():
                force, torque = self._hold(brinkman[self.obstacle_count :], u, v, gravity, applied, force, torque)
                U[self.held], omega[self.held] = 0.0, 0.0
            if self.penalised:
                self.penalty.update_all(relative)
            self.last_deformation = relative
            state.V, state.omega = U, omega
            state.move(dt)
            self.last_force[: self.count], self.last_torque[: self.count] = force, torque
        self._obstacle_loads(brinkman, u, v)
