"""A low-rank symmetric term added to the pressure Poisson operator: ``A = A_0 + B C B^T``.

The coupled projection of rigid bodies (:mod:`blockwave.flow.rigid_projection`) adds to the
Poisson operator ``A_0`` of :mod:`blockwave.flow.multigrid` one term per body,

    A phi = A_0 phi + sum_k B_k C_k B_k^T phi,

``B_k`` (cells x r) a few sparse columns (a body's r = 3 rigid modes: the divergence they
make at its edge) and ``C_k`` (r x r) symmetric positive (the inverse of its mass matrix). The
term is symmetric positive semi-definite, so ``A`` stays a CG operator, and it is of rank
``r`` per body, so the multigrid V-cycle of ``A_0`` still preconditions it: the preconditioned
operator is that of ``A_0`` plus a term of rank ``r`` per body, which adds at most ``r`` CG
iterations per body in exact arithmetic (Golub & Van Loan, *Matrix Computations*, §11.3).

Storage: ``B`` by columns (compressed sparse columns), the rows as flat cell indices
``i * ny + j``; column ``c`` belongs to block ``c // r``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


class LowRankTerm(NamedTuple):
    """``B C B^T`` of the module docstring."""

    starts: np.ndarray  # (columns + 1,) int64: column c's entries are [starts[c], starts[c + 1])
    cells: np.ndarray  # (entries,) int64 flat cell indices i * ny + j
    values: np.ndarray  # (entries,) the entries of B
    blocks: np.ndarray  # (columns // r, r, r) the symmetric positive blocks C_k

    @property
    def columns(self) -> int:
        return len(self.starts) - 1


NO_LOW_RANK = LowRankTerm(np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 3, 3)))


@njit(cache=True)
def transpose_product(starts, cells, values, phi, pad):
    """``B^T phi`` (columns,) for ``phi`` (nx, ny) padded by ``pad`` layers."""
    ny = phi.shape[1] - 2 * pad
    out = np.zeros(len(starts) - 1)
    for c in range(len(starts) - 1):
        total = 0.0
        for e in range(starts[c], starts[c + 1]):
            total += values[e] * phi[cells[e] // ny + pad, cells[e] % ny + pad]
        out[c] = total
    return out


@njit(cache=True)
def block_product(blocks, w):
    """``C w``: each block of ``blocks`` times its part of ``w``."""
    rank = blocks.shape[1]
    out = np.zeros_like(w)
    for k in range(blocks.shape[0]):
        for a in range(rank):
            for b in range(rank):
                out[k * rank + a] += blocks[k, a, b] * w[k * rank + b]
    return out


@njit(cache=True)
def add_low_rank(starts, cells, values, blocks, phi, out, sign):
    """``out += sign B C B^T phi`` (``phi`` padded by one layer, ``out`` (nx, ny)); returns
    ``phi . B C B^T phi``."""
    ny = out.shape[1]
    w = transpose_product(starts, cells, values, phi, 1)
    z = block_product(blocks, w)
    for c in range(len(starts) - 1):
        for e in range(starts[c], starts[c + 1]):
            out[cells[e] // ny, cells[e] % ny] += sign * values[e] * z[c]
    total = 0.0
    for c in range(len(w)):
        total += w[c] * z[c]
    return total
