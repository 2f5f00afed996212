"""The fluid–rigid-body projection against exact results: the divergence and rigidity it
leaves, the momentum it conserves, rest, and the potential-flow added mass of a disc."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from blockwave.bodies.footprint import face_fractions, rigid_cell_faces
from blockwave.bodies.rasterise import solid_fraction
from blockwave.bodies.shapes import Disc
from blockwave.case import Case
from blockwave.flow.differential import pressure_gradient
from blockwave.flow.projection import ProjectionSettings, impose_rigid_motion
from blockwave.flow.state import StepResult
from blockwave.grid import NO_SLIP, Boundary, Grid
from blockwave.output.gauges import column_heights
from blockwave.simulation import Simulation

RADIUS, WATER, AIR = 0.05, 1000.0, 1.2
CLOSED = (NO_SLIP, NO_SLIP, NO_SLIP, NO_SLIP)


def disc_in_water(cells_per_diameter: int, ratio: float, width: float = 1.0):
    """A closed square tank of water, side ``width``, a disc of density ``ratio`` ρ_w at its
    centre: the grid, boundary, footprint, held-face masks, the mixed face densities and the
    rigid cells (φ ≥ 1/2, the rule of a disc lighter than twice the water)."""
    n = round(width * cells_per_diameter / (2 * RADIUS))
    grid = Grid(n, n, width, width)
    footprint = solid_fraction(Disc(RADIUS), (width / 2, width / 2), 0.0, grid)
    cells = np.zeros((n, n))
    cells[footprint.window] = footprint.values
    chi_u, chi_v = face_fractions(cells)
    rho_u, rho_v = (WATER * (1 - chi + ratio * chi) for chi in (chi_u, chi_v))
    rigid = cells >= 0.5
    on_u, on_v = rigid_cell_faces(rigid[footprint.window], footprint.i0, footprint.j0, n, n, np.zeros(4, dtype=bool))
    return grid, Boundary.walls(grid, CLOSED), footprint, (on_u, on_v), (rho_u, rho_v), rigid


def project(grid, boundary, footprint, rho, rigid, u, v, dt=1e-3):
    step = StepResult(u, v, np.zeros((grid.nx, grid.ny)), 0, 0.0, True, 0.0, 0.0, 0.0)
    centre = np.array([[grid.lx / 2, grid.ly / 2]])
    settings = ProjectionSettings(tolerance=1e-12)
    return impose_rigid_motion(grid, boundary, step, [footprint], centre, *rho, rigid, dt, settings)


def held_velocity(result, footprint, held) -> np.ndarray:
    return result.v[footprint.v_faces][held[1]]


def kinetic_energy(rho, u, v) -> float:
    return 0.5 * float(np.sum(rho[0] * u**2) + np.sum(rho[1] * v**2))


def kicked(cells_per_diameter: int, ratio: float, width: float = 1.0):
    """The disc given V⁰ = 1 m/s upwards on its held faces in still water, and projected."""
    grid, boundary, footprint, held, rho, rigid = disc_in_water(cells_per_diameter, ratio, width)
    u, v = np.zeros((grid.nx + 1, grid.ny)), np.zeros((grid.nx, grid.ny + 1))
    v[footprint.v_faces] = np.where(held[1], 1.0, 0.0)
    result = project(grid, boundary, footprint, rho, rigid, u, v)
    return grid, boundary, footprint, (held, rigid), rho, (u, v), result


def test_kicked_disc_moves_rigidly_in_a_solenoidal_flow():
    """The result is solenoidal to the stop (max|div u| dt ≤ 1e-12), the body's held faces
    share one velocity to the RIGID_CONDUCTANCE (1e-9) of its share of the correction, a
    centred disc kicked upwards does not turn nor drift (to the same 1e-6), and, the
    projection being orthogonal in the kinetic energy, it loses energy (the kick's impulse
    is shared with the water: E = ½ (M + m_a) V² < ½ M V⁰²) and a second projection of its
    result changes it by no more than that spread, which its rigid fit removes (to 1e-5)."""
    grid, boundary, footprint, (held, rigid), rho, (u, v), result = kicked(10, 0.5, width=0.5)
    assert result.converged and result.max_div * 1e-3 <= 1e-12
    speeds = held_velocity(result, footprint, held)
    assert np.ptp(speeds) <= 1e-5
    assert np.abs(result.u[footprint.u_faces][held[0]]).max() <= 1e-5
    assert kinetic_energy(rho, result.u, result.v) < kinetic_energy(rho, u, v)
    again = project(grid, boundary, footprint, rho, rigid, result.u, result.v)
    assert np.abs(again.v - result.v).max() <= 1e-5 and np.abs(again.u - result.u).max() <= 1e-5


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_kicked_disc_shares_its_momentum_with_the_added_mass(ratio):
    """Potential flow: a disc of mass M given V⁰ in still water moves at V = M V⁰ / (M + m_a),
    m_a = ρ_w π r² (b² + a²)/(b² − a²) in a circular tank of radius b (Lamb, *Hydrodynamics*
    §72), 2 % above the free value for the tank's half-width b = 10 r; M the mass of the
    held faces (the fit's, :func:`~blockwave.bodies.footprint.rigid_fit_system`). At 20 cells
    per diameter within 5 %: the body's outline is its held faces' staircase, first order in
    the cell (measured 3.2-3.4 % at 20 cells per D, the added mass some 7 % high)."""
    grid, boundary, footprint, (held, _), rho, _, result = kicked(20, ratio)
    on_v = held[1]
    mass = float(np.sum(rho[1][footprint.v_faces][on_v])) * grid.cell_area
    confined = (0.5**2 + RADIUS**2) / (0.5**2 - RADIUS**2)
    expected = mass / (mass + WATER * np.pi * RADIUS**2 * confined)
    assert np.mean(held_velocity(result, footprint, held)) == pytest.approx(expected, rel=0.05)


def disc_tank(ratio: float, cells_per_diameter: int, scheme: str = "projection") -> Simulation:
    """The closed 1 m x 1 m tank full of water with the disc at its centre, at rest."""
    n = round(cells_per_diameter / (2 * RADIUS))
    case = Case.from_dict(
        {
            "name": "disc-in-a-tank",
            "domain": {"size": [1.0, 1.0], "cells": [n, n]},
            "boundary": {side: "no-slip" for side in ("left", "right", "bottom", "top")},
            "water": {"region": "y < 2"},
            "time": {"end": 1e-3, "dt_max": 1e-4},
            "solver": {"scheme": scheme},
            "body": [{"shape": "disc", "radius": RADIUS, "center": [0.5, 0.5], "density": ratio * WATER}],
            "output": {"fields": False},
        }
    )
    return Simulation(case, quiet=True)


def test_neutrally_buoyant_disc_at_rest_in_still_water_stays_exactly_at_rest():
    """A disc of water's density in still water: hydrostatic pressure, no force, so after ten
    steps the body and the water are at rest to the last bit."""
    simulation = disc_tank(1.0, 6)
    for _ in range(10):
        simulation.advance(simulation.next_dt())
    assert np.all(simulation.ensemble.state.V == 0.0) and np.all(simulation.ensemble.state.omega == 0.0)
    assert np.all(simulation.state.u == 0.0) and np.all(simulation.state.v == 0.0)


def released_acceleration(ratio: float, cells_per_diameter: int) -> float:
    simulation = disc_tank(ratio, cells_per_diameter)
    simulation.advance(1e-4)
    return float(simulation.ensemble.state.V[0, 1] / 1e-4)


@pytest.mark.parametrize("ratio", [0.5, 2.0])
def test_released_disc_accelerates_with_its_added_mass(ratio):
    """A disc released from rest in a closed tank of still water accelerates at
    (1 − s)/(1 + s) g (buoyancy less weight over mass plus the added mass ρ_w π r²), 2 % less
    in the tank of half-width 10 r (above). The body's outline is its rigid cells' staircase
    (φ ≥ 1/2, and φ ≥ 1/3 for the disc twice as dense as water, whose mass then dominates:
    materials.py), first order in the cell with a bias outwards for the dense disc, and the
    held faces carry their water share: within 10 % at 20 cells per diameter and closer than
    at 10 (measured: s = 0.5 16 %, 9.0 %; s = 2 9.0 %, 7.2 %; the augmented Lagrangian at 10
    cells per diameter 15 % and 8.8 %).
    """
    exact = (1 - ratio) / (1 + ratio) * 9.81
    coarse, fine = (released_acceleration(ratio, n) / exact - 1 for n in (10, 20))
    assert abs(fine) <= 0.10
    assert abs(fine) < abs(coarse)


TANK_WIDTH, TANK_DEPTH = 1.0, 0.3  # m: the floating bodies' tank (blockwave.validation.floating)


def floating(body: dict, bottom: float, cells_per_diameter: int, end: float, half_width: float, dt_max: float):
    """A floating body released at rest in a 1 m wide tank of water 0.3 m deep, open top:
    the mean draft (level beyond 4 r from its sides less its bottom) over the second half
    of the run, the largest |V| over it, and the water volume error."""
    n = round(TANK_WIDTH * cells_per_diameter / (2 * RADIUS))
    case = Case.from_dict(
        {
            "name": "floating",
            "domain": {"size": [TANK_WIDTH, 0.6], "cells": [n, round(0.6 * n)]},
            "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
            "water": {"region": f"y < {TANK_DEPTH}"},
            "time": {"end": end, "cfl": 0.3, "dt_max": dt_max},
            "solver": {"scheme": "projection"},
            "body": [body],
            "output": {"fields": False},
        }
    )
    simulation = Simulation(case, quiet=True)
    initial_volume = float(np.sum(simulation.state.water))
    far = np.abs(simulation.grid.xc - TANK_WIDTH / 2) > half_width + 4 * RADIUS
    drafts, speeds = [], []
    while simulation.state.t < end * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        if simulation.state.t >= end / 2:
            level = column_heights(simulation.grid, simulation.state.water)[far].mean()
            drafts.append(level - (simulation.ensemble.state.X[0, 1] - bottom))
            speeds.append(abs(simulation.ensemble.state.V[0, 1]))
    volume_error = float(np.sum(simulation.state.water)) / initial_volume - 1.0
    return float(np.mean(drafts)), max(speeds), volume_error


def disc_draft(ratio: float) -> float:
    """Archimedes' draft of the floating disc, the air's buoyancy counted (the segment's area)."""
    buoyant = (ratio * WATER - AIR) / (WATER - AIR) * np.pi * RADIUS**2
    segment = lambda d: RADIUS**2 * np.arccos((RADIUS - d) / RADIUS) - (RADIUS - d) * np.sqrt(2 * RADIUS * d - d * d)  # noqa: E731
    return brentq(lambda d: segment(d) - buoyant, 0.0, 2 * RADIUS, xtol=1e-14)


def floating_disc(ratio: float, cells_per_diameter: int, end: float, dt_max: float = 0.002):
    draft = disc_draft(ratio)
    body = {"shape": "disc", "radius": RADIUS, "center": [0.5, TANK_DEPTH + RADIUS - draft], "density": ratio * WATER}
    return draft, floating(body, RADIUS, cells_per_diameter, end, RADIUS, dt_max)


def test_light_floating_disc_stays_at_archimedes_draft():
    """A disc of 0.3 ρ_w released at Archimedes' draft at 6 cells per diameter, 0.3 s (dt
    4 ms, half its heave period over 30): its mean draft over 0.15-0.3 s within 2 % of D of
    Archimedes' (the issue's bound at 10 cells; with the bodies held against the second
    projection's push the disc started at -0.23 g and sank by 11 % of D), the water volume to
    1e-10."""
    exact, (draft, _, volume_error) = floating_disc(0.3, 6, 0.3, dt_max=0.004)
    assert abs(draft - exact) <= 0.02 * 2 * RADIUS, f"draft {draft:.5f} m, Archimedes {exact:.5f} m"
    assert abs(volume_error) <= 1e-10


@pytest.mark.slow
@pytest.mark.parametrize("ratio", [0.1, 0.9])
def test_floating_discs_settle_at_archimedes_draft(ratio):
    """Discs of 0.1 and 0.9 ρ_w at 10 cells per diameter, 1.5 s: mean draft over 0.75-1.5 s
    within 2 % of D of Archimedes' (measured 0.2 % and 0.05 %), the disc's heave below
    3 mm/s (measured 1.1 and 0.3 mm/s: the currents that the water and air keep up at the
    body's rim, as in the augmented Lagrangian; docs/measurements.md), the water volume to
    1e-10. About 30 s each."""
    exact, (draft, speed, volume_error) = floating_disc(ratio, 10, 1.5)
    assert abs(draft - exact) <= 0.02 * 2 * RADIUS, f"draft {draft:.5f} m, Archimedes {exact:.5f} m"
    assert speed < 3e-3
    assert abs(volume_error) <= 1e-10


@pytest.mark.parametrize("ratio", [0.1, 0.5])
def test_a_gradient_the_predictor_added_is_removed_with_the_steps_own_coefficients(ratio):
    """The predictor adds ``−dt Gpⁿ/(ρ* + λ dt)``, ρ* its own density, not the materials' ρ_f; the
    coupled projection takes the step's coefficients (``StepResult.correction``), so the field
    ``dt β* Gψ`` (β* = 1/ρ_f times 0.5-1.5 on the fluid faces, as where the flow carries water into
    air) is removed but for the RIGID_CONDUCTANCE (1e-9) of it on the held faces and the solver's stop
    (measured 2e-9-6e-8 of its largest value; bound 1e-4). Projected with 1/ρ_f on the fluid faces,
    3.4 % of it is left (s = 0.5), the push that grows in the air at a floating body's waterline."""
    grid, boundary, footprint, held, rho, rigid = disc_in_water(10, ratio, width=0.5)
    rng = np.random.default_rng(7)
    x, y = np.meshgrid(grid.xc, grid.yc, indexing="ij")
    psi = np.sin(7.0 * x) * np.cos(5.0 * y) + 0.1 * rng.standard_normal((grid.nx, grid.ny))
    gradient = pressure_gradient(grid, boundary, psi)
    beta, field = [], []
    for axis, (mask, face) in enumerate(zip(held, (footprint.u_faces, footprint.v_faces), strict=True)):
        factor = rng.uniform(0.5, 1.5, rho[axis].shape)
        factor[face] = np.where(mask, 1.0, factor[face])  # a body's faces carry no flux: ρ* = ρ_f there
        beta.append(factor / rho[axis])
        field.append(1e-3 * beta[-1] * gradient[axis])
    step = StepResult(*field, np.zeros((grid.nx, grid.ny)), 0, 0.0, True, 0.0, 0.0, 0.0, tuple(beta))
    settings = ProjectionSettings(tolerance=1e-12)
    centre = np.array([[grid.lx / 2, grid.ly / 2]])
    result = impose_rigid_motion(grid, boundary, step, [footprint], centre, *rho, rigid, 1e-3, settings)
    scale = max(np.abs(field[0]).max(), np.abs(field[1]).max())
    assert max(np.abs(result.u).max(), np.abs(result.v).max()) <= 1e-4 * scale
