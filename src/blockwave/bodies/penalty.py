"""Penalised rigid bodies: rigid motion from the flow, deformation, penalty viscosity,
three-material properties, hydrodynamic forces and Brinkman obstacles.

A body is a fluid of very high viscosity (paper §2.1.4, eq. 8): making ``μ_s`` large forces
the strain rate ``S = (∇u + ∇uᵀ)/2`` to vanish inside it, so the one-fluid Navier-Stokes
solve moves it rigidly and couples it to the fluid implicitly (Ritz & Caltagirone 1999,
Int. J. Numer. Meth. Fluids 30, 1067; Caltagirone & Vincent 2001, C. R. Acad. Sci. Paris
IIb 329, 607). Pure functions on arrays; every loop over cells is a Numba kernel, the loops
over bodies are Python. Body ``k`` (0-based) is given by its :class:`~blockwave.bodies.
shapes.Footprint` (exact solid fractions ``φ_k`` on a window of cells) and its centre ``X_k``.

1. Rigid motion from the flow (Patankar 2001, "A formulation for fast computations of rigid
   particulate flows", CTR Annual Research Briefs, 185-196): the body's velocity ``U_k`` and
   spin ``ω_k`` are the momentum-weighted projection of the flow onto rigid motions,

       U_k = Σ φ u / Σ φ,      ω_k = Σ φ (r × u) / Σ φ |r|²,     r = x − X_k,

   weighted by the solid mass ``ρ_k φ dV``; ``ρ_k`` and ``dV`` are uniform over one body and
   cancel. These are the formulas about the *discrete* centroid (where ``Σ φ r = 0``); the
   exact fractions' weighted centroid differs from ``X_k`` by round-off-to-O(h²), so the
   functions here solve the equivalent weighted least-squares fit about ``X_k``
   (minimise ``Σ φ |u − U − ω e_z × r|²``), the 3 x 3 normal equations

       [ W    0   −S_y ] [U_x]   [ Σ φ u_x          ]
       [ 0    W    S_x ] [U_y] = [ Σ φ u_y          ]      W = Σφ, S = Σ φ r,
       [−S_y  S_x  S_rr] [ ω ]   [ Σ φ (r × u)      ]      S_rr = Σ φ |r|²,

   which reduce to the two formulas above when ``S = 0`` and return ``U`` at ``X_k``. Any
   rigid field is recovered exactly, to round-off, at any position and angle. Two variants:

   * ``method="cells"`` (default): u at cell centres (means of the two faces), weight φ;
   * ``method="faces"``: the MAC face velocities themselves, with the face fractions
     ``χ_f`` (mean of the two cells sharing the face, a boundary face takes its one cell:
     the solid part of the face density of :mod:`blockwave.materials`), the x- and
     y-equations weighted by the x- and y-face fractions.

   Measured: the two are the *same* sums for a body clear of the domain edge (summation by
   parts, ``Σ_f (φ_L + φ_R)/2 u_f = Σ_c φ_c (u_W + u_E)/2``, and the lever arms of a u face
   and of its cells are equal), so neither is more accurate; they differ only on the domain
   faces, which the face variant weights with their cell's whole fraction. Both recover
   rigid fields to round-off, and are second-order accurate for smooth non-rigid fields
   (errors 1.8e-3, 4.6e-4, 1.2e-4, 3.1e-5 in U at 16, 32, 64, 128 cells per unit for a disc
   of radius 0.2 against the continuous projection). The default is the cell form written
   in the paper's terms; the face form is kept as the check that the identity holds.

2. Deformation measure (Ducassou 2016, PhD thesis, Univ. Bordeaux, "Modélisation d'écoulements
   à phases multiples ... pénalisation"; Vincent, Caltagirone et al.): per body

       D_k² = Σ_cells φ (S_xx² + S_yy²) / Σ_cells φ + Σ_corners φ̄ 2 S_xy² / Σ_corners φ̄,

   over the cells the body holds at least half of (its rigid staircase, see
   :mod:`blockwave.materials`), with ``S_xx = ∂u/∂x``, ``S_yy = ∂v/∂y`` by MAC differences
   at the cells and ``S_xy = (∂u/∂y + ∂v/∂x)/2`` at the interior corners at least three of
   whose four cells are the body's (the corners the materials make rigid; φ̄ the mean of
   the four fractions): the mean square of the Frobenius norm of S. A mixed corner carries the fluid's shear past the body, which no
   penalty viscosity removes; a domain-boundary corner lacks one of the two differences.
   All these differences are exact for linear fields. Relative to the rigid-motion rate

       D_rel = D_k / [(|U_k| + |ω_k| R_k + v_floor) / R_k],    v_floor = sqrt(g R_k)

   (``R_k`` the bounding radius) by default: ``sqrt(g R)`` is the speed a body gains falling
   over its own radius, the natural scale of a landslide block, so a body at rest does not
   divide by zero and a tiny rigid speed does not make round-off look like deformation.
   Pass ``velocity_floor`` for another case scale (e.g. the inflow speed of a channel).

3. Penalty viscosity controller (:class:`PenaltyViscosity`): the paper's criterion (after
   Ducassou et al.) "raise μ_s until the deformation over the body, relative to its rigid
   motion, is below a tolerance". After each step ``update(k, D_rel)`` multiplies ``μ_k``
   by ``factor`` when ``D_rel > tolerance``, capped at ``mu_max``. Start (see
   :func:`start_viscosity`): ``max(1e3 μ_ref, ρ_s R² / dt)``. Stress continuity at the
   body's surface makes the strain inside about ``μ_ref / μ_s`` of the fluid's there, so
   1e3 matches the default tolerance 1e-3 when the fluid strain is of the rigid rate; and
   ``μ_s ≥ ρ_s R² / dt`` makes the body's viscous relaxation time ``ρ_s R² / μ_s`` at most
   one step, so the implicit viscous solve damps any deformation within the step it
   appears. ``mu_max = 1e10 μ_ref``: the coupled matrix's condition number grows like
   ``μ_s / μ_ref`` (times the grid factor ~ N); beyond ~1e10 a double-precision solve
   (eps 1e-16) keeps too few digits of the fluid velocities next to the body. ``μ_k``
   never decreases within a run: deformation accumulates (a body does not "un-deform"
   when μ falls again), lowering and raising it would make the rigidity oscillate with
   the flow, and a constant matrix coefficient lets the flow solver reuse its
   factorisation / preconditioner between steps.

4. Three-material input: :func:`solid_properties` sums ``φ_k``, ``φ_k ρ_k``, ``φ_k μ_k`` over
   bodies so that materials.py mixes ``ρ = C ρ_w + Σ φ_k ρ_k + (1 − C − Cs) ρ_a`` (and the
   same for μ). Where bodies overlap (``Σ φ_k > 1``) the three sums are scaled by
   ``1 / Σ φ_k``: ``Cs`` is capped at 1 as in :func:`~blockwave.bodies.shapes.rasterise`
   and the solid density there is the fraction-weighted mean of the bodies'.

5. Hydrodynamic force and torque on a moving body from its momentum balance: the flow solve
   gives its new velocity, and

       F_k = m_k (U_k^{n+1} − U_k^n)/dt − m_k g − B_k,
       T_k = I_k (ω_k^{n+1} − ω_k^n)/dt − T_B,k,

   ``B_k``, ``T_B,k`` the applied volume force (collision driving) integrated over the body
   (:func:`integrate_over_bodies`). For a fixed obstacle held by a Brinkman term
   ``λ χ (u − 0)`` in the momentum equation (Angot, Bruneau & Fabrie 1999, Numer. Math. 81,
   497-520) the force of the fluid on the obstacle is the integral of that term,
   ``F = Σ_f λ_f u_f dV`` over the faces (:func:`brinkman_force`; its torque
   ``Σ_f r × λ_f u_f dV``: :func:`brinkman_torque`), with the velocities of the implicit
   solve in which λ was used.

6. Brinkman coefficients: ``λ_f = strength χ_f ρ_f / dt`` per face, with the face fraction
   χ_f = min of the two cells' by default, so that a face is closed only where the solid
   reaches it (the rule and its DFG evidence: :func:`brinkman_coefficients`), added by the flow solver to the diagonal ``ρ_f / dt`` of its momentum
   matrix. In a fully solid face the update becomes ``(1 + strength) u = (rhs of the free
   fluid)`` so the velocity there is ``~1/strength`` of the free stream: 1e8 gives 1e-8,
   below the solver tolerances, while the diagonal grows only by 1e8 — a direct solver is
   unaffected (its backward error is relative to the matrix norm and the penalised rows are
   diagonally dominant), and the velocities of the fluid keep ~8 digits.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import NamedTuple, Sequence

import numpy as np
from numba import njit

from ..grid import Grid
from ..materials import x_face_mean, y_face_mean

from .shapes import Footprint

__all__ = [
    "RIGID_METHODS",
    "rigid_motion",
    "strain_rate_norm",
    "deformation",
    "start_viscosity",
    "DeformationRecord",
    "PenaltyViscosity",
    "solid_properties",
    "obstacle_fraction",
    "obstacle_mask",
    "face_fractions",
    "integrate_over_bodies",
    "momentum_balance_force",
    "brinkman_coefficients",
    "brinkman_force",
    "brinkman_torque",
]

log = logging.getLogger(__name__)

RIGID_METHODS = ("cells", "faces")


# ----------------------------------------------------------------------------- kernels


@njit(cache=True)
def _window_value(values, a, b):
    """Footprint value at window index (a, b); zero outside the window."""
    if 0 <= a < values.shape[0] and 0 <= b < values.shape[1]:
        return values[a, b]
    return 0.0


@njit(cache=True)
def _face_weight(values, a, b, axis, first_face, last_face):
    """Solid fraction of the face between window cells (a - 1, b) and (a, b) (axis 0) or
    (a, b - 1) and (a, b) (axis 1): their mean, or the one cell's value on a domain face."""
    if axis == 0:
        left, right = _window_value(values, a - 1, b), _window_value(values, a, b)
    else:
        left, right = _window_value(values, a, b - 1), _window_value(values, a, b)
    if first_face:
        return right
    if last_face:
        return left
    return 0.5 * (left + right)


@njit(cache=True)
def _face_moments(u, v, values, i0, j0, dx, dy, cx, cy):
    """Normal-equation moments of the face variant: (Wu, Wv, S_y(u faces), S_x(v faces),
    S_rr, Σχu, Σχv, Σ(r x u)), r relative to (cx, cy)."""
    ni, nj = values.shape
    nx, ny = v.shape[0], u.shape[1]
    out = np.zeros(8)
    for a in range(ni + 1):  # u faces i0 .. i0 + ni
        i = i0 + a
        for b in range(nj):
            w = _face_weight(values, a, b, 0, i == 0, i == nx)
            if w == 0.0:
                continue
            ry = (j0 + b + 0.5) * dy - cy
            uf = u[i, j0 + b]
            out[0] += w
            out[2] += w * ry
            out[4] += w * ry * ry
            out[5] += w * uf
            out[7] -= w * ry * uf
    for a in range(ni):  # v faces j0 .. j0 + nj
        rx = (i0 + a + 0.5) * dx - cx
        for b in range(nj + 1):
            j = j0 + b
            w = _face_weight(values, a, b, 1, j == 0, j == ny)
            if w == 0.0:
                continue
            vf = v[i0 + a, j]
            out[1] += w
            out[3] += w * rx
            out[4] += w * rx * rx
            out[6] += w * vf
            out[7] += w * rx * vf
    return out


@njit(cache=True)
def _cell_moments(u, v, values, i0, j0, dx, dy, cx, cy):
    """Normal-equation moments of the cell variant, same layout as :func:`_face_moments`."""
    ni, nj = values.shape
    out = np.zeros(8)
    for a in range(ni):
        i = i0 + a
        rx = (i + 0.5) * dx - cx
        for b in range(nj):
            w = values[a, b]
            if w == 0.0:
                continue
            j = j0 + b
            ry = (j + 0.5) * dy - cy
            uc = 0.5 * (u[i, j] + u[i + 1, j])
            vc = 0.5 * (v[i, j] + v[i, j + 1])
            out[0] += w
            out[1] += w
            out[2] += w * ry
            out[3] += w * rx
            out[4] += w * (rx * rx + ry * ry)
            out[5] += w * uc
            out[6] += w * vc
            out[7] += w * (rx * vc - ry * uc)
    return out


@njit(cache=True)
def _cell_strain_sq(u, v, i, j, dx, dy):
    """|S|² = S_xx² + S_yy² + 2 S_xy² at the centre of cell (i, j) (see module docstring)."""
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
    the interior corners three quarters inside it (module docstring, item 2)."""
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


@njit(cache=True)
def _accumulate(total, rho, mu, values, i0, j0, density, viscosity):
    ni, nj = values.shape
    for a in range(ni):
        for b in range(nj):
            w = values[a, b]
            total[i0 + a, j0 + b] += w
            rho[i0 + a, j0 + b] += w * density
            mu[i0 + a, j0 + b] += w * viscosity


@njit(cache=True)
def _normalise_overlap(total, rho, mu):
    nx, ny = total.shape
    for i in range(nx):
        for j in range(ny):
            if total[i, j] > 1.0:
                scale = 1.0 / total[i, j]
                total[i, j] = 1.0
                rho[i, j] *= scale
                mu[i, j] *= scale


@njit(cache=True)
def _window_integrals(fx, fy, values, i0, j0, dx, dy, cx, cy):
    """(Σ φ f_x, Σ φ f_y, Σ φ r × f) dV over the footprint's cells."""
    ni, nj = values.shape
    dv = dx * dy
    out = np.zeros(3)
    for a in range(ni):
        rx = (i0 + a + 0.5) * dx - cx
        for b in range(nj):
            w = values[a, b] * dv
            if w == 0.0:
                continue
            gx, gy = fx[i0 + a, j0 + b], fy[i0 + a, j0 + b]
            out[0] += w * gx
            out[1] += w * gy
            out[2] += w * (rx * gy - ((j0 + b + 0.5) * dy - cy) * gx)
    return out


@njit(cache=True)
def _weighted_sum(coefficient, velocity, dv):
    total = 0.0
    ni, nj = coefficient.shape
    for i in range(ni):
        for j in range(nj):
            total += coefficient[i, j] * velocity[i, j]
    return total * dv


# ----------------------------------------------------------------------------- 1. rigid motion


def _per_body(values, n: int) -> np.ndarray:
    """``values`` (a scalar or (n,)) as float64 (n,), broadcast only where it must be."""
    values = np.asarray(values, dtype=np.float64)
    return values if values.shape == (n,) else np.broadcast_to(values, (n,))


def _as_centres(centres, n: int) -> np.ndarray:
    X = np.asarray(centres, dtype=np.float64).reshape(-1, 2)
    if X.shape[0] != n:
        raise ValueError(f"need {n} centres, got {X.shape[0]}")
    return X


def rigid_motion(
    grid: Grid,
    u: np.ndarray,
    v: np.ndarray,
    footprints: Sequence[Footprint],
    centres,
    method: str = "cells",
) -> tuple[np.ndarray, np.ndarray]:
    """Velocities ``U`` (n, 2) at the centres ``X`` (n, 2) and spins ``ω`` (n,) of the
    bodies: the momentum-weighted rigid projection of the MAC velocity (u, v) over each
    body's fractions (module docstring, item 1; ``method`` "faces" or "cells")."""
    if method not in RIGID_METHODS:
        raise ValueError(f"method must be one of {RIGID_METHODS}, got {method!r}")
    kernel = _face_moments if method == "faces" else _cell_moments
    X = _as_centres(centres, len(footprints))
    U = np.zeros((len(footprints), 2))
    omega = np.zeros(len(footprints))
    for k, fp in enumerate(footprints):
        m = kernel(u, v, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0,
                   grid.dx, grid.dy, X[k, 0], X[k, 1])
        wu, wv, sy, sx, srr = m[0], m[1], m[2], m[3], m[4]
        if wu <= 0.0 or wv <= 0.0:
            raise ValueError(f"body {k + 1} covers no face of the grid")
        matrix = np.array([[wu, 0.0, -sy], [0.0, wv, sx], [-sy, sx, srr]])
        U[k, 0], U[k, 1], omega[k] = np.linalg.solve(matrix, m[5:8])
    return U, omega


# ----------------------------------------------------------------------------- 2. deformation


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
    """Per body, the deformation rate ``D`` (n,) of item 2 (1/s), and the
    relative deformation ``D_rel`` (n,) = ``D R / (|U| + |ω| R + v_floor)``, with
    ``v_floor = velocity_floor`` (scalar or (n,)) or, when None, ``sqrt(gravity R)``
    (with a zero floor, a body at rest gets 0 if undeformed, inf otherwise).
    ``U``, ``ω`` are the bodies' rigid motion (:func:`rigid_motion`), ``radius`` their
    bounding radii."""
    n = len(footprints)
    R = _per_body(radius, n)
    U = np.asarray(U, dtype=np.float64).reshape(n, 2)
    omega = _per_body(omega, n)
    floor = np.sqrt(gravity * R) if velocity_floor is None else _per_body(velocity_floor, n)
    D = np.zeros(n)
    for k, fp in enumerate(footprints):
        normal, cells, shear, corners = _window_strain(u, v, np.ascontiguousarray(fp.values, dtype=np.float64),
                                                       fp.i0, fp.j0, grid.dx, grid.dy)
        if cells <= 0.0:
            raise ValueError(f"body {k + 1} covers no cell of the grid")
        D[k] = math.sqrt(normal / cells + (shear / corners if corners > 0.0 else 0.0))
    scale = (np.hypot(U[:, 0], U[:, 1]) + np.abs(omega) * R + floor) / R
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero floor on a body at rest
        relative = np.where(scale > 0.0, D / scale, np.where(D > 0.0, np.inf, 0.0))
    return D, relative


# ----------------------------------------------------------------------------- 3. controller


def start_viscosity(mu_ref: float, density, radius, dt: float, ratio: float = 1e3) -> np.ndarray:
    """Starting penalty viscosities ``max(ratio μ_ref, ρ_s R² / dt)`` per body (module
    docstring, item 3)."""
    rho = np.asarray(density, dtype=np.float64)
    R = np.asarray(radius, dtype=np.float64)
    return np.maximum(ratio * mu_ref, rho * R**2 / dt)


class DeformationRecord(NamedTuple):
    """One controller update: step count, body id (1-based), measured relative deformation,
    viscosity before and after."""

    step: int
    body: int
    deformation: float
    mu_before: float
    mu_after: float


@dataclass
class PenaltyViscosity:
    """Per-body penalty viscosity raised until each body is rigid to ``tolerance``.

    ``mu_start``: scalar or (n,) starting viscosities (default ``1e3 mu_ref``; see
    :func:`start_viscosity` for the time-scale start). ``mu_max`` defaults to
    ``1e10 mu_ref``. ``viscosity`` holds the current values; ``log`` every update.
    """

    mu_ref: float
    n_bodies: int = 1
    tolerance: float = 1e-3
    factor: float = 10.0
    mu_max: float | None = None
    mu_start: float | np.ndarray | None = None
    viscosity: np.ndarray = field(init=False)
    log: list[DeformationRecord] = field(init=False, default_factory=list)
    steps: np.ndarray = field(init=False)
    capped: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        if not self.mu_ref > 0.0:
            raise ValueError(f"mu_ref must be > 0, got {self.mu_ref}")
        if not self.factor > 1.0:
            raise ValueError(f"factor must be > 1, got {self.factor}")
        if not self.tolerance > 0.0:
            raise ValueError(f"tolerance must be > 0, got {self.tolerance}")
        if self.mu_max is None:
            self.mu_max = 1e10 * self.mu_ref
        start = 1e3 * self.mu_ref if self.mu_start is None else self.mu_start
        self.viscosity = np.minimum(_per_body(start, self.n_bodies).copy(), self.mu_max)
        self.steps = np.zeros(self.n_bodies, dtype=np.int64)
        self.capped = np.zeros(self.n_bodies, dtype=bool)  # warned once that mu_max is not enough

    def update(self, k: int, relative_deformation: float) -> np.ndarray:
        """Record body ``k``'s (0-based) relative deformation after a step; raise its
        viscosity by ``factor`` (capped at ``mu_max``) if it exceeds the tolerance.
        Returns the per-body viscosities (n,)."""
        before = float(self.viscosity[k])
        d = float(relative_deformation)
        if d > self.tolerance:
            self.viscosity[k] = min(before * self.factor, self.mu_max)
            if before >= self.mu_max and not self.capped[k]:
                self.capped[k] = True
                log.warning("body %d: deformation %.3g above tolerance %.3g at mu_max %.3g",
                            k + 1, d, self.tolerance, self.mu_max)
        self.steps[k] += 1
        self.log.append(DeformationRecord(int(self.steps[k]), k + 1, d, before, float(self.viscosity[k])))
        log.debug("body %d: relative deformation %.3g, mu_s %.3g -> %.3g",
                  k + 1, d, before, self.viscosity[k])
        return self.viscosity

    def update_all(self, relative_deformation) -> np.ndarray:
        """:meth:`update` for every body, deformations (n,)."""
        d = _per_body(relative_deformation, self.n_bodies)
        for k in range(self.n_bodies):
            self.update(k, d[k])
        return self.viscosity

    def state_dict(self) -> dict:
        """What evolves (for a checkpoint): viscosities, update counts, the capped flags;
        ``log`` is history and is not kept."""
        return {"viscosity": self.viscosity.copy(), "steps": self.steps.copy(), "capped": self.capped.copy()}

    def load_state_dict(self, state: dict) -> None:
        self.viscosity = np.array(state["viscosity"], dtype=np.float64)
        self.steps = np.array(state["steps"], dtype=np.int64)
        self.capped = np.array(state["capped"], dtype=bool)


# ----------------------------------------------------------------------------- 4. materials input


def solid_properties(
    grid: Grid, footprints: Sequence[Footprint], densities, viscosities
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell arrays (nx, ny): ``Cs = Σ φ_k``, ``Σ φ_k ρ_k`` and ``Σ φ_k μ_k`` (scaled by
    ``1 / Σ φ_k`` where bodies overlap, so that ``Cs <= 1``)."""
    n = len(footprints)
    rho_k = _per_body(densities, n)
    mu_k = _per_body(viscosities, n)
    cs = np.zeros((grid.nx, grid.ny))
    rho = np.zeros((grid.nx, grid.ny))
    mu = np.zeros((grid.nx, grid.ny))
    for k, fp in enumerate(footprints):
        _accumulate(cs, rho, mu, np.ascontiguousarray(fp.values, dtype=np.float64),
                    fp.i0, fp.j0, rho_k[k], mu_k[k])
    _normalise_overlap(cs, rho, mu)
    return cs, rho, mu


def obstacle_fraction(grid: Grid, footprints: Sequence[Footprint]) -> np.ndarray:
    """Solid fraction χ (nx, ny) of fixed obstacles, summed and capped at 1."""
    chi, _, _ = solid_properties(grid, footprints, 0.0, 0.0)
    return chi


def obstacle_mask(grid: Grid, footprints: Sequence[Footprint], threshold: float = 0.5) -> np.ndarray:
    """Boolean (nx, ny): cells at least ``threshold`` solid (same rule as the "fraction"
    identification rule of :mod:`blockwave.bodies.shapes`)."""
    return obstacle_fraction(grid, footprints) >= threshold


def face_fractions(cell_fraction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face solid fractions (x faces (nx + 1, ny), y faces (nx, ny + 1)): the mean of the two
    cells sharing the face, a boundary face its one cell (as the face densities)."""
    c = np.ascontiguousarray(cell_fraction, dtype=np.float64)
    return x_face_mean(c), y_face_mean(c)


# ----------------------------------------------------------------------------- 5. forces


def integrate_over_bodies(
    grid: Grid, footprints: Sequence[Footprint], centres, fx: np.ndarray, fy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Integrals over each body of a cell-centred force density (fx, fy) (N/m³, (nx, ny)):
    force ``Σ φ f dV`` (n, 2) and torque about ``X_k`` ``Σ φ r × f dV`` (n,); the ``B_k``,
    ``T_B,k`` of :func:`momentum_balance_force` for e.g.
    :func:`blockwave.bodies.forcing.force_on_cells`."""
    X = _as_centres(centres, len(footprints))
    fx = np.ascontiguousarray(fx, dtype=np.float64)
    fy = np.ascontiguousarray(fy, dtype=np.float64)
    force = np.zeros((len(footprints), 2))
    torque = np.zeros(len(footprints))
    for k, fp in enumerate(footprints):
        m = _window_integrals(fx, fy, np.ascontiguousarray(fp.values, dtype=np.float64),
                              fp.i0, fp.j0, grid.dx, grid.dy, X[k, 0], X[k, 1])
        force[k] = m[:2]
        torque[k] = m[2]
    return force, torque


def momentum_balance_force(
    mass,
    inertia,
    V_old,
    V_new,
    omega_old,
    omega_new,
    dt: float,
    gravity=(0.0, -9.81),
    applied_force=None,
    applied_torque=None,
) -> tuple[np.ndarray, np.ndarray]:
    """Hydrodynamic force (n, 2) and torque (n,) on free bodies from their momentum balance
    over one step: ``F = m (V_new − V_old)/dt − m g − B``, ``T = I (ω_new − ω_old)/dt − T_B``.

    ``V_*`` (n, 2) and ``omega_*`` (n,) are the bodies' rigid motion before and after the flow
    solve (:func:`rigid_motion`), ``gravity`` the acceleration (2,), ``applied_force`` (n, 2)
    and ``applied_torque`` (n,) the applied volume forces integrated over each body
    (:func:`integrate_over_bodies`; zero when None). Per unit depth: N/m and N.
    """
    m = np.atleast_1d(np.asarray(mass, dtype=np.float64))
    n = m.shape[0]
    I = _per_body(inertia, n)
    dV = np.asarray(V_new, dtype=np.float64).reshape(n, 2) - np.asarray(V_old, dtype=np.float64).reshape(n, 2)
    dw = _per_body(np.asarray(omega_new, dtype=np.float64) - np.asarray(omega_old, dtype=np.float64), n)
    B = np.zeros((n, 2)) if applied_force is None else np.asarray(applied_force, dtype=np.float64).reshape(n, 2)
    TB = np.zeros(n) if applied_torque is None else _per_body(applied_torque, n)
    g = np.asarray(gravity, dtype=np.float64).reshape(2)
    force = m[:, None] * dV / dt - m[:, None] * g[None, :] - B
    torque = I * dw / dt - TB
    return force, torque


# ----------------------------------------------------------------------------- 6. Brinkman


def brinkman_coefficients(
    grid: Grid,
    obstacle_fraction: np.ndarray,
    rho_u: np.ndarray,
    rho_v: np.ndarray,
    dt: float,
    strength: float = 1e8,
    faces: str = "touch",
) -> tuple[np.ndarray, np.ndarray]:
    """Per-face Brinkman coefficients ``λ_f = strength χ_f ρ_f / dt`` (kg m⁻³ s⁻¹), x faces
    (nx + 1, ny) and y faces (nx, ny + 1), of *one convex* obstacle whose exact cell
    fractions are ``obstacle_fraction`` (nx, ny); the flow solver adds ``λ_f`` to the
    diagonal of the momentum row of face f (module docstring, item 6, for ``strength``).

    Face fraction ``χ_f`` (``faces``):

    * ``"touch"`` (default): ``χ_f = min(χ_L, χ_R)`` of the two cells sharing the face (a
      domain-edge face takes its one cell). For a convex solid this is positive exactly
      when the face *segment itself* meets the solid's interior: if the solid reaches into
      both cells, the chord between a solid point of each lies in the solid and crosses
      the face segment; if it misses one cell, it misses the face. With ``strength`` =
      1e8 a face with ``χ_f`` well above 1e-8 is closed (u_f ~ 1e-8 / χ_f of the flow)
      and a face the solid does not touch is free, so the discrete body is the set of
      MAC faces the solid touches. Checked against the exact segment-in-disc fraction
      for the DFG disc at D/dx = 10 .. 40: the same faces above 1e-6, and below it only
      round-off slivers (≤ 1e-14, where the circle is tangent to a grid line), which the
      linear law leaves open as it should. Pass one obstacle per call (as the ensemble
      does): for a union of solids the rule can close a face between two of them;
    * ``"mean"``: ``χ_f`` from :func:`face_fractions`, the mean of the two cells. Every
      face of a cell holding any solid gets a positive ``χ_f``, so with a large
      ``strength`` the body is grown to all its cut cells, about half a cell on every
      side (the outer face of a cut cell is closed although the solid does not reach it).

    Why "touch" (Schäfer & Turek DFG 2D-1, Re = 20; cD, ΔP relative errors, cells
    [220, 41] .. [880, 164] = D/dx 10, 20, 30, 40; validation/dfg_cylinder.py --rule):

    ============  ==============================  ==============================
    rule          cD error, D/dx 10/20/30/40      ΔP error, D/dx 10/20/30/40
    ============  ==============================  ==============================
    touch         −3.26 / −0.44 / −0.20 / −0.05   −5.97 / −3.48 / −2.62 / −2.08
    mean          +1.62 / +2.19 / +1.50 / +1.23   −13.1 / −7.05 / −5.20 / −4.15
    ============  ==============================  ==============================

    (steady state at t = 8 s, cD changing by 2e-6 relative per step). "touch" converges
    monotonically, within 0.5 % of the reference from D/dx = 20 (cD = 5.5769 at D/dx = 40,
    inside the benchmark's band 5.57-5.59), ΔP within 3 % from D/dx = 30; "mean" is not
    monotone in h (how much of a cut cell lies outside the solid varies with the grid)
    and stays 1-2 % high. Variants measured and rejected (D/dx 10 / 20 / 30, cD error %):

    * volume-fraction blend ``λ_f = (ρ_f/dt) χ_f / (1 − χ_f)`` capped at ``strength ρ_f/dt``
      (Kajishima et al. 2001 type; the implicit solve would give ``u_f ≈ (1 − χ_f) u``):
      −10.6 / −8.8; the blend holds only where ``ρ/dt`` dominates the momentum row, and in
      this steady implicit run (dt = 0.2 s) the viscous part of the diagonal,
      ``μ(4/dx² + 2/dy²)``, is 12 (D/dx 10) to 190 (D/dx 40) times ``ρ/dt``, so cut faces
      leak and the body shrinks; by construction the steady result also depends on dt;
    * the same blend with the fluid row's diagonal ``ρ/dt + μ(4/dx² + 2/dy²)`` in place of
      ``ρ/dt`` (dt-independent): −3.36 / −2.40 / −1.65, slower than "touch": a finite
      penalty on the cut faces is a porous rim of depth ~h (Brinkman layer ``√(μ/λ)``)
      through which the flow slips, so the no-slip wall sits inside the true surface;
    * the blend on the exact face-segment fraction: −8.8 / −6.8 (the ρ/dt form),
      −6.1 / −3.3 (the diagonal form);
    * a face closed where its mean fraction is at least 1/2 (a volume-consistent
      staircase): −3.26 / −2.50 / −2.50, no convergence at these resolutions.
    """
    if obstacle_fraction.shape != (grid.nx, grid.ny):
        raise ValueError(f"obstacle fraction must be {(grid.nx, grid.ny)}, got {obstacle_fraction.shape}")
    if np.shape(rho_u) != (grid.nx + 1, grid.ny) or np.shape(rho_v) != (grid.nx, grid.ny + 1):
        raise ValueError(f"face densities must be {(grid.nx + 1, grid.ny)} and {(grid.nx, grid.ny + 1)},"
                         f" got {np.shape(rho_u)} and {np.shape(rho_v)}")
    if faces == "touch":  # one pass, no temporaries: the ensemble calls it every step
        return _touch_coefficients(np.ascontiguousarray(obstacle_fraction, dtype=np.float64),
                                   np.ascontiguousarray(rho_u, dtype=np.float64),
                                   np.ascontiguousarray(rho_v, dtype=np.float64), float(strength), float(dt))
    if faces == "mean":
        chi_u, chi_v = face_fractions(obstacle_fraction)
        return strength * chi_u * rho_u / dt, strength * chi_v * rho_v / dt
    raise ValueError(f"faces must be 'touch' or 'mean', got {faces!r}")


@njit(cache=True)
def _touch_coefficients(chi, rho_u, rho_v, strength, dt):
    """``strength χ_f ρ_f / dt`` on x and y faces, ``χ_f`` the smaller fraction of the
    face's two cells, the one cell's on a domain face (the "touch" rule)."""
    nx, ny = chi.shape
    lam_u = np.empty((nx + 1, ny))
    for i in range(nx + 1):
        for j in range(ny):
            chi_f = chi[0, j] if i == 0 else chi[nx - 1, j] if i == nx else min(chi[i - 1, j], chi[i, j])
            lam_u[i, j] = strength * chi_f * rho_u[i, j] / dt
    lam_v = np.empty((nx, ny + 1))
    for i in range(nx):
        for j in range(ny + 1):
            chi_f = chi[i, 0] if j == 0 else chi[i, ny - 1] if j == ny else min(chi[i, j - 1], chi[i, j])
            lam_v[i, j] = strength * chi_f * rho_v[i, j] / dt
    return lam_u, lam_v


def brinkman_force(
    grid: Grid, lam_u: np.ndarray, lam_v: np.ndarray, u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    """Force (2,) of the fluid on the Brinkman-penalised obstacles, N per unit depth:
    ``F = Σ_f λ_f u_f dV`` over x faces (F_x) and y faces (F_y), with (u, v) the velocities
    of the implicit solve that used ``λ`` (the penalisation term ``−λ u`` takes this momentum
    out of the fluid; its reaction acts on the obstacle)."""
    dv = grid.cell_area
    return np.array([
        _weighted_sum(np.ascontiguousarray(lam_u, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64), dv),
        _weighted_sum(np.ascontiguousarray(lam_v, dtype=np.float64), np.ascontiguousarray(v, dtype=np.float64), dv),
    ])


def brinkman_torque(
    grid: Grid, lam_u: np.ndarray, lam_v: np.ndarray, u: np.ndarray, v: np.ndarray, centre
) -> float:
    """Torque about ``centre`` (2,) of the force of :func:`brinkman_force`, N m per unit depth:
    ``T = Σ_f r × λ_f u_f dV``, the lever arm ``x_f − c_x`` of a y face and ``−(y_f − c_y)``
    of an x face."""
    cx, cy = centre
    lam_u, lam_v, u, v = (np.ascontiguousarray(a, dtype=np.float64) for a in (lam_u, lam_v, u, v))
    return grid.cell_area * _brinkman_moment(lam_u, lam_v, u, v, grid.dx, grid.dy, float(cx), float(cy))


@njit(cache=True)
def _brinkman_moment(lam_u, lam_v, u, v, dx, dy, cx, cy):
    """``Σ (x − c_x) λ_v v − Σ (y − c_y) λ_u u`` over the y faces and the x faces."""
    nx, ny = lam_v.shape[0], lam_u.shape[1]
    about_u = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            about_u += ((j + 0.5) * dy - cy) * lam_u[i, j] * u[i, j]
    about_v = 0.0
    for i in range(nx):
        arm = (i + 0.5) * dx - cx
        for j in range(ny + 1):
            about_v += arm * lam_v[i, j] * v[i, j]
    return about_v - about_u
