"""The time loop: one step, and the run around it.

Per step n → n+1 (Δtⁿ chosen below):

1. bodies: every body's exact solid fraction at its pose, the identification
   array (:mod:`blockwave.bodies.ensemble`); collisions: contacts predicted over
   the next steps, post-collision velocities, and the volume force that drives the
   bodies to them (:mod:`blockwave.bodies.collision.contact_model`);
2. materials: ρ, μ on cells, faces and corners from Cⁿ and the solids, with the penalty
   viscosity in the bodies, their mass on the faces they hold (:mod:`blockwave.held_mass`);
3. flow: one step of the case's flow scheme (:mod:`blockwave.flow.scheme`: the paper's augmented Lagrangian
   or the projection), with the body force ρ_f g + b on every face (b the collision drive) and the Brinkman
   term that holds fixed obstacles; the scheme then does what it does with the rigid bodies inside it;
4. kinematics: the bodies take the rigid motion of the new flow in their cells and
   move; their force, torque and deformation are measured; once the water has moved, the
   sides of their rigid cells take that motion about the new centres (``carry_motion``);
5. vof: the water fraction advected by the new, divergence-free velocity
   (Weymouth–Yue split PLIC in as many sub-steps as keep their face Courant number
   ≤ 0.5) within the room the solids leave, water pushed out by a moving body moved
   to its neighbours, never destroyed;
6. observers (:meth:`Simulation.observe`): the recorder (series, gauges, bodies,
   collisions every step; fields and frames every ``output.every`` s), the checkpoint
   schedule, then any observer a caller attached (a validation's measurements).

Time step: ``Δt = min(dt_max, cfl·min(dx/|u|max, dy/|v|max), 1.2·Δtⁿ⁻¹)``, no point of
a body moving more than a quarter cell per step, and the scheme's own bound (the
projection's explicit predictor: every momentum CV's outflow Courant number ≤ cfl and
the viscous limit; none for the implicit scheme); the last steps are split so the run
lands on its end time. For the implicit scheme the CFL bound is the interface's
accuracy, so a case without water (one fluid) steps by dt_max. ``cfl`` may reach 1:
the VOF advects with the new velocity in ``ceil(CFL / 0.5)`` sub-steps, CFL the face
Courant number of that velocity over the whole step, so a flow that accelerates beyond
the step's CFL costs one more VOF sweep pair, not a rejected flow step. The first step
also respects the free-fall bound ``|g|Δt² ≤ cfl·min(dx, dy)`` since the fluid at rest
gives no velocity scale.

A run stops itself when the velocity stops being finite or exceeds a bound far above any physical
speed of the case, when the step falls below 1e-12 of the end time, when the scheme's pressure
iterations fail to converge for 20 consecutive steps, or when the linear solver does not converge
(:class:`~blockwave.flow.linsolve.NotConverged`); it then writes ``status: "diverged"`` with the
reason and keeps the last good state in ``fields``. Any other exception raised by a step (a failure
no check foresaw) ends the run the same way with ``status: "failed"`` and a one-line reason, the
exception's type and message with the time and step (:func:`~blockwave.messages.failure_line`): a
run never ends in a traceback, and its folder holds the last committed state.

Restart (``Simulation.restart(DIR)``, ``blockwave run --restart DIR``): the run in ``DIR`` goes on
from its ``checkpoint.h5`` (:mod:`blockwave.output.checkpoint`), written every
``output.checkpoint_every`` s of simulated time and when a run ends ``ok`` or ``interrupted`` (a
diverged run keeps its last scheduled one). It holds the state of every owner of evolving state
(``state_dict()``: the flow, the accumulators here, the bodies, the collision drives, the recorder's
schedules), so the continued run takes the same steps with the same numbers as one that never
stopped; only ``time.end`` may change. SIGINT or SIGTERM (:mod:`blockwave.interrupt`) finish the
current step, write the checkpoint and end the run with ``status: "interrupted"``.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .bodies.collision.contact_model import ContactModel
from .bodies.ensemble import Ensemble
from .bodies.solids import SolidField
from .case import Case
from .constants import BODY_CELL_FRACTION, time_tolerance
from .flow.absorbing import AbsorbingZones
from .flow.differential import hydrostatic_pressure
from .flow.scheme import flow_scheme
from .flow.state import FaceForcing, FlowState
from .grid import BOTTOM, FREE_SLIP, INFLOW, LEFT, NO_SLIP, RIGHT, TOP, Grid
from .held_mass import held_materials
from .interrupt import StopOnSignals
from .materials import Materials, Phase
from .messages import failure_line, one_line
from .output.checkpoint import FILE_NAME as CHECKPOINT_FILE
from .output.checkpoint import check_restartable, read_checkpoint, write_checkpoint
from .output.recorder import Recorder
from .output.runfolder import case_file
from .reductions import largest_magnitude
from .run_checks import Divergence, check_time_step, check_velocity, speed_limit
from .vof.advect import CFL_MAX, advect, max_cfl
from .vof.capacity import redistribute_excess

GROWTH_LIMIT = 1.2
STALLED_STEPS_LIMIT = 20


@dataclass
class StepReport:
    """What one accepted step measured."""

    dt: float
    iterations: int
    max_div: float
    converged: bool
    timings: dict[str, float] = field(default_factory=dict)


Observer = Callable[["Simulation", StepReport], None]


class Simulation:
    """A case, its state and its time loop (``Simulation(case).run()``)."""

    def __init__(self, case: Case, out_dir: Path | str | None = None, quiet: bool = False):
        case.check_runnable()
        self.case = case
        self.grid: Grid = case.grid()
        self.boundary = case.boundary_conditions(self.grid)
        self.walls = tuple(bool(k in (NO_SLIP, FREE_SLIP)) for k in self.boundary.kinds)  # no rigid cell along them
        self.air = Phase(case.fluid_air.density, case.fluid_air.viscosity)
        self.water = Phase(case.fluid_water.density, case.fluid_water.viscosity)
        self.gravity = np.asarray(case.physics.gravity, dtype=float)
        self.gravity_magnitude = float(np.linalg.norm(self.gravity))
        self.scheme = flow_scheme(case.solver, self.grid, self.boundary)
        self.absorbing = AbsorbingZones.of(case, self.grid, self.gravity_magnitude)
        self.out_dir = Path(out_dir) if out_dir is not None else Path("out") / case.name
        self.quiet = quiet
        self.ensemble = Ensemble(
            case,
            self.grid,
            self.water.viscosity,
            case.time.dt_initial or case.time.dt_max,
            penalised=self.scheme.penalises_bodies,
        )
        self.contacts = ContactModel(case, self.grid, self.ensemble) if self.ensemble.count else None
        self.state = self._initial_state()
        self.wet = bool(np.any(self.state.water > 0.0))  # no water: one fluid, no interface to track
        self.timings = {"assembly": 0.0, "factorisation": 0.0, "iterations": 0.0, "vof": 0.0, "bodies": 0.0}
        self.moved_water = 0.0
        self.water_inflow = np.zeros(1)  # net water volume in through open sides
        self.water_absorbed = 0.0  # net water volume the absorbing zones added (negative: removed)
        self.speed_limit = speed_limit(case, self.boundary, self.ensemble.state.V)
        self.stalled_steps = 0  # consecutive steps the scheme's pressure iteration did not converge
        self.wall_seconds = 0.0  # of the earlier parts of a restarted run
        self.stopped_by: int | None = None  # the signal that interrupted the run
        self._resumed_recorder: dict | None = None  # the recorder's state of a restart
        self._observers: list[tuple[Observer, int]] = []
        self._ended_by: str | None = None  # an observer's reason to end the run
        self._wall_start = time.perf_counter()

    @classmethod
    def restart(cls, run_dir: Path | str, overrides=(), quiet: bool = False) -> Simulation:
        """The run in ``run_dir``, at its checkpoint, with the case of its ``case.toml``
        (``overrides``: only ``time.end`` may differ from the checkpoint's case)."""
        folder = Path(run_dir)
        source = case_file(folder, "restart")
        checkpoint = read_checkpoint(folder / CHECKPOINT_FILE)
        case = Case.load(source, overrides)
        check_restartable(case, checkpoint, folder / CHECKPOINT_FILE)
        Recorder.check_resumable(folder, checkpoint.state["recorder"])
        simulation = cls(case, out_dir=folder, quiet=quiet)
        simulation.load_state_dict(checkpoint.state)
        return simulation

    def state_dict(self, recorder: Recorder, wall_seconds: float) -> dict:
        """Everything that evolves, by owner (``recorder``: the run's; ``wall_seconds`` so far)."""
        accumulators = {
            "moved_water": self.moved_water,
            "water_inflow": self.water_inflow.copy(),
            "water_absorbed": self.water_absorbed,
            "wall_seconds": wall_seconds,
            "stalled_steps": self.stalled_steps,
            "timings": dict(self.timings),
        }
        return {
            "flow": self.state.state_dict(),
            "simulation": accumulators,
            "ensemble": self.ensemble.state_dict(),
            "contacts": self.contacts.state_dict() if self.contacts is not None else {},
            "recorder": recorder.state_dict(),
        }

    def load_state_dict(self, saved: dict) -> None:
        """Take the state of a checkpoint; :meth:`run` then continues the run it came from."""
        self.state.load_state_dict(saved["flow"])
        accumulators = saved["simulation"]
        self.moved_water = float(accumulators["moved_water"])
        self.water_inflow = np.array(accumulators["water_inflow"], dtype=np.float64).reshape(1)
        # a checkpoint without this accumulator comes from a run no zone added water to
        self.water_absorbed = float(accumulators.get("water_absorbed", 0.0))
        self.wall_seconds = float(accumulators["wall_seconds"])
        self.stalled_steps = int(accumulators["stalled_steps"])
        self.timings.update({name: float(value) for name, value in accumulators["timings"].items()})
        self.ensemble.load_state_dict(saved["ensemble"])
        if self.contacts is not None:
            self.contacts.load_state_dict(saved["contacts"])
        self.solid = self.ensemble.rasterise()
        self.current_materials = self.materials(self.state.water, self.solid)
        self._resumed_recorder = saved["recorder"]

    # ------------------------------------------------------------------ set-up
    def _initial_state(self) -> FlowState:
        grid = self.grid
        self.solid = solid = self.ensemble.rasterise()
        water = self.case.water_fraction(grid, self.ensemble.placements() + self.ensemble.obstacles, solid.room)
        u = np.zeros((grid.nx + 1, grid.ny))
        v = np.zeros((grid.nx, grid.ny + 1))
        self._apply_inflow(u, v)
        self.current_materials = materials = self.materials(water, solid)
        self.ensemble.give_motion_to_faces(u, v, solid, materials.rho_u, materials.rho_v)
        p = hydrostatic_pressure(grid, self.boundary, materials.rho_v, self.gravity[1])
        return FlowState(u=u, v=v, p=p, water=water)

    def _apply_inflow(self, u: np.ndarray, v: np.ndarray) -> None:
        kinds, normal = self.boundary.kinds, self.boundary.normal
        if kinds[LEFT] == INFLOW:
            u[0, :] = normal[LEFT]
        if kinds[RIGHT] == INFLOW:
            u[-1, :] = normal[RIGHT]
        if kinds[BOTTOM] == INFLOW:
            v[:, 0] = normal[BOTTOM]
        if kinds[TOP] == INFLOW:
            v[:, -1] = normal[TOP]

    def set_flow(self, u: np.ndarray, v: np.ndarray, water: np.ndarray) -> None:
        """Start from the velocity ``u``, ``v`` and the water fraction ``water`` instead of the
        case's (a validation's initial wave), with the hydrostatic pressure of that water."""
        self.state.u, self.state.v = np.array(u, dtype=np.float64), np.array(v, dtype=np.float64)
        self.state.water = np.minimum(np.array(water, dtype=np.float64), self.solid.room)
        self.wet = bool(np.any(self.state.water > 0.0))
        self.current_materials = materials = self.materials(self.state.water, self.solid)
        self.state.p = hydrostatic_pressure(self.grid, self.boundary, materials.rho_v, self.gravity[1])

    def materials(self, water: np.ndarray, solid: SolidField) -> Materials:
        return held_materials(self.grid, water, self.air, self.water, solid, self.walls)

    # ------------------------------------------------------------------- steps
    def next_dt(self) -> float:
        grid, state, case_time = self.grid, self.state, self.case.time
        h = min(grid.dx, grid.dy)
        candidates = [case_time.dt_max]
        if self.wet:
            candidates += self._vof_bounds(h)
        candidates.append(self.scheme.time_step_bound(state, self.current_materials, case_time.cfl))
        bodies = self.ensemble.state
        if self.ensemble.count:
            reach = float(np.max(np.hypot(*bodies.V.T) + np.abs(bodies.omega) * bodies.radius))
            if reach > 0.0:
                candidates.append(BODY_CELL_FRACTION * h / reach)
        if state.dt > 0.0:
            candidates.append(GROWTH_LIMIT * state.dt)
        elif case_time.dt_initial is not None:
            candidates.append(case_time.dt_initial)
        return _land_on_end(min(candidates), case_time.end - state.t)

    def _vof_bounds(self, h: float) -> list[float]:
        """The interface's limits: the CFL number on the fluid speed, and free fall from rest."""
        state, case_time = self.state, self.case.time
        bounds = []
        for speed, size in ((largest_magnitude(state.u), self.grid.dx), (largest_magnitude(state.v), self.grid.dy)):
            if speed > 0.0:
                bounds.append(case_time.cfl * size / speed)
        g = self.gravity_magnitude
        if g > 0.0:
            bounds.append(np.sqrt(case_time.cfl * h / g))
        return bounds

    def advance(self, dt: float) -> StepReport:
        """One step of size dt, committed."""
        solid, materials = self.solid, self.current_materials
        check_time_step(dt, self.case.time.end, self.state.t)
        brinkman = self.ensemble.brinkman(materials.rho_u, materials.rho_v, dt)
        drive = self._collision_forces(solid, dt)
        result = self._flow_step(materials, brinkman, drive, dt)
        check_velocity(self.grid, result.u, result.v, self.speed_limit, self.state.t, self.state.step + 1)
        started = time.perf_counter()
        applied = None if drive is None else (drive.body_force, drive.body_torque)
        self.ensemble.advance(solid, result.u, result.v, dt, self.gravity, brinkman, applied, rigid=materials.rigid)
        if self.contacts is not None:
            self.contacts.after_step(dt, self.state.t + dt)
        self.solid = self.ensemble.rasterise()
        self.timings["bodies"] += time.perf_counter() - started
        water = self._advect_water(result, solid, self.solid.room, dt) if self.wet else self.state.water
        self._commit(result, water, dt)
        self.current_materials = self.materials(water, self.solid)
        self.ensemble.carry_motion(self.state.u, self.state.v, self.solid, self.current_materials)
        return StepReport(dt, result.iterations, result.max_div, result.converged)

    def _advect_water(self, result, solid: SolidField, room: np.ndarray, dt: float) -> np.ndarray:
        started = time.perf_counter()
        sub_steps = max(1, math.ceil(max_cfl(result.u, result.v, dt, self.grid) / CFL_MAX))
        water = self.state.water
        for sub_step in range(sub_steps):  # the sweep order alternates from the step's parity
            water = advect(
                water,
                result.u,
                result.v,
                dt / sub_steps,
                self.grid,
                self.boundary.kinds,
                self.state.step + sub_step,
                capacity=solid.room,  # the room the fluxes saw: the solids at tⁿ
                boundary_inflow=self.water_inflow,
            )
        water, moved = redistribute_excess(water, room, self.grid, sealed=self.current_materials.rigid)
        self.moved_water += moved
        if self.absorbing is not None:
            water, added = self.absorbing.relax_water(water, room, dt)
            self.water_absorbed += added
        self.timings["vof"] += time.perf_counter() - started
        return water

    def _collision_forces(self, solid: SolidField, dt: float):
        """The collision drives' face force densities and loads on the bodies
        (:class:`~blockwave.bodies.collision.face_forces.DriveForces`), or None without bodies."""
        if self.contacts is None:
            return None
        return self.contacts.forces(solid, dt, self.state.t, self.state.water)

    def _flow_step(self, materials: Materials, brinkman, drive, dt: float):
        force_u = materials.rho_u * self.gravity[0]
        force_v = materials.rho_v * self.gravity[1]
        if drive is not None:
            force_u, force_v = force_u + drive[0], force_v + drive[1]
        penalty = self._penalty(brinkman)
        if self.absorbing is not None:
            damping = self.absorbing.penalty(materials.rho_u, materials.rho_v)
            penalty = damping if penalty is None else penalty + damping
        result = self.scheme.step(self.state, materials, FaceForcing(force_u, force_v, penalty), dt)
        if self.ensemble.count:
            free = self.ensemble.free_bodies(self.solid.footprints)
            result = self.scheme.hold_bodies_rigid(result, *free, materials, dt)  # free: footprints, centres
        self.timings["assembly"] += result.t_assembly
        self.timings["factorisation"] += result.t_factor
        self.timings["iterations"] += result.t_iterations
        return result

    def _penalty(self, brinkman) -> np.ndarray | None:
        """The obstacles' Brinkman coefficients summed face by face, packed as the velocity
        unknowns; None without obstacles."""
        if not brinkman:
            return None
        lam_u, lam_v = (functools.reduce(np.add, faces) for faces in zip(*brinkman))
        return self.grid.pack(lam_u, lam_v)

    def _commit(self, result, water: np.ndarray, dt: float) -> None:
        state = self.state
        state.u, state.v, state.p, state.water = result.u, result.v, result.p, water
        state.t += dt
        state.step += 1
        state.dt = dt

    # --------------------------------------------------------------------- run
    def observe(self, observer: Observer, every: int = 1) -> None:
        """Call ``observer(simulation, report)`` after every ``every``-th committed step of
        :meth:`run` (after the run's own recorder and checkpoint); an observer may end the
        run after that step with :meth:`end_run`."""
        if every < 1:
            raise ValueError(f"an observer's schedule is every >= 1 steps, not {every}")
        self._observers.append((observer, int(every)))

    def end_run(self, reason: str) -> None:
        """End :meth:`run` after the current step, ``ok``, with ``reason`` in the summary."""
        self._ended_by = reason

    def run(self, figures=None) -> dict:
        """Run to ``time.end`` (or on from a restart's checkpoint), writing the outputs;
        returns the summary. SIGINT or SIGTERM end it after the current step, ``interrupted``.
        ``figures``: who draws the figures (:class:`~blockwave.output.figures.FiguresHere`, the default)."""
        recorder = Recorder(self.case, self.grid, self.out_dir, self.ensemble, self.contacts, self.quiet, figures)
        if self._resumed_recorder is None:
            recorder.start(self.state, self.solid)
        else:
            recorder.resume(self._resumed_recorder, self.state, self.solid)
        self._wall_start = time.perf_counter()
        observers = [
            (recorder.after_step, 1),
            (functools.partial(self._checkpoint_if_due, recorder), 1),
            *self._observers,
        ]
        status, reason = "ok", ""
        with StopOnSignals() as stop:
            try:
                while self._running(stop):
                    self._step(observers)
            except Divergence as error:
                status, reason = "diverged", one_line(str(error))
            except Exception as error:  # noqa: BLE001 - a failure ends the run as one line
                from .flow.linsolve import NotConverged  # scipy's sparse solvers: loaded when a run fails

                status = "diverged" if isinstance(error, NotConverged) else "failed"
                reason = failure_line(error, self.state.t, self.state.step + 1)
            if status == "ok" and stop.signal is not None:
                self.stopped_by = stop.signal
                status, reason = (
                    "interrupted",
                    (
                        f"{stop.name} received: stopped after step {self.state.step} at t = {self.state.t:.6g} s;"
                        f" continue with: blockwave run --restart {self.out_dir}"
                    ),
                )
            elif status == "ok" and self._ended_by is not None:
                reason = self._ended_by
            if status not in ("diverged", "failed"):  # before finish: a restart takes back what finish adds
                self._write_checkpoint(recorder)
            wall = self.wall_seconds + time.perf_counter() - self._wall_start
            return recorder.finish(
                self.state,
                self.solid,
                status,
                reason,
                wall,
                self.timings,
                self.moved_water,
                float(self.water_inflow[0]),
                self.water_absorbed,
            )

    def _running(self, stop: StopOnSignals) -> bool:
        end = self.case.time.end
        return self.state.t < end - time_tolerance(end) and stop.signal is None and self._ended_by is None

    def _step(self, observers) -> None:
        """One step, handed to the observers; a run whose pressure iterations stall is stopped."""
        report = self.advance(self.next_dt())
        for observer, every in observers:
            if self.state.step % every == 0:
                observer(self, report)
        self.stalled_steps = 0 if report.converged else self.stalled_steps + 1
        if self.stalled_steps >= STALLED_STEPS_LIMIT:
            raise Divergence(
                f"{self.scheme.iteration_label} did not reach"
                f" max|div u|·dt ≤ {self.scheme.tolerance:g}"
                f" for {self.stalled_steps} steps (last {report.max_div * report.dt:.3e}) at t = {self.state.t:.6g} s"
            )

    def _checkpoint_if_due(self, recorder: Recorder, simulation: Simulation, report: StepReport) -> None:
        if recorder.checkpoint_due(self.state.t):
            self._write_checkpoint(recorder)

    def _write_checkpoint(self, recorder: Recorder) -> None:
        wall = self.wall_seconds + time.perf_counter() - self._wall_start
        write_checkpoint(self.out_dir / CHECKPOINT_FILE, self.case.to_toml(), self.state_dict(recorder, wall))


def _land_on_end(dt: float, remaining: float) -> float:
    """The step, shortened so that the run lands on its end time without a sliver step."""
    if remaining <= dt:
        return max(remaining, 0.0)
    if remaining < 2.0 * dt:
        return 0.5 * remaining
    return dt
