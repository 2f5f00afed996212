"""The figures of a run, drawn from its output folder.

At the end of a run (:meth:`blockwave.output.recorder.Recorder.finish`, whatever its
status) :func:`draw_end_figures` writes ``gauges.png`` from ``gauges.csv`` and
``surface_xt.png`` from ``surface.h5`` when the case has gauges, ``energy.png`` from
``series.csv`` and ``bodies.csv`` when it has moving bodies (:mod:`.wave_plots`), and
``movie.mp4`` from the field snapshots when ``output.movie = true`` (or finishes the movie a
helper encoded as the snapshots were written, :mod:`.figure_helper`).
``blockwave plot DIR`` (:func:`redraw`) draws them again from a finished or interrupted
run's files, and with ``output.frames = true`` the frames ``frames/frame_NNNNN.png`` too,
one per snapshot of ``fields.pvd`` (so it needs ``output.fields = true``; the run itself
draws its frames as it goes). A file a figure needs that is missing is one
:class:`~blockwave.output.runfolder.RunFolderError` line.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..bodies.shapes import Disc, Polygon
from ..case import Case
from ..grid import Grid
from .canvas import StateCanvas, write_frame_centred
from .movie import Movie, write_movie
from .plots import write_gauge_plot
from .profiles import FILE_NAME as PROFILES_FILE
from .runfolder import RunFolderError, case_file
from .vtk import read_cell_data, read_pvd
from .wave_plots import wave_rows, write_energy_plot, write_space_time_plot

GAUGE_PLOT = "gauges.png"
SPACE_TIME_PLOT = "surface_xt.png"
ENERGY_PLOT = "energy.png"
MOVIE = "movie.mp4"
FIELDS_PVD = "fields.pvd"


def draws_end_figures(case: Case) -> bool:
    """Whether :func:`draw_end_figures` draws anything for the case."""
    return bool(case.output.gauges or case.body or case.output.movie)


class FiguresHere:
    """A run's figures drawn in its own process: :func:`draw_end_figures` at the end, nothing as it
    goes (:class:`~blockwave.output.figure_helper.FigureHelper` is the other way); the run draws
    its frames itself."""

    draws_frames = False

    def snapshot_written(self, run_dir: Path) -> None:
        """A field snapshot is in ``run_dir``: nothing to do until the end."""

    def draw(self, run_dir: Path, case: Case, grid: Grid) -> list[Path]:
        return draw_end_figures(run_dir, case, grid)


class EndFigure(NamedTuple):
    """One end figure: the file it writes and the call that draws it there (returning that path)."""

    path: Path
    draw: Callable[[], Path]


def end_figures(run_dir: Path, case: Case, grid: Grid, movie: Movie | None = None) -> list[EndFigure]:
    """The end figures of the run in ``run_dir``, undrawn, the movie last: the gauge plot and the
    space-time plot (with gauges), the energy plot (with bodies), the movie (with ``movie = true``).
    The files they are drawn from are checked here, so a missing one stops them all before any is
    drawn. ``movie``: the movie encoded so far, finished if it holds every snapshot of
    ``fields.pvd`` in order, else dropped and the movie encoded afresh."""
    figures = []
    if case.output.gauges:
        gauges = _needed(run_dir / "gauges.csv", "the gauge plot")
        profiles = _needed(run_dir / PROFILES_FILE, "the space-time plot")
        zone = (case.domain.size[0] - case.absorbing.right, case.domain.size[0]) if _absorbs_right(case) else None
        figures.append(EndFigure(run_dir / GAUGE_PLOT, lambda: write_gauge_plot(gauges, run_dir / GAUGE_PLOT)))
        positions, rows = case.output.gauges, wave_rows(run_dir)
        target = run_dir / SPACE_TIME_PLOT
        figures.append(EndFigure(target, lambda: write_space_time_plot(profiles, target, positions, rows, zone)))
    if case.body:
        _needed(run_dir / "series.csv", "the energy plot")
        _needed(run_dir / "bodies.csv", "the energy plot")
        masses, density, g = body_masses(case), case.fluid_water.density, -float(case.physics.gravity[1])
        energy = run_dir / ENERGY_PLOT
        figures.append(EndFigure(energy, lambda: write_energy_plot(run_dir, energy, masses, density, g)))
    if case.output.movie:
        snapshots = _needed(run_dir / FIELDS_PVD, "the movie")
        figures.append(EndFigure(run_dir / MOVIE, lambda: _finish_movie(movie, snapshots, grid, run_dir / MOVIE)))
    return figures


def draw_end_figures(run_dir: Path, case: Case, grid: Grid, movie: Movie | None = None) -> list[Path]:
    """Draw the end figures (:func:`end_figures`) one after the other; returns their paths."""
    return [figure.draw() for figure in end_figures(run_dir, case, grid, movie)]


def _finish_movie(movie: Movie | None, snapshots: Path, grid: Grid, target: Path) -> Path:
    if movie is not None and movie.encoded == read_pvd(snapshots):
        return movie.finish()
    if movie is not None:
        movie.abandon()
    return write_movie(snapshots, grid, target)


def redraw(run_dir: str | Path) -> list[Path]:
    """Every figure of the run in ``run_dir`` (module docstring); returns their paths."""
    folder = Path(run_dir)
    case = Case.load(case_file(folder, "plot"))
    grid = case.grid()
    drawn = draw_frames(folder, grid) if case.output.frames else []
    return drawn + draw_end_figures(folder, case, grid)


def _absorbs_right(case: Case) -> bool:
    return case.absorbing is not None and case.absorbing.right > 0.0


def body_masses(case: Case) -> np.ndarray:
    """Mass per metre of span of each moving body (kg/m): its area times its density."""
    shapes = [Disc(body.radius) if body.shape == "disc" else Polygon.from_world(body.vertices)[0] for body in case.body]
    return np.array([shape.area * body.density for shape, body in zip(shapes, case.body, strict=True)])


class SnapshotFrames:
    """``frames/frame_NNNNN.png`` of the field snapshots ``fields.pvd`` lists, drawn from their files
    on one kept canvas, each snapshot once, in order: :meth:`draw_new` draws those listed since its
    last call (all of them at the first)."""

    def __init__(self, grid: Grid):
        self.grid = grid
        self.drawn = 0
        self._canvas = None

    def draw_new(self, run_dir: Path) -> list[Path]:
        snapshots = read_pvd(_needed(run_dir / FIELDS_PVD, "the frames"))
        if len(snapshots) > self.drawn:
            self._canvas = self._canvas or StateCanvas(self.grid, arrows=True)
        paths = []
        for index in range(self.drawn, len(snapshots)):
            t, snapshot = snapshots[index]
            cells = read_cell_data(snapshot)
            solid = cells["solid"] if cells["solid"].any() else None
            path = run_dir / "frames" / f"frame_{index:05d}.png"
            path.parent.mkdir(exist_ok=True)
            velocity = cells["velocity"]
            paths.append(write_frame_centred(path, self.grid, cells["water"], *velocity, t, solid, self._canvas))
            self.drawn = index + 1
        return paths

    def close(self) -> None:
        if self._canvas is not None:
            self._canvas.close()


def draw_frames(run_dir: Path, grid: Grid) -> list[Path]:
    """``frames/frame_NNNNN.png`` of every field snapshot, numbered as the run numbers them."""
    frames = SnapshotFrames(grid)
    try:
        return frames.draw_new(run_dir)
    finally:
        frames.close()


def _needed(path: Path, figure: str) -> Path:
    if not path.is_file():
        raise RunFolderError(
            "plot",
            path,
            f"missing; {figure} is drawn from it" + (" (output.fields = true)" if path.name == FIELDS_PVD else ""),
        )
    return path
