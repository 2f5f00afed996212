"""A run's figures drawn by a process forked as the run starts, so that matplotlib's work overlaps the run.

Importing matplotlib's figure and Agg canvas takes about 0.4 s, as long as the whole time loop
of a small case, and drawing a frame tens of milliseconds; the run itself needs neither: its end
figures (:func:`~blockwave.output.figures.draw_end_figures`) are drawn from its files, and so
are its frames where it writes field snapshots. So ``blockwave run``
(:func:`blockwave.cli.command_line`) forks a helper once the case is valid, before the run sets
up: on the machine's other core the helper imports matplotlib while the run sets up and
steps, and draws a throwaway figure (so the fonts, the text layout and the PNG writer are loaded
too), then waits on a pipe. At the end the run sends its folder, the helper draws the end
figures from that folder's files with the case of its ``case.toml`` (as ``blockwave plot``
does) and answers with the paths it drew, and the run waits for the answer. The figures are
drawn side by side, each but the last in a process forked from the helper, on the cores the
waiting run leaves idle. Where the helper
cannot answer (it failed, it was killed), the run draws the figures itself, so a failure reads
as it does without the helper. The run tells the helper of every field snapshot it writes. With
``output.frames`` the helper draws that snapshot's frame then
(:class:`~blockwave.output.figures.SnapshotFrames`, the pixels the run would draw from its state),
and the run draws none; a helper gone before the end leaves the run to draw them all from the
snapshots at its end. A run with frames and without field snapshots draws its frames itself and
gets no helper. With ``output.movie`` the helper encodes the snapshot's frame of the movie
(:class:`~blockwave.output.movie.Movie`), while the run goes on: at the end the movie only needs
closing. A movie whose frames are not the snapshots ``fields.pvd`` lists at the end, in order, is
encoded afresh. A restarted run's helper draws the frames and encodes the movie of the earlier
snapshots first.

The fork comes before Numba starts its threads and before the run opens a file, with no
Python thread but the main one (the other thread of the OS, NumPy's BLAS pool, is stopped and
restarted around a fork by its library). A fork without exec is the default of
:mod:`multiprocessing` on Linux and advised against on macOS, so elsewhere, and in a process
with other Python threads, the run draws its own figures. The helper ignores SIGINT (a Ctrl-C
stops the run, whose end still draws the figures) and exits when the run's end of the pipe
closes, whatever ended the run.
"""

from __future__ import annotations

import io
import json
import os
import signal
import sys
import threading
import warnings
from pathlib import Path

from ..case import Case
from .figures import FIELDS_PVD, MOVIE, EndFigure, SnapshotFrames, draw_end_figures, draw_frames, end_figures
from .movie import Movie
from .runfolder import case_file
from .vtk import read_pvd

HELPER_NICENESS = 10  # the helper (and its encoder) gives way to the run's threads wherever they share a core
SNAPSHOT, DRAW = "snapshot", "draw"  # the run's requests: a field snapshot is written; the end figures


class FigureHelper:
    """The forked helper, seen from the run: the recorder's figures
    (:class:`~blockwave.output.figures.FiguresHere` is the other kind)."""

    def __init__(self, pid: int, requests: int, answers: int, draws_frames: bool):
        self._pid = pid
        self._requests = os.fdopen(requests, "w")
        self._answers = os.fdopen(answers, "r")
        self.draws_frames = draws_frames  # the run's frames, from its field snapshots: the run draws none

    @classmethod
    def fork(cls, draws_frames: bool = False) -> FigureHelper | None:
        """A helper waiting for a run's folder, or None where forking is not safe (module docstring);
        ``draws_frames``: it also draws the run's frames, from the field snapshots it is told of."""
        if sys.platform != "linux" or threading.active_count() != 1:
            return None
        request_read, request_write = os.pipe()
        answer_read, answer_write = os.pipe()
        with warnings.catch_warnings():
            # Python 3.12+ warns on a fork beside any thread of the OS; Python's own are counted above,
            # and the others at this point are NumPy's BLAS pool, which the library stops and restarts
            # around a fork (pthread_atfork)
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:
            os.close(request_write)
            os.close(answer_read)
            _serve(request_read, answer_write)
        os.close(request_read)
        os.close(answer_write)
        return cls(pid, request_write, answer_read, draws_frames)

    def snapshot_written(self, run_dir: Path) -> None:
        """Tell the helper that a field snapshot is in ``run_dir`` (it adds it to the movie)."""
        self._send(SNAPSHOT, run_dir)

    def draw(self, run_dir: Path, case: Case, grid) -> list[Path]:
        """The end figures of the run in ``run_dir``, drawn by the helper, or here if it cannot."""
        answer = self._answers.readline() if self._send(DRAW, run_dir) else ""
        self.close()
        drawn = json.loads(answer).get("drawn") if answer else None
        if drawn is not None:
            return [Path(path) for path in drawn]
        if self.draws_frames:  # the helper may have left some undrawn
            draw_frames(run_dir, grid)
        return draw_end_figures(run_dir, case, grid)

    def _send(self, request: str, run_dir: Path) -> bool:
        """One request line; False once the helper is gone (its end of the pipe closed)."""
        if self._requests.closed:
            return False
        try:
            self._requests.write(f"{request} {run_dir}\n")
            self._requests.flush()
        except OSError:
            self.close()
            return False
        return True

    def close(self) -> None:
        """Close the pipe (the helper then exits) and wait for the helper; idempotent."""
        if self._pid is None:
            return
        for pipe in (self._requests, self._answers):
            try:
                pipe.close()
            except OSError:  # the helper closed its end first: nothing was left to flush to it
                pass
        os.waitpid(self._pid, 0)
        self._pid = None


def _serve(requests: int, answers: int) -> None:
    """The helper's whole life: load matplotlib; draw the frames and encode the movie's frames as the
    run's snapshots are written; draw the end figures on request (the movie finished); exit."""
    code = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        os.nice(HELPER_NICENESS)
        _warm_up()

        with os.fdopen(requests, "r") as incoming, os.fdopen(answers, "w") as outgoing:
            case = movie = frames = None
            try:
                for line in incoming:
                    request, _, name = line.rstrip("\n").partition(" ")
                    folder = Path(name)
                    case = case or Case.load(case_file(folder, "plot"))  # one run's folder, whatever the line
                    if case.output.frames:
                        frames = frames or SnapshotFrames(case.grid())
                        frames.draw_new(folder)
                    if case.output.movie:
                        movie = movie or Movie(case.grid(), folder / MOVIE)
                        _encode_new_snapshots(movie, folder)
                    if request == DRAW:
                        drawn = _draw_side_by_side(end_figures(folder, case, case.grid(), movie))
                        outgoing.write(json.dumps({"drawn": [str(path) for path in drawn]}) + "\n")
                        break
            finally:  # before the run sees the pipe close: no partial movie of the helper's is left behind
                if movie is not None:
                    movie.abandon()
                if frames is not None:
                    frames.close()
    except BaseException:  # noqa: BLE001 - whatever failed, the run draws the figures itself
        code = 1
    finally:
        os._exit(code)


def _warm_up() -> None:
    """Load what the end figures use: matplotlib's figure and Agg canvas, and, by drawing a throwaway
    figure, its font and text layout, tick formatting, colour maps and PNG writer; h5py, which
    ``surface.h5`` is read with."""
    import h5py  # noqa: F401
    import numpy as np

    from .plots import new_figure

    figure = new_figure(1.0, 1.0)
    ax = figure.add_subplot()
    figure.colorbar(ax.pcolormesh(np.zeros((2, 2)), cmap="RdBu_r"), ax=ax, label="η (m)")
    ax.plot([0.0, 1.0], label="t")
    ax.legend()
    ax.set_title("x (m)")
    figure.savefig(io.BytesIO(), format="png")


def _draw_side_by_side(figures: list[EndFigure]) -> list[Path]:
    """Draw each end figure but the last in a process of its own, forked from this one, and the last
    here (the movie, whose encoder this process holds); returns their paths once all are drawn, or
    raises if any drawing failed."""
    children = []
    for figure in figures[:-1]:
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                figure.draw()
                code = 0
            finally:
                os._exit(code)
        children.append(pid)
    try:
        if figures:
            figures[-1].draw()
    finally:
        failed = [pid for pid in children if os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) != 0]
    if failed:
        raise RuntimeError(f"{len(failed)} end figure(s) failed to draw")
    return [figure.path for figure in figures]


def _encode_new_snapshots(movie: Movie, folder: Path) -> None:
    """Add to ``movie`` the frames of the snapshots ``fields.pvd`` lists beyond those it holds."""
    for t, snapshot in read_pvd(folder / FIELDS_PVD)[len(movie.encoded) :]:
        movie.add(t, snapshot)
