"""A body's footprint on the MAC grid: its window of cells, its face fractions and the rigid
motion that best fits a velocity field over it.

A footprint holds the exact solid fractions ``φ`` of one body (:mod:`.rasterise`) on the
window of cells ``[i0, i0 + ni) x [j0, j0 + nj)``; outside the window ``φ = 0``.

Face fraction (the solid part of the face density of :mod:`blockwave.materials`): the
mean of the two cells sharing the face, ``χ_f = (φ_L + φ_R)/2``; a face on the domain edge
takes its one cell, ``χ_f = φ_c``. A body *holds* every side of its rigid cells
(:func:`rigid_cell_faces`; the cells :class:`~blockwave.materials.Materials` marks ``rigid``).

Rigid fit (Patankar 2001, "A formulation for fast computations of rigid particulate
flows", CTR Annual Research Briefs, 185-196; Sharma & Patankar 2005, J. Comput. Phys. 205,
439): the rigid motion ``U + ω e_z × r``, ``r = x − X`` about the body's centre ``X``, that
conserves the momentum of the velocity it replaces, the weighted least-squares fit

    minimise  Σ_f w_f (u_f − U_a − ω l_f)²,     l_f = −r_y (x faces),  l_f = r_x (y faces),

over the faces ``f`` of the window (``U_a`` the component normal to the face, ``l_f`` the
lever of ω in it), by the 3 x 3 normal equations

    [ W_x   0     L_x  ] [U_x]   [ Σ_x w u      ]
    [ 0     W_y   L_y  ] [U_y] = [ Σ_y w v      ]      W = Σ w,  L = Σ w l,
    [ L_x   L_y   Σ w l²] [ ω ]   [ Σ w l u_f   ]

(``Σ_x`` over the x faces, ``Σ_y`` over the y faces). With mass weights (``w_f = ρ_f`` on
the held faces: the projection scheme) ``U`` and ``ω`` conserve the faces' linear and
angular momentum; with the face fractions ``χ_f`` (:func:`rigid_motion`, ``"faces"``) they
are the solid's rigid part. The same fit over cells, ``φ`` the weights and the cell-centred
velocity ``((u_W + u_E)/2, (v_S + v_N)/2)``, is :func:`rigid_motion`'s ``"cells"``: for a
body clear of the domain edge the two are the same sums (summation by parts,
``Σ_f (φ_L + φ_R)/2 u_f = Σ_c φ_c (u_W + u_E)/2``, and the levers of a face and of its
cells are equal), and they differ only on the domain faces. About ``X`` rather than the
discrete centroid (where ``L = 0``) the fit still returns ``U`` at ``X``; it recovers any
rigid field to round-off, at any position and angle, and is second-order accurate for
smooth non-rigid fields (docs/measurements.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import njit

from ..grid import Grid
from ..materials import x_face_mean, y_face_mean
from .rigid import as_centres

__all__ = [
    "RIGID_METHODS",
    "Footprint",
    "window_value",
    "face_fraction",
    "window_face_fractions",
    "face_fractions",
    "rigid_cell_faces",
    "face_lever",
    "rigid_fit_system",
    "rigid_face_fit",
    "rigid_cell_moments",
    "set_rigid_motion",
    "rigid_motion",
]

RIGID_METHODS = ("cells", "faces")


class Footprint(NamedTuple):
    """A body's solid fractions on the cells ``[i0, i0 + ni) x [j0, j0 + nj)`` of the grid."""

    i0: int
    j0: int
    values: np.ndarray  # (ni, nj) fractions in [0, 1]

    @property
    def window(self) -> tuple[slice, slice]:
        """Index of the footprint's cells in a full (nx, ny) array."""
        ni, nj = self.values.shape
        return slice(self.i0, self.i0 + ni), slice(self.j0, self.j0 + nj)

    @property
    def u_faces(self) -> tuple[slice, slice]:
        """Index of the x faces of the window, (ni + 1, nj), in a full (nx + 1, ny) array."""
        ni, nj = self.values.shape
        return slice(self.i0, self.i0 + ni + 1), slice(self.j0, self.j0 + nj)

    @property
    def v_faces(self) -> tuple[slice, slice]:
        """Index of the y faces of the window, (ni, nj + 1), in a full (nx, ny + 1) array."""
        ni, nj = self.values.shape
        return slice(self.i0, self.i0 + ni), slice(self.j0, self.j0 + nj + 1)

    def within(self, cells: np.ndarray) -> Footprint:
        """The footprint with its fractions kept on the marked cells of the full (nx, ny)
        boolean array ``cells`` and zero elsewhere."""
        return Footprint(self.i0, self.j0, np.where(cells[self.window], self.values, 0.0))


# ----------------------------------------------------------------------------- face fractions


@njit(cache=True, inline="always")
def window_value(values, a, b):
    """Footprint value at window index (a, b); zero outside the window."""
    if 0 <= a < values.shape[0] and 0 <= b < values.shape[1]:
        return values[a, b]
    return 0.0


@njit(cache=True, inline="always")
def face_fraction(values, a, b, axis, first_face, last_face):
    """The body's fraction of the face before window cell (a, b) along ``axis`` (between
    cells (a - 1, b) and (a, b) for axis 0, (a, b - 1) and (a, b) for axis 1): the mean of
    the two cells, the one cell's on the first or last face of the domain."""
    before = window_value(values, a - 1, b) if axis == 0 else window_value(values, a, b - 1)
    here = window_value(values, a, b)
    if first_face:
        return here
    if last_face:
        return before
    return 0.5 * (before + here)


@njit(cache=True)
def _axis_face_fractions(values, start, end, axis):
    """:func:`face_fraction` of the window's faces normal to ``axis``, (ni + 1, nj) or
    (ni, nj + 1); ``start`` is the window's first cell along the axis (i0 or j0), ``end``
    the grid's cell count along it (nx or ny)."""
    ni, nj = values.shape
    out = np.empty((ni + 1, nj) if axis == 0 else (ni, nj + 1))
    for a in range(out.shape[0]):
        for b in range(out.shape[1]):
            face = start + (a if axis == 0 else b)
            out[a, b] = face_fraction(values, a, b, axis, face == 0, face == end)
    return out


@njit(cache=True)
def window_face_fractions(values, i0, j0, nx, ny):
    """The body's fractions χ_f of the x faces (ni + 1, nj) and y faces (ni, nj + 1) of its
    window, on a grid of nx x ny cells."""
    return _axis_face_fractions(values, i0, nx, 0), _axis_face_fractions(values, j0, ny, 1)


def face_fractions(cell_fraction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face solid fractions (x faces (nx + 1, ny), y faces (nx, ny + 1)) of a full (nx, ny)
    cell fraction: the mean of the two cells sharing the face, a boundary face its one cell."""
    c = np.ascontiguousarray(cell_fraction, dtype=np.float64)
    return x_face_mean(c), y_face_mean(c)


@njit(cache=True)
def rigid_cell_faces(cells, i0, j0, nx, ny, free_ends):
    """Masks of the x (ni + 1, nj) and y (ni, nj + 1) faces of the window's marked cells
    ``cells`` (ni, nj) (a body's rigid cells: every side of each), less the domain faces of
    closed sides (``free_ends``: the OPEN flags of the left, right, bottom and top sides)."""
    ni, nj = cells.shape
    on_u = np.zeros((ni + 1, nj), dtype=np.bool_)
    on_v = np.zeros((ni, nj + 1), dtype=np.bool_)
    for a in range(ni):
        for b in range(nj):
            if cells[a, b]:
                on_u[a, b] = on_u[a + 1, b] = True
                on_v[a, b] = on_v[a, b + 1] = True
    _drop_closed_domain_faces(on_u, on_v, i0, j0, nx, ny, free_ends)
    return on_u, on_v


@njit(cache=True)
def _drop_closed_domain_faces(on_u, on_v, i0, j0, nx, ny, free_ends):
    last_u, last_v = on_u.shape[0] - 1, on_v.shape[1] - 1
    if i0 == 0 and not free_ends[0]:
        on_u[0, :] = False
    if i0 + last_u == nx and not free_ends[1]:
        on_u[last_u, :] = False
    if j0 == 0 and not free_ends[2]:
        on_v[:, 0] = False
    if j0 + last_v == ny and not free_ends[3]:
        on_v[:, last_v] = False


# ----------------------------------------------------------------------------- rigid fit


@njit(cache=True, inline="always")
def face_lever(i, j, axis, h, centre):
    """The lever ``l_f`` of ω in the rigid velocity of face (i, j) normal to ``axis``:
    ``−(y_f − c_y)`` on an x face, ``x_f − c_x`` on a y face (``h``, ``centre``: spacing and
    centre coordinate along the other axis)."""
    return -((j + 0.5) * h - centre) if axis == 0 else (i + 0.5) * h - centre


@njit(cache=True)
def _add_faces(matrix, rhs, velocity, weight, marked, i0, j0, axis, h, centre):
    """Add the marked faces normal to ``axis`` of the window at (i0, j0) to the normal
    equations of the module docstring, with the weights ``weight`` of the full grid
    (``h``, ``centre``: as :func:`face_lever`)."""
    for a in range(marked.shape[0]):
        for b in range(marked.shape[1]):
            if marked[a, b]:
                i, j = i0 + a, j0 + b
                w, lever, f = weight[i, j], face_lever(i, j, axis, h, centre), velocity[i, j]
                matrix[axis, axis] += w
                matrix[axis, 2] += w * lever
                matrix[2, 2] += w * lever * lever
                rhs[axis] += w * f
                rhs[2] += w * lever * f


@njit(cache=True)
def rigid_fit_system(u, v, weight_u, weight_v, on_u, on_v, i0, j0, dx, dy, cx, cy):
    """The 3 x 3 normal equations (matrix, right-hand side) of the weighted least-squares rigid
    fit of the MAC velocity (u, v) over the marked faces of the window at (i0, j0) (module
    docstring), about (cx, cy): x faces ``on_u`` (ni + 1, nj) and y faces ``on_v`` (ni, nj + 1),
    weighted by ``weight_u`` (nx + 1, ny) and ``weight_v`` (nx, ny + 1) of the full grid. With
    mass weights the matrix is the faces' mass matrix of the rigid modes (U_x, U_y, ω)."""
    matrix = np.zeros((3, 3))
    rhs = np.zeros(3)
    _add_faces(matrix, rhs, u, weight_u, on_u, i0, j0, 0, dy, cy)
    _add_faces(matrix, rhs, v, weight_v, on_v, i0, j0, 1, dx, cx)
    matrix[2, 0], matrix[2, 1] = matrix[0, 2], matrix[1, 2]
    return matrix, rhs


@njit(cache=True)
def rigid_face_fit(u, v, weight_u, weight_v, on_u, on_v, i0, j0, dx, dy, cx, cy):
    """(U_x, U_y, ω) of the fit of :func:`rigid_fit_system`."""
    matrix, rhs = rigid_fit_system(u, v, weight_u, weight_v, on_u, on_v, i0, j0, dx, dy, cx, cy)
    return np.linalg.solve(matrix, rhs)


@njit(cache=True)
def set_rigid_motion(u, v, on_u, on_v, i0, j0, dx, dy, cx, cy, motion):
    """Give the marked x and y faces of the window at (i0, j0) the rigid velocity
    ``U + ω e_z × r`` of ``motion`` = (U_x, U_y, ω) about (cx, cy)."""
    _set_faces(u, on_u, i0, j0, 0, dy, cy, motion[0], motion[2])
    _set_faces(v, on_v, i0, j0, 1, dx, cx, motion[1], motion[2])


@njit(cache=True)
def _set_faces(velocity, marked, i0, j0, axis, h, centre, along, omega):
    """``U_a + ω l_f`` on the marked faces normal to ``axis`` (:func:`face_lever`)."""
    for a in range(marked.shape[0]):
        for b in range(marked.shape[1]):
            if marked[a, b]:
                velocity[i0 + a, j0 + b] = along + omega * face_lever(i0 + a, j0 + b, axis, h, centre)


@njit(cache=True)
def rigid_cell_moments(u, v, values, i0, j0, dx, dy, cx, cy):
    """Sums of the fit over the window's cells (weights ``values``, the cell-centred
    velocity): (W, W, S_y, S_x, Σ w |r|², Σ w u_c, Σ w v_c, Σ w r × u_c), ``S = Σ w r``."""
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


def rigid_motion(
    grid: Grid,
    u: np.ndarray,
    v: np.ndarray,
    footprints: Sequence[Footprint],
    centres,
    method: str = "cells",
) -> tuple[np.ndarray, np.ndarray]:
    """Velocities ``U`` (n, 2) at the centres ``X`` (n, 2) and spins ``ω`` (n,) of the
    bodies: the rigid fit of the MAC velocity (u, v) weighted by each body's fractions
    (module docstring; ``method`` "cells" or "faces")."""
    if method not in RIGID_METHODS:
        raise ValueError(f"method must be one of {RIGID_METHODS}, got {method!r}")
    X = as_centres(centres, len(footprints))
    U = np.zeros((len(footprints), 2))
    omega = np.zeros(len(footprints))
    for k, fp in enumerate(footprints):
        values = np.ascontiguousarray(fp.values, dtype=np.float64)
        if method == "faces":
            cells = np.zeros((grid.nx, grid.ny))
            cells[fp.window] = values
            chi_u, chi_v = face_fractions(cells)
            on_u, on_v = chi_u[fp.u_faces] > 0.0, chi_v[fp.v_faces] > 0.0
            if not (on_u.any() and on_v.any()):
                raise ValueError(f"body {k + 1} covers no face of the grid")
            U[k, 0], U[k, 1], omega[k] = rigid_face_fit(
                u, v, chi_u, chi_v, on_u, on_v, fp.i0, fp.j0, grid.dx, grid.dy, X[k, 0], X[k, 1]
            )
            continue
        # the cells' sums and NumPy's solve: the penalised scheme's numbers, bit for bit
        m = rigid_cell_moments(u, v, values, fp.i0, fp.j0, grid.dx, grid.dy, X[k, 0], X[k, 1])
        wu, wv, sy, sx, srr = m[0], m[1], m[2], m[3], m[4]
        if wu <= 0.0 or wv <= 0.0:
            raise ValueError(f"body {k + 1} covers no cell of the grid")
        matrix = np.array([[wu, 0.0, -sy], [0.0, wv, sx], [-sy, sx, srr]])
        U[k, 0], U[k, 1], omega[k] = np.linalg.solve(matrix, m[5:8])
    return U, omega
