"""The implicit momentum matrix of the augmented-Lagrangian step, written into CSR arrays.

The operator of the implicit Euler step (the paper's eq. (4), its signs of grad p and of the
stress divergence corrected) on
the packed u and v together::

    A x = rho_f/dt x + rho_f (u^n . grad) x - div[mu (grad x + grad x^T)] - grad(r div x)

as a conservative finite volume on the control volume (CV) of each velocity unknown, the
face-centred CV of the MAC grid (Harlow & Welch 1965, Phys. Fluids 8, 2182). ``rho_f`` is the
face density of the CV; ``mu`` lives at cell centres (normal stresses ``2 mu du/dx``,
``2 mu dv/dy``) and at corners (shear stress ``mu (du/dy + dv/dx)``); ``r`` is the per-cell
augmentation parameter. The full stress tensor couples u and v (cross derivatives), and so
does grad-div. Convection is the first-order upwind part of the mass-flux form of
:mod:`blockwave.flow.convection`, ``(1/V) sum_f m_f (x_f^UP - x_P)``, ``m_f = F_f rho_f^up``,
linearised about u^n; its limited part is the deferred correction on the right-hand side.
No mass flux crosses a face of a CV that moves with a body (``carried``): a body's momentum is
Lagrangian, carried by its kinematics (:mod:`blockwave.flow.convection`).
Boundaries as :mod:`blockwave.flow.boundary`; on an OPEN side ``r div x = 0`` on the
boundary (distance dx/2 or dy/2) and the normal viscous flux through it is zero. A packed
Brinkman coefficient adds ``lambda x`` to the diagonal (Angot, Bruneau & Fabrie 1999, Numer.
Math. 81, 497).

Assembly writes the CSR arrays directly. The pattern (indptr, indices) depends only on the
grid and the boundary kinds and is built once (:func:`_stencil_pattern`), with each row's slot
for each of its 9 neighbours (the 5 of its component, the 4 of the other at the ends of its
CV) and the factor (±1) with which a ghost neighbour folds onto the unknown it mirrors. Each
step computes the 27 terms of every row (:func:`_cv_terms`) and adds them
into their slots in one fixed order, so that the values are reproducible bit for bit; the rows
are filled in blocks shared among the threads (:mod:`blockwave.threads`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.sparse import csr_matrix

from ..grid import BOTTOM, LEFT, RIGHT, TOP, Boundary, Grid
from .boundary import (
    X_AXIS,
    Y_AXIS,
    boundary_arrays,
    dirichlet_rows,
    is_dirichlet,
    padded,
    padded_density,
    resolve_u,
    resolve_v,
)
from .convection import face_density

# A row's unknown P and its neighbours, in this order: the five of its own component and the four of the
# other at the ends of its CV, for u(i, j) v(i - 1, j), v(i - 1, j + 1), v(i, j), v(i, j + 1), for v(i, j)
# u(i, j - 1), u(i, j), u(i + 1, j - 1), u(i + 1, j).
W, S, P, N, E, SW, NW, SE, NE = range(9)
_U_NEIGHBOURS = ((-1, 0), (0, -1), (0, 0), (0, 1), (1, 0), (-1, 0), (-1, 1), (0, 0), (0, 1))  # (di, dj)
_V_NEIGHBOURS = ((-1, 0), (0, -1), (0, 0), (0, 1), (1, 0), (0, -1), (0, 0), (1, -1), (1, 0))
# The neighbour each of the 27 terms of a row multiplies, in the order of :func:`_cv_terms`
# ; the terms are summed into the CSR slots in this order.
_U_TERMS = np.array([P, E, P, E, P, E, P, NE, SE, W, P, W, P, P, W, NW, SW, N, P, S, N, P, S, NE, NW, SE, SW])
_V_TERMS = np.array([P, N, P, N, P, NE, NW, N, P, S, P, S, P, SE, SW, P, S, E, P, W, E, P, W, NE, SE, NW, SW])
_TERMS = 27
ROW_BLOCK = 256  # rows of a task of the parallel assembly
_IDENTITY_ROW = -1  # in the ghost masks of :func:`_stencil_pattern`


@njit(cache=True, inline="always")
def _resolve(row, neighbour, bc):
    """The neighbour of a row as ``a * x[col] + b`` (:func:`resolve_u`, :func:`resolve_v`)."""
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        i, j = row // ny, row % ny
        di, dj = _U_NEIGHBOURS[neighbour]
        if neighbour < SW:
            return resolve_u(i + di, j + dj, bc)
        return resolve_v(i + di, j + dj, bc)
    i, j = (row - n_u) // (ny + 1), (row - n_u) % (ny + 1)
    di, dj = _V_NEIGHBOURS[neighbour]
    if neighbour < SW:
        return resolve_v(i + di, j + dj, bc)
    return resolve_u(i + di, j + dj, bc)


@njit(cache=True)
def _is_identity_row(row, bc):
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        return is_dirichlet(X_AXIS, row // ny, bc)
    return is_dirichlet(Y_AXIS, (row - n_u) % (ny + 1), bc)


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
        indices[first : first + distinct.size] = distinct
        indptr[row + 1] = first + distinct.size
        for k in range(9):
            if cols[k] >= 0:
                slots[row, k] = np.searchsorted(distinct, cols[k])
    return indptr, indices[: indptr[n]].copy(), slots, scales, ghosts


# _u_terms and _v_terms stay two kernels: merged over an axis, the matrix assembly runs 1-2 % slower
@njit(cache=True, inline="always")
def _u_terms(i, j, Un, Vn, R, H, mu_c, mu_k, r, nx, dx, dy, dt, terms):
    """The 27 terms of the row of u-CV (i, j), neighbours :data:`_U_TERMS`: unsteady term, the
    east and west faces (upwind convection, normal viscous stress, grad-div of the two cells;
    zero on the boundary face of a half CV), the north and south faces (convection, shear
    stress), the cross derivatives of the shear stress. ``Un, Vn``: padded transport velocity,
    ``R``: padded face densities, ``H`` the carried CVs (:func:`~blockwave.flow.convection.face_density`
    of the mass fluxes)."""
    inv_lx = 1.0 / dx if 0 < i < nx else 2.0 / dx
    a, b = i + 2, j + 2
    terms[0] = R[a, b] / dt
    terms[1:17] = 0.0
    if i < nx:
        w = 0.5 * (Un[a, b] + Un[a + 1, b])
        ce = face_density(w, R[a, b], R[a + 1, b], H[a, b], H[a + 1, b]) * inv_lx * min(w, 0.0)
        k = 2.0 * mu_c[i, j] / dx * inv_lx
        grad_div = -inv_lx * r[i, j]
        terms[1], terms[2], terms[3], terms[4] = ce, -ce, -k, k
        terms[5], terms[6], terms[7], terms[8] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    if i > 0:
        w = 0.5 * (Un[a - 1, b] + Un[a, b])
        cw = face_density(w, R[a - 1, b], R[a, b], H[a - 1, b], H[a, b]) * inv_lx * max(w, 0.0)
        k = 2.0 * mu_c[i - 1, j] / dx * inv_lx
        grad_div = inv_lx * r[i - 1, j]
        terms[9], terms[10], terms[11], terms[12] = -cw, cw, -k, k
        terms[13], terms[14], terms[15], terms[16] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    w = 0.5 * (Vn[a - 1, b + 1] + Vn[a, b + 1])
    cn = face_density(w, R[a, b], R[a, b + 1], H[a, b], H[a, b + 1]) / dy * min(w, 0.0)
    w = 0.5 * (Vn[a - 1, b] + Vn[a, b])
    cs = face_density(w, R[a, b - 1], R[a, b], H[a, b - 1], H[a, b]) / dy * max(w, 0.0)
    mn, ms = mu_k[i, j + 1], mu_k[i, j]
    terms[17], terms[18], terms[19] = cn, cs - cn, -cs
    terms[20], terms[21], terms[22] = -mn / (dy * dy), (mn + ms) / (dy * dy), -ms / (dy * dy)
    terms[23], terms[24], terms[25], terms[26] = -mn / (dx * dy), mn / (dx * dy), ms / (dx * dy), -ms / (dx * dy)


@njit(cache=True, inline="always")
def _v_terms(i, j, Un, Vn, R, H, mu_c, mu_k, r, ny, dx, dy, dt, terms):
    """The 27 terms of the row of v-CV (i, j), neighbours :data:`_V_TERMS` (see :func:`_u_terms`
    with x and y swapped: north and south faces first, then east and west)."""
    inv_ly = 1.0 / dy if 0 < j < ny else 2.0 / dy
    a, b = i + 2, j + 2
    terms[0] = R[a, b] / dt
    terms[1:17] = 0.0
    if j < ny:
        w = 0.5 * (Vn[a, b] + Vn[a, b + 1])
        cn = face_density(w, R[a, b], R[a, b + 1], H[a, b], H[a, b + 1]) * inv_ly * min(w, 0.0)
        k = 2.0 * mu_c[i, j] / dy * inv_ly
        grad_div = -inv_ly * r[i, j]
        terms[1], terms[2], terms[3], terms[4] = cn, -cn, -k, k
        terms[5], terms[6], terms[7], terms[8] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    if j > 0:
        w = 0.5 * (Vn[a, b - 1] + Vn[a, b])
        cs = face_density(w, R[a, b - 1], R[a, b], H[a, b - 1], H[a, b]) * inv_ly * max(w, 0.0)
        k = 2.0 * mu_c[i, j - 1] / dy * inv_ly
        grad_div = inv_ly * r[i, j - 1]
        terms[9], terms[10], terms[11], terms[12] = -cs, cs, -k, k
        terms[13], terms[14], terms[15], terms[16] = grad_div / dx, -grad_div / dx, grad_div / dy, -grad_div / dy
    w = 0.5 * (Un[a + 1, b - 1] + Un[a + 1, b])
    ce = face_density(w, R[a, b], R[a + 1, b], H[a, b], H[a + 1, b]) / dx * min(w, 0.0)
    w = 0.5 * (Un[a, b - 1] + Un[a, b])
    cw = face_density(w, R[a - 1, b], R[a, b], H[a - 1, b], H[a, b]) / dx * max(w, 0.0)
    me, mw = mu_k[i + 1, j], mu_k[i, j]
    terms[17], terms[18], terms[19] = ce, cw - ce, -cw
    terms[20], terms[21], terms[22] = -me / (dx * dx), (me + mw) / (dx * dx), -mw / (dx * dx)
    terms[23], terms[24], terms[25], terms[26] = -me / (dx * dy), me / (dx * dy), mw / (dx * dy), -mw / (dx * dy)


@njit(cache=True, inline="always")
def _row_terms(row, bc, dx, dy, Un, Vn, Ru, Rv, Hu, Hv, mu_c, mu_k, r, dt, terms):
    """The terms of a row into ``terms`` and the neighbours they multiply (:data:`_U_TERMS`, :data:`_V_TERMS`)."""
    nx, ny = bc[0], bc[1]
    n_u = (nx + 1) * ny
    if row < n_u:
        _u_terms(row // ny, row % ny, Un, Vn, Ru, Hu, mu_c, mu_k, r, nx, dx, dy, dt, terms)
        return _U_TERMS
    k = row - n_u
    _v_terms(k // (ny + 1), k % (ny + 1), Un, Vn, Rv, Hv, mu_c, mu_k, r, ny, dx, dy, dt, terms)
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


@njit(cache=True, inline="always")
def _fill_rows(rows, indptr, slots, scales, ghosts, data, const, bc, dx, dy, Un, Vn, Ru, Rv, Hu, Hv, mu_c, mu_k, r, dt):
    """Rows ``rows[0] <= row < rows[1]`` of :func:`_fill_csr`: each row writes only its own
    slots of ``data`` and its own ``const``, so blocks of rows may be filled in any order."""
    terms = np.empty(_TERMS)
    b = np.empty(9)
    for row in range(rows[0], rows[1]):
        first = indptr[row]
        if ghosts[row] == _IDENTITY_ROW:
            data[first], const[row] = 1.0, _identity_value(row, bc)
            continue
        neighbours = _row_terms(row, bc, dx, dy, Un, Vn, Ru, Rv, Hu, Hv, mu_c, mu_k, r, dt, terms)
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


@njit(cache=True, parallel=True, error_model="numpy")
def _fill_csr(
    indptr, slots, scales, ghosts, data, const, bc, dx, dy, xn, rho_u, rho_v, mu_c, mu_k, r, carried_u, carried_v, dt
):
    """The matrix values into ``data`` (zeros) and the right-hand-side constants: each row's
    terms times the factors ``a`` of their neighbours, summed into the neighbours' slots in the
    order of the terms, and ``-sum_k term_k b_k`` over the ghost and Dirichlet neighbours;
    ``carried_u``, ``carried_v``: 1.0 on the CVs that move with a body, whose faces carry no flux.

    In blocks of ROW_BLOCK rows shared among the threads, so each row's numbers are the same on
    any thread count. Parallel at every size: as a parallel loop the rows take half the time of
    a serial loop even on one thread (docs/measurements.md), and starting a region
    (microseconds) is small beside a block's work."""
    Un, Vn = padded(xn, bc)
    Ru, Rv = padded_density(rho_u, rho_v)
    Hu, Hv = padded_density(carried_u, carried_v)
    n = indptr.size - 1
    for block in prange((n + ROW_BLOCK - 1) // ROW_BLOCK):
        rows = (block * ROW_BLOCK, min((block + 1) * ROW_BLOCK, n))
        _fill_rows(
            rows, indptr, slots, scales, ghosts, data, const, bc, dx, dy, Un, Vn, Ru, Rv, Hu, Hv, mu_c, mu_k, r, dt
        )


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
        self.dirichlet = dirichlet_rows(grid, unit)
        self.diagonal_slots = self.indptr[:-1] + self._slots[:, P]

    def assemble(self, boundary: Boundary, u_n, v_n, rho_u, rho_v, mu_c, mu_corner, r, dt, penalty=None, carried=None):
        """``(A, b)``: the CSR matrix and the boundary part of the right-hand side.

        ``b`` holds the prescribed values on Dirichlet rows and, elsewhere, the
        contribution of the prescribed ghost values (inflow and moving walls).
        ``penalty`` (packed, ≥ 0, zero on Dirichlet rows) is added to the diagonal:
        the implicit Brinkman term λ u of fixed solids. ``carried`` (packed bool, default none)
        marks the CVs that move with a body: no convective flux crosses their faces.
        """
        grid = self.grid
        data = np.zeros(self.indices.size)
        const = np.empty(self.indptr.size - 1)
        _fill_csr(
            self.indptr,
            self._slots,
            self._scales,
            self._ghosts,
            data,
            const,
            boundary_arrays(grid, boundary),
            grid.dx,
            grid.dy,
            grid.pack(u_n, v_n),
            *(_f64(a) for a in (rho_u, rho_v, mu_c, mu_corner, r)),
            *(_f64(a) for a in grid.unpack(np.zeros(const.size) if carried is None else _f64(carried))),
            float(dt),
        )
        if penalty is not None:
            data[self.diagonal_slots] += np.where(self.dirichlet, 0.0, penalty)
        n = const.size
        matrix = csr_matrix((data, self.indices, self.indptr), shape=(n, n))
        matrix.has_sorted_indices = True
        return matrix, const


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)
