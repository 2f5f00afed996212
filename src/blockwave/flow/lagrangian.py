"""One time step of the augmented-Lagrangian (Uzawa) Navier-Stokes solver.

Scheme of the paper, eq. (4) (implicit Euler, convection linearised about u^n; the paper
prints wrong signs on grad p and on the stress divergence, the equations below are the
physics): within a step, for k = 0, 1, ...::

    A u^{k+1} = rho_f u^n/dt - G p^k + f + DC
    p^{k+1}   = p^k - r div u^{k+1}

with ``A = rho_f/dt + rho_f (u^n.grad) - div[mu (grad + grad^T)] - grad(r div)`` from
:mod:`blockwave.flow.momentum_matrix` (upwind convection, implicit), ``f`` the body force per
volume on the faces and ``DC`` the deferred correction of the convective flux, the limited
second-order (TVD) flux less the upwind one (:mod:`blockwave.flow.convection`). A is built and
factorised once per step (:mod:`blockwave.flow.linsolve`); each iteration is one solve. The
iteration is the Uzawa algorithm for the saddle point of the augmented Lagrangian (Fortin &
Glowinski 1983, *Augmented Lagrangian Methods*, North-Holland); it stops when
``max|div u| dt <= tolerance`` (the volume change of a cell per step, relative to the cell)
or after ``max_iterations``. Anderson mixing of the iterates (:mod:`blockwave.flow.anderson`,
``acceleration`` iterates kept, 0: none) takes about a third fewer iterations to the same
stop (docs/measurements.md).

``[solver] correction`` says which velocity the correction is taken from:

* ``"lagged"`` (the default): ``DC = DC(u^n)``, once a step, the explicit deferred correction
  (Khosla & Rubin 1974, Comput. Fluids 2, 207): the limited part of the convection is lagged
  by one step, an O(dt) change, as implicit Euler's own error, and none at a steady state.
  Each iteration is then Uzawa alone, contracting a divergence mode by
  ``1/(1 + K (h k)^2)``; on the dam break it takes half the iterations of the iterated form.
* ``"iterated"``: ``DC = DC(u^k)``, the latest iterate (u^0 = u^n), which converges to the
  implicit limited scheme; the correction makes the iteration a fixed point in (u, p) that
  contracts by only 0.3-0.65 per iteration at Courant number 0.9.

Adaptive augmentation (Vincent, Caltagirone, Lubin & Randrianarivelo 2004, Comput.
Fluids 33, 1273): one Uzawa iteration divides a divergence mode by ``1 + r s``,
where s is the matching eigenvalue of the Schur complement ``D A0^{-1} D^T``
(A0 = A without grad-div); at the grid scale ``s ~ 1/(rho dx dy/dt + mu)``.
Choosing per cell::

    r = K (rho_c dx dy / dt + mu_c + lambda_c dx dy),      r_p = r

(lambda_c the Brinkman coefficient of fixed solids, a diagonal term like rho/dt)
makes the grad-div block K times the rest of A at the grid scale in water, air,
penalised and Brinkman solid alike, whatever the density or viscosity jump. A divergence
mode of wavenumber k then contracts by about ``1/(1 + K (h k)^2)`` per iteration when
density dominates (by ``1/(1 + K)`` when viscosity does), so the slowest, domain-scale
modes set the count and it grows like (N^2/K) on refinement. Larger K costs round-off
and, where the correction is iterated along with Uzawa, fewer correction sweeps per step;
K = 1e4 is the default (iteration counts against K:
docs/measurements.md). The pressure update uses ``r_p = r``, inside the range
0 < r_p < 2 r in which Uzawa on the augmented Lagrangian converges for uniform r (Fortin &
Glowinski).

Per step: the matrix (:class:`~blockwave.flow.momentum_matrix.MomentumOperator`), the face
fluxes of the deferred correction (:class:`~blockwave.flow.convection.ConvectionCorrection`),
the lagged correction, and the factorisation; per iteration: one solve, the correction of the
iterate where it is iterated, ``G p``, ``D u``, the pressure update, written into buffers kept
for the step, and the mixing.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit

from ..constants import (
    ANDERSON_DEPTH,
    AUGMENTATION,
    CORRECTION,
    DIVERGENCE_TOLERANCE,
    LIMITER,
    LINEAR_BACKEND,
    UZAWA_ITERATIONS,
)
from ..grid import Boundary, Grid
from ..materials import Materials, rigid_faces
from .anderson import AndersonMixing
from .boundary import boundary_arrays
from .convection import LIMITERS, ConvectionCorrection
from .differential import divergence, packed_gradient
from .linsolve import LinearSolver, linear_solver, require_finite
from .momentum_matrix import MomentumOperator
from .state import FaceForcing, FlowState, StepResult

CORRECTIONS = ("lagged", "iterated")  # the deferred correction from u^n, or from each iterate (module docstring)


@dataclass
class ALSettings:
    """Controls of the augmented-Lagrangian step."""

    tolerance: float = DIVERGENCE_TOLERANCE  # on max|div u| * dt
    max_iterations: int = UZAWA_ITERATIONS
    augmentation: float = AUGMENTATION  # K in r = K (rho dx dy / dt + mu)
    acceleration: int = ANDERSON_DEPTH  # iterates kept by the Anderson mixing (flow/anderson.py); 0: plain Uzawa
    backend: str = LINEAR_BACKEND  # see flow/linsolve.py
    limiter: str = LIMITER  # or "mc", "upwind" (no deferred correction)
    correction: str = CORRECTION  # the deferred correction from u^n ("lagged") or from each iterate ("iterated")
    solver: LinearSolver = field(init=False, repr=False, compare=False)  # kept across the steps of a run

    def __post_init__(self):
        self.solver = linear_solver(self.backend)
        if self.limiter not in LIMITERS:
            raise ValueError(f"unknown limiter {self.limiter!r}; available: {sorted(LIMITERS)}")
        if self.correction not in CORRECTIONS:
            raise ValueError(f"unknown correction {self.correction!r}; available: {sorted(CORRECTIONS)}")
        if not (self.tolerance > 0 and self.max_iterations >= 1 and self.augmentation > 0 and self.acceleration >= 0):
            raise ValueError("tolerance and augmentation must be > 0, max_iterations >= 1, acceleration >= 0")


@lru_cache(maxsize=1)
def _default_settings() -> ALSettings:
    """One default ALSettings for the calls that pass none: its linear solver (PARDISO keeps
    its analysis between steps) is built once, not per step (0.2 s each)."""
    return ALSettings()


@lru_cache(maxsize=8)
def _momentum_operator(grid: Grid, kinds: tuple[int, ...]) -> MomentumOperator:
    return MomentumOperator(grid, Boundary(np.array(kinds, dtype=np.int64)))


def augmentation_parameter(grid: Grid, rho_u, rho_v, mu_c, dt: float, factor: float, penalty=None) -> np.ndarray:
    """Per-cell ``r = K (rho_c dx dy/dt + mu_c + lambda_c dx dy)``; rho_c and lambda_c are
    the means of the 4 face densities and Brinkman coefficients (``penalty``, packed)."""
    rho_c = _face_mean(rho_u, rho_v)
    local = rho_c * grid.dx * grid.dy / dt + mu_c
    if penalty is not None:
        local = local + _face_mean(*grid.unpack(penalty)) * grid.dx * grid.dy
    return factor * local


def _face_mean(on_u, on_v) -> np.ndarray:
    return 0.25 * (on_u[:-1, :] + on_u[1:, :] + on_v[:, :-1] + on_v[:, 1:])


@njit(cache=True)
def _uzawa_update(div, r, p):
    """``p -= r div`` in place; returns ``max|div|`` (NaN if a divergence is NaN, as ``np.max``)."""
    largest = 0.0
    for i in range(p.shape[0]):
        for j in range(p.shape[1]):
            p[i, j] -= r[i, j] * div[i, j]
            largest = np.maximum(largest, abs(div[i, j]))
    return largest


def al_step(
    grid: Grid,
    boundary: Boundary,
    state: FlowState,
    materials: Materials,
    forcing: FaceForcing,
    dt: float,
    settings: ALSettings | None = None,
) -> StepResult:
    """Advance (u, v, p) of ``state`` by one implicit step of length dt (see module docstring).

    ``materials``: rho_u, rho_v, mu_c and mu_corner of t^n; ``forcing``: the body force on
    the faces and the Brinkman coefficients λ ≥ 0 of fixed solids, adding λ u to the
    momentum balance (implicitly) so that u → 0 inside them. Boundary values are those at
    t^{n+1}.
    """
    settings = settings or _default_settings()
    u_n, v_n, p_n = state.u, state.v, state.p
    rho_u, rho_v, mu_c, mu_corner = materials.rho_u, materials.rho_v, materials.mu_c, materials.mu_corner
    force_u, force_v, penalty = forcing.force_u, forcing.force_v, forcing.penalty
    start = time.perf_counter()
    operator = _momentum_operator(grid, tuple(int(k) for k in boundary.kinds))
    r = augmentation_parameter(grid, rho_u, rho_v, mu_c, dt, settings.augmentation, penalty)
    carried = grid.pack(*rigid_faces(materials.moving)) if materials.moving.any() else None
    matrix, boundary_rhs = operator.assemble(boundary, u_n, v_n, rho_u, rho_v, mu_c, mu_corner, r, dt, penalty, carried)
    x_n = grid.pack(u_n, v_n)
    rho = grid.pack(rho_u, rho_v)
    fixed_rhs = boundary_rhs + np.where(operator.dirichlet, 0.0, rho * x_n / dt + grid.pack(force_u, force_v))
    correction = ConvectionCorrection(grid, boundary, x_n, rho_u, rho_v, settings.limiter, carried)
    bc = boundary_arrays(grid, boundary)
    t_assembly = time.perf_counter() - start

    start = time.perf_counter()
    require_finite(matrix.data, "momentum matrix")
    lu = settings.solver.factorize(matrix)
    t_factor = time.perf_counter() - start

    start = time.perf_counter()
    n_x = x_n.size
    lagged = correction(x_n, np.empty(n_x)) if settings.correction == "lagged" else None  # DC(u^n)
    iterate = np.concatenate((x_n, np.ravel(p_n).astype(np.float64)))  # (velocity, pressure) in one vector
    image = np.empty_like(iterate)  # its image by one iteration
    rhs, forcing, div = np.empty(n_x), np.empty(n_x), np.empty(p_n.shape)  # reused by every iteration
    mixing = AndersonMixing(settings.acceleration, iterate.size, n_x) if settings.acceleration else None
    converged, iterations = False, 0
    while not converged and iterations < settings.max_iterations:
        iterations += 1
        if iterations > 1:  # the next iterate from the last one and its image
            iterate, image = (mixing.next(iterate, image, out=iterate), image) if mixing else (image, iterate)
        x, p = iterate[:n_x], iterate[n_x:].reshape(p_n.shape)
        x_next, p_next = image[:n_x], image[n_x:].reshape(p_n.shape)
        forcing = np.subtract(fixed_rhs, packed_gradient(grid, bc, p, forcing), out=forcing)
        if lagged is None:
            rhs = correction(x, rhs)
            rhs += forcing
        else:
            np.add(lagged, forcing, out=rhs)
        require_finite(rhs, "momentum right-hand side")
        x_next[:] = lu.solve(rhs, x)
        p_next[:] = p
        max_div = _uzawa_update(divergence(grid, *grid.unpack(x_next), div), r, p_next)
        converged = max_div * dt <= settings.tolerance
    u, v = grid.unpack(x_next)
    t_iterations = time.perf_counter() - start
    result = (u.copy(), v.copy(), p_next.copy(), iterations, max_div, converged)
    return StepResult(*result, t_assembly, t_factor, t_iterations)


class AugmentedLagrangianScheme:
    """The implicit scheme of the paper as a :class:`~blockwave.flow.scheme.FlowScheme`.

    Implicit Euler has no stability limit on dt; the bodies are penalised fluid inside the
    step, their viscosity raised by :mod:`blockwave.bodies.penalty`.
    """

    name = "augmented-lagrangian"
    penalises_bodies = True
    iteration_label = "augmented Lagrangian"

    def __init__(self, grid: Grid, boundary: Boundary, settings: ALSettings):
        self.grid, self.boundary, self.settings = grid, boundary, settings

    @classmethod
    def from_solver(cls, solver, grid: Grid, boundary: Boundary) -> AugmentedLagrangianScheme:
        """The scheme of a case's ``[solver]`` section (``case.solver``)."""
        return cls(
            grid,
            boundary,
            ALSettings(
                tolerance=solver.tolerance,
                max_iterations=solver.max_iterations,
                augmentation=solver.augmentation,
                acceleration=solver.acceleration,
                limiter=solver.limiter,
                correction=solver.correction,
                backend=solver.linear,
            ),
        )

    @property
    def tolerance(self) -> float:
        return self.settings.tolerance

    def time_step_bound(self, state: FlowState, materials: Materials, cfl: float) -> float:
        return math.inf

    def step(self, state: FlowState, materials: Materials, forcing: FaceForcing, dt: float) -> StepResult:
        return al_step(self.grid, self.boundary, state, materials, forcing, dt, self.settings)

    def hold_bodies_rigid(self, result: StepResult, footprints, centres, materials: Materials, dt: float) -> StepResult:
        return result
