"""Linear-algebra backends for the augmented-Lagrangian momentum matrix.

The augmented-Lagrangian step assembles one momentum matrix per time step and solves it
3-20 times (one Uzawa iteration each), so a backend is "prepare, then many solves".
A backend is a stateful :class:`LinearSolver` (``linear_solver(name)``), created once per
run and asked for ``factorize(A)`` every step: it may keep what it learnt from the
previous steps (a symbolic analysis, old factors). ``factorize(A, name)`` is the one-shot
form. ``Factorization.solve(b, x0)`` takes the latest Uzawa iterate as a start; direct
backends ignore it. Every backend returns a solution with relative residual
``|b - A x| / |b| <= RELATIVE_RESIDUAL``: the direct ones reach 4e-12 on dam-break
matrices from 32^2 to 256^2, the iterative ones stop at :data:`KRYLOV_RTOL`.

* ``"pardiso"`` (default): Intel MKL PARDISO (Schenk & Gärtner 2004, Future Gener.
  Comput. Syst. 20, 475) through pypardiso, real non-symmetric (mtype 11), METIS
  ordering, pivot perturbation 1e-13, no iterative refinement, no scaling or matching
  (they would tie the factors to the first step's values, see PARDISO_IPARM): a
  substitution leaves a relative residual of 2e-16 on the 48² and 88² dam-break matrices,
  the Uzawa counts and velocities are those with one refinement step (docs/measurements.md),
  and it costs 70 % of a refined solve. ``"pardiso-refined"``: the same with one refinement step. A
  run is then bit-reproducible from process to process, restarts included; but in a
  process that has used SuperLU before, later PARDISO runs differ in the last bits (6e-8
  m/s after 30 steps of two-disc-collision: state the two libraries' threading runtimes
  share), so compare runs made in fresh processes. The matrix pattern is the same every
  step (the operator fixes the CSR slots), so the ordering and symbolic factorisation
  (phase 11) are done once and each step only refactorises numerically (phase 22); a
  solve is phase 33 alone. MKL is called directly with the 1-based int32 indices made
  once per pattern. PARDISO runs on the run's threads (``[solver] threads``, unless
  ``MKL_NUM_THREADS`` says otherwise) with its two-level factorisation (``iparm[23] = 1``):
  measured, the same bits in every run on a given count, and from one count to another
  different bits in the last places (docs/measurements.md gives the size).
* ``"superlu"``: sparse LU with partial pivoting (Li 2005, ACM TOMS 31, 302) through
  :func:`scipy.sparse.linalg.splu`, ordering ``MMD_AT_PLUS_A`` (minimum degree on
  A + A^T), diagonal pivot threshold 0.01 and SymmetricMode: the matrix is structurally
  symmetric and diagonally heavy.
* ``"superlu-reuse"``: the SuperLU factors of an earlier step's matrix precondition
  GMRES (Saad & Schultz 1986, SIAM J. Sci. Stat. Comput. 7, 856) on the current one,
  started from the latest Uzawa iterate; when a solve needs more than
  :data:`REUSE_KRYLOV_MAX` iterations the current matrix is refactorised and solved
  directly.
* ``"ilu-gmres"``: incomplete LU (SuperLU's ILUTP, drop tolerance 1e-5, fill factor 20)
  as the GMRES preconditioner, rebuilt every step. A solve that does not reach
  :data:`KRYLOV_RTOL` raises :class:`NotConverged` (the run ends ``diverged``).

A system with entries that are not finite is refused before any backend sees it
(:func:`require_finite`, :class:`NotConverged`): a run whose numbers overflowed ends
``diverged`` at once instead of in minutes of PARDISO pivoting on NaNs.

The speeds of the backends, and the solvers measured and not offered (algebraic multigrid,
UMFPACK): docs/measurements.md.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys
import weakref
from collections.abc import Callable
from typing import Protocol

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import LinearOperator, gmres, spilu, splu

from ..constants import LINEAR_BACKEND

RELATIVE_RESIDUAL = 1e-10  # what every backend guarantees on dam-break matrices (tests/test_linsolve.py)
KRYLOV_RTOL = 1e-11  # iterative backends stop at |b - A x| <= KRYLOV_RTOL |b|, the direct solvers' level
KRYLOV_PASS_REDUCTION = 1e-4  # asked of one GMRES pass, above its round-off floor (see _gmres)
REUSE_KRYLOV_MAX = 10  # GMRES iterations with old factors before "superlu-reuse" refactorises
ILU_KRYLOV_MAX = 200
ILU_DROP_TOLERANCE = 1e-5
ILU_FILL_FACTOR = 20
MKL_THREADING_INTEL = 0  # mkl_set_threading_layer: the Intel OpenMP layer, MKL's own default
# iparm[0] = 1: own settings; [1] = 2: METIS; [9] = 13: pivot perturbation 1e-13 (MKL's default for mtype 11);
# [10] = 0, [12] = 0: no scaling, no weighted matching. MKL computes those two from the matrix values in the
# analysis (phase 11), which runs once per pattern, so the factors would depend on the first step's values and a
# restarted run would leave the uninterrupted one in the last bits. Without them the analysis depends on the
# pattern alone; the matrix is diagonally heavy. [23] = 1: the two-level factorisation, whose results on
# several threads are the same bits from run to run (the default one-level factorisation's are not) and which
# is the faster on 2 threads (docs/measurements.md).
# iparm[7], the steps of iterative refinement, is the backend's: none for "pardiso", one for "pardiso-refined".
PARDISO_IPARM_SLOTS = (0, 1, 9, 10, 12, 23)
PARDISO_IPARM = (1, 2, 13, 0, 0, 1)
SUPERLU_OPTIONS = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.01, "options": {"SymmetricMode": True}}


class Factorization(Protocol):
    def solve(self, b: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray: ...


class LinearSolver(Protocol):
    factorizations: int  # numerical factorisations so far
    krylov_iterations: int  # Krylov iterations so far (0 for direct backends)

    def factorize(self, matrix: csr_matrix) -> Factorization: ...


class _Solve:
    """A :class:`Factorization` from a function of ``(b, x0)``."""

    def __init__(self, function: Callable[[np.ndarray, np.ndarray | None], np.ndarray]):
        self._function = function

    def solve(self, b: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
        return self._function(b, x0)


def _superlu_factors(matrix: csr_matrix):
    return splu(matrix.tocsc(), **SUPERLU_OPTIONS)


def _gmres(matrix: csr_matrix, b: np.ndarray, x0, preconditioner, max_iterations: int) -> tuple[np.ndarray, int, bool]:
    """GMRES with iterative refinement until ``|b - A x| <= KRYLOV_RTOL |b|``; returns (x, iterations, converged).

    scipy's GMRES is left-preconditioned: it stops on the preconditioned residual, whose
    round-off floor leaves the true residual near 1e-10 on these matrices (K = 1e4 makes
    them stiff). Each pass therefore asks only :data:`KRYLOV_PASS_REDUCTION` of the true
    residual it starts from, and the next pass restarts from the true residual.
    """
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=np.float64)
    target = KRYLOV_RTOL * np.linalg.norm(b)
    operator = LinearOperator(matrix.shape, preconditioner)
    count = [0]

    def tally(_):
        count[0] += 1

    while count[0] < max_iterations:
        residual = b - matrix @ x
        size = np.linalg.norm(residual)
        if size <= target:
            return x, count[0], True
        correction, _ = gmres(
            matrix,
            residual,
            rtol=max(target / size, KRYLOV_PASS_REDUCTION),
            atol=0.0,
            restart=max_iterations - count[0],
            maxiter=1,
            M=operator,
            callback=tally,
            callback_type="pr_norm",
        )
        x += correction
    return x, count[0], np.linalg.norm(b - matrix @ x) <= target


class SuperLU:
    """SuperLU, factorised afresh every step."""

    def __init__(self):
        self.factorizations = 0
        self.krylov_iterations = 0

    def factorize(self, matrix: csr_matrix) -> Factorization:
        self.factorizations += 1
        factors = _superlu_factors(matrix)
        return _Solve(lambda b, x0: factors.solve(b))


class Pardiso:
    """MKL PARDISO; the symbolic analysis is kept while the CSR pattern stays the same.

    MKL is called directly (the library and the handle of pypardiso's ``PyPardisoSolver``):
    the 1-based int32 index arrays and the pointers that stay put are made once per pattern,
    not converted again on every call as ``_call_pardiso`` does.
    """

    def __init__(self, refinement_steps: int = 0):
        _locate_mkl()
        from pypardiso import PyPardisoSolver  # optional dependency (x86-64 only)
        from pypardiso.pardiso_wrapper import PyPardisoError

        self._mkl = PyPardisoSolver(mtype=11)
        self._error = PyPardisoError
        self._mkl.iparm[list(PARDISO_IPARM_SLOTS)] = PARDISO_IPARM
        self._mkl.iparm[7] = refinement_steps
        self._pattern: tuple[np.ndarray, np.ndarray] | None = None
        self._threads = 0  # MKL's threads at the analysis
        self._arguments: tuple | None = None
        self._release = None  # frees MKL's memory once there is some: freeing a handle never analysed fails
        self.factorizations = 0
        self.krylov_iterations = 0

    def _set_run_threads(self) -> int:
        """Set MKL to the run's threads (:mod:`blockwave.threads`), unless ``MKL_NUM_THREADS`` sets its
        own, and return the count. Set at every factorisation, as MKL's count is one for the whole
        process; the analysis is redone when it changes, since the two-level factorisation's plan
        is made for the threads of the analysis (factors on fewer threads than that plan are wrong)."""
        if "MKL_NUM_THREADS" not in os.environ:
            import numba

            self._mkl.libmkl.MKL_Set_Num_Threads(numba.get_num_threads())
        return int(self._mkl.libmkl.MKL_Get_Max_Threads())

    def _same_pattern(self, matrix: csr_matrix) -> bool:
        if self._pattern is None:
            return False
        indptr, indices = self._pattern
        return np.array_equal(indptr, matrix.indptr) and np.array_equal(indices, matrix.indices)

    def _bind(self, matrix: csr_matrix) -> None:
        """The arguments of every call on this pattern; the 1-based indices kept alive with them."""
        mkl, int32 = self._mkl, ctypes.POINTER(ctypes.c_int32)
        ia, ja = matrix.indptr.astype(np.int32) + 1, matrix.indices.astype(np.int32) + 1
        self._pattern = (matrix.indptr.copy(), matrix.indices.copy())
        self._arguments = (
            ia,
            ja,
            mkl.pt.ctypes.data_as(ctypes.POINTER(mkl._pt_type[0])),
            ctypes.c_int32(1),
            ctypes.c_int32(mkl.mtype),
            ctypes.c_int32(matrix.shape[0]),
            ia.ctypes.data_as(int32),
            ja.ctypes.data_as(int32),
            mkl.perm.ctypes.data_as(int32),
            mkl.iparm.ctypes.data_as(int32),
            ctypes.c_int32(mkl.msglvl),
        )

    def _call(self, phase: int, matrix: csr_matrix, b: np.ndarray) -> np.ndarray:
        """``_call_pardiso`` of pypardiso on the bound pattern: b (n,) or (n, nrhs), Fortran order."""
        _, _, pt, one, mtype, n, ia, ja, perm, iparm, msglvl = self._arguments
        b = np.asfortranarray(b, dtype=np.float64)
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        self._mkl._mkl_pardiso(
            pt,
            ctypes.byref(one),
            ctypes.byref(one),
            ctypes.byref(mtype),
            ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(n),
            matrix.data.ctypes.data,
            ia,
            ja,
            perm,
            ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),
            iparm,
            ctypes.byref(msglvl),
            b.ctypes.data,
            x.ctypes.data,
            ctypes.byref(error),
        )
        if error.value != 0:
            raise self._error(error.value)
        return np.ascontiguousarray(x)

    def factorize(self, matrix: csr_matrix) -> Factorization:
        matrix = matrix if matrix.has_sorted_indices else matrix.sorted_indices()
        matrix = matrix.astype(np.float64, copy=False)
        threads = self._set_run_threads()
        if threads != self._threads or not self._same_pattern(matrix):
            self._bind(matrix)
            self._call(11, matrix, np.zeros(matrix.shape[0]))
            self._threads = threads
            self._release = self._release or weakref.finalize(self, self._mkl.free_memory, True)
        self._call(22, matrix, np.zeros(matrix.shape[0]))
        self.factorizations += 1
        return _Solve(lambda b, x0: self._call(33, matrix, b))


def _locate_mkl() -> None:
    """Tell pypardiso where MKL's runtime is (``PYPARDISO_MKL_RT``) when it lies in this
    environment's ``lib``, as pip installs it: pypardiso would otherwise search the whole
    environment's tree for it, twice (on import and per solver), a second or more. MKL is set to
    its Intel OpenMP layer before its first call (unless ``MKL_THREADING_LAYER`` says otherwise):
    its runtime picks the GNU layer, whatever the environment says, once Numba's OpenMP threads
    (:mod:`blockwave.threads`) have loaded libgomp, and PARDISO's answers differ between the two
    layers in the last bits, even on one thread."""
    if "PYPARDISO_MKL_RT" not in os.environ:
        found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
        if found:
            os.environ["PYPARDISO_MKL_RT"] = found[0]
    if "PYPARDISO_MKL_RT" in os.environ and "MKL_THREADING_LAYER" not in os.environ:
        ctypes.CDLL(os.environ["PYPARDISO_MKL_RT"]).MKL_Set_Threading_Layer(MKL_THREADING_INTEL)


class SuperLUReuse:
    """Old SuperLU factors as the GMRES preconditioner; refactorise when GMRES needs too many iterations."""

    def __init__(self):
        self._factors = None
        self._matrix: csr_matrix | None = None
        self._exact = False
        self.factorizations = 0
        self.krylov_iterations = 0

    def _refactorize(self) -> None:
        self._factors = _superlu_factors(self._matrix)
        self._exact = True
        self.factorizations += 1

    def factorize(self, matrix: csr_matrix) -> Factorization:
        self._matrix = matrix
        self._exact = False
        if self._factors is None or self._factors.shape != matrix.shape:
            self._refactorize()
        return self

    def solve(self, b: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
        if not self._exact:
            x, iterations, converged = _gmres(self._matrix, b, x0, self._factors.solve, REUSE_KRYLOV_MAX)
            self.krylov_iterations += iterations
            if converged:
                return x
            self._refactorize()
        return self._factors.solve(b)


class NotConverged(RuntimeError):
    """No solution: an iterative backend did not reach its tolerance, or the system is not finite;
    the message says which and how to avoid it."""


def require_finite(values: np.ndarray, what: str) -> None:
    """:class:`NotConverged` if ``values`` (a matrix's entries, a right-hand side) hold NaN or ±inf:
    no backend solves such a system, and a direct one may spend minutes failing to (MKL
    PARDISO's pivoting and refinement on NaNs)."""
    if not np.all(np.isfinite(values)):
        raise NotConverged(f"the {what} holds values that are not finite: the flow has left the range of floats")


class ILUGMRES:
    """GMRES preconditioned by an incomplete LU of the current matrix."""

    def __init__(self):
        self.factorizations = 0
        self.krylov_iterations = 0

    def factorize(self, matrix: csr_matrix) -> Factorization:
        ilu = spilu(matrix.tocsc(), drop_tol=ILU_DROP_TOLERANCE, fill_factor=ILU_FILL_FACTOR, **SUPERLU_OPTIONS)
        self.factorizations += 1
        return _Solve(lambda b, x0: self._solve(matrix, ilu, b, x0))

    def _solve(self, matrix: csr_matrix, ilu, b: np.ndarray, x0) -> np.ndarray:
        x, iterations, converged = _gmres(matrix, b, x0, ilu.solve, ILU_KRYLOV_MAX)
        self.krylov_iterations += iterations
        if not converged:
            raise NotConverged(
                f"ILU-preconditioned GMRES did not reach {KRYLOV_RTOL:g} in {ILU_KRYLOV_MAX} iterations;"
                ' use [solver] linear = "pardiso" or "superlu"'
            )
        return x


BACKENDS: dict[str, Callable[[], LinearSolver]] = {
    "pardiso": Pardiso,
    "pardiso-refined": lambda: Pardiso(refinement_steps=1),
    "superlu": SuperLU,
    "superlu-reuse": SuperLUReuse,
    "ilu-gmres": ILUGMRES,
}
DEFAULT_BACKEND = LINEAR_BACKEND


def linear_solver(backend: str = DEFAULT_BACKEND) -> LinearSolver:
    """A fresh stateful solver of the named backend; call ``.factorize(A)`` once per step."""
    try:
        factory = BACKENDS[backend]
    except KeyError:
        raise ValueError(f"unknown linear-solver backend {backend!r}; available: {sorted(BACKENDS)}") from None
    return factory()


def factorize(matrix: csr_matrix, backend: str = DEFAULT_BACKEND) -> Factorization:
    """Factorise ``matrix`` once with the named backend; the result has ``.solve(b, x0=None)``."""
    return linear_solver(backend).factorize(matrix)
