"""How far a penalised body is from rigid: the strain rate over it, relative to its rigid motion.

Deformation measure (Ducassou 2016, PhD thesis, Univ. Bordeaux, "Modélisation d'écoulements
à phases multiples ... pénalisation"; Vincent, Caltagirone et al.): per body ``k``

    D_k² = Σ_cells φ (S_xx² + S_yy²) / Σ_cells φ + Σ_corners φ̄ 2 S_xy² / Σ_corners φ̄,

the mean square of the Frobenius norm of ``S = (∇u + ∇uᵀ)/2`` over the body, with
``S_xx = ∂u/∂x``, ``S_yy = ∂v/∂y`` by MAC differences at the cells of its footprint (the
cells it moves with, :mod:`blockwave.materials`) and ``S_xy = (∂u/∂y + ∂v/∂x)/2`` at the
interior corners at least three of whose four cells are the body's (the corners the
materials make rigid; ``φ̄`` the mean of the four fractions). A mixed corner carries the
fluid's shear past the body, which no penalty viscosity removes; a domain-boundary corner
lacks one of the two differences. All these differences are exact for linear fields.
Relative to the rigid-motion rate

    D_rel = D_k / [(|U_k| + |ω_k| R_k + v_floor) / R_k],    v_floor = sqrt(g R_k)

(``R_k`` the bounding radius, ``U_k``, ``ω_k`` the body's rigid motion,
:func:`~blockwave.bodies.footprint.rigid_motion`) by default: ``sqrt(g R)`` is the speed a
body gains falling over its own radius, the natural scale of a landslide block, so a body at
rest does not divide by zero and a tiny rigid speed does not make round-off look like
deformation. Pass ``velocity_floor`` for another case scale (e.g. the inflow speed of a
channel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit

from ..grid import Grid
from .footprint import Footprint
from .rigid import per_body

__all__ = ["strain_rate_norm", "deformation"]


@njit(cache=True)
def _cell_strain_sq(u, v, i, j, dx, dy):
    """|S|² = S_xx² + S_yy² + 2 S_xy² at the centre of cell (i, j), S_xy the mean of the
    cell's interior corners."""
    nx, ny = v.shape[0], u.shape[1]
    sxx = (u[i + 1, j] - u[i, j]) / dx
    syy = (v[i, j + 1] - v[i, j]) / dy
    total = 0.0
    count = 0
    for ci in range(i, i + 2):
        if ci == 0 or ci == nx:
            continue
        for cj in range(j, j + 2):
            if cj == 0 or cj == ny:
                continue
            dudy = (u[ci, cj] - u[ci, cj - 1]) / dy
            dvdx = (v[ci, cj] - v[ci - 1, cj]) / dx
            total += 0.5 * (dudy + dvdx)
            count += 1
    sxy = total / count if count > 0 else 0.0
    return sxx * sxx + syy * syy + 2.0 * sxy * sxy


@njit(cache=True)
def _strain_field(u, v, dx, dy):
    nx, ny = v.shape[0], u.shape[1]
    out = np.empty((nx, ny))
    for i in range(nx):
        for j in range(ny):
            out[i, j] = _cell_strain_sq(u, v, i, j, dx, dy)
    return out


@njit(cache=True)
def _window_strain(u, v, values, i0, j0, dx, dy):
    """(Σ φ (S_xx² + S_yy²), Σ φ) over the footprint's cells and (Σ φ̄ 2 S_xy², Σ φ̄) over
    the interior corners three quarters inside it (module docstring)."""
    nx, ny = v.shape[0], u.shape[1]
    ni, nj = values.shape
    num = 0.0
    den = 0.0
    shear = 0.0
    corners = 0.0
    for a in range(ni):
        for b in range(nj):
            w = values[a, b]
            if w == 0.0:
                continue
            i, j = i0 + a, j0 + b
            sxx = (u[i + 1, j] - u[i, j]) / dx
            syy = (v[i, j + 1] - v[i, j]) / dy
            num += w * (sxx * sxx + syy * syy)
            den += w
    for a in range(1, ni):
        for b in range(1, nj):
            ci, cj = i0 + a, j0 + b
            if ci == 0 or ci == nx or cj == 0 or cj == ny:
                continue
            inside = 0
            weight = 0.0
            for da in range(a - 1, a + 1):
                for db in range(b - 1, b + 1):
                    if values[da, db] > 0.0:
                        inside += 1
                        weight += values[da, db]
            if inside < 3:
                continue
            sxy = 0.5 * ((u[ci, cj] - u[ci, cj - 1]) / dy + (v[ci, cj] - v[ci - 1, cj]) / dx)
            shear += 0.25 * weight * 2.0 * sxy * sxy
            corners += 0.25 * weight
    return num, den, shear, corners


def strain_rate_norm(grid: Grid, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``|S|`` (Frobenius norm of the strain rate) at every cell centre, (nx, ny)."""
    return np.sqrt(_strain_field(u, v, grid.dx, grid.dy))


def deformation(
    grid: Grid,
    u: np.ndarray,
    v: np.ndarray,
    footprints: Sequence[Footprint],
    U: np.ndarray,
    omega: np.ndarray,
    radius,
    velocity_floor=None,
    gravity: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """Per body, the deformation rate ``D`` (n,) of the module docstring (1/s), and the
    relative deformation ``D_rel`` (n,) = ``D R / (|U| + |ω| R + v_floor)``, with
    ``v_floor = velocity_floor`` (scalar or (n,)) or, when None, ``sqrt(gravity R)``
    (with a zero floor, a body at rest gets 0 if undeformed, inf otherwise).
    ``U``, ``ω`` are the bodies' rigid motion, ``radius`` their bounding radii."""
    n = len(footprints)
    R = per_body(radius, n)
    U = np.asarray(U, dtype=np.float64).reshape(n, 2)
    omega = per_body(omega, n)
    floor = np.sqrt(gravity * R) if velocity_floor is None else per_body(velocity_floor, n)
    D = np.zeros(n)
    for k, fp in enumerate(footprints):
        normal, cells, shear, corners = _window_strain(
            u, v, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0, grid.dx, grid.dy
        )
        if cells <= 0.0:
            raise ValueError(f"body {k + 1} covers no cell of the grid")
        D[k] = math.sqrt(normal / cells + (shear / corners if corners > 0.0 else 0.0))
    scale = (np.hypot(U[:, 0], U[:, 1]) + np.abs(omega) * R + floor) / R
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero floor on a body at rest
        relative = np.where(scale > 0.0, D / scale, np.where(D > 0.0, np.inf, 0.0))
    return D, relative
