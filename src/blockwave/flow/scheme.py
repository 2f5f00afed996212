"""What the time loop asks of a flow scheme, and the schemes by the name a case gives them.

A flow scheme advances the velocity and pressure of a :class:`~blockwave.flow.state.FlowState`
by one step of the incompressible Navier-Stokes equations of the one-fluid model,

    rho (du/dt + u.grad u) = -grad p + div[mu (grad u + grad u^T)] + f - lambda u,    div u = 0,

with the materials of t^n (rho, mu on faces, cells and corners), the body force f on the faces
and the Brinkman coefficient lambda of fixed obstacles (:class:`~blockwave.flow.state.FaceForcing`).
It bounds the step it can take, and it says how the rigid bodies move inside it: as penalised
fluid whose viscosity :mod:`blockwave.bodies.penalty` raises (``penalises_bodies``), or by
:meth:`FlowScheme.hold_bodies_rigid` after the solve.

* ``"augmented-lagrangian"``: :class:`~blockwave.flow.lagrangian.AugmentedLagrangianScheme`,
  implicit Euler with Uzawa iterations on the augmented Lagrangian (the paper's scheme);
* ``"projection"``: :class:`~blockwave.flow.projection.ProjectionScheme`, an explicit
  predictor and a multigrid pressure projection.

A third scheme is a module of this package with a class of this interface, added to
:data:`SCHEMES` by its module and class names (and to the choices of the case's ``[solver]
scheme``). A scheme's module is imported when a case picks it: a projection run loads no
sparse solver.
"""

from __future__ import annotations

import importlib
from typing import Protocol, runtime_checkable

from ..grid import Boundary, Grid
from ..kernel_cache import load_kernels_lightly
from ..materials import Materials
from ..threads import use_threads
from .state import FaceForcing, FlowState, StepResult


@runtime_checkable
class FlowScheme(Protocol):
    """One flow scheme on one grid and boundary, with its settings."""

    name: str  # the case's ``[solver] scheme``
    penalises_bodies: bool  # the bodies are penalised fluid inside the step (else hold_bodies_rigid moves them)
    iteration_label: str  # what a message calls the scheme's pressure iteration

    @classmethod
    def from_solver(cls, solver, grid: Grid, boundary: Boundary) -> FlowScheme:
        """The scheme with the settings of a case's ``[solver]`` section."""

    @property
    def tolerance(self) -> float:
        """The stop of the pressure iteration on ``max|div u| dt``."""

    def time_step_bound(self, state: FlowState, materials: Materials, cfl: float) -> float:
        """The largest stable dt from this state (``math.inf``: none), at Courant number ``cfl``."""

    def step(self, state: FlowState, materials: Materials, forcing: FaceForcing, dt: float) -> StepResult:
        """(u, v, p) of ``state`` advanced by dt; the boundary values are those of t^n + dt."""

    def hold_bodies_rigid(self, result: StepResult, footprints, centres, materials: Materials, dt: float) -> StepResult:
        """``result`` with the bodies (their footprints and centres, (n, 2)) moving rigidly."""


SCHEMES = {  # the case's [solver] scheme -> (module of this package, class)
    "augmented-lagrangian": ("lagrangian", "AugmentedLagrangianScheme"),
    "projection": ("projection", "ProjectionScheme"),
}


def flow_scheme(solver, grid: Grid, boundary: Boundary) -> FlowScheme:
    """The scheme of a case's ``[solver]`` section (``case.solver``: scheme, tolerance,
    max_iterations, multigrid_iterations, augmentation, limiter, linear) on this grid and boundary,
    its parallel kernels set to run on ``solver.threads`` threads (:mod:`blockwave.threads`) and
    loaded from Numba's cache without its compiler's registries (:mod:`blockwave.kernel_cache`)."""
    try:
        module, name = SCHEMES[solver.scheme]
    except KeyError:
        raise ValueError(f"unknown flow scheme {solver.scheme!r}; available: {sorted(SCHEMES)}") from None
    scheme = getattr(importlib.import_module(f"{__package__}.{module}"), name)
    load_kernels_lightly()
    use_threads(solver.threads)
    return scheme.from_solver(solver, grid, boundary)
