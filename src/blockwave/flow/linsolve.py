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
  ordering, pivot perturbation 1e-13, no scaling or matching (they would tie the factors to the
  first step's values, see PARDISO_IPARM). A run is then bit-reproducible from process to
  process, restarts included; but in a process that has used SuperLU before, later PARDISO
  runs differ in the last bits (6e-8 m/s after 30 steps of two-disc-collision: state the two
  libraries' threading runtimes share), so compare runs made in fresh processes.
  The matrix pattern is the same every step (the operator fixes the CSR slots), so the
  ordering and symbolic factorisation (phase 11) are done once and each step only
  refactorises numerically (phase 22); a solve is phase 33 alone. MKL is called directly
  with the 1-based int32 indices made once per pattern (pypardiso's ``_call_pardiso``
  converted both index arrays on every call): a solve of the 48^2 dam break with obstacle
  (4704 unknowns, 3.0e5 nonzeros in the factors) 0.47 ms against 0.51 ms, 88^2 (15664,
  1.3e6) 1.66 against 1.80 ms; the same solutions bit for bit. Its one refinement step is
  about 30 % of a solve (0.30 and 1.30 ms without it).
* ``"superlu"``: sparse LU with partial pivoting (Li 2005, ACM TOMS 31, 302) through
  :func:`scipy.sparse.linalg.splu`, ordering ``MMD_AT_PLUS_A`` (minimum degree on
  A + A^T), diagonal pivot threshold 0.01 and SymmetricMode: the matrix is structurally
  symmetric and diagonally heavy. 128^2: factorisation 0.18 s, fill 4.1 M against 0.27 s
  and 5.7 M for COLAMD; 256 x 128: 0.47 s, 9.0 M against 0.69 s and 13.2 M.
* ``"superlu-reuse"``: the SuperLU factors of an earlier step's matrix precondition
  GMRES (Saad & Schultz 1986) on the current one, started from the latest Uzawa iterate;
  when a solve needs more than :data:`REUSE_KRYLOV_MAX` iterations the current matrix is
  refactorised and solved directly.
* ``"ilu-gmres"``: incomplete LU (SuperLU's ILUTP, drop tolerance 1e-5, fill factor 20)
  as the GMRES preconditioner, rebuilt every step.

Measured (``benchmarks/bench_linear.py``, dam break from rest, 2 cores shared with three
other jobs, load 4-8, so only ratios within one run count): seconds per step spent in the
factorisation and the Uzawa iterations (the solves plus the deferred correction and
divergence around them, the same work for every backend), over 8 steps after a warm-up
(3 at 256^2), as a multiple of the same run's ``superlu``:

    backend          128x128   256x128   256x256      Uzawa its/step: 7.0, 9.2, 20
    pardiso            0.51      0.59      0.57
    superlu            1         1         1          (1.42, 2.52, 11.6 s/step loaded)
    superlu-reuse      3.60      3.56      2.98       (LUs 4/8, 6/8, 1/3 steps)
    ilu-gmres          6.53      7.13       -

Factorisation alone (128^2, 1 thread, quiet): PARDISO 0.05-0.07 s against SuperLU
0.21-0.29 s (fill 3.0 M against 4.1 M); a PARDISO solve with its one refinement step
costs ~2x a SuperLU solve, which is why the step gains less than the factorisation.
PARDISO on 2 threads under this load was 2-3x slower than on 1 (solves 0.035 s against
0.016 s), hence one thread unless ``MKL_NUM_THREADS`` says otherwise. Every backend kept
the largest relative residual at 4e-12 (direct) to 1e-11 (Krylov), the Uzawa counts and
the water volume (to 4e-16) unchanged, and the velocity within 1.4e-10 (1.1e-9 for ILU)
of ``superlu``'s; the front of a 32^2 dam break at 0.1 s was the same to 5 digits.
``superlu-reuse`` loses because the density jump moves through cells every step: after
one step GMRES with the old factors needs 3-10 iterations, after three steps 20-150,
each costing an LU solve (~1/30 of a factorisation at 128^2) plus scipy's GMRES
overhead, so the reuse rarely pays. ILU needs the tight drop tolerance to converge at
all (1e-4: no convergence in 300 iterations), which makes it as dense as the LU and as
slow to build.
Algebraic multigrid (pyamg 5.4.1, 128^2): smoothed aggregation and Ruge-Stüben as GMRES
preconditioners stalled at 1.8e-3 relative residual after 200 iterations, AIR took 83 s to
set up and did not converge: the grad-div
block ``r D^T D`` (r ~ 1e4 times the rest) has the divergence-free fields as a
near-null space that point-wise smoothers and aggregation cannot represent, so it is
not offered. scikit-umfpack has no binary wheel on PyPI for this platform (it
builds against SuiteSparse), so UMFPACK was not tried.
"""
from __future__ import annotations

import ctypes
import os
import weakref
from collections.abc import Callable
from typing import Protocol

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import LinearOperator, gmres, spilu, splu

RELATIVE_RESIDUAL = 1e-10  # what every backend guarantees on dam-break matrices (tests/test_linsolve.py)
KRYLOV_RTOL = 1e-11  # iterative backends stop at |b - A x| <= KRYLOV_RTOL |b|, the direct solvers' level
KRYLOV_PASS_REDUCTION = 1e-4  # asked of one GMRES pass, above its round-off floor (see _gmres)
REUSE_KRYLOV_MAX = 10  # GMRES iterations with old factors before "superlu-reuse" refactorises
ILU_KRYLOV_MAX = 200
ILU_DROP_TOLERANCE = 1e-5
ILU_FILL_FACTOR = 20
# iparm[0] = 1: own settings; [1] = 2: METIS; [7] = 1: one refinement step (MKL's default two cost a
# third more per solve for 4e-12 instead of 3e-12 relative residual); [9] = 13: pivot perturbation 1e-13
# (MKL's default for mtype 11); [10] = 0, [12] = 0: no scaling, no weighted matching. MKL computes those
# two from the matrix values in the analysis (phase 11), which runs once per pattern: the factors then
# depended on the first step's values and a restarted run left the uninterrupted one in the last bits.
# Without them the analysis depends on the pattern alone; the matrix is diagonally heavy, and residuals
# (3.8e-12 at 128^2) and speed (0.57 of superlu's step) were unchanged.
PARDISO_IPARM = (1, 2, 1, 13, 0, 0)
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
        correction, _ = gmres(matrix, residual, rtol=max(target / size, KRYLOV_PASS_REDUCTION), atol=0.0,
                              restart=max_iterations - count[0], maxiter=1, M=operator, callback=tally,
                              callback_type="pr_norm")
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

    def __init__(self):
        from pypardiso import PyPardisoSolver  # optional dependency (x86-64 only)
        from pypardiso.pardiso_wrapper import PyPardisoError

        self._mkl = PyPardisoSolver(mtype=11)
        self._error = PyPardisoError
        self._mkl.iparm[[0, 1, 7, 9, 10, 12]] = PARDISO_IPARM
        if "MKL_NUM_THREADS" not in os.environ:
            self._mkl.libmkl.MKL_Set_Num_Threads(1)
        self._pattern: tuple[np.ndarray, np.ndarray] | None = None
        self._arguments: tuple | None = None
        self.factorizations = 0
        self.krylov_iterations = 0
        weakref.finalize(self, self._mkl.free_memory, True)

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
        self._arguments = (ia, ja, mkl.pt.ctypes.data_as(ctypes.POINTER(mkl._pt_type[0])), ctypes.c_int32(1),
                           ctypes.c_int32(mkl.mtype), ctypes.c_int32(matrix.shape[0]), ia.ctypes.data_as(int32),
                           ja.ctypes.data_as(int32), mkl.perm.ctypes.data_as(int32), mkl.iparm.ctypes.data_as(int32),
                           ctypes.c_int32(mkl.msglvl))

    def _call(self, phase: int, matrix: csr_matrix, b: np.ndarray) -> np.ndarray:
        """``_call_pardiso`` of pypardiso on the bound pattern: b (n,) or (n, nrhs), Fortran order."""
        _, _, pt, one, mtype, n, ia, ja, perm, iparm, msglvl = self._arguments
        b = np.asfortranarray(b, dtype=np.float64)
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        self._mkl._mkl_pardiso(pt, ctypes.byref(one), ctypes.byref(one), ctypes.byref(mtype),
                               ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(n), matrix.data.ctypes.data, ia, ja,
                               perm, ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])), iparm,
                               ctypes.byref(msglvl), b.ctypes.data, x.ctypes.data, ctypes.byref(error))
        if error.value != 0:
            raise self._error(error.value)
        return np.ascontiguousarray(x)

    def factorize(self, matrix: csr_matrix) -> Factorization:
        matrix = matrix if matrix.has_sorted_indices else matrix.sorted_indices()
        matrix = matrix.astype(np.float64, copy=False)
        if not self._same_pattern(matrix):
            self._bind(matrix)
            self._call(11, matrix, np.zeros(matrix.shape[0]))
        self._call(22, matrix, np.zeros(matrix.shape[0]))
        self.factorizations += 1
        return _Solve(lambda b, x0: self._call(33, matrix, b))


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
            raise RuntimeError(f"ILU-preconditioned GMRES did not reach {KRYLOV_RTOL:g} in {ILU_KRYLOV_MAX} iterations;"
                               " use [solver] linear = \"pardiso\" or \"superlu\"")
        return x


BACKENDS: dict[str, Callable[[], LinearSolver]] = {
    "pardiso": Pardiso,
    "superlu": SuperLU,
    "superlu-reuse": SuperLUReuse,
    "ilu-gmres": ILUGMRES,
}
DEFAULT_BACKEND = "pardiso"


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
