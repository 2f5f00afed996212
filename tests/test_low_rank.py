"""The low-rank term B C B^T against its dense matrix, and CG on A_0 + B C B^T."""

from __future__ import annotations

import numpy as np

from blockwave.flow.low_rank import LowRankTerm, add_low_rank
from blockwave.flow.multigrid import PoissonMultigrid
from blockwave.grid import NO_SLIP, OPEN, Grid


def random_term(nx: int, ny: int, bodies: int, seed: int) -> tuple[LowRankTerm, np.ndarray]:
    """A term of ``bodies`` blocks of 3 sparse columns and its dense (cells x cells) matrix."""
    rng = np.random.default_rng(seed)
    starts, cells, values, dense_b = [0], [], [], np.zeros((nx * ny, 3 * bodies))
    for c in range(3 * bodies):
        rows = rng.choice(nx * ny, size=12, replace=False)
        entries = rng.normal(size=12)
        dense_b[rows, c] = entries
        cells.extend(rows)
        values.extend(entries)
        starts.append(len(cells))
    factors = rng.normal(size=(bodies, 3, 3))
    blocks = np.einsum("kab,kcb->kac", factors, factors) + 0.1 * np.eye(3)
    term = LowRankTerm(np.array(starts, np.int64), np.array(cells, np.int64), np.array(values), blocks)
    dense_c = np.zeros((3 * bodies, 3 * bodies))
    for k in range(bodies):
        dense_c[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = blocks[k]
    return term, dense_b @ dense_c @ dense_b.T


def test_low_rank_product_is_the_dense_one():
    """``out += B C B^T phi`` and ``phi . B C B^T phi`` equal the dense products to round-off
    (1e-12 relative: sums of a few dozen terms of order one)."""
    nx, ny = 7, 5
    term, dense = random_term(nx, ny, bodies=2, seed=3)
    phi = np.random.default_rng(4).normal(size=(nx, ny))
    padded = np.zeros((nx + 2, ny + 2))
    padded[1:-1, 1:-1] = phi
    out = np.ones((nx, ny))
    energy = add_low_rank(*term, padded, out, 1.0)
    expected = dense @ phi.ravel()
    np.testing.assert_allclose(out.ravel() - 1.0, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    assert abs(energy - phi.ravel() @ expected) <= 1e-12 * abs(energy)


def test_cg_solves_the_operator_with_the_low_rank_term():
    """PoissonMultigrid.solve with a low-rank term solves (A_0 + B C B^T) phi = b: the dense
    system's residual of the returned phi is the solver's stop, 1e-10 of max|b|; with an open
    top (A_0 regular) and 1000:1 coefficients."""
    nx, ny = 16, 12
    grid = Grid(nx, ny, 1.6, 1.2)
    kinds = (NO_SLIP, NO_SLIP, NO_SLIP, OPEN)
    rng = np.random.default_rng(5)
    beta_u = np.where(rng.random((nx + 1, ny)) < 0.3, 1e-3, 1.0)
    beta_v = np.where(rng.random((nx, ny + 1)) < 0.3, 1e-3, 1.0)
    term, dense = random_term(nx, ny, bodies=3, seed=6)
    multigrid = PoissonMultigrid(grid, kinds)
    b = rng.normal(size=(nx, ny))
    solution = multigrid.solve(beta_u, beta_v, b, rtol=1e-10, max_iterations=200, low_rank=term)
    assert solution.converged
    applied = multigrid.operator(beta_u, beta_v, solution.phi).ravel() + dense @ solution.phi.ravel()
    assert np.abs(applied - b.ravel()).max() <= 1.01e-10 * np.abs(b).max()
