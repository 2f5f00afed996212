"""The coarsest level of the multigrid pressure solve: a direct solve by band Cholesky.

On the coarsest level (at most two cells a side) the operator ``A`` of
:mod:`blockwave.flow.multigrid` — symmetric positive definite, or semi-definite with the
constants as null space when no side is open — is factorised as ``A = L L^T`` (Cholesky;
Golub & Van Loan 2013, *Matrix Computations*, §4.3 for band matrices) in LAPACK's lower band
storage, with the cells numbered along the shorter side so the band is that side's width.
The factorisation is LAPACK's unblocked ``dpbtf2`` step for step (the square root of the
pivot, the column scaled by its reciprocal, the rank-one update of the rest of the band),
which SciPy's ``cholesky_banded`` (``dpbtrf``) runs for these bands: the same factors bit for
bit on the coarsest levels, at most two cells a side (``tests/test_band_cholesky.py``),
without importing ``scipy.linalg``, 0.14 s of a run's start-up. The triangular solves
``L y = b``, ``L^T x = y`` are compiled so that the whole V-cycle runs in one compiled call.
A singular operator gets cell 0 pinned to 0 (an identity row and column), which keeps the
factor positive definite and selects the solution of zero value there; the multigrid
projects the mean out afterwards.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def band_index(i, j, nx, ny):
    """The coarsest level's cell number: along the shorter side first (band width = that side)."""
    return i * ny + j if ny <= nx else j * nx + i


@njit(cache=True)
def band_matrix(gx, gy, pin):
    """A of the coarsest level in LAPACK's lower band storage ``ab[k, m] = A[m + k, m]``;
    cell 0 pinned (identity row and column) if ``pin``."""
    nx, ny = gy.shape[0], gx.shape[1]
    width = min(nx, ny)
    ab = np.zeros((width + 1, nx * ny))
    for i in range(nx):
        for j in range(ny):
            m = band_index(i, j, nx, ny)
            ab[0, m] = gx[i + 1, j] + gx[i, j] + gy[i, j + 1] + gy[i, j]
            for neighbour, coupling, present in (
                (band_index(i + 1, j, nx, ny), gx[i + 1, j], i + 1 < nx),
                (band_index(i, j + 1, nx, ny), gy[i, j + 1], j + 1 < ny),
            ):
                if present and not (pin and m == 0):
                    ab[neighbour - m, m] = -coupling
    if pin:
        ab[0, 0] = 1.0
    return ab


@njit(cache=True)
def band_solve(factor, rhs, phi, pin):
    """phi (padded) = A^-1 rhs on the coarsest level from the band Cholesky ``factor``
    (L in lower band storage): L y = rhs, then L^T x = y."""
    nx, ny = rhs.shape
    n, width = nx * ny, factor.shape[0] - 1
    x = np.empty(n)
    for i in range(nx):
        for j in range(ny):
            x[band_index(i, j, nx, ny)] = rhs[i, j]
    if pin:
        x[0] = 0.0
    for m in range(n):
        for k in range(1, min(width, m) + 1):
            x[m] -= factor[k, m - k] * x[m - k]
        x[m] /= factor[0, m]
    for m in range(n - 1, -1, -1):
        for k in range(1, min(width, n - 1 - m) + 1):
            x[m] -= factor[k, m] * x[m + k]
        x[m] /= factor[0, m]
    for i in range(nx):
        for j in range(ny):
            phi[i + 1, j + 1] = x[band_index(i, j, nx, ny)]


@njit(cache=True)
def factorise_band(band):
    """In place, the Cholesky factor L of the matrix in lower band storage ``band``
    (``band[k, m] = A[m + k, m]``), as LAPACK's ``dpbtf2`` computes it; returns 0, or the
    1-based column whose pivot is not positive (as LAPACK's ``info``)."""
    width, n = band.shape[0] - 1, band.shape[1]
    for j in range(n):
        pivot = band[0, j]
        if not pivot > 0.0:
            return j + 1
        pivot = np.sqrt(pivot)
        band[0, j] = pivot
        below = min(width, n - j - 1)
        scale = 1.0 / pivot
        for k in range(1, below + 1):
            band[k, j] *= scale
        for c in range(below):  # A[j+1:, j+1:] -= x x^T, x = band[1:below + 1, j], column by column
            factor = -band[c + 1, j]
            for r in range(c, below):
                band[r - c, j + 1 + c] += factor * band[r + 1, j]
    return 0


def band_factor(gx, gy, pin: bool) -> np.ndarray:
    """The band Cholesky factor ``L`` of the coarsest level's operator (couplings gx, gy;
    cell 0 pinned if ``pin``), for :func:`band_solve`; ``numpy.linalg.LinAlgError`` where the
    operator is not positive definite."""
    band = band_matrix(gx, gy, pin)
    failed = factorise_band(band)
    if failed:
        raise np.linalg.LinAlgError(f"the coarsest level's operator is not positive definite (column {failed})")
    return band
