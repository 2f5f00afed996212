"""The multigrid's coarse couplings: each coarse face the sum of the fine couplings across it, in
the order of the fine rows, bit for bit on 1 thread and on every thread Numba may use, on a level
above PARALLEL_CELLS (a coarse row per thread) with odd sides (one-cell aggregates at the end).

Bit for bit: the reference below adds the same terms in the same order in plain Python."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.constants import PARALLEL_CELLS
from blockwave.flow.multigrid_levels import COARSE_SCALE, coarse_couplings

NX, NY = 193, 107


def reference(gx, gy, sx, sy):
    """The coarse couplings from the rule, fine faces visited row by row."""
    nx, ny = gy.shape[0], gx.shape[1]
    cnx, cny = (nx + sx) >> sx, (ny + sy) >> sy
    cgx, cgy = np.zeros((cnx + 1, cny)), np.zeros((cnx, cny + 1))
    scale_x, scale_y = (COARSE_SCALE if sx else 1.0), (COARSE_SCALE if sy else 1.0)
    for big_i in range(cnx + 1):
        for j in range(ny):
            cgx[big_i, j >> sy] += scale_x * gx[min(big_i << sx, nx), j]
    for i in range(nx):
        for big_j in range(cny + 1):
            cgy[i >> sx, big_j] += scale_y * gy[i, min(big_j << sy, ny)]
    return cgx, cgy


@pytest.mark.usefixtures("threads")
@pytest.mark.parametrize(("sx", "sy"), [(1, 1), (1, 0), (0, 1)])
def test_the_coarse_couplings_sum_the_fine_ones_in_order(sx, sy):
    assert NX * NY >= PARALLEL_CELLS
    random = np.random.default_rng(4)
    gx, gy = random.uniform(0.1, 10.0, (NX + 1, NY)), random.uniform(0.1, 10.0, (NX, NY + 1))
    expected_x, expected_y = reference(gx, gy, sx, sy)
    cgx, cgy = np.full_like(expected_x, np.nan), np.full_like(expected_y, np.nan)
    coarse_couplings(gx, gy, cgx, cgy, sx, sy)
    np.testing.assert_array_equal(cgx, expected_x)
    np.testing.assert_array_equal(cgy, expected_y)
