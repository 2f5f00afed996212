"""Anderson acceleration of the augmented-Lagrangian step's fixed-point iteration.

The Uzawa iteration of :mod:`blockwave.flow.lagrangian` with the deferred correction of the
convection evaluated at the latest iterate is a fixed-point iteration ``z_{k+1} = g(z_k)`` on
``z = (u, p)``. Alone, the Uzawa part contracts a divergence mode by ``1/(1 + K (h k)^2)``
per iteration; the deferred correction contracts only by about the ratio of its limited flux
to the implicit terms (0.3-0.65 a step on the dam break at Courant number 0.9), and that sets
the count. Anderson's mixing (Anderson 1965, J. ACM 12, 547; in the form of Walker & Ni 2011,
SIAM J. Numer. Anal. 49, 1715, their "Anderson(m)") keeps the last ``m`` differences of the
iterates and of their residuals ``f = g(z) - z`` and takes as the next iterate::

    z_{k+1} = g(z_k) - sum_i gamma_i (g(z_{k-i+1}) - g(z_{k-i})),
    gamma = argmin | f_k - sum_i gamma_i (f_{k-i+1} - f_{k-i}) |

a GMRES-like extrapolation for the linear part of g (Walker & Ni, Sect. 4). The residual
measured is the velocity part alone: the pressure follows the velocity through the Uzawa
update, and weighting its residual in as well took more iterations on the dam break
(docs/measurements.md). The least-squares problem has ``m`` columns; it is solved through
its normal equations with the columns scaled to unit length (their Gram matrix then holds
the cosines between them; singular values below ``GRAM_RCOND`` of the largest are dropped),
in one compiled kernel, with dot products of its own: LAPACK's solve on the tall matrix and
BLAS's threaded dot products cost more than a substitution of the factors on a shared machine.
The iteration stops where the plain one does (``max|div u| dt`` of the latest solve); the
fixed point is the same, so the answers differ at the level of that tolerance.
"""

from __future__ import annotations

import numpy as np
from numba import njit

GRAM_RCOND = 1e-12  # singular values of the scaled Gram matrix below this fraction of the largest are dropped


class AndersonMixing:
    """Anderson(m) on iterates of ``size`` values whose first ``measured`` values form the residual.

    The dot products of the kept residual differences with one another are kept too: a call
    replaces one difference, so only its products with the others are new.
    """

    def __init__(self, depth: int, size: int, measured: int):
        self.depth, self.measured = depth, measured
        self._residual_steps = np.empty((depth, measured))  # rows f_{j+1} - f_j, oldest overwritten first
        self._image_steps = np.empty((depth, size))  # rows g(z_{j+1}) - g(z_j)
        self._products = np.empty((depth, depth))  # the rows' dot products with one another
        self._residual = np.empty(measured)
        self._image = np.empty(size)
        self._count = 0  # mixing calls so far

    def next(self, iterate: np.ndarray, image: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The next iterate from the current one and its image ``g(iterate)``, into ``out`` (which may
        be ``iterate``) when given; ``image`` is not kept."""
        kept = min(self._count, self.depth)
        row = (self._count - 1) % self.depth
        out = np.empty_like(image) if out is None else out
        _next(
            iterate,
            image,
            self._residual,
            self._image,
            self._residual_steps,
            self._image_steps,
            self._products,
            row,
            kept,
            out,
        )
        self._count += 1
        return out


@njit(cache=True)
def _next(iterate, image, residual, last_image, residual_steps, image_steps, products, row, kept, out):
    """One call of :meth:`AndersonMixing.next` in one kernel: the residual ``image - iterate`` of the
    measured values and, with ``kept`` > 0, its change and the image's since the last call into
    ``row`` of the differences and the row's dot products; the residual and image kept; ``out`` the
    image itself on the first call, else the extrapolation (:func:`_mixed_image`)."""
    for n in range(residual.size):
        current = image[n] - iterate[n]
        if kept:
            residual_steps[row, n] = current - residual[n]
        residual[n] = current
    if kept:
        for n in range(image.size):
            image_steps[row, n] = image[n] - last_image[n]
    last_image[:] = image
    if not kept:
        out[:] = image
        return
    _update_products(products, residual_steps, row, kept)
    _mixed_image(image, residual, residual_steps[:kept], image_steps[:kept], products[:kept, :kept], out)


@njit(cache=True)
def _update_products(products, residual_steps, row, kept):
    """The dot products of difference ``row`` with the first ``kept`` differences, both ways round."""
    for i in range(kept):
        products[row, i] = products[i, row] = _dot(residual_steps[row], residual_steps[i])


@njit(cache=True)
def _dot(a, b):
    """``sum a b`` in four interleaved partial sums, a fixed order that the compiler can pipeline
    (BLAS's ddot would bring its threads, which stall on a loaded machine)."""
    partial = np.zeros(4)
    whole = a.size - a.size % 4
    for n in range(0, whole, 4):
        for k in range(4):
            partial[k] += a[n + k] * b[n + k]
    total = (partial[0] + partial[1]) + (partial[2] + partial[3])
    for n in range(whole, a.size):
        total += a[n] * b[n]
    return total


@njit(cache=True)
def _extrapolated(image, residual, residual_steps, image_steps):
    """``image - gamma @ image_steps`` with ``gamma = argmin |residual - gamma @ residual_steps|``."""
    kept = residual_steps.shape[0]
    products = np.empty((kept, kept))
    for i in range(kept):
        for j in range(i + 1):
            products[i, j] = products[j, i] = _dot(residual_steps[i], residual_steps[j])
    return _mixed_image(image, residual, residual_steps, image_steps, products, np.empty_like(image))


@njit(cache=True)
def _mixed_image(image, residual, residual_steps, image_steps, products, out):
    """:func:`_extrapolated` with the dot products of the residual differences given (``products``),
    into ``out``."""
    kept = residual_steps.shape[0]
    scale = np.empty(kept)
    for i in range(kept):
        scale[i] = np.sqrt(products[i, i])
        scale[i] = scale[i] if scale[i] > 0.0 else 1.0
    gram, projection = np.empty((kept, kept)), np.empty(kept)
    for i in range(kept):
        projection[i] = _dot(residual_steps[i], residual) / scale[i]
        for j in range(i + 1):
            gram[i, j] = gram[j, i] = products[i, j] / (scale[i] * scale[j])
    gamma = np.linalg.lstsq(gram, projection, rcond=GRAM_RCOND)[0] / scale
    out[:] = image
    for i in range(kept):
        out -= gamma[i] * image_steps[i]
    return out
