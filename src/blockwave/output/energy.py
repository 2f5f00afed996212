"""Energy budget of a landslide run: the slide's energy, the waves' energy, the transfer ratio.

Per step (``series.csv``, J per metre of span, 2D):

* ``slide_kinetic``   ``E_sk = Σ_k ½ m_k |U_k|² + ½ I_k ω_k²`` over the moving bodies
  (mass and inertia per unit depth, :class:`~blockwave.bodies.rigid.RigidBodies`);
* ``slide_potential`` ``E_sp = −Σ_k m_k g·(X_k − X_k⁰)``: the bodies' gravitational
  energy relative to their initial centres (``m g (y − y⁰)`` for g along −y);
* ``wave_kinetic``    ``E_wk = ½ ρ_w Σ_cells C |u_c|² dx dy``: the water's kinetic
  energy, C the water fraction and ``u_c`` the face velocities averaged to the cell
  centre (as ``kinetic_energy`` of ``series.csv``, but water only: no air, no solid, since
  C = 0 in a body's cells);
* ``wave_potential``  ``E_wp = ½ ρ_w g Σ_i η_i² dx`` with ``η_i`` the free-surface
  elevation above the still-water level ``h₀`` in cell column i.

Which potential energy, and why. The potential energy of the water above still water is
``∫ ρ_w g (y − h₀) (C − C_still) dA`` (troughs count positively: missing water below
``h₀``); for a single-valued surface it is exactly ``½ ρ_w g ∫ η² dx`` (integrate
``y − h₀`` from ``h₀`` to ``h₀ + η`` in each column). The column form is the one computed:
it needs only each column's water volume, which the VOF keeps exactly, while the area form
with the cell-average C at the cell centre makes an O(dy²) error per surface cell
(docs/measurements.md). Splashes and overturning crests count as if stacked on their
column. ``η_i = Σ_j (C_ij − C_still,ij) dy`` with ``C_still,ij = (1 − Cs_ij) b_j``: the room
the solids (bodies and obstacles, ``Cs`` at that step) leave in the part ``b_j`` of row j
below ``h₀``. So a body under water is not counted as a trough, water it pushes up is
counted, and ``η`` is the surface elevation minus ``h₀`` wherever the column is water up
to the surface. The still-water level is the level at which the initial water would rest
around the initial solids: ``Σ_j b_j(h₀) Σ_i (1 − Cs⁰_ij) dx dy = V⁰`` (solved exactly: the
left side is piecewise linear in ``h₀``); for a flat initial surface it is that surface.
A slide that stays in the water raises the mean level by its submerged volume over the
tank length; that rise enters ``η`` (``½ ρ_w g Δh² L``, small for a long tank).

Energy-transfer ratio (``summary.json``). ``E_w = E_wk + E_wp``; its maximum over the run
``E_w,max`` against the slide's kinetic energy at impact,

    ratio = E_w,max / E_s,impact,   E_s,impact = Σ_k E_sk,k(t_k),

``t_k`` the first step at which body k's lowest point is at or below ``h₀`` (it reaches the
still-water surface). This is the definition of the laboratory studies of landslide
tsunamis: McFall & Fritz (2016), Proc. R. Soc. A 472: 20160052 ("between 1 % and 24 % of
the landslide kinetic energy is transferred into the wave train", the landslide's kinetic
energy at impact against the wave train's energy). Bodies that never reach the water
do not count. ``E_w`` here holds all the water, the flow around a slide still moving under
water included, and gravity keeps working on a slide after its impact, so this ratio can
exceed 1 (docs/measurements.md): an upper bound of the laboratory one, which is measured on
the waves that left the slide, from gauges away from it. That measure is ``summary.json``'s
``waves``: the wave-train energy that passed each gauge and its share of the same
``E_s,impact`` (:mod:`.wave_metrics`, computed by the recorder).
Also reported: ``E_w,max`` over the slide's largest potential-energy drop during the run
(``slide_potential_released``), the efficiency against the released potential energy that
numerical studies of the whole generation process also quote.
Gravity is taken along −y (``g = −g_y``) for the waves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..bodies.shapes import Disc
from ..grid import Grid

ENERGY_COLUMNS = ["slide_kinetic", "slide_potential", "wave_kinetic", "wave_potential"]


def rows_below(grid: Grid, level: float) -> np.ndarray:
    """Fraction of each row of cells below ``level``, shape (ny,)."""
    return np.clip((level - grid.yf[:-1]) / grid.dy, 0.0, 1.0)


def still_water_level(grid: Grid, water: np.ndarray, solid_fraction: np.ndarray) -> float:
    """The level ``h₀`` at which the water volume Σ C dA fills the room the solids leave
    below it (module docstring); 0.0 without water."""
    volume_in_rows = float(water.sum())  # in cells
    if volume_in_rows <= 0.0:
        return 0.0
    room = (1.0 - solid_fraction).sum(axis=0)  # per row, in cells
    filled = np.cumsum(room)
    row = int(np.searchsorted(filled, volume_in_rows * (1.0 - 1e-15)))
    row = min(row, grid.ny - 1)
    before = filled[row - 1] if row > 0 else 0.0
    return float(grid.yf[row] + grid.dy * (volume_in_rows - before) / room[row])


@njit(cache=True)
def _column_excess(water, solid_fraction, below):
    """``Σ_j (C_ij − (1 − Cs_ij) b_j)`` of each column i, in cells (``below``: b_j)."""
    nx, ny = water.shape
    out = np.empty(nx)
    for i in range(nx):
        total = 0.0
        for j in range(ny):
            total += water[i, j] - (1.0 - solid_fraction[i, j]) * below[j]
        out[i] = total
    return out


@njit(cache=True)
def weighted_speed_squared(weight, u, v):
    """``Σ_cells w |u_c|²`` with ``u_c`` the face velocities averaged to the cell centre (the
    weight: the density for the kinetic energy, the water fraction for the water's), in one pass."""
    nx, ny = weight.shape
    total = 0.0
    for i in range(nx):
        for j in range(ny):
            uc = 0.5 * (u[i, j] + u[i + 1, j])
            vc = 0.5 * (v[i, j] + v[i, j + 1])
            total += weight[i, j] * (uc * uc + vc * vc)
    return total


def surface_elevations(grid: Grid, water: np.ndarray, solid_fraction: np.ndarray, level: float) -> np.ndarray:
    """``η_i``: each column's water above the still room below ``level`` (m), shape (nx,)."""
    return _column_excess(_f64(water), _f64(solid_fraction), rows_below(grid, level)) * grid.dy


def wave_potential_energy(grid: Grid, water, solid_fraction, level: float, rho_water: float, g: float) -> float:
    """``½ ρ_w g Σ η_i² dx`` (J/m)."""
    eta = surface_elevations(grid, water, solid_fraction, level)
    return float(0.5 * rho_water * g * (eta @ eta) * grid.dx)


def wave_kinetic_energy(grid: Grid, water, u, v, rho_water: float) -> float:
    """``½ ρ_w Σ C |u_c|² dx dy`` (J/m)."""
    return float(0.5 * rho_water * weighted_speed_squared(_f64(water), _f64(u), _f64(v)) * grid.cell_area)


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def body_kinetic_energies(bodies) -> np.ndarray:
    """``½ m |U|² + ½ I ω²`` of each body (J/m), shape (n,)."""
    return 0.5 * (bodies.mass * np.sum(bodies.V**2, axis=1) + bodies.inertia * bodies.omega**2)


def slide_potential_energy(bodies, initial_centres: np.ndarray, gravity: np.ndarray) -> float:
    """``−Σ m g·(X − X⁰)`` (J/m)."""
    return float(-np.sum(bodies.mass * ((bodies.X - initial_centres) @ gravity)))


def lowest_points(ensemble) -> np.ndarray:
    """The lowest y of each moving body at its current pose (m), shape (n,)."""
    state = ensemble.state
    lowest = np.empty(ensemble.count)
    for k, shape in enumerate(ensemble.shapes):
        if isinstance(shape, Disc):
            lowest[k] = state.X[k, 1] - shape.radius
        else:
            lowest[k] = shape.world_vertices(state.X[k], float(state.angle[k]))[:, 1].min()
    return lowest


class EnergyBudget:
    """The four energies of every step, the wave-energy maximum and the slide's energy at impact."""

    def __init__(self, case, grid: Grid, ensemble):
        self.grid, self.ensemble = grid, ensemble
        self.rho_water = case.fluid_water.density
        self.gravity = np.asarray(case.physics.gravity, dtype=float)
        self.g = -float(self.gravity[1])
        self.level = 0.0
        self.initial_centres = ensemble.state.X.copy()
        self.impact_energy = np.full(ensemble.count, math.nan)  # per body, NaN until it reaches h₀
        self.wave_max, self.wave_max_time, self.released_max = 0.0, 0.0, 0.0

    def start(self, water: np.ndarray, solid_fraction: np.ndarray) -> None:
        """Fix ``h₀`` and the bodies' reference centres from the initial state."""
        self.level = still_water_level(self.grid, water, solid_fraction)
        self.initial_centres = self.ensemble.state.X.copy()

    def record(self, t: float, u, v, water, solid_fraction) -> list[float]:
        """The row of ``series.csv`` columns :data:`ENERGY_COLUMNS` at ``t``; updates the maxima."""
        bodies = self.ensemble.state
        kinetic = body_kinetic_energies(bodies)
        slide_potential = slide_potential_energy(bodies, self.initial_centres, self.gravity)
        wave_kinetic = wave_kinetic_energy(self.grid, water, u, v, self.rho_water)
        wave_potential = wave_potential_energy(self.grid, water, solid_fraction, self.level, self.rho_water, self.g)
        entering = np.isnan(self.impact_energy) & (lowest_points(self.ensemble) <= self.level)
        self.impact_energy[entering] = kinetic[entering]
        if wave_kinetic + wave_potential > self.wave_max:
            self.wave_max, self.wave_max_time = wave_kinetic + wave_potential, t
        self.released_max = max(self.released_max, -slide_potential)
        return [float(kinetic.sum()), slide_potential, wave_kinetic, wave_potential]

    def summary(self) -> dict:
        """``summary.json``'s ``energy`` entry (ratios NaN when their denominator is 0)."""
        impact = float(np.nansum(self.impact_energy))
        return {
            "still_water_level": self.level,
            "wave_energy_max": self.wave_max,
            "wave_energy_max_time": self.wave_max_time,
            "slide_kinetic_at_impact": impact,
            "bodies_reaching_water": int(np.count_nonzero(~np.isnan(self.impact_energy))),
            "slide_potential_released": self.released_max,
            "energy_transfer_ratio": self.wave_max / impact if impact > 0.0 else math.nan,
            "energy_transfer_ratio_potential": self.wave_max / self.released_max
            if self.released_max > 0.0
            else math.nan,
        }

    def state_dict(self) -> dict:
        return {
            "level": self.level,
            "initial_centres": self.initial_centres.copy(),
            "impact_energy": self.impact_energy.copy(),
            "wave_max": self.wave_max,
            "wave_max_time": self.wave_max_time,
            "released_max": self.released_max,
        }

    def load_state_dict(self, saved: dict) -> None:
        self.level = float(saved["level"])
        self.initial_centres = np.array(saved["initial_centres"], dtype=np.float64).reshape(-1, 2)
        self.impact_energy = np.array(saved["impact_energy"], dtype=np.float64).reshape(-1)
        self.wave_max, self.wave_max_time = float(saved["wave_max"]), float(saved["wave_max_time"])
        self.released_max = float(saved["released_max"])
