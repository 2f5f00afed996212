"""Anderson mixing (flow/anderson.py) on linear fixed-point maps with a known fixed point."""

import numpy as np
import pytest

from blockwave.flow.anderson import AndersonMixing, _extrapolated

SIZE = 200


def _contraction(low: float, high: float, seed: int = 0):
    """``g(z) = M z + b`` with the eigenvalues of M spread over [low, high] in a random basis, and its fixed point."""
    rng = np.random.default_rng(seed)
    basis = np.linalg.qr(rng.standard_normal((SIZE, SIZE)))[0]
    matrix = basis @ np.diag(np.linspace(low, high, SIZE)) @ basis.T
    offset = rng.standard_normal(SIZE)
    return matrix, offset, np.linalg.solve(np.eye(SIZE) - matrix, offset)


def _iterate(matrix, offset, depth: int, tolerance: float = 1e-10) -> tuple[np.ndarray, int]:
    """The image of the last iterate and the count when ``max|g(z) - z| <= tolerance``."""
    mixing = AndersonMixing(depth, SIZE, SIZE) if depth else None
    z = np.zeros(SIZE)
    for count in range(1, 2000):
        image = matrix @ z + offset
        if np.abs(image - z).max() <= tolerance:
            return image, count
        z = mixing.next(z, image) if mixing else image
    raise AssertionError("no convergence in 2000 iterations")


@pytest.mark.parametrize("depth", [3, 5])
def test_the_same_fixed_point_in_fewer_iterations(depth):
    """Eigenvalues in [0, 0.9], like the deferred correction's contraction (0.3-0.65 a step): the
    plain iteration takes 208 iterations here (~log(1e-10)/log(0.9) = 219), Anderson(3) 69 and
    Anderson(5) 57. Half the plain count is asked; the fixed point to 1e-9, ten times the stop on the
    residual (|z* - z| <= |g(z) - z| / (1 - 0.9))."""
    matrix, offset, fixed = _contraction(0.0, 0.9)
    plain, plain_count = _iterate(matrix, offset, 0)
    mixed, mixed_count = _iterate(matrix, offset, depth)
    assert mixed_count <= plain_count / 2
    assert np.abs(mixed - fixed).max() <= 1e-9 and np.abs(plain - fixed).max() <= 1e-9


def test_only_the_measured_values_set_the_mixing():
    """With the last values left out of the residual, changing them in the images changes the
    mixed iterate only by the images themselves: the coefficients come from the first values."""
    rng = np.random.default_rng(3)
    iterates, images = rng.standard_normal((4, 12)), rng.standard_normal((4, 12))
    other = images.copy()
    other[:, 8:] += 1.0
    first, second = AndersonMixing(3, 12, 8), AndersonMixing(3, 12, 8)
    for z, g, h in zip(iterates, images, other, strict=True):
        a, b = first.next(z, g), second.next(z, h)
    np.testing.assert_array_equal(a[:8], b[:8])


def test_extrapolation_solves_the_least_squares_problem():
    """Against numpy's lstsq on the tall matrix, to round-off (columns of unit scale, 1e-12)."""
    rng = np.random.default_rng(5)
    steps, images = rng.standard_normal((4, 300)), rng.standard_normal((4, 450))
    image, residual = rng.standard_normal(450), rng.standard_normal(300)
    gamma = np.linalg.lstsq(steps.T, residual, rcond=None)[0]
    np.testing.assert_allclose(_extrapolated(image, residual, steps, images), image - gamma @ images, atol=1e-12)


def test_kept_dot_products_give_the_iterates_of_products_computed_afresh():
    """Seven calls at depth 3 (the differences' store wraps round twice): each mixed iterate equals,
    bit for bit, the extrapolation whose dot products are all computed from the stored differences."""
    rng = np.random.default_rng(7)
    mixing = AndersonMixing(3, 12, 8)
    for call in range(7):
        iterate, image = rng.standard_normal(12), rng.standard_normal(12)
        mixed = mixing.next(iterate, image)
        kept = min(call, 3)
        expected = (
            image
            if not kept
            else _extrapolated(
                image, image[:8] - iterate[:8], mixing._residual_steps[:kept], mixing._image_steps[:kept]
            )
        )
        np.testing.assert_array_equal(mixed, expected)
