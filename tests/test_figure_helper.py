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

# the shipped dam break with its gauges, a few steps, on a coarse grid
RUN = ["dam-break-obstacle", "--quiet", "--set", "domain.cells=[16,16]", "--set", "time.end=0.02"]
RUN += ["--set", "output.frames=false", "--set", "output.fields=false"]
FIGURES = ("gauges.png", "surface_xt.png")
# a process with one thread that forks a helper and asks it for the figures of argv[1]; "kill": the helper is
# killed first, so this process draws them; "keep": this process's own drawing fails, so the helper must draw
ASK = """
import os, signal, sys
from pathlib import Path
from blockwave.case import Case
from blockwave.output import figure_helper
folder = Path(sys.argv[1])
case = Case.load(folder / "case.toml")
helper = figure_helper.FigureHelper.fork()
assert helper is not None
if sys.argv[2] == "kill":
    os.kill(helper._pid, signal.SIGKILL)
else:
    def refuse(*arguments):
        raise AssertionError("the run drew the figures the helper was asked for")
    figure_helper.draw_end_figures = refuse
print(len(helper.draw(folder, case, case.grid())))
"""


def _blockwave(*arguments: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "blockwave", *arguments]
    return subprocess.run(command, capture_output=True, text=True, timeout=180)


@pytest.fixture(scope="module")
def helper_run(tmp_path_factory) -> Path:
    """``blockwave run`` from the shell, whose end figures the helper draws."""
    folder = tmp_path_factory.mktemp("helper") / "run"
    done = _blockwave("run", *RUN, "--out", str(folder))
    assert done.returncode == 0, done.stderr
    return folder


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
