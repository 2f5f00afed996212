"""The thread count of the parallel kernels: the same states bit for bit on 1 and 2 threads (both
schemes, with a body, on a grid large enough for the parallel sweeps), a restart on another
count continuing bit for bit, and bad counts refused in one line.

Bit for bit, not within a tolerance: every cell is computed by the same expressions whichever
thread holds its row, and every sum over the grid adds each row, then the rows, in one order
(:mod:`blockwave.threads`), so any difference is a defect. The 2-thread runs are made in a child
process with ``NUMBA_NUM_THREADS=2``, so they have two threads on any machine.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from blockwave import cli
from blockwave.case import Case, CaseError
from blockwave.constants import PARALLEL_CELLS
from blockwave.simulation import Simulation
from blockwave.threads import available_threads, load_tbb

# the disc entering water on 144 x 144 cells: above PARALLEL_CELLS, so the multigrid's finest level
# runs the parallel sweeps; SuperLU, since PARDISO's last bits depend on its own thread count
CELLS = (144, 144)
OVERRIDES = [f"domain.cells=[{CELLS[0]},{CELLS[1]}]", 'solver.linear="superlu"', "output.fields=false"]
STEPS = {"projection": 12, "augmented-lagrangian": 3}
SPLIT_STEP = 6  # of the restarted run's 12


def state_digests(threads: int) -> dict[str, str]:
    """SHA-256 of the flow and the body after STEPS steps of each scheme on ``threads`` threads."""
    digests = {}
    for scheme, steps in STEPS.items():
        case = Case.load("disc-water-entry", [*OVERRIDES, f'solver.scheme="{scheme}"', f"solver.threads={threads}"])
        simulation = Simulation(case, quiet=True)
        for _ in range(steps):
            simulation.advance(simulation.next_dt())
        flow, bodies = simulation.state, simulation.ensemble.state
        digest = hashlib.sha256()
        for array in (flow.u, flow.v, flow.p, flow.water, [flow.t], bodies.X, bodies.V, bodies.angle, bodies.omega):
            digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
        digests[scheme] = digest.hexdigest()
    return digests


def test_the_grid_is_large_enough_for_the_parallel_sweeps():
    assert CELLS[0] * CELLS[1] >= PARALLEL_CELLS


@pytest.mark.slow  # about 10 s each: a child process's start-up and the augmented Lagrangian's factorisations
@pytest.mark.parametrize("layer", ["default", "omp"])
def test_one_and_two_threads_give_the_same_states_bit_for_bit(layer):
    """On Numba's default threading layer (TBB, where the wheel loads) and on OpenMP alike."""
    one = state_digests(1)
    program = (
        f"import json, sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); from test_threads import state_digests;"
        " import numba; print(json.dumps([state_digests(2), numba.threading_layer()]))"
    )
    environment = {**os.environ, "NUMBA_NUM_THREADS": "2", "MKL_NUM_THREADS": "1", "NUMBA_THREADING_LAYER": layer}
    child = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, env=environment)
    assert child.returncode == 0, child.stderr[-2000:]
    two, used = json.loads(child.stdout.splitlines()[-1])
    assert two == one
    assert used == ("tbb" if layer == "default" and load_tbb() else "omp")


@pytest.mark.slow  # about 7 s on a loaded machine: three runs and their energy plots
@pytest.mark.skipif(available_threads() < 2, reason="needs NUMBA_NUM_THREADS >= 2 in this process")
def test_a_restart_on_another_thread_count_continues_bit_for_bit(tmp_path):
    """Half the run on 1 thread, interrupted (SIGINT after step 6), restarted with --threads 2:
    the checkpoint at the end equals that of the straight run on 2 threads."""
    overrides = [*OVERRIDES, 'solver.scheme="projection"', "time.end=0.024", "output.frames=false", "output.gauges=[]"]
    Simulation(Case.load("disc-water-entry", [*overrides, "solver.threads=2"]), tmp_path / "straight", True).run()
    first = Simulation(Case.load("disc-water-entry", [*overrides, "solver.threads=1"]), tmp_path / "split", True)
    advance = first.advance

    def advance_then_interrupt(dt):
        report = advance(dt)
        if first.state.step == SPLIT_STEP:
            os.kill(os.getpid(), signal.SIGINT)
        return report

    first.advance = advance_then_interrupt
    assert first.run()["status"] == "interrupted"
    assert cli.main(["run", "--restart", str(tmp_path / "split"), "--threads", "2", "--quiet"]) == cli.EXIT_OK
    with h5py.File(tmp_path / "straight" / "checkpoint.h5") as a, h5py.File(tmp_path / "split" / "checkpoint.h5") as b:
        assert a["flow"]["step"][()] == b["flow"]["step"][()] > SPLIT_STEP
        for name in ("u", "v", "p", "water"):
            assert np.array_equal(a["flow"][name][()], b["flow"][name][()]), name


@pytest.mark.parametrize("threads", [-1, available_threads() + 1])
def test_a_thread_count_numba_cannot_run_is_one_case_error(threads):
    with pytest.raises(CaseError) as error:
        Case.load("dam-break", [f"solver.threads={threads}"]).check_runnable()
    message = str(error.value)
    assert message.startswith(f"case error: solver.threads = {threads}:") and "\n" not in message


@pytest.mark.parametrize("value", ["-1", "two", str(available_threads() + 1)])
def test_a_bad_threads_flag_is_one_line_exit_2(capsys, tmp_path, value):
    with pytest.raises(SystemExit) as leaving:
        cli.main(["run", "dam-break", "--out", str(tmp_path / "run"), "--threads", value])
    error = capsys.readouterr().err
    assert leaving.value.code == cli.EXIT_BAD_INPUT and error.count("\n") == 1
    assert "--threads" in error and value in error
    assert not (tmp_path / "run").exists()
