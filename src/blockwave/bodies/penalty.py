"""The penalty viscosity of moving bodies, raised until each body moves rigidly.

A body is a fluid of very high viscosity (paper §2.1.4, eq. 8): making ``μ_s`` large forces
the strain rate ``S = (∇u + ∇uᵀ)/2`` to vanish inside it, so the one-fluid Navier-Stokes
solve moves it rigidly and couples it to the fluid implicitly (Ritz & Caltagirone 1999,
Int. J. Numer. Meth. Fluids 30, 1067; Caltagirone & Vincent 2001, C. R. Acad. Sci. Paris
IIb 329, 607).

Controller (:class:`PenaltyViscosity`), the paper's criterion after Ducassou et al.: raise
``μ_s`` until the deformation over the body, relative to its rigid motion
(:func:`~blockwave.bodies.deformation.deformation`), is below a tolerance. After each step
``update(k, D_rel)`` multiplies ``μ_k`` by ``factor`` when ``D_rel > tolerance``, capped at
``mu_max``.

* Start (:func:`start_viscosity`): ``max(1e3 μ_ref, ρ_s R² / dt)``. Stress continuity at
  the body's surface makes the strain inside about ``μ_ref / μ_s`` of the fluid's there, so
  1e3 matches the default tolerance 1e-3 when the fluid strain is of the rigid rate; and
  ``μ_s ≥ ρ_s R² / dt`` makes the body's viscous relaxation time ``ρ_s R² / μ_s`` at most
  one step, so the implicit viscous solve damps any deformation within the step it appears.
* Cap ``mu_max = 1e10 μ_ref``: the coupled matrix's condition number grows like
  ``μ_s / μ_ref`` (times the grid factor ~ N); beyond ~1e10 a double-precision solve
  (eps 1e-16) keeps too few digits of the fluid velocities next to the body.
* ``μ_k`` never decreases within a run: deformation accumulates (a body does not
  "un-deform" when μ falls again), lowering and raising it would make the rigidity
  oscillate with the flow, and a constant matrix coefficient lets the flow solver reuse
  its factorisation / preconditioner between steps.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .rigid import per_body

__all__ = [
    "DEFORMATION_TOLERANCE",
    "START_RATIO",
    "MAX_RATIO",
    "RAISE_FACTOR",
    "start_viscosity",
    "DeformationRecord",
    "PenaltyViscosity",
]

log = logging.getLogger(__name__)

DEFORMATION_TOLERANCE = 1e-3  # of the relative deformation D_rel
START_RATIO = 1e3  # starting viscosity over the fluid's (module docstring)
MAX_RATIO = 1e10  # largest viscosity over the fluid's
RAISE_FACTOR = 10.0  # of the viscosity of a body deforming beyond the tolerance


def start_viscosity(mu_ref: float, density, radius, dt: float, ratio: float = START_RATIO) -> np.ndarray:
    """Starting penalty viscosities ``max(ratio μ_ref, ρ_s R² / dt)`` per body (module
    docstring)."""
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

    ``mu_start``: scalar or (n,) starting viscosities (default ``START_RATIO mu_ref``; see
    :func:`start_viscosity` for the time-scale start). ``mu_max`` defaults to
    ``MAX_RATIO mu_ref``. ``viscosity`` holds the current values; ``log`` every update.
    """

    mu_ref: float
    n_bodies: int = 1
    tolerance: float = DEFORMATION_TOLERANCE
    factor: float = RAISE_FACTOR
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
            self.mu_max = MAX_RATIO * self.mu_ref
        start = START_RATIO * self.mu_ref if self.mu_start is None else self.mu_start
        self.viscosity = np.minimum(per_body(start, self.n_bodies).copy(), self.mu_max)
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
                log.warning(
                    "body %d: deformation %.3g above tolerance %.3g at mu_max %.3g",
                    k + 1,
                    d,
                    self.tolerance,
                    self.mu_max,
                )
        self.steps[k] += 1
        self.log.append(DeformationRecord(int(self.steps[k]), k + 1, d, before, float(self.viscosity[k])))
        log.debug("body %d: relative deformation %.3g, mu_s %.3g -> %.3g", k + 1, d, before, self.viscosity[k])
        return self.viscosity

    def update_all(self, relative_deformation) -> np.ndarray:
        """:meth:`update` for every body, deformations (n,)."""
        d = per_body(relative_deformation, self.n_bodies)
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
