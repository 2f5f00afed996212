"""The multigrid's sweeps: each parallel form gives the serial form's numbers bit for bit, on 1
and on every thread Numba may use, on a level of odd sides (aggregates one cell wide at the end)
with random couplings. Bit for bit: a cell's update is the same expression whichever thread
computes it and a colour reads only the other colour (:mod:`blockwave.flow.multigrid_sweeps`)."""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.flow.multigrid_sweeps import (
    prolong_add,
    prolong_add_parallel,
    residual,
    residual_parallel,
    restrict,
    restrict_parallel,
    smooth,
    smooth_parallel,
)

NX, NY = 193, 107  # odd sides: the last aggregates are one cell wide


@pytest.fixture
def level():
    random = np.random.default_rng(7)
    gx, gy = random.uniform(0.1, 10.0, (NX + 1, NY)), random.uniform(0.1, 10.0, (NX, NY + 1))
    gx[[0, -1], :] = 0.0  # Neumann sides
    phi = np.zeros((NX + 2, NY + 2))
    phi[1:-1, 1:-1] = random.normal(size=(NX, NY))
    return phi, random.normal(size=(NX, NY)), gx, gy


@pytest.mark.parametrize("first", [0, 1])
@pytest.mark.parametrize("from_zero", [True, False])
def test_the_parallel_smoother_is_the_serial_one(level, threads, first, from_zero):
    phi, b, gx, gy = level
    serial, parallel = phi.copy(), phi.copy()
    for sweep in range(2):
        smooth(serial, b, gx, gy, first, from_zero and sweep == 0)
        smooth_parallel(parallel, b, gx, gy, first, from_zero and sweep == 0)
    assert np.array_equal(serial, parallel)
    assert not np.array_equal(serial, phi)  # it did sweep


def gauss_seidel_reference(phi, b, gx, gy, first, from_zero):
    """A red-black sweep pair cell by cell, the formula of the module docstring written out: the
    oracle for the smoother's row-buffered form (the same expression per cell, so the same bits)."""
    phi = phi.copy()
    if from_zero:
        phi[1:-1, 1:-1] = 0.0
    nx, ny = b.shape
    for colour in (first, 1 - first):
        for i in range(nx):
            for j in range(ny):
                if (i + j) % 2 == colour:
                    diagonal = gx[i + 1, j] + gx[i, j] + gy[i, j + 1] + gy[i, j]
                    off = gx[i + 1, j] * phi[i + 2, j + 1] + gx[i, j] * phi[i, j + 1]
                    off = off + gy[i, j + 1] * phi[i + 1, j + 2] + gy[i, j] * phi[i + 1, j]
                    phi[i + 1, j + 1] = (b[i, j] + off) / diagonal
    return phi


@pytest.mark.parametrize("first", [0, 1])
@pytest.mark.parametrize("from_zero", [True, False])
def test_the_smoother_is_red_black_gauss_seidel(level, first, from_zero):
    phi, b, gx, gy = level
    swept = phi.copy()
    smooth(swept, b, gx, gy, first, from_zero)
    assert np.array_equal(swept, gauss_seidel_reference(phi, b, gx, gy, first, from_zero))


def test_the_parallel_residual_is_the_serial_one(level, threads):
    phi, b, gx, gy = level
    serial, parallel = np.full_like(b, np.nan), np.full_like(b, np.nan)
    residual(phi, b, gx, gy, serial)
    residual_parallel(phi, b, gx, gy, parallel)
    assert np.array_equal(serial, parallel) and np.isfinite(serial).all()


@pytest.mark.parametrize("sx, sy", [(1, 1), (1, 0), (0, 1)])
def test_the_parallel_transfers_are_the_serial_ones(level, threads, sx, sy):
    _, fine, _, _ = level
    shape = ((NX + sx) >> sx, (NY + sy) >> sy)
    serial, parallel = np.full(shape, np.nan), np.full(shape, np.nan)
    restrict(fine, serial, sx, sy)
    restrict_parallel(fine, parallel, sx, sy)
    assert np.array_equal(serial, parallel)
    assert np.isclose(serial.sum(), fine.sum())  # P^T keeps the sum: every fine cell in one aggregate
    coarse = np.pad(serial, 1)
    fine_serial, fine_parallel = np.zeros((NX + 2, NY + 2)), np.zeros((NX + 2, NY + 2))
    prolong_add(coarse, fine_serial, sx, sy)
    prolong_add_parallel(coarse, fine_parallel, sx, sy)
    assert np.array_equal(fine_serial, fine_parallel)
    assert np.array_equal(fine_serial[1 : -1 : 2 if sx else 1, 1 : -1 : 2 if sy else 1], serial)
