"""Loads on moving bodies: the hydrodynamic force and torque from each body's momentum
balance, and the integrals of a volume force over the bodies.

The flow solve gives each body's new rigid motion (:func:`~blockwave.bodies.footprint.
rigid_motion`); what changed its momentum over the step, less gravity and the applied
volume forces, is the fluid's force on it:

    F_k = m_k (U_k^{n+1} − U_k^n)/dt − m_k g − B_k,
    T_k = I_k (ω_k^{n+1} − ω_k^n)/dt − T_B,k,

``B_k``, ``T_B,k`` the applied volume force ``f`` (e.g. the collision drive of
:func:`blockwave.bodies.forcing.force_on_cells`) integrated over the body's fractions,

    B_k = Σ φ_k f dV,      T_B,k = Σ φ_k (r × f) dV,      r = x_c − X_k

at the cell centres (:func:`integrate_over_bodies`). Per unit depth: N/m and N.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from ..grid import Grid
from .footprint import Footprint
from .rigid import as_centres, per_body

__all__ = ["integrate_over_bodies", "momentum_balance_force"]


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


def integrate_over_bodies(
    grid: Grid, footprints: Sequence[Footprint], centres, fx: np.ndarray, fy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Integrals over each body of a cell-centred force density (fx, fy) (N/m³, (nx, ny)):
    force ``Σ φ f dV`` (n, 2) and torque about ``X_k`` ``Σ φ r × f dV`` (n,); the ``B_k``,
    ``T_B,k`` of :func:`momentum_balance_force` for e.g.
    :func:`blockwave.bodies.forcing.force_on_cells`."""
    X = as_centres(centres, len(footprints))
    fx = np.ascontiguousarray(fx, dtype=np.float64)
    fy = np.ascontiguousarray(fy, dtype=np.float64)
    force = np.zeros((len(footprints), 2))
    torque = np.zeros(len(footprints))
    for k, fp in enumerate(footprints):
        m = _window_integrals(
            fx, fy, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0, grid.dx, grid.dy, X[k, 0], X[k, 1]
        )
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
    solve (:func:`~blockwave.bodies.footprint.rigid_motion`), ``gravity`` the acceleration
    (2,), ``applied_force`` (n, 2) and ``applied_torque`` (n,) the applied volume forces
    integrated over each body (:func:`integrate_over_bodies`; zero when None). Per unit
    depth: N/m and N.
    """
    m = np.atleast_1d(np.asarray(mass, dtype=np.float64))
    n = m.shape[0]
    inertia = per_body(inertia, n)
    dV = np.asarray(V_new, dtype=np.float64).reshape(n, 2) - np.asarray(V_old, dtype=np.float64).reshape(n, 2)
    dw = per_body(np.asarray(omega_new, dtype=np.float64) - np.asarray(omega_old, dtype=np.float64), n)
    B = np.zeros((n, 2)) if applied_force is None else np.asarray(applied_force, dtype=np.float64).reshape(n, 2)
    TB = np.zeros(n) if applied_torque is None else per_body(applied_torque, n)
    g = np.asarray(gravity, dtype=np.float64).reshape(2)
    force = m[:, None] * dV / dt - m[:, None] * g[None, :] - B
    torque = inertia * dw / dt - TB
    return force, torque
