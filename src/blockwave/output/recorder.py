"""What a run writes, on its schedules; the run's first observer (:meth:`Recorder.after_step`).

* ``series.csv`` every step: ``t, dt, water_volume, kinetic_energy, front_x,
  max_div, iterations`` with ``water_volume = Σ C dx dy`` (m² per metre of span),
  ``kinetic_energy = ½ Σ ρ_c |u_c|² dx dy`` (J per metre, cell-centred velocity),
  ``max_div = max |∇·u|`` (s⁻¹) after the step; then ``slide_kinetic,
  slide_potential, wave_kinetic, wave_potential`` (J/m, :mod:`.energy`, whose
  maxima and transfer ratio go into ``summary.json``'s ``energy``);
* ``gauges.csv`` every step: ``t`` and the free-surface height at each gauge;
* ``bodies.csv`` every step, a row per body then per obstacle: ``t, id, x, y,
  angle, u, v, omega, fx, fy, torque, deformation, penalty_viscosity`` (centre,
  rigid motion, the hydrodynamic force (N/m) and torque (N) on it during the step,
  its deformation rate relative to its rigid motion and the penalty viscosity
  (Pa s) the criterion chose; obstacles: zero motion, 0, 0);
* ``fields.pvd`` + ``fields/*.vtr`` and ``frames/*.png`` every ``output.every`` s;
* ``collisions.csv`` with bodies: one row per impact, ``t, id_a, id_b`` (walls
  −1 left, −2 right, −3 bottom, −4 top; obstacles after the bodies), the normal
  ``nx, ny`` from a to b, both velocities before and the targets after, the
  forcing steps used, and ``t_detect`` (the step that predicted it);
* ``surface.h5`` with gauges, every ``output.every`` s: the surface elevation of every cell
  column (:mod:`.profiles`), the space–time plot's data;
* ``case.toml``: the resolved case the run used (overrides applied);
* ``summary.json`` at the end (written atomically), with ``waves``: the leading wave at each
  gauge and the wave-train energy that passed it (:mod:`.wave_metrics`), the largest run-up
  on the slope (:mod:`.runup`, measured every step);
* ``gauges.png``, ``surface_xt.png`` (with gauges), ``energy.png`` (with bodies) and
  ``movie.mp4`` (with ``output.movie``) at the end (:mod:`.figures`), by the run's ``figures``:
  its own process, or a helper told of each field snapshot, which encodes the movie as they come
  (:mod:`.figure_helper`); ``checkpoint.h5`` is the
  simulation's (:mod:`.checkpoint`), on the schedule :meth:`Recorder.checkpoint_due` keeps.

A restart (:meth:`Recorder.resume`) continues a run in its folder from the recorder's
:meth:`~Recorder.state_dict` in the checkpoint: the files of writes a kill interrupted are
removed, the logs are cut back to their sizes at the checkpoint (a torn last line with
them) and appended to, the snapshot and frame numbering and both schedules go
on, and nothing is written for the checkpoint's own instant (it was logged already).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from ..bodies.collision.log import COLLISION_COLUMNS
from ..constants import time_tolerance
from ..grid import Grid
from .canvas import StateCanvas, write_frame
from .energy import ENERGY_COLUMNS, EnergyBudget, weighted_speed_squared
from .figures import FiguresHere
from .gauges import column_heights, front_position, surface_heights
from .plots import read_gauges
from .profiles import FILE_NAME as PROFILES_FILE
from .profiles import SurfaceProfiles
from .progress import Progress
from .runup import RunUp, shoreline, slope_heights
from .series import CsvLog, check_log_size, remove_partial_files, write_json_atomic, write_text_atomic
from .vtk import FieldWriter, cell_centred_velocity
from .wave_metrics import gauge_table

SERIES_COLUMNS = ["t", "dt", "water_volume", "kinetic_energy", "front_x", "max_div", "iterations", *ENERGY_COLUMNS]
SCHEDULE_JUMP = 4  # intervals a schedule steps through one by one before it jumps
BODY_COLUMNS = [
    "t",
    "id",
    "x",
    "y",
    "angle",
    "u",
    "v",
    "omega",
    "fx",
    "fy",
    "torque",
    "deformation",
    "penalty_viscosity",
]
# the recorder's own state in a checkpoint: where its schedules and numbering stand
SCHEDULE_STATE = ("next_output_time", "output_index", "initial_volume", "last_snapshot_step", "next_checkpoint_time")


def next_scheduled(scheduled: float, every: float, t: float, end: float) -> float:
    """The first time of the schedule ``scheduled + k·every`` (k ≥ 0) after ``t`` (times within
    :func:`~blockwave.constants.time_tolerance` of ``end`` being one instant).

    The schedule steps one interval at a time, as a run meets it, unless ``t`` lies more
    than :data:`SCHEDULE_JUMP` intervals ahead: then it jumps to the last multiple before
    ``t`` at once, so an interval far below the step (or a long gap) costs no loop over the
    intervals it skips. Where ``every`` is below the rounding of the times, the next time
    is the first float after ``t``.
    """
    limit = t + time_tolerance(end)
    if limit - scheduled > SCHEDULE_JUMP * every:
        scheduled += math.floor((limit - scheduled) / every) * every
    while scheduled <= limit:
        advanced = scheduled + every
        if advanced <= scheduled:
            return math.nextafter(limit, math.inf)
        scheduled = advanced
    return scheduled


def kinetic_energy(grid: Grid, rho_c: np.ndarray, u: np.ndarray, v: np.ndarray) -> float:
    """½ Σ ρ |u|² dV with the face velocities averaged to the cell centres."""
    rho_c, u, v = (np.ascontiguousarray(a, dtype=np.float64) for a in (rho_c, u, v))
    return float(0.5 * weighted_speed_squared(rho_c, u, v) * grid.cell_area)


def water_volume(grid: Grid, water: np.ndarray) -> float:
    return float(np.sum(water) * grid.cell_area)


class Recorder:
    """Owns the output files of one run."""

    def __init__(self, case, grid: Grid, out_dir: Path, ensemble, contacts=None, quiet: bool = False, figures=None):
        self.case = case
        self.figures = figures or FiguresHere()  # told of each field snapshot; draws the end figures
        self.ensemble = ensemble
        self.contacts = contacts
        self.grid = grid
        self.out_dir = Path(out_dir)
        self.quiet = quiet
        self.output = case.output
        self.next_output_time = 0.0
        self.output_index = 0
        self.initial_volume = 0.0
        self.last_snapshot_step = -1
        self.next_checkpoint_time = case.output.checkpoint_every or 0.0
        self.energy = EnergyBudget(case, grid, ensemble)
        self.run_up: RunUp | None = None
        self.profiles: SurfaceProfiles | None = None
        self.obstacle_fraction = np.zeros((grid.nx, grid.ny))
        self.frame_canvas: StateCanvas | None = None  # the frames' figure, made by the first frame

    def start(self, state, solid) -> None:
        self.out_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(self.out_dir / "case.toml", self.case.to_toml())
        self._open_logs({name: CsvLog(self.out_dir / f"{name}.csv", columns) for name, columns in self._logs().items()})
        self.fields = FieldWriter(self.out_dir, self.grid) if self.output.fields else None
        self.initial_volume = water_volume(self.grid, state.water)
        self.energy.start(state.water, solid.fraction)
        self._start_waves(solid)
        if self.output.gauges:
            self.profiles = SurfaceProfiles(self.out_dir / PROFILES_FILE, self.grid)
        self.progress = Progress(self.case.time.end, enabled=not self.quiet, cells=self.grid.cells)
        self.progress.__enter__()
        self._record_gauges(state, solid)
        self._record_bodies(state)
        self._snapshot(state, solid)

    def _start_waves(self, solid) -> None:
        """The slope line of the run-up, from the obstacles and the still-water level."""
        self.obstacle_fraction = solid.obstacle
        self.run_up = RunUp(self.grid, solid.obstacle, self.energy.level)

    def resume(self, saved: dict, state, solid) -> None:
        """Continue the run in ``out_dir`` from :meth:`state_dict` ``saved`` at ``state``
        (the files of writes a kill interrupted removed first)."""
        remove_partial_files(self.out_dir)
        write_text_atomic(self.out_dir / "case.toml", self.case.to_toml())
        self._open_logs(
            {
                name: CsvLog.resume(self.out_dir / f"{name}.csv", columns, saved["log_sizes"][name])
                for name, columns in self._logs().items()
            }
        )
        self.fields = FieldWriter(self.out_dir, self.grid) if self.output.fields else None
        if self.fields is not None:
            self.fields.load_state_dict(saved["fields"])
        for name in SCHEDULE_STATE:
            setattr(self, name, saved[name])
        self.energy.load_state_dict(saved["energy"])
        self._start_waves(solid)
        if "run_up" in saved:  # a checkpoint written before the run-up was kept holds none
            self.run_up.load_state_dict(saved["run_up"])
        if self.output.gauges:
            self.profiles = SurfaceProfiles.resume(
                self.out_dir / PROFILES_FILE, self.grid, int(saved.get("profile_rows", 0))
            )
        self.progress = Progress(
            self.case.time.end, enabled=not self.quiet, cells=self.grid.cells, t_start=state.t, step_start=state.step
        )
        self.progress.__enter__()

    def state_dict(self) -> dict:
        """Schedules, counters, the initial water volume and each log's size in bytes."""
        saved = {name: getattr(self, name) for name in SCHEDULE_STATE}
        saved["log_sizes"] = {name: self._open[name].size for name in self._open}
        saved["fields"] = self.fields.state_dict() if self.fields is not None else {"times": []}
        saved["energy"] = self.energy.state_dict()
        saved["run_up"] = self.run_up.state_dict()
        saved["profile_rows"] = self.profiles.rows if self.profiles is not None else 0
        return saved

    @staticmethod
    def check_resumable(out_dir: Path, saved: dict) -> None:
        """Refuse (:class:`RunFolderError`) logs a restart could not continue: missing or cut short."""
        for name, size in saved["log_sizes"].items():
            check_log_size(Path(out_dir) / f"{name}.csv", size)

    def _logs(self) -> dict[str, list[str]]:
        """Name → columns of the CSV logs this case writes."""
        logs = {"series": SERIES_COLUMNS, "gauges": ["t"] + [f"x={x:g}" for x in self.output.gauges]}
        if self.ensemble.count + self.ensemble.obstacle_count > 0:
            logs["bodies"] = BODY_COLUMNS
        if self.contacts:
            logs["collisions"] = list(COLLISION_COLUMNS)
        return logs

    def _open_logs(self, logs: dict[str, CsvLog]) -> None:
        self._open = logs
        self.series, self.gauges = logs["series"], logs["gauges"]
        self.bodies, self.collisions = logs.get("bodies"), logs.get("collisions")

    def checkpoint_due(self, t: float) -> bool:
        """Whether ``output.checkpoint_every`` asks for a checkpoint at ``t``; if so, the
        schedule moves past ``t``."""
        every = self.output.checkpoint_every
        if every is None or t < self.next_checkpoint_time - time_tolerance(self.case.time.end):
            return False
        self.next_checkpoint_time = next_scheduled(self.next_checkpoint_time, every, t, self.case.time.end)
        return True

    def after_step(self, simulation, report) -> None:
        """Log the step just committed by ``simulation`` (its observer in the run)."""
        state, materials, solid = simulation.state, simulation.current_materials, simulation.solid
        grid = self.grid
        self.series.write(
            [
                state.t,
                report.dt,
                water_volume(grid, state.water),
                kinetic_energy(grid, materials.rho_c, state.u, state.v),
                front_position(grid, state.water),
                report.max_div,
                report.iterations,
                *self.energy.record(state.t, state.u, state.v, state.water, solid.fraction),
            ]
        )
        self._record_gauges(state, solid)
        self._record_bodies(state)
        self.run_up.record(state.t, state.water)
        if state.t >= self.next_output_time - time_tolerance(self.case.time.end):
            self._snapshot(state, solid)
        self.progress.update(state.t, report.dt, state.step)

    def _record_gauges(self, state, solid) -> None:
        if self.output.gauges:
            heights = surface_heights(
                self.grid, state.water, np.asarray(self.output.gauges, dtype=float), solid.fraction
            )
            self.gauges.write([state.t, *heights])

    def _record_collisions(self, final: bool = False) -> None:
        if self.collisions is not None:
            for row in self.contacts.log.drain(final):
                self.collisions.write(row.values())

    def _record_bodies(self, state) -> None:
        self._record_collisions()
        if self.bodies is None:
            return
        ensemble = self.ensemble
        bodies = ensemble.state
        for k in range(ensemble.count):
            self.bodies.write(
                [
                    state.t,
                    k + 1,
                    *bodies.X[k],
                    bodies.angle[k],
                    *bodies.V[k],
                    bodies.omega[k],
                    *ensemble.last_force[k],
                    ensemble.last_torque[k],
                    ensemble.last_deformation[k],
                    ensemble.penalty.viscosity[k],
                ]
            )
        for k in range(ensemble.obstacle_count):
            row = ensemble.count + k
            self.bodies.write(
                [
                    state.t,
                    row + 1,
                    *ensemble.obstacle_centres[k],
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    *ensemble.last_force[row],
                    ensemble.last_torque[row],
                    0.0,
                    0.0,
                ]
            )

    def _snapshot(self, state, solid) -> None:
        if self.profiles is not None:
            self.profiles.append(state.t, column_heights(self.grid, state.water, solid.fraction))
        if self.fields is not None:
            uc, vc = cell_centred_velocity(state.u, state.v)
            self.fields.write(
                state.t,
                {"p": state.p, "water": state.water, "solid": solid.fraction, "id": solid.ident},
                {"velocity": (uc, vc)},
            )
            self.figures.snapshot_written(self.out_dir)
        if self.output.frames and not self.figures.draws_frames:
            frames = self.out_dir / "frames"
            frames.mkdir(exist_ok=True)
            solid_fraction = solid.fraction if self.ensemble.count + self.ensemble.obstacle_count else None
            self.frame_canvas = self.frame_canvas or StateCanvas(self.grid, arrows=True)
            path = frames / f"frame_{self.output_index:05d}.png"
            write_frame(path, self.grid, state.water, state.u, state.v, state.t, solid_fraction, self.frame_canvas)
        self.output_index += 1
        self.last_snapshot_step = state.step
        self.next_output_time = next_scheduled(self.next_output_time, self.output.every, state.t, self.case.time.end)

    def finish(
        self,
        state,
        solid,
        status: str,
        reason: str,
        wall: float,
        timings: dict,
        moved_water: float,
        water_inflow: float,
        water_absorbed: float = 0.0,
    ) -> dict:
        self.progress.__exit__(None, None, None)
        if state.step != self.last_snapshot_step:
            self._snapshot(state, solid)
        if self.frame_canvas is not None:
            self.frame_canvas.close()
        self._record_collisions(final=True)
        for log in self._open.values():
            log.close()
        if self.profiles is not None:
            self.profiles.close()
        volume = water_volume(self.grid, state.water)
        cell_steps = self.grid.cells * state.step
        summary = {
            "case": self.case.name,
            "cells": [self.grid.nx, self.grid.ny],
            "steps": state.step,
            "time": state.t,
            "wall_seconds": wall,
            "cell_steps_per_second": cell_steps / wall if wall > 0 else 0.0,
            "water_volume_error": (volume - self.initial_volume - water_inflow - water_absorbed) / self.initial_volume
            if self.initial_volume
            else 0.0,
            "water_through_boundaries": water_inflow,
            "water_added_by_absorbing_zones": water_absorbed,
            "water_moved_by_bodies": moved_water,
            "status": status,
            "reason": reason,
            "timings": timings,
            "energy": self.energy.summary(),
            "waves": self._wave_summary(),
        }
        if self.contacts is not None:
            h = min(self.grid.dx, self.grid.dy)
            summary["contacts"] = {
                "max_body_overlap_cells": self.contacts.deepest_overlap / h,
                "max_wall_or_obstacle_penetration_cells": self.contacts.deepest_penetration / h,
            }
        write_json_atomic(self.out_dir / "summary.json", summary)
        self.figures.draw(self.out_dir, self.case, self.grid)  # after the summary: the wave plots read it
        self._print_closing_line(summary)
        return summary

    def _wave_summary(self) -> dict:
        """``summary.json``'s ``waves``: the gauges' leading waves (:func:`gauge_table`) with the
        share of the slide's kinetic energy at impact each wave train carried past its gauge
        (and of the slide's released potential energy: the measure for a slide that starts at
        the surface), the shoreline and the run-up."""
        level, grid = self.energy.level, self.grid
        rows = []
        if self.output.gauges:
            _, values = read_gauges(self.out_dir / "gauges.csv")
            positions = np.asarray(self.output.gauges, dtype=float)
            depths = level - np.interp(positions, grid.xc, slope_heights(grid, self.obstacle_fraction))
            g = self.energy.g
            rows = gauge_table(values[:, 0], values[:, 1:], positions, depths, self.energy.rho_water, g, self._shore)
            energy = self.energy.summary()
            impact, released = energy["slide_kinetic_at_impact"], energy["slide_potential_released"]
            for row in rows:
                row["energy_transfer_ratio"] = row["wave_train_energy"] / impact if impact > 0.0 else math.nan
                row["energy_transfer_ratio_potential"] = (
                    row["wave_train_energy"] / released if released > 0.0 else math.nan
                )
        return {"still_water_level": level, "shoreline": self._shore, "gauges": rows, "run_up": self.run_up.summary()}

    @property
    def _shore(self) -> float:
        return shoreline(self.grid, self.obstacle_fraction, self.energy.level)

    def _print_closing_line(self, summary: dict) -> None:
        if summary["status"] != "ok":
            print(f"blockwave: run {summary['status']}: {summary['reason']}", file=sys.stderr)
        print(
            f"blockwave: {summary['case']}: {summary['steps']} steps to t = {summary['time']:.4g} s in "
            f"{summary['wall_seconds']:.1f} s, {summary['cell_steps_per_second']:.3g} cell-steps/s, "
            f"water volume error {summary['water_volume_error']:.2e}, status {summary['status']}",
            file=sys.stderr,
        )
