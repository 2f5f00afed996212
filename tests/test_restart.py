"""Restart and interruption of whole runs and the end-of-run figures.

The case: the paper's two discs, in water, on a 56 × 40 grid, 30 steps; the second disc is
moved so that the collision drive runs over steps 16–24, across the split at step 21 (not
a snapshot time, so the interrupted half writes a snapshot of its own that the restart
must take back). Everything is compared exactly: file bytes, and arrays with ``==``.
The linear solver is SuperLU: a run is then reproducible to the last bit (multi-threaded
PARDISO is not, even between two uninterrupted runs).
"""

from __future__ import annotations

import filecmp
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import matplotlib.image
import numpy as np
import pytest

from blockwave import cli
from blockwave.case import Case
from blockwave.output.vtk import read_cell_data, read_pvd
from blockwave.simulation import Simulation

OVERRIDES = [
    "domain.cells=[56,40]",
    "body.1.center=[0.63,0.55]",
    'water={region="y < 0.9"}',
    "physics.gravity=[0.0,-9.81]",
    "time.end=0.06",
    "output.every=0.01",
    "output.gauges=[0.1,1.2]",
    "output.frames=true",
    "output.movie=true",
    "output.checkpoint_every=0.015",
]
SPLIT_STEP = 21
STEPS = 30
LOGS = ["series.csv", "gauges.csv", "bodies.csv", "collisions.csv", "fields.pvd"]


def interrupt_at(simulation: Simulation, step: int) -> None:
    """Send this process SIGINT right after ``step`` (the run must finish that step and stop)."""
    advance = simulation.advance

    def advance_then_interrupt(dt):
        report = advance(dt)
        if simulation.state.step == step:
            os.kill(os.getpid(), signal.SIGINT)
        return report

    simulation.advance = advance_then_interrupt


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The straight run, and the same run interrupted at SPLIT_STEP and restarted."""
    root = tmp_path_factory.mktemp("restart")
    case = Case.load("two-disc-collision", OVERRIDES)
    Simulation(case, out_dir=root / "straight", quiet=True).run()
    first = Simulation(case, out_dir=root / "split", quiet=True)
    interrupt_at(first, SPLIT_STEP)
    interrupted = first.run()
    drives_at_split = first.contacts.forcing.active.copy()
    half = root / "half"
    shutil.copytree(root / "split", half)  # the interrupted folder, for the other tests
    resumed = Simulation.restart(root / "split", quiet=True).run()
    return {
        "root": root,
        "straight": root / "straight",
        "split": root / "split",
        "half": half,
        "interrupted": interrupted,
        "resumed": resumed,
        "drives_at_split": drives_at_split,
    }


def assert_same_run(reference: Path, other: Path) -> None:
    for name in LOGS:
        assert filecmp.cmp(reference / name, other / name, shallow=False), name
    snapshots = [path for _, path in read_pvd(reference / "fields.pvd")]
    assert [p.name for _, p in read_pvd(other / "fields.pvd")] == [p.name for p in snapshots]
    for path in snapshots:
        assert filecmp.cmp(path, other / "fields" / path.name, shallow=False), path.name
    last, last_other = read_cell_data(snapshots[-1]), read_cell_data(other / "fields" / snapshots[-1].name)
    for name in ("p", "water", "solid", "id"):
        assert np.array_equal(last[name], last_other[name]), name
    with h5py.File(reference / "checkpoint.h5") as a, h5py.File(other / "checkpoint.h5") as b:
        for name in ("u", "v", "p", "water"):
            assert np.array_equal(a["flow"][name][()], b["flow"][name][()]), name
        assert a["flow"]["step"][()] == b["flow"]["step"][()] == STEPS


def test_the_collision_drive_runs_across_the_split(runs):
    assert runs["drives_at_split"].all()
    assert runs["interrupted"]["status"] == "interrupted" and runs["interrupted"]["steps"] == SPLIT_STEP
    assert "blockwave run --restart" in runs["interrupted"]["reason"]


def test_two_halves_via_restart_equal_the_straight_run_bit_for_bit(runs):
    assert runs["resumed"]["status"] == "ok" and runs["resumed"]["steps"] == STEPS
    assert_same_run(runs["straight"], runs["split"])
    straight = json.loads((runs["straight"] / "summary.json").read_text())
    assert runs["resumed"]["water_volume_error"] == straight["water_volume_error"]
    assert runs["resumed"]["water_moved_by_bodies"] == straight["water_moved_by_bodies"]


def test_frames_continue_their_numbering(runs):
    frames = sorted((runs["straight"] / "frames").iterdir())
    assert [p.name for p in sorted((runs["split"] / "frames").iterdir())] == [p.name for p in frames]
    for path in frames:
        assert np.array_equal(
            matplotlib.image.imread(path), matplotlib.image.imread(runs["split"] / "frames" / path.name)
        )


def test_interrupted_half_holds_a_checkpoint_and_says_interrupted(runs):
    summary = json.loads((runs["half"] / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["steps"] == SPLIT_STEP
    with h5py.File(runs["half"] / "checkpoint.h5") as checkpoint:
        assert checkpoint.attrs["step"] == SPLIT_STEP and checkpoint.attrs["version"] == 1
    assert not [p for p in runs["half"].iterdir() if p.name.startswith(".")]  # no temporary left behind


def test_gauge_plot_and_movie_are_written_and_redrawn(runs, capsys):
    folder = runs["split"]
    for name in ("gauges.png", "movie.mp4"):
        assert (folder / name).stat().st_size > 5_000, name
    assert (folder / "movie.mp4").read_bytes()[4:8] == b"ftyp"  # an MP4 container
    frame = matplotlib.image.imread(folder / "frames" / "frame_00003.png")
    for name in ("gauges.png", "movie.mp4"):
        (folder / name).unlink()
    (folder / "frames" / "frame_00003.png").unlink()
    assert cli.main(["plot", str(folder)]) == cli.EXIT_OK
    assert (folder / "gauges.png").is_file() and (folder / "movie.mp4").read_bytes()[4:8] == b"ftyp"
    assert np.array_equal(matplotlib.image.imread(folder / "frames" / "frame_00003.png"), frame)
    assert "figures redrawn" in capsys.readouterr().err


def test_sigint_to_a_running_command_then_restart_completes_it(tmp_path):
    """A real ``blockwave run`` process, interrupted at a random step; the restart, in
    another process, ends where the straight run, a third process, ended, bit for bit.
    (The reference is a fresh process too: in a process that has run SuperLU before, later
    PARDISO runs differ in the last bits, 6e-8 m/s after 30 steps here; see flow/linsolve.py.)"""
    out, straight = tmp_path / "cli", tmp_path / "straight"
    arguments = [sys.executable, "-m", "blockwave", "run", "two-disc-collision", "--quiet"]
    arguments += [f"--set={item}" for item in OVERRIDES if "movie" not in item]
    reference = subprocess.run(arguments + ["--out", str(straight)], capture_output=True, text=True, timeout=120)
    assert reference.returncode == 0, reference.stderr
    process = subprocess.Popen(arguments + ["--out", str(out)], stderr=subprocess.PIPE, text=True)
    series = out / "series.csv"
    deadline = time.monotonic() + 120
    while not (series.is_file() and series.read_text().count("\n") > 3) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and 0 < summary["steps"] < STEPS
    assert (out / "checkpoint.h5").is_file() and "Traceback" not in stderr
    restarted = subprocess.run(
        [sys.executable, "-m", "blockwave", "run", "--restart", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert restarted.returncode == 0, restarted.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"
    assert_same_run(straight, out)


def test_restart_with_a_later_end_continues_the_run(runs, tmp_path, capsys):
    folder = tmp_path / "longer"
    shutil.copytree(runs["straight"], folder)
    code = cli.main(["run", "--restart", str(folder), "--quiet", "--set", "time.end=0.07"])
    assert code == cli.EXIT_OK, capsys.readouterr().err
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["time"] == pytest.approx(0.07) and summary["steps"] > STEPS
    assert Case.load(folder / "case.toml").time.end == 0.07
    straight_rows = (runs["straight"] / "bodies.csv").read_text()
    assert (folder / "bodies.csv").read_text().startswith(straight_rows)


def corrupt(path: Path) -> None:
    path.write_bytes(b"not an hdf5 file")


def other_version(path: Path) -> None:
    with h5py.File(path, "a") as handle:
        handle.attrs["version"] = 99


def other_grid(folder: Path) -> None:
    case = folder / "case.toml"
    case.write_text(case.read_text().replace("cells = [56, 40]", "cells = [28, 20]"))


def shortened_log(folder: Path) -> None:
    (folder / "bodies.csv").write_text("t\n")


BAD_RESTARTS = [
    ("no folder", lambda folder: shutil.rmtree(folder), [], "restart error: {folder}: no such folder"),
    ("no case", lambda folder: (folder / "case.toml").unlink(), [], "restart error: {folder}/case.toml: missing"),
    (
        "no checkpoint",
        lambda folder: (folder / "checkpoint.h5").unlink(),
        [],
        "restart error: {folder}/checkpoint.h5: missing",
    ),
    (
        "not hdf5",
        lambda folder: corrupt(folder / "checkpoint.h5"),
        [],
        "restart error: {folder}/checkpoint.h5: not a readable HDF5 file",
    ),
    (
        "version",
        lambda folder: other_version(folder / "checkpoint.h5"),
        [],
        "restart error: {folder}/checkpoint.h5: format version 99; this blockwave reads version 1",
    ),
    (
        "other grid",
        other_grid,
        [],
        "restart error: {folder}/checkpoint.h5: written for domain.cells = [56, 40], but the case has [28, 20]",
    ),
    ("log cut short", shortened_log, [], "restart error: {folder}/bodies.csv: 2 bytes; the checkpoint expects"),
    (
        "earlier end",
        lambda folder: None,
        ["--set", "time.end=0.01"],
        "case error: time.end = 0.01: must be ≥ the checkpoint's time 0.042 s",
    ),
    (
        "other key",
        lambda folder: None,
        ["--set", "domain.cells=[28,20]"],
        'case error: --set = "domain.cells=[28,20]": a restart may change only time.end',
    ),
]


@pytest.mark.parametrize("label, spoil, extra, expected", BAD_RESTARTS, ids=[bad[0] for bad in BAD_RESTARTS])
def test_bad_restart_is_one_line_exit_2(runs, tmp_path, capsys, label, spoil, extra, expected):
    folder = tmp_path / "run"
    shutil.copytree(runs["half"], folder)
    spoil(folder)
    before = sorted(folder.rglob("*")) if folder.exists() else []
    code = cli.main(["run", "--restart", str(folder), "--quiet", *extra])
    stderr = capsys.readouterr().err
    assert code == cli.EXIT_BAD_INPUT
    assert stderr.startswith(expected.format(folder=folder)), stderr
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    assert (sorted(folder.rglob("*")) if folder.exists() else []) == before


@pytest.mark.parametrize(
    "arguments", [["run"], ["run", "sloshing", "--restart", "x"], ["run", "--restart", "x", "--out", "y"]]
)
def test_run_needs_a_case_or_a_restart_folder_not_both(capsys, arguments):
    with pytest.raises(SystemExit) as stop:
        cli.main(arguments)
    assert stop.value.code == cli.EXIT_BAD_INPUT
    assert capsys.readouterr().err.count("\n") == 1


def test_plot_of_a_folder_without_a_run_is_one_line(tmp_path, capsys):
    assert cli.main(["plot", str(tmp_path)]) == cli.EXIT_BAD_INPUT
    assert (
        capsys.readouterr().err == f"plot error: {tmp_path}/case.toml: missing;"
        " expected the copy of the case every blockwave run writes first\n"
    )
