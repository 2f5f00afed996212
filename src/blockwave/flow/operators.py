"""Discrete operators of the flow solver on the MAC grid, as Numba kernels.

Staggered layout of Harlow & Welch (1965, Phys. Fluids 8, 2182): p, rho_c, mu_c at
cell centres, u on x-faces, v on y-faces, shear viscosity at corners (see
:mod:`blockwave.grid`). Every term is a conservative finite volume on the control
volume (CV) of its unknown: the cell for the divergence, the face-centred CV for each
velocity component.

Operators
---------
* divergence  ``(D x)_c = (u_e - u_w)/dx + (v_n - v_s)/dy`` on cells;
* gradient    ``(G p)_f = (p_E - p_W)/L`` on faces, ``L = dx`` (or dy) inside and
  ``L = dx/2`` on an OPEN boundary face where ``p = 0``; zero on Dirichlet faces;
* momentum matrix, the implicit operator of the paper's scheme (implicit Euler,
  augmented Lagrangian, eq. (4) corrected in DESIGN.md), on u and v together::

      A x = rho_f/dt x + rho_f (u^n . grad) x - div[mu (grad x + grad x^T)] - grad(r div x)

  ``rho_f`` is the face density of the CV, ``mu`` lives at cell centres (normal
  stresses ``2 mu du/dx``, ``2 mu dv/dy``) and at corners (shear stress
  ``mu (du/dy + dv/dx)``), ``r`` is the per-cell augmentation parameter. The full
  stress tensor couples u and v (cross derivatives), and so does grad-div.
* convection, linearised ``(u^n . grad) x`` in the mass-flux form ``(1/V) sum_f m_f (x_f - x_P)``
  with ``m_f = F_f rho_f^up``, ``F_f = u^n_f . n_f |f|`` (Patankar 1980) and ``rho_f^up`` the
  density of the CV upwind of face f: the advective form left by subtracting ``x_P`` times
  the CV's mass balance from the conservative ``d(rho x)/dt + div(m x)`` (Rudman 1998, Int.
  J. Numer. Meth. Fluids 28, 357), so momentum enters a CV with the mass that brings it.
  The receiving CV's density in place of ``rho_f^up`` (the plain advective form) let the
  air behind a dense body brake its rigid rim faces: a disc of 2000 kg/m³ thrown through
  air lost momentum at every step (the flow's momentum is the bodies', so the error
  scaled with the rim, 1/R), and a disc bouncing on a platform lost 5.6 % of its rebound.
  First-order upwind ``x_f`` in the matrix, plus a deferred correction (Khosla &
  Rubin 1974, Comput. Fluids 2, 207) on the right-hand side,
  ``-(1/V) sum_f m_f (x_f^TVD - x_f^UP)``, where ``x_f^TVD`` is the MUSCL face value
  limited by van Leer's (1974, J. Comput. Phys. 14, 361) or the monotonised-central
  limiter (van Leer 1977); the limited value is second order in smooth flow and TVD.

Boundaries (ghost values, codes of :mod:`blockwave.grid`)
---------------------------------------------------------
* normal faces of NO_SLIP, FREE_SLIP and INFLOW sides are Dirichlet: identity rows,
  the prescribed ``Boundary.normal`` on the right-hand side;
* tangential ghost: ``2 u_wall - u_interior`` for NO_SLIP and INFLOW (``u_wall`` from
  ``Boundary.tangential``), ``u_interior`` for FREE_SLIP (zero shear stress) and OPEN
  (zero normal gradient);
* OPEN: the boundary normal face is an unknown on a half CV; there ``p = 0`` and
  ``r div x = 0`` on the boundary (distance dx/2 or dy/2), and the normal viscous
  flux through the boundary is zero (zero normal gradient).

Assembly writes CSR arrays directly: the pattern (indptr, indices) depends only on
the grid and the boundary kinds and is built once; each step refills ``data``.
"""
from __future__ import annotations

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix

from ..grid import BOTTOM, INFLOW, LEFT, NO_SLIP, OPEN, RIGHT, TOP, Boundary, Grid

LIMITERS = {"upwind": 0, "van-leer": 1, "mc": 2}
_ROW_BUFFER = 32  # > the 9 distinct columns of a row (5 of its component, 4 of the other)


# --------------------------------------------------------------------------- boundary


def boundary_arrays(grid: Grid, boundary: Boundary) -> tuple:
    """The boundary as a Numba-friendly tuple ``(nx, ny, kinds, normal, tangential)``.

    ``normal`` is (4, max(nx, ny)) and ``tangential`` (4, max(nx, ny) + 1), zero-padded;
    missing profiles (empty lists) mean zero velocities.
    """
    m = max(grid.nx, grid.ny)
    normal = np.zeros((4, m))
    tangential = np.zeros((4, m + 1))
    for side in range(4):
        if len(boundary.normal) > side:
            values = np.asarray(boundary.normal[side], dtype=np.float64)
            normal[side, : values.size] = values
        if len(boundary.tangential) > side:
            values = np.asarray(boundary.tangential[side], dtype=np.float64)
            tangential[side, : values.size] = values
    kinds = np.ascontiguousarray(boundary.kinds, dtype=np.int64)
    return (grid.nx, grid.ny, kinds, normal, tangential)


@njit(cache=True)
def _mirror(kind, wall):
    """Ghost = s * interior + t across a side, for the tangential velocity."""
    if kind == NO_SLIP or kind == INFLOW:
        return -1.0, 2.0 * wall
    return 1.0, 0.0


@njit(cache=True)
def _resolve_u(i, j, bc):
    """u at (i, j), possibly a ghost, as ``a * x[col] + b`` (col = -1: the constant b).

    Beyond the normal boundary faces the value is clamped (zero normal gradient),
    beyond the tangential sides it is mirrored by :func:`_mirror`.
    """
    nx, ny, kinds, normal, tangential = bc
    i = min(max(i, 0), nx)
    s, t = 1.0, 0.0
    if j < 0:
        s, t = _mirror(kinds[BOTTOM], tangential[BOTTOM, i])
        j = -1 - j
    elif j >= ny:
        s, t = _mirror(kinds[TOP], tangential[TOP, i])
        j = 2 * ny - 1 - j
    if i == 0 and kinds[LEFT] != OPEN:
        return -1, 0.0, s * normal[LEFT, j] + t
    if i == nx and kinds[RIGHT] != OPEN:
        return -1, 0.0, s * normal[RIGHT, j] + t
    return i * ny + j, s, t


@njit(cache=True)
def _resolve_v(i, j, bc):
    """v at (i, j), possibly a ghost, as ``a * x[col] + b`` (see :func:`_resolve_u`)."""
    nx, ny, kinds, normal, tangential = bc
    j = min(max(j, 0), ny)
    s, t = 1.0, 0.0
    if i < 0:
        s, t = _mirror(kinds[LEFT], tangential[LEFT, j])
        i = -1 - i
    elif i >= nx:
        s, t = _mirror(kinds[RIGHT], tangential[RIGHT, j])
        i = 2 * nx - 1 - i
    if j == 0 and kinds[BOTTOM] != OPEN:
        return -1, 0.0, s * normal[BOTTOM, i] + t
    if j == ny and kinds[TOP] != OPEN:
        return -1, 0.0, s * normal[TOP, i] + t
    return (nx + 1) * ny + i * (ny + 1) + j, s, t


@njit(cache=True)
def _u_at(x, i, j, bc):
    col, a, b = _resolve_u(i, j, bc)
    return b if col < 0 else a * x[col] + b


@njit(cache=True)
def _v_at(x, i, j, bc):
    col, a, b = _resolve_v(i, j, bc)
    return b if col < 0 else a * x[col] + b


@njit(cache=True)
def _u_is_dirichlet(i, bc):
    nx, kinds = bc[0], bc[2]
    return (i == 0 and kinds[LEFT] != OPEN) or (i == nx and kinds[RIGHT] != OPEN)


@njit(cache=True)
def _v_is_dirichlet(j, bc):
    ny, kinds = bc[1], bc[2]
    return (j == 0 and kinds[BOTTOM] != OPEN) or (j == ny and kinds[TOP] != OPEN)


# --------------------------------------------------------------------------- div, grad


@njit(cache=True)
def _divergence_kernel(u, v, dx, dy):
    nx, ny = v.shape[0], u.shape[1]
    div = np.empty((nx, ny))
    for i in range(nx):
        for j in range(ny):
            div[i, j] = (u[i + 1, j] - u[i, j]) / dx + (v[i, j + 1] - v[i, j]) / dy
    return div


def divergence(grid: Grid, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cell divergence (nx, ny) of face velocities (boundary faces included)."""
    return _divergence_kernel(u, v, grid.dx, grid.dy)


@njit(cache=True)
def _gradient_kernel(p, bc, dx, dy):
    nx, ny = bc[0], bc[1]
    gu = np.zeros((nx + 1, ny))
    gv = np.zeros((nx, ny + 1))
    for i in range(nx + 1):
        if _u_is_dirichlet(i, bc):
            continue
        length = dx if 0 < i < nx else 0.5 * dx
        for j in range(ny):
            east = p[i, j] if i < nx else 0.0
            west = p[i - 1, j] if i > 0 else 0.0
            gu[i, j] = (east - west) / length
    for i in range(nx):
        for j in range(ny + 1):
            if _v_is_dirichlet(j, bc):
                continue
            length = dy if 0 < j < ny else 0.5 * dy
            north = p[i, j] if j < ny else 0.0
            south = p[i, j - 1] if j > 0 else 0.0
            gv[i, j] = (north - south) / length
    return gu, gv


def pressure_gradient(grid: Grid, boundary: Boundary, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gradient of a cell field onto u and v faces; p = 0 on OPEN boundary faces.

    Dirichlet (wall, inflow) normal faces get 0: their rows are identities.
    """
    return _gradient_kernel(np.ascontiguousarray(p, dtype=np.float64), boundary_arrays(grid, boundary), grid.dx, grid.dy)


@njit(cache=True)
def _hydrostatic_kernel(rho_v, gy, dy, open_top):
    nx, ny = rho_v.shape[0], rho_v.shape[1] - 1
    p = np.zeros((nx, ny))
    for i in range(nx):
        if open_top:
            p[i, ny - 1] = -rho_v[i, ny] * gy * 0.5 * dy
        for j in range(ny - 1, 0, -1):
            p[i, j - 1] = p[i, j] - rho_v[i, j] * gy * dy
    return p


def hydrostatic_pressure(grid: Grid, boundary: Boundary, rho_v: np.ndarray, gy: float) -> np.ndarray:
    """Cell pressure (nx, ny) whose discrete gradient balances ``rho_v * gy`` exactly.

    Integrates ``(p_j - p_{j-1})/dy = rho_v[i, j] gy`` downwards, column by column,
    from ``p = 0`` on an OPEN top boundary (distance dy/2 to the top cells) or, for a
    closed top, from ``p = 0`` in the top cells. The horizontal gradient vanishes
    when rho_v is uniform along x at each height (a flat interface).
    """
    open_top = bool(boundary.kinds[TOP] == OPEN)
    return _hydrostatic_kernel(np.ascontiguousarray(rho_v, dtype=np.float64), float(gy), grid.dy, open_top)


# --------------------------------------------------------------------------- row stencils


@njit(cache=True)
def _padded(x, bc):
    """u and v with two ghost layers per side, ``U[i + 2, j + 2] = u(i, j)``."""
    nx, ny = bc[0], bc[1]
    U = np.empty((nx + 5, ny + 4))
    V = np.empty((nx + 4, ny + 5))
    for i in range(-2, nx + 3):
        for j in range(-2, ny + 2):
            U[i + 2, j + 2] = _u_at(x, i, j, bc)
    for i in range(-2, nx + 2):
        for j in range(-2, ny + 3):
            V[i + 2, j + 2] = _v_at(x, i, j, bc)
    return U, V


@njit(cache=True)
def padded_density(rho_u, rho_v):
    """The face densities in the padded layout (``R[i + 2, j + 2] = rho(i, j)``), the ghosts
    zero-gradient (the nearest face's value): the density a CV face upwind of the domain
    carries, as the zero-gradient ghost velocity and the VOF's inflow fraction."""
    nx, ny = rho_u.shape[0] - 1, rho_u.shape[1]
    Ru = np.empty((nx + 5, ny + 4))
    Rv = np.empty((nx + 4, ny + 5))
    for a in range(nx + 5):
        for b in range(ny + 4):
            Ru[a, b] = rho_u[min(max(a - 2, 0), nx), min(max(b - 2, 0), ny - 1)]
    for a in range(nx + 4):
        for b in range(ny + 5):
            Rv[a, b] = rho_v[min(max(a - 2, 0), nx - 1), min(max(b - 2, 0), ny)]
    return Ru, Rv


@njit(cache=True)
def _accumulate(cols, vals, n, col, coef):
    for k in range(n):
        if cols[k] == col:
            vals[k] += coef
            return n
    cols[n] = col
    vals[n] = coef
    return n + 1


@njit(cache=True)
def _add_u(cols, vals, n, const, i, j, coef, bc):
    """Add ``coef * u(i, j)`` to a row: a matrix entry and/or a right-hand-side constant."""
    col, a, b = _resolve_u(i, j, bc)
    if col >= 0:
        n = _accumulate(cols, vals, n, col, coef * a)
    return n, const - coef * b


@njit(cache=True)
def _add_v(cols, vals, n, const, i, j, coef, bc):
    """Add ``coef * v(i, j)`` to a row (see :func:`_add_u`)."""
    col, a, b = _resolve_v(i, j, bc)
    if col >= 0:
        n = _accumulate(cols, vals, n, col, coef * a)
    return n, const - coef * b


@njit(cache=True)
def _add_div(cols, vals, n, const, i, j, coef, bc, dx, dy):
    """Add ``coef * (D x)(i, j)``, the divergence of cell (i, j)."""
    n, const = _add_u(cols, vals, n, const, i + 1, j, coef / dx, bc)
    n, const = _add_u(cols, vals, n, const, i, j, -coef / dx, bc)
    n, const = _add_v(cols, vals, n, const, i, j + 1, coef / dy, bc)
    n, const = _add_v(cols, vals, n, const, i, j, -coef / dy, bc)
    return n, const


@njit(cache=True)
def _u_face_fluxes(Un, Vn, i, j, nx):
    """Transport velocities through the east, west, north, south faces of u-CV (i, j).

    ``Un, Vn`` are the padded transport velocities of :func:`_padded`; the normal
    faces of a boundary half CV carry no flux (zero normal gradient)."""
    a, b = i + 2, j + 2
    east = 0.5 * (Un[a, b] + Un[a + 1, b]) if i < nx else 0.0
    west = 0.5 * (Un[a - 1, b] + Un[a, b]) if i > 0 else 0.0
    return east, west, 0.5 * (Vn[a - 1, b + 1] + Vn[a, b + 1]), 0.5 * (Vn[a - 1, b] + Vn[a, b])


@njit(cache=True)
def _v_face_fluxes(Un, Vn, i, j, ny):
    """Transport velocities through the east, west, north, south faces of v-CV (i, j)."""
    a, b = i + 2, j + 2
    north = 0.5 * (Vn[a, b] + Vn[a, b + 1]) if j < ny else 0.0
    south = 0.5 * (Vn[a, b - 1] + Vn[a, b]) if j > 0 else 0.0
    return 0.5 * (Un[a + 1, b - 1] + Un[a + 1, b]), 0.5 * (Un[a, b - 1] + Un[a, b]), north, south


@njit(cache=True)
def _u_row(i, j, cols, vals, bc, dx, dy, Un, Vn, R, mu_c, mu_k, r, dt):
    """Row of u-CV (i, j): entries into (cols, vals), returns (count, rhs constant).
    ``R``: the padded face densities of :func:`padded_density`."""
    nx, ny, normal = bc[0], bc[1], bc[3]
    if _u_is_dirichlet(i, bc):
        cols[0] = i * ny + j
        vals[0] = 1.0
        return 1, normal[LEFT, j] if i == 0 else normal[RIGHT, j]
    inner_x = 0 < i < nx
    inv_lx = 1.0 / dx if inner_x else 2.0 / dx
    a, b = i + 2, j + 2
    n, c = _add_u(cols, vals, 0, 0.0, i, j, R[a, b] / dt, bc)
    east, west, north, south = _u_face_fluxes(Un, Vn, i, j, nx)
    # upwind convection (1/V) sum_f m_f (x_f - x_P), m_f = F_f rho_upwind
    ce, cw = R[a + 1, b] * inv_lx * min(east, 0.0), R[a - 1, b] * inv_lx * max(west, 0.0)
    cn, cs = R[a, b + 1] / dy * min(north, 0.0), R[a, b - 1] / dy * max(south, 0.0)
    if i < nx:
        n, c = _add_u(cols, vals, n, c, i + 1, j, ce, bc)
        n, c = _add_u(cols, vals, n, c, i, j, -ce, bc)
        k = 2.0 * mu_c[i, j] / dx * inv_lx
        n, c = _add_u(cols, vals, n, c, i + 1, j, -k, bc)
        n, c = _add_u(cols, vals, n, c, i, j, k, bc)
        n, c = _add_div(cols, vals, n, c, i, j, -inv_lx * r[i, j], bc, dx, dy)
    if i > 0:
        n, c = _add_u(cols, vals, n, c, i - 1, j, -cw, bc)
        n, c = _add_u(cols, vals, n, c, i, j, cw, bc)
        k = 2.0 * mu_c[i - 1, j] / dx * inv_lx
        n, c = _add_u(cols, vals, n, c, i - 1, j, -k, bc)
        n, c = _add_u(cols, vals, n, c, i, j, k, bc)
        n, c = _add_div(cols, vals, n, c, i - 1, j, inv_lx * r[i - 1, j], bc, dx, dy)
    n, c = _add_u(cols, vals, n, c, i, j + 1, cn, bc)
    n, c = _add_u(cols, vals, n, c, i, j, cs - cn, bc)
    n, c = _add_u(cols, vals, n, c, i, j - 1, -cs, bc)
    # shear stress mu (du/dy + dv/dx) on the north and south corners
    mn, ms = mu_k[i, j + 1], mu_k[i, j]
    n, c = _add_u(cols, vals, n, c, i, j + 1, -mn / (dy * dy), bc)
    n, c = _add_u(cols, vals, n, c, i, j, (mn + ms) / (dy * dy), bc)
    n, c = _add_u(cols, vals, n, c, i, j - 1, -ms / (dy * dy), bc)
    n, c = _add_v(cols, vals, n, c, i, j + 1, -mn / (dx * dy), bc)
    n, c = _add_v(cols, vals, n, c, i - 1, j + 1, mn / (dx * dy), bc)
    n, c = _add_v(cols, vals, n, c, i, j, ms / (dx * dy), bc)
    n, c = _add_v(cols, vals, n, c, i - 1, j, -ms / (dx * dy), bc)
    return n, c


@njit(cache=True)
def _v_row(i, j, cols, vals, bc, dx, dy, Un, Vn, R, mu_c, mu_k, r, dt):
    """Row of v-CV (i, j): entries into (cols, vals), returns (count, rhs constant)."""
    nx, ny, normal = bc[0], bc[1], bc[3]
    if _v_is_dirichlet(j, bc):
        cols[0] = (nx + 1) * ny + i * (ny + 1) + j
        vals[0] = 1.0
        return 1, normal[BOTTOM, i] if j == 0 else normal[TOP, i]
    inner_y = 0 < j < ny
    inv_ly = 1.0 / dy if inner_y else 2.0 / dy
    a, b = i + 2, j + 2
    n, c = _add_v(cols, vals, 0, 0.0, i, j, R[a, b] / dt, bc)
    east, west, north, south = _v_face_fluxes(Un, Vn, i, j, ny)
    ce, cw = R[a + 1, b] / dx * min(east, 0.0), R[a - 1, b] / dx * max(west, 0.0)
    cn, cs = R[a, b + 1] * inv_ly * min(north, 0.0), R[a, b - 1] * inv_ly * max(south, 0.0)
    if j < ny:
        n, c = _add_v(cols, vals, n, c, i, j + 1, cn, bc)
        n, c = _add_v(cols, vals, n, c, i, j, -cn, bc)
        k = 2.0 * mu_c[i, j] / dy * inv_ly
        n, c = _add_v(cols, vals, n, c, i, j + 1, -k, bc)
        n, c = _add_v(cols, vals, n, c, i, j, k, bc)
        n, c = _add_div(cols, vals, n, c, i, j, -inv_ly * r[i, j], bc, dx, dy)
    if j > 0:
        n, c = _add_v(cols, vals, n, c, i, j - 1, -cs, bc)
        n, c = _add_v(cols, vals, n, c, i, j, cs, bc)
        k = 2.0 * mu_c[i, j - 1] / dy * inv_ly
        n, c = _add_v(cols, vals, n, c, i, j - 1, -k, bc)
        n, c = _add_v(cols, vals, n, c, i, j, k, bc)
        n, c = _add_div(cols, vals, n, c, i, j - 1, inv_ly * r[i, j - 1], bc, dx, dy)
    n, c = _add_v(cols, vals, n, c, i + 1, j, ce, bc)
    n, c = _add_v(cols, vals, n, c, i, j, cw - ce, bc)
    n, c = _add_v(cols, vals, n, c, i - 1, j, -cw, bc)
    # shear stress mu (dv/dx + du/dy) on the east and west corners
    me, mw = mu_k[i + 1, j], mu_k[i, j]
    n, c = _add_v(cols, vals, n, c, i + 1, j, -me / (dx * dx), bc)
    n, c = _add_v(cols, vals, n, c, i, j, (me + mw) / (dx * dx), bc)
    n, c = _add_v(cols, vals, n, c, i - 1, j, -mw / (dx * dx), bc)
    n, c = _add_u(cols, vals, n, c, i + 1, j, -me / (dx * dy), bc)
    n, c = _add_u(cols, vals, n, c, i + 1, j - 1, me / (dx * dy), bc)
    n, c = _add_u(cols, vals, n, c, i, j, mw / (dx * dy), bc)
    n, c = _add_u(cols, vals, n, c, i, j - 1, -mw / (dx * dy), bc)
    return n, c


@njit(cache=True)
def _row(row, cols, vals, bc, dx, dy, Un, Vn, Ru, Rv, mu_c, mu_k, r, dt):
    n_u = (bc[0] + 1) * bc[1]
    if row < n_u:
        ny = bc[1]
        return _u_row(row // ny, row % ny, cols, vals, bc, dx, dy, Un, Vn, Ru, mu_c, mu_k, r, dt)
    k, stride = row - n_u, bc[1] + 1
    return _v_row(k // stride, k % stride, cols, vals, bc, dx, dy, Un, Vn, Rv, mu_c, mu_k, r, dt)


@njit(cache=True)
def _sort_row(cols, vals, n):
    for a in range(1, n):
        col, val = cols[a], vals[a]
        b = a - 1
        while b >= 0 and cols[b] > col:
            cols[b + 1], vals[b + 1] = cols[b], vals[b]
            b -= 1
        cols[b + 1], vals[b + 1] = col, val


@njit(cache=True)
def _row_counts(n_rows, bc, dx, dy, xn, rho_u, rho_v, mu_c, mu_k, r, dt):
    counts = np.zeros(n_rows, dtype=np.int64)
    Un, Vn = _padded(xn, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    cols = np.empty(_ROW_BUFFER, dtype=np.int64)
    vals = np.empty(_ROW_BUFFER)
    for row in range(n_rows):
        counts[row] = _row(row, cols, vals, bc, dx, dy, Un, Vn, Ru, Rv, mu_c, mu_k, r, dt)[0]
    return counts


@njit(cache=True)
def _fill_csr(indptr, indices, data, const, bc, dx, dy, xn, rho_u, rho_v, mu_c, mu_k, r, dt):
    Un, Vn = _padded(xn, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    cols = np.empty(_ROW_BUFFER, dtype=np.int64)
    vals = np.empty(_ROW_BUFFER)
    for row in range(indptr.size - 1):
        n, c = _row(row, cols, vals, bc, dx, dy, Un, Vn, Ru, Rv, mu_c, mu_k, r, dt)
        _sort_row(cols, vals, n)
        first = indptr[row]
        for k in range(n):
            indices[first + k] = cols[k]
            data[first + k] = vals[k]
        const[row] = c


# --------------------------------------------------------------------------- deferred correction


@njit(cache=True, inline="always")
def _limited_slope(back, front, limiter):
    """Limited slope times 2 from upwind (back) and downwind (front) differences, 0 where
    their signs differ. Selects rather than early returns, so that loops over faces
    vectorise (the explicit predictor of :mod:`blockwave.flow.projection`: 2.6x faster, the
    same numbers); the van Leer denominator is kept nonzero where its slope is not taken."""
    if limiter == 1:  # van Leer: harmonic mean
        slope = 2.0 * back * front / (back + front if back * front > 0.0 else 1.0)
    else:  # monotonised central
        magnitude = min(2.0 * abs(back), 2.0 * abs(front), 0.5 * abs(back + front))
        slope = magnitude if front > 0.0 else -magnitude
    return 0.0 if back * front <= 0.0 else slope


@njit(cache=True, inline="always")
def _face_correction(velocity, a0, a1, a2, a3, limiter):
    """TVD minus upwind face value; the face lies between a1 and a2 on the line a0..a3."""
    forward = velocity >= 0.0
    back = a1 - a0 if forward else a2 - a3
    front = a2 - a1 if forward else a1 - a2
    return 0.5 * _limited_slope(back, front, limiter)


@njit(cache=True, inline="always")
def _upwind(velocity, back, front):
    """The upwind one of the values behind (``back``) and in front of a CV face."""
    return back if velocity >= 0.0 else front


@njit(cache=True, inline="always")
def _u_correction(i, j, Un, Vn, U, R, nx, dx, dy, limiter):
    """Deferred correction of u-CV (i, j) times -1 (padded arrays, offset 2): the sum over
    the CV's faces of the mass flux (upwind density R) times the TVD-minus-upwind value."""
    a, b = i + 2, j + 2
    inv_lx = 1.0 / dx if 0 < i < nx else 2.0 / dx
    north = 0.5 * (Vn[a - 1, b + 1] + Vn[a, b + 1])
    south = 0.5 * (Vn[a - 1, b] + Vn[a, b])
    p, r = U[a, b], R[a, b]
    total = (north / dy * _upwind(north, r, R[a, b + 1])
             * _face_correction(north, U[a, b - 1], p, U[a, b + 1], U[a, b + 2], limiter))
    total -= (south / dy * _upwind(south, R[a, b - 1], r)
              * _face_correction(south, U[a, b - 2], U[a, b - 1], p, U[a, b + 1], limiter))
    if i < nx:
        east = 0.5 * (Un[a, b] + Un[a + 1, b])
        total += (inv_lx * east * _upwind(east, r, R[a + 1, b])
                  * _face_correction(east, U[a - 1, b], p, U[a + 1, b], U[a + 2, b], limiter))
    if i > 0:
        west = 0.5 * (Un[a - 1, b] + Un[a, b])
        total -= (inv_lx * west * _upwind(west, R[a - 1, b], r)
                  * _face_correction(west, U[a - 2, b], U[a - 1, b], p, U[a + 1, b], limiter))
    return total


@njit(cache=True, inline="always")
def _v_correction(i, j, Un, Vn, V, R, ny, dx, dy, limiter):
    """Deferred correction of v-CV (i, j) times -1 (see :func:`_u_correction`)."""
    a, b = i + 2, j + 2
    inv_ly = 1.0 / dy if 0 < j < ny else 2.0 / dy
    east = 0.5 * (Un[a + 1, b - 1] + Un[a + 1, b])
    west = 0.5 * (Un[a, b - 1] + Un[a, b])
    p, r = V[a, b], R[a, b]
    total = (east / dx * _upwind(east, r, R[a + 1, b])
             * _face_correction(east, V[a - 1, b], p, V[a + 1, b], V[a + 2, b], limiter))
    total -= (west / dx * _upwind(west, R[a - 1, b], r)
              * _face_correction(west, V[a - 2, b], V[a - 1, b], p, V[a + 1, b], limiter))
    if j < ny:
        north = 0.5 * (Vn[a, b] + Vn[a, b + 1])
        total += (inv_ly * north * _upwind(north, r, R[a, b + 1])
                  * _face_correction(north, V[a, b - 1], p, V[a, b + 1], V[a, b + 2], limiter))
    if j > 0:
        south = 0.5 * (Vn[a, b - 1] + Vn[a, b])
        total -= (inv_ly * south * _upwind(south, R[a, b - 1], r)
                  * _face_correction(south, V[a, b - 2], V[a, b - 1], p, V[a, b + 1], limiter))
    return total


@njit(cache=True)
def _correction_kernel(xn, xk, bc, dx, dy, rho_u, rho_v, limiter):
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    Un, Vn = _padded(xn, bc)
    U, V = _padded(xk, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    out = np.zeros(xn.size)
    for i in range(nx + 1):
        if not _u_is_dirichlet(i, bc):
            for j in range(ny):
                out[i * ny + j] = -_u_correction(i, j, Un, Vn, U, Ru, nx, dx, dy, limiter)
    for i in range(nx):
        for j in range(ny + 1):
            if not _v_is_dirichlet(j, bc):
                out[n_u + i * (ny + 1) + j] = -_v_correction(i, j, Un, Vn, V, Rv, ny, dx, dy, limiter)
    return out


# --------------------------------------------------------------------------- assembler


class MomentumOperator:
    """The implicit momentum matrix of one grid and one set of boundary kinds.

    The CSR pattern is built once (:meth:`__init__`); :meth:`assemble` refills the
    values for new densities, viscosities, augmentation, transport velocity and dt.
    """

    def __init__(self, grid: Grid, boundary: Boundary):
        self.grid = grid
        n = grid.n_u + grid.n_v
        bc = boundary_arrays(grid, boundary)
        unit = _unit_fields(grid)  # every coefficient nonzero: the full pattern
        counts = _row_counts(n, bc, grid.dx, grid.dy, *unit)
        self.indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(counts, out=self.indptr[1:])
        self.indices = np.empty(self.indptr[-1], dtype=np.int64)
        self._fill(bc, *unit)
        self.dirichlet = _dirichlet_rows(grid, bc)
        self.diagonal_slots = _diagonal_slots(self.indptr, self.indices)

    def _fill(self, bc, xn, rho_u, rho_v, mu_c, mu_corner, r, dt):
        data = np.empty(self.indices.size)
        const = np.empty(self.indptr.size - 1)
        _fill_csr(self.indptr, self.indices, data, const, bc, self.grid.dx, self.grid.dy,
                  xn, rho_u, rho_v, mu_c, mu_corner, r, dt)
        return data, const

    def assemble(self, boundary: Boundary, u_n, v_n, rho_u, rho_v, mu_c, mu_corner, r, dt, penalty=None):
        """``(A, b)``: the CSR matrix and the boundary part of the right-hand side.

        ``b`` holds the prescribed values on Dirichlet rows and, elsewhere, the
        contribution of the prescribed ghost values (inflow and moving walls).
        ``penalty`` (packed, ≥ 0, zero on Dirichlet rows) is added to the diagonal:
        the implicit Brinkman term λ u of fixed solids (Angot, Bruneau & Fabrie 1999).
        """
        bc = boundary_arrays(self.grid, boundary)
        xn = self.grid.pack(u_n, v_n)
        data, const = self._fill(bc, xn, *(_f64(a) for a in (rho_u, rho_v, mu_c, mu_corner, r)), float(dt))
        if penalty is not None:
            data[self.diagonal_slots] += np.where(self.dirichlet, 0.0, penalty)
        n = const.size
        matrix = csr_matrix((data, self.indices, self.indptr), shape=(n, n))
        matrix.has_sorted_indices = True
        return matrix, const


def convection_correction(grid: Grid, boundary: Boundary, x_transport, x_values, rho_u, rho_v, limiter: str):
    """Deferred-correction right-hand side: upwind minus TVD convective flux, packed.

    ``x_transport`` (u^n, packed) carries, ``x_values`` (the latest iterate) is carried.
    Returns zeros for ``limiter="upwind"``.
    """
    code = LIMITERS[limiter]
    if code == 0:
        return np.zeros(x_values.size)
    return _correction_kernel(x_transport, x_values, boundary_arrays(grid, boundary), grid.dx, grid.dy,
                              _f64(rho_u), _f64(rho_v), code)


def _dirichlet_rows(grid: Grid, bc) -> np.ndarray:
    """Boolean mask of the identity (Dirichlet) rows, in packed order."""
    u_rows = np.array([_u_is_dirichlet(i, bc) for i in range(grid.nx + 1)])
    v_rows = np.array([_v_is_dirichlet(j, bc) for j in range(grid.ny + 1)])
    return grid.pack(np.repeat(u_rows[:, None], grid.ny, axis=1), np.repeat(v_rows[None, :], grid.nx, axis=0))


@njit(cache=True)
def _diagonal_slots(indptr, indices):
    """Position in the CSR data of each row's diagonal entry."""
    n = indptr.size - 1
    slots = np.empty(n, dtype=np.int64)
    for row in range(n):
        for k in range(indptr[row], indptr[row + 1]):
            if indices[k] == row:
                slots[row] = k
    return slots


def _unit_fields(grid: Grid) -> tuple:
    """(x_n, rho_u, rho_v, mu_c, mu_corner, r, dt) placeholders for building the pattern."""
    nx, ny = grid.nx, grid.ny
    return (np.zeros(grid.n_u + grid.n_v), np.ones((nx + 1, ny)), np.ones((nx, ny + 1)), np.ones((nx, ny)),
            np.ones((nx + 1, ny + 1)), np.ones((nx, ny)), 1.0)


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)
