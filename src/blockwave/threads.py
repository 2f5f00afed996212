"""The threads the parallel kernels run on, and why their number never changes a result.

The kernels of a step (the multigrid's smoother, residual and transfers, the CG's updates and
inner products, the predictor and its padding, the projection's face passes, the materials'
mixing, the VOF's lines and sweeps, the time-step bounds and the run's checks) are
``@njit(cache=True, parallel=True)`` with ``prange`` over the rows (or columns) of the grid:
each row's cells are computed by the same expressions in the same order as a serial loop, so a
cell's value does not depend on which thread computed it; a sum over the grid (CG's inner
products, a mean) adds each row's cells in order, a row per thread, then the rows' sums in
order on one thread, and a maximum is taken per row and then over the rows
(:mod:`blockwave.reductions`). Numba's static schedule splits the rows among the threads; the
answers are bit for bit the same for every thread count, so a run restarts bit for bit on any
number of threads. MKL PARDISO, the augmented Lagrangian's default linear solver, runs on the
same count (:mod:`blockwave.flow.linsolve`); its bits are the same in every run on one count and
differ from one count to another, so that scheme restarts bit for bit on the run's count. A
level or field of fewer than :data:`~blockwave.constants.PARALLEL_CELLS` cells runs the serial
form of a kernel: waking the threads costs a few microseconds per kernel, more than a sweep over
a few thousand cells.

The count: ``blockwave run --threads N``, else the case's ``[solver] threads``, else (0) all
that Numba may use, ``NUMBA_NUM_THREADS`` (default: the machine's cores). A study's points run
on one thread each (:mod:`blockwave.study.runner`): its workers already fill the cores.
Threading layer: Numba's default choice, TBB (Intel oneTBB) where it loads, else OpenMP,
else its own workqueue. The ``tbb`` wheel (a dependency on x86-64 Linux, MKL's too) puts
``libtbb.so.12`` in the environment's ``lib`` folder, off the dynamic linker's path, where
Numba's TBB layer does not find it: :func:`use_threads` loads it from there first
(:func:`load_tbb`; elsewhere, or without the wheel, Numba takes OpenMP). TBB's idle
workers spin briefly and then sleep: a parallel region costs 4.5 us to start where OpenMP's
sleeping threads take 9.3 us and spinning ones 1.7 us, and spinning threads take the cores
that the threads with work wait for when other processes share them (2 cores, one busy: 2
spinning threads ran at 0.61 of one thread, TBB's at 0.93). Idle, 2 threads against 1 run the
projection at 512 x 256 1.68 times faster on TBB, 1.49 on OpenMP's sleeping threads, at 256 x 128
1.40 and 1.22 (best of 4, ``benchmarks/bench_threads.py --layers default omp``,
docs/measurements.md). Under OpenMP (``NUMBA_THREADING_LAYER = "omp"``, or no TBB) the idle
threads sleep at once (``OMP_WAIT_POLICY=passive``, unless the environment sets it or
``GOMP_SPINCOUNT``).
"""

from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path

from .case.errors import CaseError

WAIT_POLICY = "passive"  # OpenMP's idle threads sleep at once (module docstring)

THREADS_KEY = "solver.threads"
TBB_LIBRARY = {"linux": "libtbb.so.12"}  # the name Numba's TBB layer loads, where the wheel is a dependency


def available_threads() -> int:
    """The most threads Numba may run: ``NUMBA_NUM_THREADS``, by default the machine's cores."""
    from numba import config  # with the run: the case and the CLI load without Numba

    return int(config.NUMBA_NUM_THREADS)


def check_threads(requested: int, key: str = THREADS_KEY) -> None:
    """Refuse a thread count Numba cannot run (``key``: the case key or CLI flag that gave it)."""
    most = available_threads()
    if not 0 <= requested <= most:
        raise CaseError(key, requested, f"0 (all {most}) or 1 to {most}, the threads Numba may use (NUMBA_NUM_THREADS)")


def load_tbb() -> bool:
    """Load the ``tbb`` wheel's library from the environment's ``lib`` folder, so that Numba's
    TBB layer, which asks the dynamic linker for it by name, finds it loaded; whether it is."""
    name = TBB_LIBRARY.get(sys.platform)
    library = Path(sys.prefix) / "lib" / name if name else None
    if library is None or not library.is_file():
        return False
    try:
        ctypes.CDLL(str(library), mode=ctypes.RTLD_GLOBAL)
    except OSError:  # a library this machine cannot load: Numba falls back to OpenMP
        return False
    return True


def use_threads(requested: int) -> int:
    """Run the parallel kernels on ``requested`` threads (0: all Numba may use); returns the count."""
    if "GOMP_SPINCOUNT" not in os.environ:
        os.environ.setdefault("OMP_WAIT_POLICY", WAIT_POLICY)  # read when OpenMP's threads start, below
    load_tbb()  # before Numba picks its threading layer, when the threads start below
    import numba

    check_threads(requested)
    count = requested or available_threads()
    numba.set_num_threads(count)
    return count
