"""The rasterised solids at one instant (:class:`SolidField`): the three-material sums of the
moving bodies, the fraction of the fixed obstacles, and which body owns each cell.

:func:`solid_properties` sums the bodies' exact fractions ``φ_k`` (:mod:`.rasterise`),
weighted by their densities and (penalty) viscosities,

    Cs = Σ φ_k,      Σ φ_k ρ_k,      Σ φ_k μ_k,

so that :mod:`blockwave.materials` mixes ``ρ = C ρ_w + Σ φ_k ρ_k + (1 − C − Cs) ρ_a`` (and
the same for μ). Where bodies overlap (``Σ φ_k > 1``) the three sums are scaled by
``1 / Σ φ_k``: ``Cs`` is capped at 1 as in :func:`~blockwave.bodies.rasterise.rasterise`
and the solid density there is the fraction-weighted mean of the bodies'. The fraction
``χ`` of fixed obstacles is the same sum without weights (:func:`obstacle_fraction`).

A cell's owner (:func:`owners`) is the body holding the largest fraction of it: the body a
rigid cell moves with, which the materials keep apart from other bodies' rigid cells.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from ..grid import Grid
from ..materials import HELD_FRACTION
from .footprint import Footprint
from .rigid import per_body

__all__ = ["SolidField", "solid_properties", "obstacle_fraction", "obstacle_mask", "owners"]


@dataclass
class SolidField:
    """What the materials and the flow need from the bodies at one instant."""

    fraction: np.ndarray  # (nx, ny) Cs of moving bodies and obstacles together, ≤ 1
    bodies: np.ndarray  # (nx, ny) Σ φ of moving bodies, ≤ 1
    rho_sum: np.ndarray  # (nx, ny) Σ φ ρ over moving bodies
    mu_sum: np.ndarray  # (nx, ny) Σ φ μ over moving bodies
    obstacle: np.ndarray  # (nx, ny) obstacle fraction χ
    ident: np.ndarray  # (nx, ny) int32: body ids 1..n, obstacle ids n+1..n+m, 0 elsewhere
    footprints: list[Footprint]  # moving bodies only, id k+1 at index k
    owner: np.ndarray | None = None  # (nx, ny) int32: id of the body with most of the cell, 0 none
    held: np.ndarray | None = None  # (n,) bool: body k + 1 held in place (motion = "held"), None: none
    lower: np.ndarray | None = None  # (nx, ny) Σ φ of moving bodies in each cell's lower half, None: as ``bodies``

    @cached_property
    def room(self) -> np.ndarray:
        """(nx, ny) ``1 − fraction``: the room the solids leave for water."""
        return 1.0 - self.fraction


@njit(cache=True)
def _accumulate(total, rho, mu, values, i0, j0, density, viscosity):
    """Add one body's φ, φ ρ and φ μ (``values`` from cell (i0, j0)) to the three sums."""
    ni, nj = values.shape
    for a in range(ni):
        for b in range(nj):
            w = values[a, b]
            total[i0 + a, j0 + b] += w
            rho[i0 + a, j0 + b] += w * density
            mu[i0 + a, j0 + b] += w * viscosity


@njit(cache=True)
def _normalise_overlap(total, rho, mu):
    """Scale the three sums by 1 / Σ φ where the bodies overlap (Σ φ > 1)."""
    nx, ny = total.shape
    for i in range(nx):
        for j in range(ny):
            if total[i, j] > 1.0:
                scale = 1.0 / total[i, j]
                total[i, j] = 1.0
                rho[i, j] *= scale
                mu[i, j] *= scale


def solid_properties(
    grid: Grid, footprints: Sequence[Footprint], densities, viscosities
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell arrays (nx, ny): ``Cs = Σ φ_k``, ``Σ φ_k ρ_k`` and ``Σ φ_k μ_k`` (scaled by
    ``1 / Σ φ_k`` where bodies overlap, so that ``Cs <= 1``)."""
    n = len(footprints)
    rho_k = per_body(densities, n)
    mu_k = per_body(viscosities, n)
    cs = np.zeros((grid.nx, grid.ny))
    rho = np.zeros((grid.nx, grid.ny))
    mu = np.zeros((grid.nx, grid.ny))
    for k, fp in enumerate(footprints):
        _accumulate(cs, rho, mu, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0, rho_k[k], mu_k[k])
    _normalise_overlap(cs, rho, mu)
    return cs, rho, mu


def obstacle_fraction(grid: Grid, footprints: Sequence[Footprint]) -> np.ndarray:
    """Solid fraction χ (nx, ny) of fixed obstacles, summed and capped at 1."""
    chi, _, _ = solid_properties(grid, footprints, 0.0, 0.0)
    return chi


def obstacle_mask(grid: Grid, footprints: Sequence[Footprint], threshold: float = HELD_FRACTION) -> np.ndarray:
    """Boolean (nx, ny): cells at least ``threshold`` solid (by default the cells the
    obstacles hold, as the "fraction" identification rule of :mod:`blockwave.bodies.rasterise`)."""
    return obstacle_fraction(grid, footprints) >= threshold


def owners(shape: tuple[int, int], footprints: Sequence[Footprint]) -> np.ndarray:
    """The id (k + 1) of the body holding the largest fraction of each cell, 0 where none
    does (module docstring)."""
    owner = np.zeros(shape, dtype=np.int32)
    best = np.zeros(shape)
    for k, fp in enumerate(footprints):
        _claim_larger(owner, best, np.ascontiguousarray(fp.values, dtype=np.float64), fp.i0, fp.j0, k + 1)
    return owner


@njit(cache=True)
def _claim_larger(owner, best, values, i0, j0, body_id):
    """Give ``body_id`` the cells of its window (``values`` from cell (i0, j0)) where it
    holds more than the largest fraction so far (``best``, updated)."""
    for a in range(values.shape[0]):
        for b in range(values.shape[1]):
            if values[a, b] > best[i0 + a, j0 + b]:
                owner[i0 + a, j0 + b] = body_id
                best[i0 + a, j0 + b] = values[a, b]
