"""PLIC reconstruction: area <-> line constant, cut areas, MYC normals, exact lines."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from blockwave.vof.plic import (
    _unit_alpha,
    _unit_normal,
    area_fraction,
    cut_area,
    fill_lines,
    line_alpha,
    myc_normal,
    reconstruct,
)


def clipped_area(mx, my, alpha, x0, y0, w, h):
    """Area of {mx x + my y <= alpha} in a box, by Sutherland-Hodgman clipping and the
    shoelace formula: an independent check on the analytic relations."""
    corners = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]
    side = [mx * x + my * y - alpha for x, y in corners]
    kept = []
    for k in range(4):
        (px, py), (qx, qy), fp, fq = corners[k], corners[(k + 1) % 4], side[k], side[(k + 1) % 4]
        if fp <= 0.0:
            kept.append((px, py))
        if fp * fq < 0.0:
            t = fp / (fp - fq)
            kept.append((px + t * (qx - px), py + t * (qy - py)))
    if len(kept) < 3:
        return 0.0
    twice = sum(
        kept[k][0] * kept[(k + 1) % len(kept)][1] - kept[(k + 1) % len(kept)][0] * kept[k][1] for k in range(len(kept))
    )
    return 0.5 * abs(twice)


def line_fractions(mx, my, d, nx, ny, dx, dy):
    """Exact cell fractions of the water side {mx x + my y <= d} on an nx x ny grid."""
    return np.array(
        [[clipped_area(mx, my, d, i * dx, j * dy, dx, dy) / (dx * dy) for j in range(ny)] for i in range(nx)]
    )


angles = st.floats(0.0, 2.0 * math.pi, allow_nan=False)
fractions = st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1e-14, 1.0 - 1e-14, 0.5]))
sizes = st.floats(1e-2, 1e2)  # aspect ratios up to 1e4


@settings(max_examples=1000, deadline=None)
@given(angles, st.sampled_from([None, 0.0, 0.5, 1.0, 1.5]), fractions, sizes, sizes)
def test_area_of_alpha_is_identity(theta, axis, c, w, h):
    # axis pins the normal to a grid direction (multiples of pi/2), where n1 = 0
    angle = theta if axis is None else axis * math.pi
    mx, my = math.cos(angle), math.sin(angle)
    alpha = line_alpha(mx, my, c, w, h)
    # closed-form relations: the round trip loses a few ulps of the unit-square fraction
    assert abs(area_fraction(mx, my, alpha, w, h) - c) <= 1e-12


@settings(max_examples=300, deadline=None)
@given(angles, st.floats(-1.0, 2.0), st.floats(0.1, 10.0), st.floats(0.1, 10.0))
def test_area_matches_polygon_clipping(theta, a, w, h):
    mx, my = math.cos(theta), math.sin(theta)
    alpha = a * (abs(mx) * w + abs(my) * h) + min(mx, 0.0) * w + min(my, 0.0) * h
    expected = clipped_area(mx, my, alpha, 0.0, 0.0, w, h) / (w * h)
    # two exact formulas in double precision: agreement to round-off of O(10) lengths
    assert abs(area_fraction(mx, my, alpha, w, h) - expected) <= 1e-12


@settings(max_examples=300, deadline=None)
@given(angles, st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_cut_area_of_a_strip(theta, c, start, width):
    dx, dy = 1.0, 0.7
    mx, my = math.cos(theta), math.sin(theta)
    alpha = line_alpha(mx, my, c, dx, dy)
    x0, w = start * dx, width * (1.0 - start) * dx
    expected = clipped_area(mx, my, alpha, x0, 0.0, w, dy)
    # both are exact; the tolerance is round-off on an O(1) area
    assert abs(cut_area(mx, my, alpha, x0, 0.0, w, dy) - expected) <= 1e-12


def test_strips_partition_the_cell():
    mx, my, dx, dy = -0.3, 0.7, 0.8, 1.3
    alpha = line_alpha(mx, my, 0.37, dx, dy)
    edges = np.linspace(0.0, dx, 7)
    total = sum(cut_area(mx, my, alpha, a, 0.0, b - a, dy) for a, b in zip(edges[:-1], edges[1:], strict=True))
    assert total == pytest.approx(0.37 * dx * dy, abs=1e-15)  # six sums of O(0.1) areas


@pytest.mark.parametrize("transpose", [False, True])
def test_myc_normal_of_a_line_is_exact(transpose):
    """A line crossing the centre cell with |slope| <= 1/2 (in cells) stays within the three
    cells of each column of the 3x3 block: the centred-columns normal is exact."""
    rng = np.random.default_rng(7)
    for _ in range(500):
        dx, dy = 1.0, rng.uniform(0.5, 2.0)
        slope = rng.uniform(-0.5, 0.5) * dy / dx
        side = rng.choice([-1.0, 1.0])
        mx, my = -slope * side, side  # water below (side = 1) or above the line
        d = mx * 1.5 * dx + my * (1.5 + rng.uniform(-0.2, 0.2)) * dy
        block = line_fractions(mx, my, d, 3, 3, dx, dy)
        if transpose:  # the same line seen with x and y swapped
            block, dx, dy, mx, my = block.T.copy(), dy, dx, my, mx
        nx_, ny_ = myc_normal(block, 1, 1, dx, dy)
        norm = abs(mx) + abs(my)
        # exact heights; differences of O(1) sums keep ~1e-15
        assert nx_ == pytest.approx(mx / norm, abs=1e-12)
        assert ny_ == pytest.approx(my / norm, abs=1e-12)


def test_myc_normal_of_uniform_blocks_is_finite():
    for value in (0.0, 1.0):
        mx, my = myc_normal(np.full((3, 3), value), 1, 1, 1.0, 1.0)
        # any unit normal will do there; the check is that the scaling did not divide 0 by 0
        assert abs(mx) + abs(my) == pytest.approx(1.0, abs=1e-15)


def test_reconstruct_recovers_a_line():
    rng = np.random.default_rng(11)
    nx, ny = 14, 12
    checked = 0
    for _ in range(40):
        dx, dy = 1.0, rng.uniform(0.5, 2.0)
        slope = rng.uniform(-0.5, 0.5) * dy / dx
        side = rng.choice([-1.0, 1.0])
        mx, my = -slope * side, side
        d = mx * 0.5 * nx * dx + my * rng.uniform(4.0, ny - 4.0) * dy
        C = line_fractions(mx, my, d, nx, ny, dx, dy)
        rmx, rmy, ralpha = reconstruct(C, dx, dy)
        norm = abs(mx) + abs(my)
        for i in range(1, nx - 1):
            for j in range(1, ny - 1):
                # cells cut by more than round-off of the clipped areas
                if 1e-6 < C[i, j] < 1.0 - 1e-6:
                    checked += 1
                    assert rmx[i, j] == pytest.approx(mx / norm, abs=1e-12)
                    assert rmy[i, j] == pytest.approx(my / norm, abs=1e-12)
                    # alpha ~ sqrt(C) in corner cells amplifies the 1e-15 error of C
                    local = (d - mx * i * dx - my * j * dy) / norm
                    assert ralpha[i, j] == pytest.approx(local, abs=1e-10)
    assert checked > 300


def test_reconstruct_full_and_empty_cells_hold_their_fraction():
    C = np.zeros((6, 5))
    C[:3] = 1.0
    mx, my, alpha = reconstruct(C, 0.5, 0.25)
    for i in range(6):
        for j in range(5):
            # the trivial lines sit on a corner: the fraction comes back as exactly 0 or 1
            assert area_fraction(mx[i, j], my[i, j], alpha[i, j], 0.5, 0.25) == C[i, j]


def test_mixed_only_lines_are_those_of_reconstruct():
    """fill_lines(mixed_only=True), the advection's, gives the cells with 0 < C < 1 the lines
    of reconstruct to the bit and leaves the others as they were."""
    rng = np.random.default_rng(5)
    C = np.clip(rng.uniform(-0.5, 1.5, (9, 7)), 0.0, 1.0)
    lines = reconstruct(C, 0.5, 0.25)
    partial = [np.full_like(C, np.nan) for _ in range(3)]
    fill_lines(C, 0.5, 0.25, *partial, True)
    mixed = (C > 0.0) & (C < 1.0)
    for full, part in zip(lines, partial, strict=True):
        assert np.array_equal(full[mixed], part[mixed]) and np.all(np.isnan(part[~mixed]))


@settings(max_examples=300, deadline=None)
@given(angles, st.sampled_from([0.0, 1.0]), sizes, sizes)
def test_line_alpha_of_full_and_empty_cells_skips_no_bits(theta, c, w, h):
    """line_alpha's shortcut for C = 0 and 1 gives what the general inverse gives there."""
    mx, my = math.cos(theta), math.sin(theta)
    n1, n2, s = _unit_normal(mx, my, w, h)
    general = _unit_alpha(n1, n2, c) * s + min(mx, 0.0) * w + min(my, 0.0) * h
    assert line_alpha(mx, my, c, w, h) == general
