"""One time step of the projection scheme: explicit predictor, multigrid pressure, correction.

The fast path of issue 5 on the operators of :mod:`blockwave.flow.operators` (same
grid, boundary kinds, face densities, viscosities and limiters as the augmented
Lagrangian). Incremental pressure-correction projection (Chorin 1968, Math. Comp. 22,
745; Goda 1979, J. Comput. Phys. 30, 76; the variable-density form of Bell & Marcus
1992, J. Comput. Phys. 101, 334), forward Euler in time::

    rho* = rho_f - dt (1/V) sum_k F_k (rho_k - rho_f)
    (rho* + lambda dt) u* = rho* u^n + dt [ -(1/V) sum_k m_k (u_k - u^n) + div(mu (grad u^n + grad u^n^T))
                                            - G p^n + f ]
    -D beta G phi = -D u* / dt,            beta = 1 / (rho* + lambda dt)
    u^{n+1} = u* - dt beta G phi,          p^{n+1} = p^n + phi

* convection: mass-momentum consistent on the CV of each face (Rudman 1998, Int. J.
  Numer. Meth. Fluids 28, 357; Bussmann, Kothe & Sicilian 2002, ASME FEDSM2002-31125;
  on a staggered grid as Nangia, Griffith, Patankar & Bhalla 2019, J. Comput. Phys.
  390, 548): over the faces k of the CV, ``F_k`` the volume flux of the transport
  velocity (the mean of the two faces' u^n, as in ``operators``), ``rho_k`` the upwind
  face density and ``m_k = F_k rho_k`` the mass flux; ``u_k`` the first-order upwind
  face value plus the limited (van Leer or MC) MUSCL correction times ``1 - nu_k``,
  ``nu_k = |w_k| dt / L`` the face's Courant number (w the transport velocity, L the
  distance between the two CV centres it separates): Sweby's flux-limited Lax-Wendroff
  form (Sweby 1984, SIAM J. Numer. Anal. 21, 995), TVD in one dimension for any
  Courant number up to 1 and second order in time as well as space where the limiter
  is inactive; the plain correction with forward Euler is TVD only up to 1/2
  (tests/test_projection.py: a step carried at 0.9 overshot by 7 % without the factor,
  not at all with it). Density and momentum
  move with the same mass fluxes (``rho* u* - rho_f u^n`` is ``-dt (1/V) sum_k
  (m_k u_k - F_k rho_f u^n)``), so the velocity that water brings into a CV enters
  with the water's mass: a face an interface crosses takes the mass-weighted mean
  velocity. The advective form ``rho_f (u.grad) u`` instead kept the air's velocity on a
  face the water filled: the VOF then gave that velocity the water's density, creating
  momentum and kinetic energy wherever a thin air layer between water closed (dam break
  with obstacle, 88 x 88: the kinetic energy tripled in 0.03 s, water at 30 m/s, and the
  run diverged). Where the density is uniform over the stencil, rho* = rho_f and the
  terms are the advective form's, bit for bit. rho* is the convex combination
  ``(1 - sum_in nu_k) rho_f + sum_in nu_k rho_k`` (nu_k = |F_k| dt / V over the inflow
  faces), bounded by the densities of the stencil while the outflow Courant number of
  every CV, ``dt sum_out |F_k| / V``, is at most 1 (:func:`explicit_time_step`, the
  positivity of the donor-cell part; interFoam's Courant number for a divergence-free
  flow). rho* is used for this step only (the next step's face densities are the VOF's);
* viscosity: the full stress ``div[mu (grad u + grad u^T)]`` with mu at cell centres
  (normal stresses) and corners (shear), the same stencil as the implicit matrix,
  explicit. Forward Euler on it is stable when ``dt <= rho_f / d_f`` on every face,
  ``d_f`` the diagonal of the viscous operator (Gershgorin: its eigenvalues are below
  ``2 d_f / rho_f``); :func:`explicit_time_step` keeps dt within half of that, the
  outflow Courant number within ``time.cfl`` (<= 1), and the two rates together within
  forward Euler's positivity, ``dt (sum_out |F_k| / V + d_f / rho_f) <= 1``; the time
  loop respects it. It takes rho_f for rho*, which differs from it only across an interface (there
  rho* >= (1 - sum_in nu_k) rho_f, and the CFL step is far below this bound). For water and air on the grids of the landslide cases the bound is far above
  the CFL step (dam break 160 x 80: 1.8e-2 s, set by the air, against ~2e-4 s); it
  matters for viscous single-fluid cases (DFG 2D-1 at D/dx = 20: 2.1e-3 s, below its
  CFL step 5.5e-3 s, so 1441 steps to t = 3 s where the implicit scheme takes 15);
* Brinkman term of fixed obstacles ``lambda u``: implicit, diagonal (Angot, Bruneau &
  Fabrie 1999), which puts ``rho* + lambda dt`` in the pressure equation as well, so
  that the correction keeps the obstacle at rest;
* pressure: :class:`~blockwave.flow.multigrid.PoissonMultigrid`, stopped when the new
  velocity's ``max|div u| dt <= tolerance`` (the residual r of the Poisson equation
  gives ``div u^{n+1} = -dt r``), the criterion of the augmented Lagrangian;
* boundaries: the prescribed normal velocities (walls, inflow) are kept on their faces
  (Neumann for phi); an OPEN side has p = phi = 0 on the boundary;
* still water: with ``p^n`` the discrete hydrostatic pressure, ``G p^n = rho_f g``
  face by face, and rho* = rho_f at rest, so u* = 0 and phi = 0 exactly.

The explicit terms are evaluated face by face (:func:`_face_terms`): each CV face's
transport velocity, upwind density, limited MUSCL value and viscous stress once, one
column of faces at a time into small work arrays (the x-faces of the u-CVs lie at the
cell centres, their y-faces at the corners, and the other way round for v; the corner
shear stress serves both), and each CV adds those of the two faces it lies behind and
subtracts those of the two it lies in front of. Dam break with obstacle, in runs stepped
alternately with the former predictor (every CV evaluated its four faces itself, each
face twice, its limiter behind branches): 88 x 88, 0.24 ms a step against 2.2 ms (5 % of
the step instead of 28 %); 512 x 256, 3.2 ms against 36 ms (12 against 136 ns a face).

Bodies (:func:`impose_rigid_motion`): the infinite-viscosity limit of the penalty
(Patankar 2001, CTR Annual Research Briefs 185; Sharma & Patankar 2005, J. Comput.
Phys. 205, 439): after the projection, the faces a body holds at least half of
(the mean of the two cells' fractions, as the face density) take the rigid motion
``U + omega e_z x r`` that conserves the linear and angular momentum of those faces,
the least-squares fit weighted by the face densities. This leaves a divergence in the
cells along each body's edge, which a second projection with the bodies' faces nearly
frozen removes (the VOF needs a solenoidal velocity to conserve the water volume:
without it a disc entering water lost 2.5e-3 of the water in 0.35 s).

Time split of the returned :class:`~blockwave.flow.lagrangian.ALResult`:
``t_assembly`` the predictor (explicit terms) and the Poisson right-hand side,
``t_factor`` the multigrid set-up (coupling restriction and the coarsest factor),
``t_iterations`` the preconditioned CG iterations and the correction.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from ..grid import BOTTOM, LEFT, OPEN, RIGHT, TOP, Boundary, Grid
from .boundary import (
    boundary_arrays,
    pad,
    padded_density,
    u_is_dirichlet,
    v_is_dirichlet,
)
from .convection import LIMITERS, face_correction, upwind
from .differential import divergence, pressure_gradient
from .lagrangian import ALResult
from .multigrid import PoissonMultigrid

VISCOUS_SAFETY = 0.5  # of the forward-Euler limit rho_f / d_f
RIGID_CONDUCTANCE = 1e-6  # of 1/rho on the bodies' rigid faces in the second projection


@dataclass
class ProjectionSettings:
    """Controls of the projection step."""

    tolerance: float = 1e-10  # on max|div u| * dt
    max_iterations: int = 100  # multigrid-preconditioned CG iterations
    limiter: str = "van-leer"  # or "mc", "upwind"

    def __post_init__(self):
        if self.limiter not in LIMITERS:
            raise ValueError(f"unknown limiter {self.limiter!r}; available: {sorted(LIMITERS)}")
        if not (self.tolerance > 0 and self.max_iterations >= 1):
            raise ValueError("tolerance must be > 0, max_iterations >= 1")


@lru_cache(maxsize=8)
def _multigrid(grid: Grid, kinds: tuple[int, ...]) -> PoissonMultigrid:
    return PoissonMultigrid(grid, kinds)


# ----------------------------------------------------------------------------- explicit terms


@njit(cache=True, inline="always")
def _density_flux(velocity, difference):
    """``velocity * difference``, exactly 0 where the two densities are equal, whatever the
    velocity (a uniform density stays uniform even when a velocity has overflowed)."""
    return velocity * difference if difference != 0.0 else 0.0


@njit(cache=True, inline="always")
def _face_terms(w, x0, x1, x2, x3, r1, r2, stress, limiter, time_per_length):
    """What one CV face gives the CV behind it (value x1, density r1) and the one in front
    (x2, r2), the carried velocity x0..x3 along the line through the face, ``w`` its
    transport velocity and ``stress`` its viscous stress: for each of the two CVs P,
    ``stress - m (x_f - x_P)`` and ``w (rho_f - rho_P)``, with ``rho_f`` the upwind density,
    ``m = w rho_f`` and ``x_f`` the upwind value plus the limited MUSCL correction times
    ``1 - nu``, nu = |w| dt / L the face's Courant number (``time_per_length`` = dt / L;
    module docstring). Returned as (momentum behind, momentum in front, density behind, density
    in front), the rows 0-3 of the work arrays; the CV behind adds its two, the one in
    front subtracts its two (:func:`_cv_star`)."""
    into_behind, into_front = min(w, 0.0), max(w, 0.0)
    rise = x2 - x1
    correction = 0.0
    if limiter != 0:
        courant = min(abs(w) * time_per_length, 1.0)
        correction = w * upwind(w, r1, r2) * (1.0 - courant) * face_correction(w, x0, x1, x2, x3, limiter)
    return (stress - (into_behind * r2 * rise + correction), stress - (correction - into_front * r1 * rise),
            _density_flux(into_behind, r2 - r1), _density_flux(into_front, r1 - r2))


@njit(cache=True)
def _corner_shear(U, V, mu_k, dx, dy):
    """The shear stress ``mu (du/dy + dv/dx)`` at the corners (padded velocities): the y-faces
    of the u-CVs and the x-faces of the v-CVs."""
    shear = np.empty(mu_k.shape)
    for i in range(mu_k.shape[0]):
        a = i + 2
        for j in range(mu_k.shape[1]):
            b = j + 2
            shear[i, j] = mu_k[i, j] * ((U[a, b] - U[a, b - 1]) / dy + (V[a, b] - V[a - 1, b]) / dx)
    return shear


@njit(cache=True, inline="always")
def _u_centre_faces(U, R, mu_c, i, dx, dt, limiter, terms):
    """:func:`_face_terms` of the x-faces of the u-CVs at the cell centres (i, j), between
    u(i, j) and u(i + 1, j), into ``terms[:, j]`` (padded U and R)."""
    a = i + 2
    for j in range(terms.shape[1]):
        b = j + 2
        stress = 2.0 * mu_c[i, j] * (U[a + 1, b] - U[a, b]) / dx
        terms[0, j], terms[1, j], terms[2, j], terms[3, j] = _face_terms(
            0.5 * (U[a, b] + U[a + 1, b]), U[a - 1, b], U[a, b], U[a + 1, b], U[a + 2, b], R[a, b], R[a + 1, b],
            stress, limiter, dt / dx)


@njit(cache=True, inline="always")
def _u_corner_faces(U, V, R, shear, i, dt_per_dy, limiter, terms):
    """:func:`_face_terms` of the y-faces of the u-CVs at the corners (i, j), between u(i, j - 1)
    and u(i, j), into ``terms[:, j]``."""
    a = i + 2
    for j in range(terms.shape[1]):
        b = j + 2
        terms[0, j], terms[1, j], terms[2, j], terms[3, j] = _face_terms(
            0.5 * (V[a - 1, b] + V[a, b]), U[a, b - 2], U[a, b - 1], U[a, b], U[a, b + 1], R[a, b - 1], R[a, b],
            shear[i, j], limiter, dt_per_dy)


@njit(cache=True, inline="always")
def _v_corner_faces(U, V, R, shear, i, dt_per_dx, limiter, terms):
    """:func:`_face_terms` of the x-faces of the v-CVs at the corners (i, j), between v(i - 1, j)
    and v(i, j), into ``terms[:, j]``."""
    a = i + 2
    for j in range(terms.shape[1]):
        b = j + 2
        terms[0, j], terms[1, j], terms[2, j], terms[3, j] = _face_terms(
            0.5 * (U[a, b - 1] + U[a, b]), V[a - 2, b], V[a - 1, b], V[a, b], V[a + 1, b], R[a - 1, b], R[a, b],
            shear[i, j], limiter, dt_per_dx)


@njit(cache=True, inline="always")
def _v_centre_faces(V, R, mu_c, i, dy, dt, limiter, terms):
    """:func:`_face_terms` of the y-faces of the v-CVs at the cell centres (i, j), between
    v(i, j) and v(i, j + 1), into ``terms[:, j + 1]`` (columns 0 and ny + 1, the boundary
    faces of the half CVs, carry nothing: zero normal gradient)."""
    a = i + 2
    for j in range(terms.shape[1] - 2):
        b = j + 2
        stress = 2.0 * mu_c[i, j] * (V[a, b + 1] - V[a, b]) / dy
        terms[0, j + 1], terms[1, j + 1], terms[2, j + 1], terms[3, j + 1] = _face_terms(
            0.5 * (V[a, b] + V[a, b + 1]), V[a, b - 1], V[a, b], V[a, b + 1], V[a, b + 2], R[a, b], R[a, b + 1],
            stress, limiter, dt / dy)


@njit(cache=True, inline="always")
def _cv_star(x, rho, west, east, ends, j, inv_lx, inv_ly, force, pressure_gradient, lam, dt):
    """(u*, rho*) of CV j of a column from the :func:`_face_terms` of its faces, ``west[:, j]``,
    ``east[:, j]``, ``ends[:, j]`` (south) and ``ends[:, j + 1]`` (north): rows 0 (momentum)
    and 2 (density) of the faces it lies behind (east, north) added, rows 1 and 3 of those it
    lies in front of (west, south) subtracted::

        rho* = rho - dt (1/V) sum_f F_f (rho_f - rho)
        (rho* + lam dt) u* = rho* u^n + dt (visc - (1/V) sum_f m_f (u_f - u^n) + f - G p)"""
    flux = inv_lx * (east[0, j] - west[1, j]) + inv_ly * (ends[0, j + 1] - ends[1, j])
    drho = inv_lx * (east[2, j] - west[3, j]) + inv_ly * (ends[2, j + 1] - ends[3, j])
    rho_star = rho - dt * drho
    return (rho_star * x + dt * (flux + (force - pressure_gradient))) / (rho_star + lam * dt), rho_star


@njit(cache=True, error_model="numpy")
def _u_star(U, V, R, p, shear, bc, dx, dy, mu_c, force_u, lam_u, dt, limiter, u, rho):
    """(u*, rho*) into ``(u, rho)`` column by column (:func:`_cv_star`), the terms of each CV
    face computed once: the x-faces (cell centres) of cell columns i - 1 and i, the y-faces
    (corners) of column i. On Dirichlet faces the prescribed normal velocity and rho_f^n;
    the boundary face of a half CV (OPEN) carries nothing (zero normal gradient), and
    p = 0 on it. The two columns of x-faces alternate in one buffer (swapping two arrays
    instead made the loop 2x slower)."""
    nx, ny, normal = bc[0], bc[1], bc[3]
    x_faces = np.zeros((2, 4, ny))
    corners = np.empty((4, ny + 1))
    for i in range(nx + 1):
        west, east = x_faces[(i + 1) % 2], x_faces[i % 2]
        if i < nx:
            _u_centre_faces(U, R, mu_c, i, dx, dt, limiter, east)
        else:
            east[:] = 0.0
        if u_is_dirichlet(i, bc):
            u[i, :] = normal[LEFT if i == 0 else RIGHT, :ny]
            rho[i, :] = R[i + 2, 2:ny + 2]
            continue
        _u_corner_faces(U, V, R, shear, i, dt / dy, limiter, corners)
        if 0 < i < nx:
            for j in range(ny):
                u[i, j], rho[i, j] = _cv_star(U[i + 2, j + 2], R[i + 2, j + 2], west, east, corners, j, 1.0 / dx,
                                              1.0 / dy, force_u[i, j], (p[i, j] - p[i - 1, j]) / dx, lam_u[i, j], dt)
        else:
            for j in range(ny):
                gradient = ((p[i, j] if i < nx else 0.0) - (p[i - 1, j] if i > 0 else 0.0)) / (0.5 * dx)
                u[i, j], rho[i, j] = _cv_star(U[i + 2, j + 2], R[i + 2, j + 2], west, east, corners, j, 2.0 / dx,
                                              1.0 / dy, force_u[i, j], gradient, lam_u[i, j], dt)


@njit(cache=True, error_model="numpy")
def _v_star(U, V, R, p, shear, bc, dx, dy, mu_c, force_v, lam_v, dt, limiter, v, rho):
    """(v*, rho*) into ``(v, rho)`` column by column (see :func:`_u_star`): the x-faces
    (corners) of columns i and i + 1, the y-faces (cell centres) of column i."""
    nx, ny, normal = bc[0], bc[1], bc[3]
    x_faces = np.empty((2, 4, ny + 1))
    centres = np.zeros((4, ny + 2))
    ends = ((0, BOTTOM, v_is_dirichlet(0, bc)), (ny, TOP, v_is_dirichlet(ny, bc)))
    _v_corner_faces(U, V, R, shear, 0, dt / dx, limiter, x_faces[0])
    for i in range(nx):
        west, east = x_faces[i % 2], x_faces[(i + 1) % 2]
        _v_corner_faces(U, V, R, shear, i + 1, dt / dx, limiter, east)
        _v_centre_faces(V, R, mu_c, i, dy, dt, limiter, centres)
        for j in range(1, ny):
            v[i, j], rho[i, j] = _cv_star(V[i + 2, j + 2], R[i + 2, j + 2], west, east, centres, j, 1.0 / dx,
                                          1.0 / dy, force_v[i, j], (p[i, j] - p[i, j - 1]) / dy, lam_v[i, j], dt)
        for j, side, dirichlet in ends:
            if dirichlet:
                v[i, j], rho[i, j] = normal[side, i], R[i + 2, j + 2]
            else:
                gradient = ((p[i, j] if j < ny else 0.0) - (p[i, j - 1] if j > 0 else 0.0)) / (0.5 * dy)
                v[i, j], rho[i, j] = _cv_star(V[i + 2, j + 2], R[i + 2, j + 2], west, east, centres, j, 1.0 / dx,
                                              2.0 / dy, force_v[i, j], gradient, lam_v[i, j], dt)


def predictor(grid: Grid, boundary: Boundary, u_n, v_n, p_n, rho_u, rho_v, mu_c, mu_corner, force_u, force_v,
              dt: float, limiter: str = "van-leer", penalty=None) -> tuple[np.ndarray, ...]:
    """The intermediate velocity and face density (u*, v*, rho_u*, rho_v*) of the module docstring."""
    bc = boundary_arrays(grid, boundary)
    U, V = np.empty((grid.nx + 5, grid.ny + 4)), np.empty((grid.nx + 4, grid.ny + 5))
    pad(grid.pack(u_n, v_n), bc, U, V)  # two ghost layers, U[i + 2, j + 2] = u(i, j)
    Ru, Rv = padded_density(_f64(rho_u), _f64(rho_v))
    shear = _corner_shear(U, V, _f64(mu_corner), grid.dx, grid.dy)
    lam_u, lam_v = _penalty_faces(grid, penalty)
    u, rho_u_star = np.empty((grid.nx + 1, grid.ny)), np.empty((grid.nx + 1, grid.ny))
    v, rho_v_star = np.empty((grid.nx, grid.ny + 1)), np.empty((grid.nx, grid.ny + 1))
    p, code, mu_c = _f64(p_n), LIMITERS[limiter], _f64(mu_c)
    _u_star(U, V, Ru, p, shear, bc, grid.dx, grid.dy, mu_c, _f64(force_u), lam_u, float(dt), code, u, rho_u_star)
    _v_star(U, V, Rv, p, shear, bc, grid.dx, grid.dy, mu_c, _f64(force_v), lam_v, float(dt), code, v, rho_v_star)
    return u, v, rho_u_star, rho_v_star


def _penalty_faces(grid: Grid, penalty) -> tuple[np.ndarray, np.ndarray]:
    """The Brinkman coefficients (lam_u, lam_v) of a packed ``penalty``, zeros without one."""
    if penalty is None:
        return np.zeros((grid.nx + 1, grid.ny)), np.zeros((grid.nx, grid.ny + 1))
    return tuple(np.ascontiguousarray(a) for a in grid.unpack(np.asarray(penalty, dtype=np.float64)))


# ----------------------------------------------------------------------------- the step


def projection_step(grid: Grid, boundary: Boundary, u_n, v_n, p_n, rho_u, rho_v, mu_c, mu_corner,
                    force_u, force_v, dt: float, settings: ProjectionSettings | None = None,
                    penalty=None) -> ALResult:
    """Advance (u, v, p) by one projection step of length dt (module docstring).

    Arguments as :func:`blockwave.flow.lagrangian.al_step`; ``iterations`` counts the
    multigrid-preconditioned CG iterations and ``converged`` says that the multigrid
    reached ``max|div u| dt <= settings.tolerance``.
    """
    settings = settings or ProjectionSettings()
    started = time.perf_counter()
    u_star, v_star, rho_u_star, rho_v_star = predictor(grid, boundary, u_n, v_n, p_n, rho_u, rho_v, mu_c, mu_corner,
                                                       force_u, force_v, dt, settings.limiter, penalty)
    beta_u, beta_v = _inverse_density(grid, rho_u_star, rho_v_star, penalty, dt)
    rhs = -divergence(grid, u_star, v_star) / dt
    t_assembly = time.perf_counter() - started

    started = time.perf_counter()
    solution = _multigrid(grid, tuple(int(k) for k in boundary.kinds)).solve(
        beta_u, beta_v, rhs, rtol=0.0, atol=settings.tolerance / dt**2, max_iterations=settings.max_iterations)
    gp_u, gp_v = pressure_gradient(grid, boundary, solution.phi)
    u = u_star - dt * beta_u * gp_u
    v = v_star - dt * beta_v * gp_v
    max_div = float(np.max(np.abs(divergence(grid, u, v))))
    t_solve = time.perf_counter() - started - solution.t_setup
    return ALResult(u, v, np.asarray(p_n, dtype=np.float64) + solution.phi, solution.iterations, max_div,
                    solution.converged, t_assembly, solution.t_setup, t_solve)


def _inverse_density(grid: Grid, rho_u, rho_v, penalty, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """beta = 1 / (rho* + lambda dt) on the faces (rho* of the predictor)."""
    if penalty is None:
        return 1.0 / _f64(rho_u), 1.0 / _f64(rho_v)
    lam_u, lam_v = grid.unpack(np.asarray(penalty, dtype=np.float64))
    return 1.0 / (_f64(rho_u) + lam_u * dt), 1.0 / (_f64(rho_v) + lam_v * dt)


# ----------------------------------------------------------------------------- time step


@njit(cache=True)
def _viscous_rate(rho_u, rho_v, mu_c, mu_k, dx, dy):
    """max over faces of d_f / rho_f, d_f the diagonal of the viscous operator (1/s)."""
    nx, ny = mu_c.shape
    worst = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            normal = (mu_c[i, j] if i < nx else 0.0) + (mu_c[i - 1, j] if i > 0 else 0.0)
            d = 2.0 * normal / (dx * dx) * (1.0 if 0 < i < nx else 2.0) + (mu_k[i, j] + mu_k[i, j + 1]) / (dy * dy)
            worst = max(worst, d / rho_u[i, j])
    for i in range(nx):
        for j in range(ny + 1):
            normal = (mu_c[i, j] if j < ny else 0.0) + (mu_c[i, j - 1] if j > 0 else 0.0)
            d = 2.0 * normal / (dy * dy) * (1.0 if 0 < j < ny else 2.0) + (mu_k[i, j] + mu_k[i + 1, j]) / (dx * dx)
            worst = max(worst, d / rho_v[i, j])
    return worst


@njit(cache=True)
def _convective_rate(u, v, dx, dy, open_sides):
    """max over the momentum CVs of their outflow rate ``sum_out |F_f| / V`` (1/s), bounded by
    that of the cells: a CV's transport velocities are means of two cells' face velocities,
    so its rate is at most the mean of the two cells' (convexity of max(., 0)); the half
    CVs on OPEN sides (``open_sides``: left, right, bottom, top) by their one inner face."""
    nx, ny = v.shape[0], u.shape[1]
    worst = 0.0
    for i in range(nx):
        for j in range(ny):
            across = (max(u[i + 1, j], 0.0) - min(u[i, j], 0.0)) / dx
            along = (max(v[i, j + 1], 0.0) - min(v[i, j], 0.0)) / dy
            worst = max(worst, across + along)
            if (open_sides[0] and i == 0) or (open_sides[1] and i == nx - 1):
                face, inner = (0, 1) if i == 0 else (nx, nx - 1)
                worst = max(worst, 2.0 * max(abs(u[face, j]), abs(u[inner, j])) / dx + along)
            if (open_sides[2] and j == 0) or (open_sides[3] and j == ny - 1):
                face, inner = (0, 1) if j == 0 else (ny, ny - 1)
                worst = max(worst, 2.0 * max(abs(v[i, face]), abs(v[i, inner])) / dy + across)
    return worst


def explicit_time_step(grid: Grid, boundary: Boundary, u, v, rho_u, rho_v, mu_c, mu_corner, cfl: float) -> float:
    """The largest dt the explicit predictor allows (module docstring): every momentum CV's
    outflow Courant number ``dt sum_out |F_f| / V <= cfl``, the viscous term within
    :data:`VISCOUS_SAFETY` of its forward-Euler limit, and both together within the
    positivity of forward Euler, ``dt (convective + viscous rate) <= 1``."""
    convective = _convective_rate(_f64(u), _f64(v), grid.dx, grid.dy, np.asarray(boundary.kinds) == OPEN)
    viscous = _viscous_rate(_f64(rho_u), _f64(rho_v), _f64(mu_c), _f64(mu_corner), grid.dx, grid.dy)
    bounds = [np.inf]
    if convective > 0.0:
        bounds.append(cfl / convective)
    if viscous > 0.0:
        bounds.append(VISCOUS_SAFETY / viscous)
    if convective + viscous > 0.0:
        bounds.append(1.0 / (convective + viscous))
    return min(bounds)


# ----------------------------------------------------------------------------- rigid bodies


@njit(cache=True)
def _face_fraction(values, a, b, axis, first_face, last_face):
    """A body's fraction of the face before window cell (a, b) along ``axis``: the mean
    of the two cells, the one cell on a domain face."""
    ni, nj = values.shape
    inside = 0 <= a < ni and 0 <= b < nj
    here = values[a, b] if inside else 0.0
    pa, pb = (a - 1, b) if axis == 0 else (a, b - 1)
    before = values[pa, pb] if 0 <= pa < ni and 0 <= pb < nj else 0.0
    if first_face:
        return here
    if last_face:
        return before
    return 0.5 * (here + before)


@njit(cache=True)
def _rigid_faces(values, i0, j0, nx, ny, free_ends):
    """Masks of the u and v faces of the window the body holds at least half of
    (Dirichlet domain faces excluded; ``free_ends`` = OPEN flags left, right, bottom, top)."""
    ni, nj = values.shape
    on_u = np.zeros((ni + 1, nj), dtype=np.bool_)
    on_v = np.zeros((ni, nj + 1), dtype=np.bool_)
    for a in range(ni + 1):
        i = i0 + a
        if (i == 0 and not free_ends[0]) or (i == nx and not free_ends[1]):
            continue
        for b in range(nj):
            on_u[a, b] = _face_fraction(values, a, b, 0, i == 0, i == nx) >= 0.5
    for a in range(ni):
        for b in range(nj + 1):
            j = j0 + b
            if (j == 0 and not free_ends[2]) or (j == ny and not free_ends[3]):
                continue
            on_v[a, b] = _face_fraction(values, a, b, 1, j == 0, j == ny) >= 0.5
    return on_u, on_v


@njit(cache=True)
def _rigid_fit(u, v, rho_u, rho_v, on_u, on_v, i0, j0, dx, dy, cx, cy):
    """(U_x, U_y, omega) conserving the momentum sum(rho u) and sum(rho r x u) of the faces."""
    m = np.zeros((3, 3))
    rhs = np.zeros(3)
    for a in range(on_u.shape[0]):
        for b in range(on_u.shape[1]):
            if on_u[a, b]:
                i, j = i0 + a, j0 + b
                w, ry = rho_u[i, j], (j + 0.5) * dy - cy
                m[0, 0] += w
                m[0, 2] -= w * ry
                m[2, 2] += w * ry * ry
                rhs[0] += w * u[i, j]
                rhs[2] -= w * ry * u[i, j]
    for a in range(on_v.shape[0]):
        for b in range(on_v.shape[1]):
            if on_v[a, b]:
                i, j = i0 + a, j0 + b
                w, rx = rho_v[i, j], (i + 0.5) * dx - cx
                m[1, 1] += w
                m[1, 2] += w * rx
                m[2, 2] += w * rx * rx
                rhs[1] += w * v[i, j]
                rhs[2] += w * rx * v[i, j]
    m[2, 0], m[2, 1] = m[0, 2], m[1, 2]
    return np.linalg.solve(m, rhs)


@njit(cache=True)
def _set_rigid(u, v, on_u, on_v, i0, j0, dx, dy, cx, cy, motion):
    ux, uy, omega = motion[0], motion[1], motion[2]
    for a in range(on_u.shape[0]):
        for b in range(on_u.shape[1]):
            if on_u[a, b]:
                u[i0 + a, j0 + b] = ux - omega * ((j0 + b + 0.5) * dy - cy)
    for a in range(on_v.shape[0]):
        for b in range(on_v.shape[1]):
            if on_v[a, b]:
                v[i0 + a, j0 + b] = uy + omega * ((i0 + a + 0.5) * dx - cx)


def impose_rigid_motion(grid: Grid, boundary: Boundary, step: ALResult, footprints, centres, rho_u, rho_v,
                        dt: float, settings: ProjectionSettings) -> ALResult:
    """The step's velocity with the bodies made rigid (module docstring): the faces each
    body holds at least half of take the rigid motion conserving their momentum, then a
    second projection, with the bodies' faces :data:`RIGID_CONDUCTANCE` times harder to
    move, removes the divergence this leaves in the cells around each body (so the VOF
    keeps the water volume) while the bodies stay rigid to that factor. Its pressure is
    a constraint's, large inside the bodies, and is not added to p."""
    started = time.perf_counter()
    u, v = step.u.copy(), step.v.copy()
    rigid_u, rigid_v = np.zeros(u.shape, dtype=bool), np.zeros(v.shape, dtype=bool)
    free_ends = np.asarray(boundary.kinds) == OPEN
    for k, footprint in enumerate(footprints):
        values = np.ascontiguousarray(footprint.values, dtype=np.float64)
        i0, j0 = footprint.i0, footprint.j0
        on_u, on_v = _rigid_faces(values, i0, j0, grid.nx, grid.ny, free_ends)
        if not (on_u.any() and on_v.any()):
            continue  # a body thinner than a cell
        cx, cy = centres[k]
        motion = _rigid_fit(u, v, _f64(rho_u), _f64(rho_v), on_u, on_v, i0, j0, grid.dx, grid.dy, cx, cy)
        _set_rigid(u, v, on_u, on_v, i0, j0, grid.dx, grid.dy, cx, cy, motion)
        rigid_u[i0:i0 + on_u.shape[0], j0:j0 + on_u.shape[1]] |= on_u
        rigid_v[i0:i0 + on_v.shape[0], j0:j0 + on_v.shape[1]] |= on_v
    beta_u = np.where(rigid_u, RIGID_CONDUCTANCE, 1.0) / _f64(rho_u)
    beta_v = np.where(rigid_v, RIGID_CONDUCTANCE, 1.0) / _f64(rho_v)
    solution = _multigrid(grid, tuple(int(k) for k in boundary.kinds)).solve(
        beta_u, beta_v, -divergence(grid, u, v) / dt, rtol=0.0, atol=settings.tolerance / dt**2,
        max_iterations=settings.max_iterations)
    gp_u, gp_v = pressure_gradient(grid, boundary, solution.phi)
    u -= dt * beta_u * gp_u
    v -= dt * beta_v * gp_v
    max_div = float(np.max(np.abs(divergence(grid, u, v))))
    return ALResult(u, v, step.p, step.iterations + solution.iterations, max_div,
                    step.converged and solution.converged, step.t_assembly, step.t_factor + solution.t_setup,
                    step.t_iterations + time.perf_counter() - started - solution.t_setup)


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)
