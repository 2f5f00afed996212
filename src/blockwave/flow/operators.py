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
the grid and the boundary kinds and is built once (:func:`_stencil_pattern`), with each
row's slot for each of its 9 neighbours (the 5 of its component, the 4 of the other at
the ends of its CV) and the factor (±1) with which a ghost neighbour folds onto the unknown
it mirrors. Each step computes the 27 terms of every row (:func:`_u_terms`,
:func:`_v_terms`) and adds them into their slots in a fixed order, the one in which the
former assembly (a row buffer with a linear search per term, a sort per row) summed
them, so the values are the same bit for bit. Dam break with obstacle, both in one
process: 48^2 (4704 rows) 0.74 ms a step against 16 ms (157 ns a row against 3.4 us; the
former assembly passed the boundary tuple to ~100 small calls a row), 88^2 2.6 ms against
55 ms. A row's cost is now mostly its ~20 divisions.

The deferred correction is evaluated face by face (:func:`_u_corrections`,
:func:`_v_corrections`, as the predictor of :mod:`blockwave.flow.projection`): the
transport velocity and mass-flux coefficient ``m = w rho_up / L`` of every CV face once a
step (:class:`ConvectionCorrection`), and each Uzawa iteration only the limited face values
of the iterate, once per face, one column of faces at a time; each CV adds the terms of the
faces it lies behind and subtracts those of the faces it lies in front of, twice a half
CV's x-face term (``2/dx`` against ``1/dx``: exact in binary). Against the former
evaluation (each CV its four faces, each face twice, both velocity fields padded per call)
the correction is the same bit for bit; 48^2: 0.017 ms a call against 1.2 ms (3.6 against
257 ns an unknown), 88^2: 0.056 ms against 4.0 ms (0.023 and 0.054 ms inside the Uzawa
loop, where each PARDISO solve has just passed its factors through the cache).
"""
from __future__ import annotations

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix

from ..grid import BOTTOM, INFLOW, LEFT, NO_SLIP, OPEN, RIGHT, TOP, Boundary, Grid

LIMITERS = {"upwind": 0, "van-leer": 1, "mc": 2}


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
def _u_is_dirichlet(i, bc):
    nx, kinds = bc[0], bc[2]
    return (i == 0 and kinds[LEFT] != OPEN) or (i == nx and kinds[RIGHT] != OPEN)


@njit(cache=True)
def _v_is_dirichlet(j, bc):
    ny, kinds = bc[1], bc[2]
    return (j == 0 and kinds[BOTTOM] != OPEN) or (j == ny and kinds[TOP] != OPEN)


# --------------------------------------------------------------------------- div, grad


@njit(cache=True, error_model="numpy")
def _divergence_kernel(u, v, dx, dy, div):
    nx, ny = v.shape[0], u.shape[1]
    for i in range(nx):
        for j in range(ny):
            div[i, j] = (u[i + 1, j] - u[i, j]) / dx + (v[i, j + 1] - v[i, j]) / dy


def divergence(grid: Grid, u: np.ndarray, v: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Cell divergence (nx, ny) of face velocities (boundary faces included), into ``out`` when given."""
    out = np.empty((grid.nx, grid.ny)) if out is None else out
    _divergence_kernel(u, v, grid.dx, grid.dy, out)
    return out


@njit(cache=True, error_model="numpy")
def _gradient_kernel(p, bc, dx, dy, g):
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    gu, gv = g[:n_u].reshape((nx + 1, ny)), g[n_u:].reshape((nx, ny + 1))
    for i in range(nx + 1):
        if _u_is_dirichlet(i, bc):
            gu[i, :] = 0.0
            continue
        length = dx if 0 < i < nx else 0.5 * dx
        for j in range(ny):
            east = p[i, j] if i < nx else 0.0
            west = p[i - 1, j] if i > 0 else 0.0
            gu[i, j] = (east - west) / length
    bottom, top = _v_is_dirichlet(0, bc), _v_is_dirichlet(ny, bc)
    for i in range(nx):
        for j in range(ny + 1):
            if (j == 0 and bottom) or (j == ny and top):
                gv[i, j] = 0.0
                continue
            length = dy if 0 < j < ny else 0.5 * dy
            north = p[i, j] if j < ny else 0.0
            south = p[i, j - 1] if j > 0 else 0.0
            gv[i, j] = (north - south) / length


def pressure_gradient(grid: Grid, boundary: Boundary, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gradient of a cell field onto u and v faces; p = 0 on OPEN boundary faces.

    Dirichlet (wall, inflow) normal faces get 0: their rows are identities.
    """
    return grid.unpack(packed_gradient(grid, boundary_arrays(grid, boundary), p))


def packed_gradient(grid: Grid, bc: tuple, p: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`pressure_gradient`, packed, into ``out`` when given; ``bc`` of :func:`boundary_arrays`."""
    out = np.empty(grid.n_u + grid.n_v) if out is None else out
    _gradient_kernel(np.ascontiguousarray(p, dtype=np.float64), bc, grid.dx, grid.dy, out)
    return out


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


# --------------------------------------------------------------------------- padding


@njit(cache=True)
def _padded(x, bc):
    """u and v of the packed ``x`` with two ghost layers per side, ``U[i + 2, j + 2] = u(i, j)``
    (:func:`_pad`)."""
    nx, ny = bc[0], bc[1]
    U = np.empty((nx + 5, ny + 4))
    V = np.empty((nx + 4, ny + 5))
    _pad(x, bc, U, V)
    return U, V


@njit(cache=True)
def _pad(x, bc, U, V):
    """The padded u and v of :func:`_padded` into ``U, V``: the values of :func:`_resolve_u` and
    :func:`_resolve_v`, line by line. Dirichlet faces take their prescribed value, lines beyond
    the normal boundary faces are copies (zero normal gradient) and the ghosts across the
    tangential sides mirror the lines inside (:func:`_mirror`)."""
    nx, ny, kinds, normal, tangential = bc
    n_u = (nx + 1) * ny
    left, right = _u_is_dirichlet(0, bc), _u_is_dirichlet(nx, bc)
    for a in range(nx + 5):
        i = min(max(a - 2, 0), nx)
        if (i == 0 and left) or (i == nx and right):
            side = LEFT if i == 0 else RIGHT
            for j in range(ny):
                U[a, j + 2] = normal[side, j]
        else:
            for j in range(ny):
                U[a, j + 2] = x[i * ny + j]
        s, t = _mirror(kinds[BOTTOM], tangential[BOTTOM, i])
        U[a, 1], U[a, 0] = s * U[a, 2] + t, s * U[a, 3] + t
        s, t = _mirror(kinds[TOP], tangential[TOP, i])
        U[a, ny + 2], U[a, ny + 3] = s * U[a, ny + 1] + t, s * U[a, ny] + t
    bottom, top = _v_is_dirichlet(0, bc), _v_is_dirichlet(ny, bc)
    for i in range(nx):
        a, first = i + 2, n_u + i * (ny + 1)
        for j in range(ny + 1):
            V[a, j + 2] = x[first + j]
        if bottom:
            V[a, 2] = normal[BOTTOM, i]
        if top:
            V[a, ny + 2] = normal[TOP, i]
        V[a, 0], V[a, 1] = V[a, 2], V[a, 2]
        V[a, ny + 3], V[a, ny + 4] = V[a, ny + 2], V[a, ny + 2]
    for b in range(ny + 5):
        j = min(max(b - 2, 0), ny)
        s, t = _mirror(kinds[LEFT], tangential[LEFT, j])
        V[1, b], V[0, b] = s * V[2, b] + t, s * V[3, b] + t
        s, t = _mirror(kinds[RIGHT], tangential[RIGHT, j])
        V[nx + 2, b], V[nx + 3, b] = s * V[nx + 1, b] + t, s * V[nx, b] + t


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


# --------------------------------------------------------------------------- row stencils
# A row's unknown P and its neighbours, in this order: the five of its own component and the four of the
# other at the ends of its CV, for u(i, j) v(i - 1, j), v(i - 1, j + 1), v(i, j), v(i, j + 1), for v(i, j)
# u(i, j - 1), u(i, j), u(i + 1, j - 1), u(i + 1, j).
W, S, P, N, E, SW, NW, SE, NE = range(9)
_U_NEIGHBOURS = ((-1, 0), (0, -1), (0, 0), (0, 1), (1, 0), (-1, 0), (-1, 1), (0, 0), (0, 1))  # (di, dj)
_V_NEIGHBOURS = ((-1, 0), (0, -1), (0, 0), (0, 1), (1, 0), (0, -1), (0, 0), (1, -1), (1, 0))
# The neighbour each of the 27 terms of a row multiplies, in the order of :func:`_u_terms` and
# :func:`_v_terms`; the terms are summed into the CSR slots in this order.
_U_TERMS = np.array([P, E, P, E, P, E, P, NE, SE, W, P, W, P, P, W, NW, SW, N, P, S, N, P, S, NE, NW, SE, SW])
_V_TERMS = np.array([P, N, P, N, P, NE, NW, N, P, S, P, S, P, SE, SW, P, S, E, P, W, E, P, W, NE, SE, NW, SW])
_TERMS = 27
_IDENTITY_ROW = -1  # in the ghost masks of :func:`_stencil_pattern`


@njit(cache=True, inline="always")
def _resolve(row, neighbour, bc):
    """The neighbour of a row as ``a * x[col] + b`` (:func:`_resolve_u`, :func:`_resolve_v`)."""
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        i, j = row // ny, row % ny
        di, dj = _U_NEIGHBOURS[neighbour]
        if neighbour < SW:
            return _resolve_u(i + di, j + dj, bc)
        return _resolve_v(i + di, j + dj, bc)
    i, j = (row - n_u) // (ny + 1), (row - n_u) % (ny + 1)
    di, dj = _V_NEIGHBOURS[neighbour]
    if neighbour < SW:
        return _resolve_v(i + di, j + dj, bc)
    return _resolve_u(i + di, j + dj, bc)


@njit(cache=True)
def _is_identity_row(row, bc):
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        return _u_is_dirichlet(row // ny, bc)
    return _v_is_dirichlet((row - n_u) % (ny + 1), bc)


@njit(cache=True)
def _stencil_pattern(bc):
    """The CSR pattern and, per row and neighbour, the slot (offset in the row; -1: none) and
    the factor ``a`` of :func:`_resolve`: ghosts fold onto the unknowns they mirror, Dirichlet
    faces leave the matrix; identity rows hold their diagonal only. ``bc`` with unit boundary
    values marks in ``ghosts`` (bit k) the neighbours whose constant ``b`` can be nonzero;
    ``_IDENTITY_ROW`` there marks the identity rows."""
    nx, ny = bc[0], bc[1]
    n = (nx + 1) * ny + nx * (ny + 1)
    indptr = np.zeros(n + 1, dtype=np.int32)
    indices = np.empty(9 * n, dtype=np.int32)
    slots = np.full((n, 9), -1, dtype=np.int8)
    scales = np.zeros((n, 9), dtype=np.int8)
    ghosts = np.zeros(n, dtype=np.int16)
    cols = np.empty(9, dtype=np.int64)
    for row in range(n):
        first = indptr[row]
        if _is_identity_row(row, bc):
            indices[first], slots[row, P], scales[row, P], ghosts[row] = row, 0, 1, _IDENTITY_ROW
            indptr[row + 1] = first + 1
            continue
        for k in range(9):
            cols[k], a, b = _resolve(row, k, bc)
            scales[row, k] = int(a)
            if b != 0.0:
                ghosts[row] |= 1 << k
        distinct = np.unique(cols[cols >= 0])
        indices[first:first + distinct.size] = distinct
        indptr[row + 1] = first + distinct.size
        for k in range(9):
            if cols[k] >= 0:
                slots[row, k] = np.searchsorted(distinct, cols[k])
    return indptr, indices[:indptr[n]].copy(), slots, scales, ghosts


@njit(cache=True, inline="always")
def _u_terms(i, j, Un, Vn, R, mu_c, mu_k, r, nx, dx, dy, dt, terms):
    """The 27 terms of the row of u-CV (i, j), neighbours :data:`_U_TERMS`: unsteady term, the
    east and west faces (upwind convection, normal viscous stress, grad-div of the two cells;
    zero on the boundary face of a half CV), the north and south faces (convection, shear
    stress), the cross derivatives of the shear stress. ``Un, Vn``: padded transport velocity,
    ``R``: padded face densities (upwind density of the mass fluxes)."""
    inv_lx = 1.0 / dx if 0 < i < nx else 2.0 / dx
    a, b = i + 2, j + 2
    terms[0] = R[a, b] / dt
    terms[1:17] = 0.0
    if i < nx:
        ce = R[a + 1, b] * inv_lx * min(0.5 * (Un[a, b] + Un[a + 1, b]), 0.0)
        k = 2.0 * mu_c[i, j] / dx * inv_lx
        grad_div = -inv_lx * r[i, j]
        terms[1], terms[2], terms[3], terms[4] = ce, -ce, -k, k
        terms[5], terms[6], terms[7], terms[8] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    if i > 0:
        cw = R[a - 1, b] * inv_lx * max(0.5 * (Un[a - 1, b] + Un[a, b]), 0.0)
        k = 2.0 * mu_c[i - 1, j] / dx * inv_lx
        grad_div = inv_lx * r[i - 1, j]
        terms[9], terms[10], terms[11], terms[12] = -cw, cw, -k, k
        terms[13], terms[14], terms[15], terms[16] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    cn = R[a, b + 1] / dy * min(0.5 * (Vn[a - 1, b + 1] + Vn[a, b + 1]), 0.0)
    cs = R[a, b - 1] / dy * max(0.5 * (Vn[a - 1, b] + Vn[a, b]), 0.0)
    mn, ms = mu_k[i, j + 1], mu_k[i, j]
    terms[17], terms[18], terms[19] = cn, cs - cn, -cs
    terms[20], terms[21], terms[22] = -mn / (dy * dy), (mn + ms) / (dy * dy), -ms / (dy * dy)
    terms[23], terms[24], terms[25], terms[26] = -mn / (dx * dy), mn / (dx * dy), ms / (dx * dy), -ms / (dx * dy)


@njit(cache=True, inline="always")
def _v_terms(i, j, Un, Vn, R, mu_c, mu_k, r, ny, dx, dy, dt, terms):
    """The 27 terms of the row of v-CV (i, j), neighbours :data:`_V_TERMS` (see :func:`_u_terms`
    with x and y swapped: north and south faces first, then east and west)."""
    inv_ly = 1.0 / dy if 0 < j < ny else 2.0 / dy
    a, b = i + 2, j + 2
    terms[0] = R[a, b] / dt
    terms[1:17] = 0.0
    if j < ny:
        cn = R[a, b + 1] * inv_ly * min(0.5 * (Vn[a, b] + Vn[a, b + 1]), 0.0)
        k = 2.0 * mu_c[i, j] / dy * inv_ly
        grad_div = -inv_ly * r[i, j]
        terms[1], terms[2], terms[3], terms[4] = cn, -cn, -k, k
        terms[5], terms[6], terms[7], terms[8] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    if j > 0:
        cs = R[a, b - 1] * inv_ly * max(0.5 * (Vn[a, b - 1] + Vn[a, b]), 0.0)
        k = 2.0 * mu_c[i, j - 1] / dy * inv_ly
        grad_div = inv_ly * r[i, j - 1]
        terms[9], terms[10], terms[11], terms[12] = -cs, cs, -k, k
        terms[13], terms[14], terms[15], terms[16] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    ce = R[a + 1, b] / dx * min(0.5 * (Un[a + 1, b - 1] + Un[a + 1, b]), 0.0)
    cw = R[a - 1, b] / dx * max(0.5 * (Un[a, b - 1] + Un[a, b]), 0.0)
    me, mw = mu_k[i + 1, j], mu_k[i, j]
    terms[17], terms[18], terms[19] = ce, cw - ce, -cw
    terms[20], terms[21], terms[22] = -me / (dx * dx), (me + mw) / (dx * dx), -mw / (dx * dx)
    terms[23], terms[24], terms[25], terms[26] = -me / (dx * dy), me / (dx * dy), mw / (dx * dy), -mw / (dx * dy)


@njit(cache=True, inline="always")
def _row_terms(row, bc, dx, dy, Un, Vn, Ru, Rv, mu_c, mu_k, r, dt, terms):
    """The terms of a row into ``terms`` and the neighbours they multiply (:data:`_U_TERMS`, :data:`_V_TERMS`)."""
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        _u_terms(row // ny, row % ny, Un, Vn, Ru, mu_c, mu_k, r, nx, dx, dy, dt, terms)
        return _U_TERMS
    k = row - n_u
    _v_terms(k // (ny + 1), k % (ny + 1), Un, Vn, Rv, mu_c, mu_k, r, ny, dx, dy, dt, terms)
    return _V_TERMS


@njit(cache=True, inline="always")
def _identity_value(row, bc):
    """The prescribed normal velocity of an identity row."""
    nx, ny, normal = bc[0], bc[1], bc[3]
    n_u = (nx + 1) * ny
    if row < n_u:
        return normal[LEFT if row < ny else RIGHT, row % ny]
    i, j = (row - n_u) // (ny + 1), (row - n_u) % (ny + 1)
    return normal[BOTTOM if j == 0 else TOP, i]


@njit(cache=True, error_model="numpy")
def _fill_csr(indptr, slots, scales, ghosts, data, const, bc, dx, dy, xn, rho_u, rho_v, mu_c, mu_k, r, dt):
    """The matrix values into ``data`` (zeros) and the right-hand-side constants: each row's
    terms times the factors ``a`` of their neighbours, summed into the neighbours' slots in the
    order of the terms, and ``-sum_k term_k b_k`` over the ghost and Dirichlet neighbours."""
    Un, Vn = _padded(xn, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    terms = np.empty(_TERMS)
    b = np.empty(9)
    for row in range(indptr.size - 1):
        first = indptr[row]
        if ghosts[row] == _IDENTITY_ROW:
            data[first], const[row] = 1.0, _identity_value(row, bc)
            continue
        neighbours = _row_terms(row, bc, dx, dy, Un, Vn, Ru, Rv, mu_c, mu_k, r, dt, terms)
        for k in range(_TERMS):
            slot = slots[row, neighbours[k]]
            if slot >= 0:
                data[first + slot] += terms[k] * scales[row, neighbours[k]]
        const[row] = 0.0
        if ghosts[row]:
            for k in range(9):
                b[k] = _resolve(row, k, bc)[2] if ghosts[row] & (1 << k) else 0.0
            for k in range(_TERMS):
                const[row] -= terms[k] * b[neighbours[k]]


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


@njit(cache=True)
def _correction_fluxes(xn, bc, dx, dy, rho_u, rho_v):
    """Transport velocity ``w`` and mass-flux coefficient ``m = w rho_up / L`` of every CV face,
    as ``(w, m)`` pairs: the x-faces of the u-CVs (cell centres, between u(i, j) and u(i + 1, j)),
    their y-faces (corners, between u(i, j - 1) and u(i, j)), the x-faces of the v-CVs (corners)
    and their y-faces (cell centres). ``L`` is dx or dy, the CV length of a full CV (a half CV
    at an OPEN boundary doubles its faces' terms)."""
    nx, ny = bc[0], bc[1]
    Un, Vn = _padded(xn, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    u_x, u_y = np.empty((2, nx, ny)), np.empty((2, nx + 1, ny + 1))
    v_x, v_y = np.empty((2, nx + 1, ny + 1)), np.empty((2, nx, ny))
    for i in range(nx + 1):
        a = i + 2
        for j in range(ny + 1):
            b = j + 2
            if i < nx and j < ny:
                w = 0.5 * (Un[a, b] + Un[a + 1, b])
                u_x[0, i, j], u_x[1, i, j] = w, 1.0 / dx * w * _upwind(w, Ru[a, b], Ru[a + 1, b])
                w = 0.5 * (Vn[a, b] + Vn[a, b + 1])
                v_y[0, i, j], v_y[1, i, j] = w, 1.0 / dy * w * _upwind(w, Rv[a, b], Rv[a, b + 1])
            w = 0.5 * (Vn[a - 1, b] + Vn[a, b])
            u_y[0, i, j], u_y[1, i, j] = w, w / dy * _upwind(w, Ru[a, b - 1], Ru[a, b])
            w = 0.5 * (Un[a, b - 1] + Un[a, b])
            v_x[0, i, j], v_x[1, i, j] = w, w / dx * _upwind(w, Rv[a - 1, b], Rv[a, b])
    return u_x, u_y, v_x, v_y


@njit(cache=True, inline="always")
def _line_corrections(X, coefficients, i, back, along_i, limiter, out):
    """Face terms ``m (x^TVD - x^UP)`` of :func:`_correction_fluxes` for the faces j of column i
    into ``out``: face j lies between the second and third of the four values
    ``X[a + k di, b + k dj]``, k = back .. back + 3 (padded X, a = i + 2, b = j + 2), along i
    (di, dj = 1, 0) or along j (0, 1). u-CVs: x-faces at the cell centres back = -1 along i,
    y-faces at the corners back = -2 along j; v-CVs: x-faces at the corners back = -2 along
    i, y-faces at the cell centres back = -1 along j."""
    di, dj = (1, 0) if along_i else (0, 1)
    a = i + 2
    for j in range(out.size):
        b = j + 2
        out[j] = coefficients[1, i, j] * _face_correction(
            coefficients[0, i, j], X[a + back * di, b + back * dj], X[a + (back + 1) * di, b + (back + 1) * dj],
            X[a + (back + 2) * di, b + (back + 2) * dj], X[a + (back + 3) * di, b + (back + 3) * dj], limiter)


@njit(cache=True, error_model="numpy")
def _u_corrections(U, u_x, u_y, bc, limiter, out):
    """The deferred correction of the u-CVs into ``out`` (packed; 0 on Dirichlet faces), column by column: each CV
    adds the face terms of the faces it lies behind (east, north) and subtracts those of the
    faces it lies in front of (west, south), twice those of a half CV's x-face; the two columns
    of x-faces alternate in one buffer."""
    nx, ny = bc[0], bc[1]
    x_faces = np.zeros((2, ny))
    corners = np.empty(ny + 1)
    for i in range(nx + 1):
        west, east = x_faces[(i + 1) % 2], x_faces[i % 2]
        if i < nx:
            _line_corrections(U, u_x, i, -1, True, limiter, east)
        row = out[i * ny:(i + 1) * ny]
        if _u_is_dirichlet(i, bc):
            row[:] = 0.0
            continue
        _line_corrections(U, u_y, i, -2, False, limiter, corners)
        if 0 < i < nx:
            for j in range(ny):
                row[j] = -(corners[j + 1] - corners[j] + east[j] - west[j])
        elif i == 0:
            for j in range(ny):
                row[j] = -(corners[j + 1] - corners[j] + 2.0 * east[j])
        else:
            for j in range(ny):
                row[j] = -(corners[j + 1] - corners[j] - 2.0 * west[j])


@njit(cache=True, error_model="numpy")
def _v_corrections(V, v_x, v_y, bc, limiter, out):
    """The deferred correction of the v-CVs into ``out`` (packed), column by column (see
    :func:`_u_corrections`): the x-faces at the corners of columns i and i + 1, the y-faces at
    the cell centres of column i."""
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    x_faces = np.empty((2, ny + 1))
    centres = np.empty(ny)
    bottom, top = not _v_is_dirichlet(0, bc), not _v_is_dirichlet(ny, bc)
    _line_corrections(V, v_x, 0, -2, True, limiter, x_faces[0])
    for i in range(nx):
        west, east = x_faces[i % 2], x_faces[(i + 1) % 2]
        _line_corrections(V, v_x, i + 1, -2, True, limiter, east)
        _line_corrections(V, v_y, i, -1, False, limiter, centres)
        row = out[n_u + i * (ny + 1):n_u + (i + 1) * (ny + 1)]
        for j in range(1, ny):
            row[j] = -(east[j] - west[j] + centres[j] - centres[j - 1])
        row[0] = -(east[0] - west[0] + 2.0 * centres[0]) if bottom else 0.0
        row[ny] = -(east[ny] - west[ny] - 2.0 * centres[ny - 1]) if top else 0.0


@njit(cache=True)
def _correction_kernel(x, bc, faces, limiter, U, V, out):
    _pad(x, bc, U, V)
    _u_corrections(U, faces[0], faces[1], bc, limiter, out)
    _v_corrections(V, faces[2], faces[3], bc, limiter, out)


# --------------------------------------------------------------------------- assembler


class MomentumOperator:
    """The implicit momentum matrix of one grid and one set of boundary kinds.

    The CSR pattern and the slot of every row's neighbours are built once (:meth:`__init__`);
    :meth:`assemble` refills the values for new densities, viscosities, augmentation,
    transport velocity, boundary values and dt.
    """

    def __init__(self, grid: Grid, boundary: Boundary):
        self.grid = grid
        nx, ny, kinds, normal, tangential = boundary_arrays(grid, boundary)
        unit = (nx, ny, kinds, np.ones_like(normal), np.ones_like(tangential))
        self.indptr, self.indices, self._slots, self._scales, self._ghosts = _stencil_pattern(unit)
        self.dirichlet = _dirichlet_rows(grid, unit)
        self.diagonal_slots = self.indptr[:-1] + self._slots[:, P]

    def assemble(self, boundary: Boundary, u_n, v_n, rho_u, rho_v, mu_c, mu_corner, r, dt, penalty=None):
        """``(A, b)``: the CSR matrix and the boundary part of the right-hand side.

        ``b`` holds the prescribed values on Dirichlet rows and, elsewhere, the
        contribution of the prescribed ghost values (inflow and moving walls).
        ``penalty`` (packed, ≥ 0, zero on Dirichlet rows) is added to the diagonal:
        the implicit Brinkman term λ u of fixed solids (Angot, Bruneau & Fabrie 1999).
        """
        grid = self.grid
        data = np.zeros(self.indices.size)
        const = np.empty(self.indptr.size - 1)
        _fill_csr(self.indptr, self._slots, self._scales, self._ghosts, data, const, boundary_arrays(grid, boundary),
                  grid.dx, grid.dy, grid.pack(u_n, v_n), *(_f64(a) for a in (rho_u, rho_v, mu_c, mu_corner, r)),
                  float(dt))
        if penalty is not None:
            data[self.diagonal_slots] += np.where(self.dirichlet, 0.0, penalty)
        n = const.size
        matrix = csr_matrix((data, self.indices, self.indptr), shape=(n, n))
        matrix.has_sorted_indices = True
        return matrix, const


class ConvectionCorrection:
    """The deferred-correction right-hand side of one step: upwind minus TVD convective flux, packed.

    The transport velocity (u^n, packed) and the densities are fixed within a step, so each
    face's transport velocity and mass-flux coefficient are computed once
    (:func:`_correction_fluxes`); a call limits the face values of an iterate, in padded
    buffers kept for the step. Zeros for ``limiter="upwind"``.
    """

    def __init__(self, grid: Grid, boundary: Boundary, x_transport, rho_u, rho_v, limiter: str):
        self.size = x_transport.size
        self.limiter = LIMITERS[limiter]
        if self.limiter:
            self.bc = boundary_arrays(grid, boundary)
            self.faces = _correction_fluxes(_f64(x_transport), self.bc, grid.dx, grid.dy, _f64(rho_u), _f64(rho_v))
            self._padded = np.empty((grid.nx + 5, grid.ny + 4)), np.empty((grid.nx + 4, grid.ny + 5))

    def __call__(self, x_values, out: np.ndarray | None = None) -> np.ndarray:
        """The correction of ``x_values`` (packed), into ``out`` when given."""
        out = np.empty(self.size) if out is None else out
        if self.limiter:
            _correction_kernel(_f64(x_values), self.bc, self.faces, self.limiter, *self._padded, out)
        else:
            out[:] = 0.0
        return out


def convection_correction(grid: Grid, boundary: Boundary, x_transport, x_values, rho_u, rho_v, limiter: str):
    """:class:`ConvectionCorrection` of ``x_values`` (carried) by ``x_transport`` (carrying)."""
    return ConvectionCorrection(grid, boundary, x_transport, rho_u, rho_v, limiter)(x_values)


def _dirichlet_rows(grid: Grid, bc) -> np.ndarray:
    """Boolean mask of the identity (Dirichlet) rows, in packed order."""
    u_rows = np.array([_u_is_dirichlet(i, bc) for i in range(grid.nx + 1)])
    v_rows = np.array([_v_is_dirichlet(j, bc) for j in range(grid.ny + 1)])
    return grid.pack(np.repeat(u_rows[:, None], grid.ny, axis=1), np.repeat(v_rows[None, :], grid.nx, axis=0))


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)
