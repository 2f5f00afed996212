"""Linear-solver backends on real augmented-Lagrangian momentum matrices (flow/linsolve.py)."""

import gc
import importlib.util
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from blockwave.case import Case, CaseError
from blockwave.flow.linsolve import (
    BACKENDS,
    RELATIVE_RESIDUAL,
    NotConverged,
    factorize,
    linear_solver,
    require_finite,
)
from blockwave.simulation import Simulation
from blockwave.threads import available_threads

STEPS = 4
MINIMAL = 'name = "x"\n[domain]\nsize = [1.0, 0.5]\ncells = [20, 10]\n[time]\nend = 0.1\n'
NEEDS = {"pardiso": "pypardiso", "pardiso-refined": "pypardiso"}


def _available(backend: str) -> bool:
    module = NEEDS.get(backend)
    return module is None or importlib.util.find_spec(module) is not None


AVAILABLE = [
    pytest.param(b, marks=pytest.mark.skipif(not _available(b), reason=f"{NEEDS.get(b)} not installed"))
    for b in BACKENDS
]


class Recorder:
    """Passes through to a backend and keeps every step's matrix with its Uzawa right-hand sides."""

    def __init__(self, solver):
        self.solver = solver
        self.systems: list[tuple] = []

    def factorize(self, matrix):
        factors = self.solver.factorize(matrix)
        rhs = []
        self.systems.append((matrix, rhs))

        class Recording:
            def solve(self, b, x0=None):
                rhs.append(b.copy())
                return factors.solve(b, x0)

        return Recording()


def _dam_break(backend: str) -> Simulation:
    return Simulation(
        Case.load("dam-break", ["domain.cells=[24,24]", "output.fields=false", f"solver.linear='{backend}'"]),
        out_dir=None,
        quiet=True,
    )


def _run(backend: str) -> tuple[Simulation, list[int]]:
    simulation = _dam_break(backend)
    iterations = [simulation.advance(simulation.next_dt()).iterations for _ in range(STEPS)]
    return simulation, iterations


@pytest.fixture(scope="module")
def systems():
    """Momentum matrices and right-hand sides of the first steps of a 24^2 dam break."""
    simulation = _dam_break("superlu")
    recorder = simulation.scheme.settings.solver = Recorder(simulation.scheme.settings.solver)
    for _ in range(STEPS):
        simulation.advance(simulation.next_dt())
    return recorder.systems


def _relative_residual(matrix, x, b) -> float:
    return float(np.linalg.norm(matrix @ x - b) / np.linalg.norm(b))


@pytest.mark.parametrize("backend", AVAILABLE)
def test_every_backend_solves_a_dam_break_matrix(systems, backend):
    matrix, rhs = systems[-1]
    factors = factorize(matrix, backend)
    for b in rhs:
        assert _relative_residual(matrix, factors.solve(b), b) <= RELATIVE_RESIDUAL


@pytest.mark.parametrize("backend", AVAILABLE)
def test_a_backend_kept_across_steps_still_solves_each_new_matrix(systems, backend):
    # what a run does: one solver, a new matrix every step (superlu-reuse then solves with old factors)
    solver = linear_solver(backend)
    for matrix, rhs in systems:
        factors = solver.factorize(matrix)
        x = None
        for b in rhs:
            x = factors.solve(b, x)
            assert _relative_residual(matrix, x, b) <= RELATIVE_RESIDUAL


@pytest.fixture(scope="module")
def reference_run():
    return _run("superlu")


@pytest.mark.parametrize("backend", AVAILABLE)
def test_the_al_step_gives_the_same_velocity_with_every_backend(reference_run, backend):
    # Every solve is within RELATIVE_RESIDUAL = 1e-10 of exact; the Uzawa iterates then agree to about
    # that, relative (measured: 1e-10 to 5e-10 at 128^2, bench_linear.py). 1e-8 leaves a factor 20 for
    # the ill-conditioning of the r = 1e4 grad-div block at other grids, and is 1e3 below the change of
    # the velocity in one step here.
    reference, reference_iterations = reference_run
    simulation, iterations = _run(backend)
    assert iterations == reference_iterations
    for mine, theirs in ((simulation.state.u, reference.state.u), (simulation.state.v, reference.state.v)):
        assert np.max(np.abs(mine - theirs)) <= 1e-8 * np.max(np.abs(theirs))
    assert simulation.state.water.sum() == pytest.approx(reference.state.water.sum(), rel=1e-12)


def test_an_unknown_backend_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="unknown linear-solver backend 'mumps'; available: .*superlu"):
        linear_solver("mumps")


def test_the_case_file_lists_the_backends_in_one_line():
    with pytest.raises(CaseError) as error:
        Case.from_text(MINIMAL + '[solver]\nlinear = "mumps"\n')
    message = str(error.value)
    assert "\n" not in message and 'solver.linear = "mumps": must be one of' in message
    assert all(f"'{backend}'" in message for backend in BACKENDS)


def test_the_default_backend_is_pardiso():
    assert Case.from_text(MINIMAL).solver.linear == "pardiso"


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_system_that_is_not_finite_is_refused_before_any_backend(bad):
    values = np.array([1.0, bad, 3.0])
    with pytest.raises(NotConverged, match="the momentum matrix holds values that are not finite"):
        require_finite(values, "momentum matrix")
    require_finite(np.array([1.0, -1e308]), "momentum matrix")  # large but finite: no refusal


PARDISO_ONLY = pytest.mark.skipif(not _available("pardiso"), reason="pypardiso not installed")


@PARDISO_ONLY
@pytest.mark.skipif(available_threads() < 2 or "MKL_NUM_THREADS" in os.environ, reason="needs 2 threads for MKL")
def test_pardiso_follows_the_run_threads_and_solves_after_they_change(systems):
    # MKL's count is the process's; PARDISO's two-level factorisation plans for the threads of its
    # analysis, and factors made on fewer threads than the plan solved this run's first step to 1e81 m/s
    solver = linear_solver("pardiso")
    before = numba.get_num_threads()
    try:
        for threads in (2, 1, 2):
            numba.set_num_threads(threads)
            for matrix, rhs in systems[:2]:
                factors = solver.factorize(matrix)
                assert solver._mkl.libmkl.MKL_Get_Max_Threads() == threads
                for b in rhs:
                    assert _relative_residual(matrix, factors.solve(b), b) <= RELATIVE_RESIDUAL
    finally:
        numba.set_num_threads(before)


def _digest_on_two_threads() -> str:
    """SHA-256 of u, v, p and the water after 6 augmented-Lagrangian steps of the 48² dam break with
    obstacle, in a child process with two threads for Numba and MKL."""
    program = (
        "import hashlib, numpy as np; from blockwave.case import Case; from blockwave.simulation import Simulation;"
        "s = Simulation(Case.load('dam-break-obstacle', ['domain.cells=[48,48]', 'output.fields=false',"
        " 'time.cfl=0.9', 'time.dt_max=0.01']), quiet=True); [s.advance(s.next_dt()) for _ in range(6)];"
        "print(hashlib.sha256(b''.join(np.ascontiguousarray(a).tobytes()"
        " for a in (s.state.u, s.state.v, s.state.p, s.state.water))).hexdigest())"
    )
    environment = {key: value for key, value in os.environ.items() if key != "MKL_NUM_THREADS"}
    environment["NUMBA_NUM_THREADS"] = "2"
    child = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, env=environment)
    assert child.returncode == 0, child.stderr[-2000:]
    return child.stdout.split()[-1]


@PARDISO_ONLY
@pytest.mark.slow  # two child processes, about 4 s each
def test_pardiso_on_two_threads_gives_the_same_bits_in_every_run():
    # what a restart on the same threads relies on; MKL's default one-level factorisation fails it
    assert _digest_on_two_threads() == _digest_on_two_threads()


@PARDISO_ONLY
@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")
def test_a_pardiso_solver_freed_before_any_factorisation_raises_nothing():
    # a run's scheme is built before its first step: MKL fails (-2) to free a two-level handle never analysed
    solver = linear_solver("pardiso")
    del solver
    gc.collect()
