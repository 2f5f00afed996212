"""Brinkman penalisation of fixed obstacles: the face coefficients, and the force and torque
the fluid exerts through them.

An obstacle is held at rest by a Brinkman term ``λ χ (u − 0)`` in the momentum equation
(Angot, Bruneau & Fabrie 1999, Numer. Math. 81, 497-520), implicit and diagonal: the flow
solver adds ``λ_f`` to the diagonal ``ρ_f / dt`` of the momentum row of face ``f``, with

    λ_f = strength χ_f ρ_f / dt,

``χ_f`` the obstacle's fraction of the face (:func:`brinkman_coefficients`, by default the
smaller fraction of its two cells: the face is closed only where the solid reaches it). In
a fully solid face the update becomes ``(1 + strength) u = (rhs of the free fluid)``, so the
velocity there is ``~1/strength`` of the free stream: ``strength = 1e8`` gives 1e-8, below
the solver tolerances, while the diagonal grows only by 1e8 — a direct solver is
unaffected (its backward error is relative to the matrix norm and the penalised rows are
diagonally dominant), and the velocities of the fluid keep ~8 digits.

The penalisation term ``−λ u`` takes momentum out of the fluid; its reaction is the force of
the fluid on the obstacle, from the velocities of the implicit solve in which λ was used:

    F = Σ_f λ_f u_f dV,        T = Σ_f r × λ_f u_f dV

(:func:`brinkman_force`, :func:`brinkman_torque`; the lever arm of a y face is
``x_f − c_x``, that of an x face ``−(y_f − c_y)``).

The coefficients live with the bodies rather than with the flow: they are a rule on an
obstacle's exact cell fractions, the flow only adds the λ it is given to its diagonal.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..grid import Grid
from .footprint import face_fractions

__all__ = ["BRINKMAN_STRENGTH", "BRINKMAN_FACES", "brinkman_coefficients", "brinkman_force", "brinkman_torque"]

BRINKMAN_STRENGTH = 1e8  # λ_f dt / ρ_f of a fully solid face (module docstring)
BRINKMAN_FACES = ("touch", "mean")


def brinkman_coefficients(
    grid: Grid,
    obstacle_fraction: np.ndarray,
    rho_u: np.ndarray,
    rho_v: np.ndarray,
    dt: float,
    strength: float = BRINKMAN_STRENGTH,
    faces: str = "touch",
) -> tuple[np.ndarray, np.ndarray]:
    """Per-face Brinkman coefficients ``λ_f = strength χ_f ρ_f / dt`` (kg m⁻³ s⁻¹), x faces
    (nx + 1, ny) and y faces (nx, ny + 1), of *one convex* obstacle whose exact cell
    fractions are ``obstacle_fraction`` (nx, ny) (module docstring).

    Face fraction ``χ_f`` (``faces``):

    * ``"touch"`` (default): ``χ_f = min(χ_L, χ_R)`` of the two cells sharing the face (a
      domain-edge face takes its one cell). For a convex solid this is positive exactly
      when the face *segment itself* meets the solid's interior: if the solid reaches into
      both cells, the chord between a solid point of each lies in the solid and crosses
      the face segment; if it misses one cell, it misses the face. With ``strength`` =
      1e8 a face with ``χ_f`` well above 1e-8 is closed (u_f ~ 1e-8 / χ_f of the flow)
      and a face the solid does not touch is free, so the discrete body is the set of
      MAC faces the solid touches; only round-off slivers where the circle is tangent to
      a grid line stay open, as the linear law leaves them. Pass one obstacle per call
      (as the ensemble does): for a union of solids the rule can close a face between
      two of them;
    * ``"mean"``: ``χ_f`` from :func:`~blockwave.bodies.footprint.face_fractions`, the mean
      of the two cells. Every face of a cell holding any solid gets a positive ``χ_f``, so
      with a large ``strength`` the body is grown to all its cut cells, about half a cell
      on every side (the outer face of a cut cell is closed although the solid does not
      reach it).

    The two rules on the DFG 2D-1 cylinder: docs/measurements.md.
    """
    if obstacle_fraction.shape != (grid.nx, grid.ny):
        raise ValueError(f"obstacle fraction must be {(grid.nx, grid.ny)}, got {obstacle_fraction.shape}")
    if np.shape(rho_u) != (grid.nx + 1, grid.ny) or np.shape(rho_v) != (grid.nx, grid.ny + 1):
        raise ValueError(
            f"face densities must be {(grid.nx + 1, grid.ny)} and {(grid.nx, grid.ny + 1)},"
            f" got {np.shape(rho_u)} and {np.shape(rho_v)}"
        )
    if faces == "touch":  # one pass, no temporaries: the ensemble calls it every step
        chi = np.ascontiguousarray(obstacle_fraction, dtype=np.float64)
        strength, dt = float(strength), float(dt)
        return (
            _touch_coefficients(chi, np.ascontiguousarray(rho_u, dtype=np.float64), strength, dt, 0),
            _touch_coefficients(chi, np.ascontiguousarray(rho_v, dtype=np.float64), strength, dt, 1),
        )
    if faces == "mean":
        chi_u, chi_v = face_fractions(obstacle_fraction)
        return strength * chi_u * rho_u / dt, strength * chi_v * rho_v / dt
    raise ValueError(f"faces must be one of {BRINKMAN_FACES}, got {faces!r}")


@njit(cache=True)
def _touch_coefficients(chi, rho, strength, dt, axis):
    """``strength χ_f ρ_f / dt`` on the faces normal to ``axis`` (x faces: 0, y faces: 1),
    ``χ_f`` the smaller fraction of the face's two cells, the one cell's on a domain face
    (the "touch" rule)."""
    cells = chi.shape[axis]
    lam = np.empty(rho.shape)
    for i in range(lam.shape[0]):
        for j in range(lam.shape[1]):
            face = i if axis == 0 else j
            if face == 0:
                chi_f = chi[i, j]
            else:
                before = chi[i - 1, j] if axis == 0 else chi[i, j - 1]
                chi_f = before if face == cells else min(before, chi[i, j])
            lam[i, j] = strength * chi_f * rho[i, j] / dt
    return lam


def brinkman_force(grid: Grid, lam_u: np.ndarray, lam_v: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Force (2,) of the fluid on the Brinkman-penalised obstacles, N per unit depth:
    ``F = Σ_f λ_f u_f dV`` over x faces (F_x) and y faces (F_y), with (u, v) the velocities
    of the implicit solve that used ``λ`` (the penalisation term ``−λ u`` takes this momentum
    out of the fluid; its reaction acts on the obstacle)."""
    dv = grid.cell_area
    return np.array(
        [
            _weighted_sum(np.ascontiguousarray(lam_u, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64), dv),
            _weighted_sum(np.ascontiguousarray(lam_v, dtype=np.float64), np.ascontiguousarray(v, dtype=np.float64), dv),
        ]
    )


def brinkman_torque(grid: Grid, lam_u: np.ndarray, lam_v: np.ndarray, u: np.ndarray, v: np.ndarray, centre) -> float:
    """Torque about ``centre`` (2,) of the force of :func:`brinkman_force`, N m per unit depth:
    ``T = Σ_f r × λ_f u_f dV``, the lever arm ``x_f − c_x`` of a y face and ``−(y_f − c_y)``
    of an x face."""
    cx, cy = centre
    lam_u, lam_v, u, v = (np.ascontiguousarray(a, dtype=np.float64) for a in (lam_u, lam_v, u, v))
    about_v = _face_moment(lam_v, v, 1, grid.dx, float(cx))
    return grid.cell_area * (about_v - _face_moment(lam_u, u, 0, grid.dy, float(cy)))


@njit(cache=True)
def _face_moment(lam, velocity, axis, h, centre):
    """``Σ r_a λ u`` over the faces normal to ``axis``, ``r_a`` the arm along the other axis
    (``y − c_y`` of an x face, ``x − c_x`` of a y face; spacing ``h``, centre coordinate
    ``centre``)."""
    total = 0.0
    for i in range(lam.shape[0]):
        for j in range(lam.shape[1]):
            arm = ((j if axis == 0 else i) + 0.5) * h - centre
            total += arm * lam[i, j] * velocity[i, j]
    return total


@njit(cache=True)
def _weighted_sum(coefficient, velocity, dv):
    """``Σ coefficient velocity dV`` over all faces."""
    total = 0.0
    ni, nj = coefficient.shape
    for i in range(ni):
        for j in range(nj):
            total += coefficient[i, j] * velocity[i, j]
    return total * dv
