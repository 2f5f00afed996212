"""The grid sweeps of the pressure multigrid (:mod:`blockwave.flow.multigrid`), each in a serial
and a row-parallel form that give the same numbers bit for bit.

Per cell (i, j) of a level, with the face couplings ``gx``, ``gy`` and phi padded by one layer
of zeros (``phi[i + 1, j + 1]`` is cell (i, j))::

    (A phi)_ij = gx_{i+1,j} (phi_ij - phi_{i+1,j}) + gx_{i,j} (phi_ij - phi_{i-1,j})
               + gy_{i,j+1} (phi_ij - phi_{i,j+1}) + gy_{i,j} (phi_ij - phi_{i,j-1})

* red-black Gauss-Seidel, ``phi_ij = (b_ij + sum_nb g_nb phi_nb) / sum_nb g_nb`` on the cells
  with ``(i + j) % 2 == first``, then on the others (Trottenberg, Oosterlee & Schüller 2001,
  *Multigrid*, §2.1): a cell of one colour reads only the other's, so the cells of a colour
  may be updated in any order, one row per thread, with the same result;
* the residual ``b - A phi``, the restriction (the sum of an aggregate's fine cells, in the
  order of the serial loop) and the piecewise-constant prolongation (:mod:`.multigrid_levels`).

The serial forms sweep the rows once (the smoother: row i's first colour, then row i - 1's
second); the parallel forms, ``prange`` over the rows (:mod:`blockwave.threads`), run where a
level holds at least :data:`~blockwave.constants.PARALLEL_CELLS` cells.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def a_phi(phi, gx, gy, i, j):
    """(A phi)_ij, phi padded by one layer of zeros: the values beyond the domain are 0
    without a branch."""
    p = phi[i + 1, j + 1]
    return (
        gx[i + 1, j] * (p - phi[i + 2, j + 1])
        + gx[i, j] * (p - phi[i, j + 1])
        + gy[i, j + 1] * (p - phi[i + 1, j + 2])
        + gy[i, j] * (p - phi[i + 1, j])
    )


@njit(cache=True, inline="always")
def _relax_row(phi, b, gx, gy, i, start, zero, updated):
    """The Gauss-Seidel update of the cells ``start, start + 2, ...`` of row i; ``zero``: their
    neighbours hold the zero guess, so the update is b / diag. The update is computed for every
    cell of the row into ``updated``, a contiguous loop that the compiler vectorises (the colour's
    cells, every other one, it does not), and copied to the cells of the colour: twice the
    arithmetic, in less time (docs/measurements.md)."""
    ny = b.shape[1]
    for j in range(ny):
        diagonal = gx[i + 1, j] + gx[i, j] + gy[i, j + 1] + gy[i, j]
        off = (
            0.0
            if zero
            else (
                gx[i + 1, j] * phi[i + 2, j + 1]
                + gx[i, j] * phi[i, j + 1]
                + gy[i, j + 1] * phi[i + 1, j + 2]
                + gy[i, j] * phi[i + 1, j]
            )
        )
        updated[j] = (b[i, j] + off) / diagonal
    for j in range(start, ny, 2):
        phi[i + 1, j + 1] = updated[j]


@njit(cache=True, error_model="numpy")
def smooth(phi, b, gx, gy, first, from_zero):
    """One red-black sweep pair, the cells with (i + j) % 2 == ``first`` before the others, in
    one pass over the rows: row i's first colour, then row i - 1's second, whose neighbours
    (rows i - 2 .. i, first colour) are all updated by then. ``from_zero``: the sweep starts
    from the zero guess, whose values are never read (each colour reads only the other), so
    phi need not be cleared."""
    nx, ny = b.shape
    updated = np.empty(ny)
    for row in range(nx + 1):
        start = (row + first) % 2
        if row < nx:
            _relax_row(phi, b, gx, gy, row, start, from_zero, updated)
        if row > 0:
            _relax_row(phi, b, gx, gy, row - 1, start, False, updated)


@njit(cache=True, parallel=True, error_model="numpy")
def smooth_parallel(phi, b, gx, gy, first, from_zero):
    """:func:`smooth` with the rows of each colour shared among the threads."""
    nx, ny = b.shape
    updated = np.empty((nx, ny))
    for i in prange(nx):
        _relax_row(phi, b, gx, gy, i, (i + first) % 2, from_zero, updated[i])
    for i in prange(nx):
        _relax_row(phi, b, gx, gy, i, (i + first + 1) % 2, False, updated[i])


@njit(cache=True, inline="always")
def _residual_row(phi, b, gx, gy, out, i):
    for j in range(out.shape[1]):
        out[i, j] = b[i, j] - a_phi(phi, gx, gy, i, j)


@njit(cache=True)
def residual(phi, b, gx, gy, out):
    """out = b - A phi (phi padded)."""
    for i in range(out.shape[0]):
        _residual_row(phi, b, gx, gy, out, i)


@njit(cache=True, parallel=True)
def residual_parallel(phi, b, gx, gy, out):
    """:func:`residual` a row per thread."""
    for i in prange(out.shape[0]):
        _residual_row(phi, b, gx, gy, out, i)


@njit(cache=True, inline="always")
def _prolong_row(coarse, fine, sx, sy, i):
    for j in range(fine.shape[1] - 2):
        fine[i + 1, j + 1] += coarse[(i >> sx) + 1, (j >> sy) + 1]


@njit(cache=True)
def prolong_add(coarse, fine, sx, sy):
    """fine += P coarse (both padded): each fine cell takes the correction of the coarse
    cell holding it (``sx``, ``sy``: 1 along a coarsened direction, 0 along the other)."""
    for i in range(fine.shape[0] - 2):
        _prolong_row(coarse, fine, sx, sy, i)


@njit(cache=True, parallel=True)
def prolong_add_parallel(coarse, fine, sx, sy):
    """:func:`prolong_add` a fine row per thread."""
    for i in prange(fine.shape[0] - 2):
        _prolong_row(coarse, fine, sx, sy, i)


@njit(cache=True, inline="always")
def _restrict_row(fine, coarse, sx, sy, big_i):
    """Coarse row ``big_i``: the sum of its fine cells, fine rows in order, each along j."""
    coarse[big_i, :] = 0.0
    for i in range(big_i << sx, min((big_i + 1) << sx, fine.shape[0])):
        for j in range(fine.shape[1]):
            coarse[big_i, j >> sy] += fine[i, j]


@njit(cache=True)
def restrict(fine, coarse, sx, sy):
    """coarse = P^T fine: the sum of the fine cells of each aggregate."""
    for big_i in range(coarse.shape[0]):
        _restrict_row(fine, coarse, sx, sy, big_i)


@njit(cache=True, parallel=True)
def restrict_parallel(fine, coarse, sx, sy):
    """:func:`restrict` a coarse row per thread."""
    for big_i in prange(coarse.shape[0]):
        _restrict_row(fine, coarse, sx, sy, big_i)
