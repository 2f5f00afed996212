"""The figures of a run, drawn from its output folder.

At the end of a run (:meth:`blockwave.output.recorder.Recorder.finish`, whatever its
status) :func:`draw_end_figures` writes ``gauges.png`` from ``gauges.csv`` when the case
has gauges, and ``movie.mp4`` from the field snapshots when ``output.movie = true``.
``blockwave plot DIR`` (:func:`redraw`) draws them again from a finished or interrupted
run's files, and with ``output.frames = true`` the frames ``frames/frame_NNNNN.png`` too,
one per snapshot of ``fields.pvd`` (so it needs ``output.fields = true``; the run itself
draws its frames as it goes). A file a figure needs that is missing is one
:class:`~blockwave.output.runfolder.RunFolderError` line.
"""

from __future__ import annotations

from pathlib import Path

from ..case import Case
from ..grid import Grid
from .movie import write_movie
from .plots import write_frame_centred, write_gauge_plot
from .runfolder import RunFolderError, case_file
from .vtk import read_cell_data, read_pvd

GAUGE_PLOT = "gauges.png"
MOVIE = "movie.mp4"
FIELDS_PVD = "fields.pvd"


def draw_end_figures(run_dir: Path, case: Case, grid: Grid) -> list[Path]:
    """The gauge plot (with gauges) and the movie (with ``movie = true``); returns their paths."""
    drawn = []
    if case.output.gauges:
        drawn.append(write_gauge_plot(_needed(run_dir / "gauges.csv", "the gauge plot"), run_dir / GAUGE_PLOT))
    if case.output.movie:
        drawn.append(write_movie(_needed(run_dir / FIELDS_PVD, "the movie"), grid, run_dir / MOVIE))
    return drawn


def redraw(run_dir: str | Path) -> list[Path]:
    """Every figure of the run in ``run_dir`` (module docstring); returns their paths."""
    folder = Path(run_dir)
    case = Case.load(case_file(folder, "plot"))
    grid = case.grid()
    drawn = draw_frames(folder, grid) if case.output.frames else []
    return drawn + draw_end_figures(folder, case, grid)


def draw_frames(run_dir: Path, grid: Grid) -> list[Path]:
    """``frames/frame_NNNNN.png`` of every field snapshot, numbered as the run numbers them."""
    drawn = []
    for index, (t, snapshot) in enumerate(read_pvd(_needed(run_dir / FIELDS_PVD, "the frames"))):
        cells = read_cell_data(snapshot)
        solid = cells["solid"] if cells["solid"].any() else None
        drawn.append(
            write_frame_centred(
                run_dir / "frames" / f"frame_{index:05d}.png", grid, cells["water"], *cells["velocity"], t, solid
            )
        )
    return drawn


def _needed(path: Path, figure: str) -> Path:
    if not path.is_file():
        raise RunFolderError(
            "plot",
            path,
            f"missing; {figure} is drawn from it" + (" (output.fields = true)" if path.name == FIELDS_PVD else ""),
        )
    return path
