"""The forked helper that draws a run's end figures: the same files, and the run's own figures where it cannot."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from blockwave.case import Case
from blockwave.output.figure_helper import FigureHelper
from blockwave.output.figures import draw_end_figures
from blockwave.output.movie import Movie, write_movie
from blockwave.output.vtk import read_pvd

# the shipped dam break with its gauges, a few steps, on a coarse grid
RUN = ["dam-break-obstacle", "--quiet", "--set", "domain.cells=[16,16]", "--set", "time.end=0.02"]
RUN += ["--set", "output.frames=false", "--set", "output.fields=false"]
FIGURES = ("gauges.png", "surface_xt.png")
MOVIE = ["--set", "output.fields=true", "--set", "output.every=0.004", "--set", "output.movie=true"]
# a process with one thread that forks a helper and asks it for the figures of argv[1]; "kill": the helper is
# killed first, so this process draws them; "keep": this process's own drawing fails, so the helper must draw;
# "stream": the same, the helper told of the snapshots first and unable to encode a movie from the files;
# "broken": told of the snapshots, then a file the end figures need is gone, so both fail
ASK = """
import os, signal, sys
from pathlib import Path
from blockwave.case import Case
from blockwave.output import figure_helper, figures
def refuse(*arguments):
    raise AssertionError("drawn where it should not be")
folder = Path(sys.argv[1])
case = Case.load(folder / "case.toml")
if sys.argv[2] == "stream":
    figures.write_movie = refuse
helper = figure_helper.FigureHelper.fork()
assert helper is not None
if sys.argv[2] == "kill":
    os.kill(helper._pid, signal.SIGKILL)
elif sys.argv[2] != "broken":
    figure_helper.draw_end_figures = refuse
if sys.argv[2] in ("stream", "broken"):
    helper.snapshot_written(folder)
if sys.argv[2] == "broken":
    (folder / "gauges.csv").unlink()
    try:
        helper.draw(folder, case, case.grid())
    except Exception as error:
        print(type(error).__name__)
else:
    print(len(helper.draw(folder, case, case.grid())))
"""


def _blockwave(*arguments: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "blockwave", *arguments]
    return subprocess.run(command, capture_output=True, text=True, timeout=180)


def _shell_run(tmp_path_factory, name: str, *settings: str) -> Path:
    """The folder of ``blockwave run`` of :data:`RUN` with ``settings``, from the shell."""
    folder = tmp_path_factory.mktemp(name) / "run"
    done = _blockwave("run", *RUN, *settings, "--out", str(folder))
    assert done.returncode == 0, done.stderr
    return folder


@pytest.fixture(scope="module")
def helper_run(tmp_path_factory) -> Path:
    """``blockwave run`` from the shell, whose end figures the helper draws."""
    return _shell_run(tmp_path_factory, "helper")


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_the_helper_draws_the_bytes_the_run_draws_itself(helper_run, tmp_path):
    """The PNGs of the helper and of :func:`draw_end_figures` in this process are the same bytes."""
    own = tmp_path / "own"
    shutil.copytree(helper_run, own)
    for name in FIGURES:
        (own / name).unlink()
    case = Case.load(own / "case.toml")
    draw_end_figures(own, case, case.grid())
    for name in FIGURES:
        assert (helper_run / name).read_bytes() == (own / name).read_bytes(), name


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
@pytest.mark.parametrize("helper", ["keep", "kill"])
def test_a_killed_helper_leaves_the_figures_to_the_run(helper_run, tmp_path, helper):
    """A live helper draws the figures; for a helper killed first, the run draws them: the same bytes."""
    folder = tmp_path / "run"
    shutil.copytree(helper_run, folder)
    for name in FIGURES:
        (folder / name).unlink()
    done = subprocess.run([sys.executable, "-c", ASK, str(folder), helper], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "2", done.stderr
    for name in FIGURES:
        assert (folder / name).read_bytes() == (helper_run / name).read_bytes(), name


def test_no_helper_is_forked_beside_other_threads():
    """Forking a process with other threads could leave the child holding their locks."""
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert FigureHelper.fork() is None
    finally:
        release.set()
        other.join()


def test_a_helper_closed_unasked_exits():
    """Closing the pipe without a request ends the helper (``close`` waits for it)."""
    script = "from blockwave.output.figure_helper import FigureHelper\nFigureHelper.fork().close()\nprint('closed')"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "closed", done.stderr


@pytest.fixture(scope="module")
def movie_run(tmp_path_factory) -> Path:
    """``blockwave run`` from the shell with a movie, which the helper encodes as the snapshots come."""
    return _shell_run(tmp_path_factory, "movie", *MOVIE)


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_the_movie_encoded_as_the_run_goes_is_the_movie_of_its_files(movie_run, tmp_path):
    """The movie of the helper, frame by frame during the run, and the one of the finished run's
    snapshots (:func:`write_movie`) are the same bytes; six snapshots, t = 0 to 0.02 s."""
    assert len(read_pvd(movie_run / "fields.pvd")) == 6
    case = Case.load(movie_run / "case.toml")
    write_movie(movie_run / "fields.pvd", case.grid(), tmp_path / "movie.mp4")
    assert (movie_run / "movie.mp4").read_bytes() == (tmp_path / "movie.mp4").read_bytes()


def test_a_movie_missing_a_snapshot_is_encoded_afresh(movie_run, tmp_path):
    """A movie whose frames are not every snapshot of fields.pvd, in order, is dropped: the end
    figures encode the movie from the files."""
    folder = tmp_path / "run"
    shutil.copytree(movie_run, folder)
    (folder / "movie.mp4").unlink()
    case = Case.load(folder / "case.toml")
    partial = Movie(case.grid(), folder / "movie.mp4")
    for t, snapshot in read_pvd(folder / "fields.pvd")[1:]:  # the first snapshot left out
        partial.add(t, snapshot)
    draw_end_figures(folder, case, case.grid(), partial)
    assert (folder / "movie.mp4").read_bytes() == (movie_run / "movie.mp4").read_bytes()
    assert not [path.name for path in folder.iterdir() if path.name.startswith(".")]


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_the_helper_finishes_the_movie_it_encoded_as_told_of_the_snapshots(movie_run, tmp_path):
    """Told of the snapshots, the helper encodes the movie itself: neither it nor the run may encode
    it from the files at the end, and the bytes are those of the run from the shell."""
    folder = tmp_path / "run"
    shutil.copytree(movie_run, folder)
    (folder / "movie.mp4").unlink()
    done = subprocess.run(
        [sys.executable, "-c", ASK, str(folder), "stream"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout.strip() == "3", done.stderr
    assert (folder / "movie.mp4").read_bytes() == (movie_run / "movie.mp4").read_bytes()


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_a_helper_that_fails_leaves_no_partial_movie_and_the_run_says_why(movie_run, tmp_path):
    """The helper has begun the movie when a file the end figures need is gone: it drops its partial
    movie before the run draws the figures itself, which then fails with the run folder's error."""
    folder = tmp_path / "run"
    shutil.copytree(movie_run, folder)
    done = subprocess.run(
        [sys.executable, "-c", ASK, str(folder), "broken"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout.strip() == "RunFolderError", done.stderr
    assert not [path.name for path in folder.iterdir() if path.name.startswith(".")]


# three end figures, each writing the pid of the process that drew it; argv[2] "fail": the second one raises
SIDE_BY_SIDE = """
import os, sys
from pathlib import Path
from blockwave.output.figure_helper import _draw_side_by_side
from blockwave.output.figures import EndFigure
folder = Path(sys.argv[1])
def drawer(path, fails):
    def draw():
        if fails:
            raise OSError("disk full")
        path.write_text(str(os.getpid()))
        return path
    return draw
figures = [EndFigure(folder / n, drawer(folder / n, sys.argv[2] == "fail" and n == "b")) for n in "abc"]
try:
    print([path.name for path in _draw_side_by_side(figures)], os.getpid())
except RuntimeError as error:
    print("failed:", error, os.getpid())
"""


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
@pytest.mark.parametrize("outcome", ["draw", "fail"])
def test_the_end_figures_are_drawn_side_by_side(tmp_path, outcome):
    """Each figure but the last is drawn in a process of its own, the last in the helper; one that
    fails makes the whole drawing fail (so the run draws its figures itself), the others drawn."""
    done = subprocess.run(
        [sys.executable, "-c", SIDE_BY_SIDE, str(tmp_path), outcome], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    *answer, helper = done.stdout.split()
    pids = {name: (tmp_path / name).read_text() for name in "abc" if (tmp_path / name).exists()}
    assert pids["c"] == helper and pids["a"] != helper
    if outcome == "draw":
        assert answer == ["['a',", "'b',", "'c']"] and len(set(pids.values())) == 3
    else:
        assert " ".join(answer) == "failed: 1 end figure(s) failed to draw" and "b" not in pids


FRAMES = ["--set", "output.frames=true", "--set", "output.fields=true", "--set", "output.every=0.004"]
# a process with one thread that forks a helper drawing the frames, kills it, then asks it for the figures of
# argv[1]: this process draws the frames and the end figures itself
KILLED_FRAMES = """
import os, signal, sys
from pathlib import Path
from blockwave.case import Case
from blockwave.output.figure_helper import FigureHelper
folder = Path(sys.argv[1])
case = Case.load(folder / "case.toml")
helper = FigureHelper.fork(draws_frames=True)
os.kill(helper._pid, signal.SIGKILL)
print(len(helper.draw(folder, case, case.grid())))
"""


@pytest.fixture(scope="module")
def frames_run(tmp_path_factory) -> Path:
    """``blockwave run`` from the shell with frames, which the helper draws from the field snapshots."""
    return _shell_run(tmp_path_factory, "frames", *FRAMES)


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_the_helper_draws_the_frames_the_run_draws_itself(frames_run, tmp_path):
    """The frames the helper draws from the snapshots' files are the bytes of those a run draws from its
    state in its own process (no helper: a run from Python), one a snapshot, six from t = 0 to 0.02 s."""
    from blockwave.simulation import Simulation

    case = Case.load(frames_run / "case.toml")
    Simulation(case, out_dir=tmp_path / "own", quiet=True).run()
    helper_frames = sorted((frames_run / "frames").iterdir())
    own_frames = sorted((tmp_path / "own" / "frames").iterdir())
    assert [path.name for path in helper_frames] == [path.name for path in own_frames]
    assert len(helper_frames) == len(read_pvd(frames_run / "fields.pvd")) == 6
    for helper_frame, own_frame in zip(helper_frames, own_frames, strict=True):
        assert helper_frame.read_bytes() == own_frame.read_bytes(), helper_frame.name


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux alone")
def test_frames_a_killed_helper_left_are_drawn_by_the_run(frames_run, tmp_path):
    """A helper that drew the frames and is gone at the end leaves them to the run: it draws them all
    from the snapshots, with the end figures, the same bytes."""
    folder = tmp_path / "run"
    shutil.copytree(frames_run, folder)
    shutil.rmtree(folder / "frames")
    done = subprocess.run(
        [sys.executable, "-c", KILLED_FRAMES, str(folder)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout.strip() == "2", done.stderr
    for frame in sorted((frames_run / "frames").iterdir()):
        assert (folder / "frames" / frame.name).read_bytes() == frame.read_bytes(), frame.name
