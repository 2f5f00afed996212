"""The energy budget (blockwave.output.energy) against analytic values."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from blockwave.bodies.rigid import RigidBodies
from blockwave.case import Case
from blockwave.output.energy import (
    body_kinetic_energies,
    slide_potential_energy,
    still_water_level,
    surface_elevations,
    wave_kinetic_energy,
    wave_potential_energy,
    weighted_speed_squared,
)
from blockwave.output.recorder import SERIES_COLUMNS
from blockwave.simulation import Simulation

RHO, G = 1000.0, 9.81


def tank(region: str, cells=(64, 32), size=(1.0, 1.0), solids: str = "") -> Simulation:
    """A simulation at t = 0 (not run): its initial water and solids."""
    nx, ny = cells
    text = f"""
name = "tank"
[domain]
size = [{size[0]}, {size[1]}]
cells = [{nx}, {ny}]
[water]
region = "{region}"
[time]
end = 0.1
{solids}
"""
    return Simulation(Case.from_text(text), quiet=True)


def energies(simulation: Simulation, level: float | None = None) -> tuple[float, float]:
    state, solid = simulation.state, simulation.solid
    level = still_water_level(simulation.grid, state.water, solid.fraction) if level is None else level
    potential = wave_potential_energy(simulation.grid, state.water, solid.fraction, level, RHO, G)
    kinetic = wave_kinetic_energy(simulation.grid, state.water, state.u, state.v, RHO)
    return potential, kinetic


SLOPE_AND_SUBMERGED_DISC = """
[[obstacle]]
shape = "polygon"
vertices = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.6]]
[[body]]
shape = "disc"
radius = 0.1
center = [0.7, 0.2]
density = 2000.0
"""


@pytest.mark.parametrize("solids", ["", SLOPE_AND_SUBMERGED_DISC], ids=["empty", "slope-and-submerged-disc"])
def test_still_tank_has_no_wave_energy(solids):
    """Still water off the cell faces (0.4371 m: 0.99 of a cell row), with or without a
    slope and a disc under water: the still level is the surface, η = 0 in every column
    to round-off, and the water is at rest. Scale of the comparison: ρ g h² L / 2 = 937 J/m;
    the bound 1e-12 of it is round-off of sums over 32 rows."""
    simulation = tank("y < 0.4371", solids=solids)
    level = still_water_level(simulation.grid, simulation.state.water, simulation.solid.fraction)
    assert level == pytest.approx(0.4371, abs=simulation.grid.dy / 64)  # the region's 32×32 sampling
    potential, kinetic = energies(simulation)
    assert abs(potential) <= 1e-12 * 0.5 * RHO * G * 0.4371**2
    assert kinetic == 0.0


def test_submerged_body_is_not_a_trough():
    """A disc under the surface: η is the surface elevation above h₀ (zero), not minus the
    disc's cross-section in its columns."""
    simulation = tank("y < 0.4371", solids=SLOPE_AND_SUBMERGED_DISC)
    eta = surface_elevations(simulation.grid, simulation.state.water, simulation.solid.fraction, 0.4371)
    assert np.max(np.abs(eta)) <= simulation.grid.dy / 32


def test_sinusoidal_surface_has_potential_energy_rho_g_a2_L_over_4():
    """η = a cos(2πx/L) over one wavelength: E_p = ½ ρ g ∫ η² dx = ρ g a² L / 4 (1.226 J/m
    for a = 0.05 m, L = 1 m). The columns hold the cell averages of η, a cos(k x_i) sinc(k dx/2),
    so the discrete value is the analytic one times sinc² = 0.99968 at 64 columns; the
    initial fractions come from 32×32 samples per surface cell, the column heights to
    ±dy/64 = 4.9e-4 m at worst, relative errors in η² that average out over the columns:
    measured 3e-4; bound 2e-3. The mean level is h₀ = 0.5 exactly (cos integrates to 0)."""
    a, L = 0.05, 1.0
    simulation = tank(f"y < 0.5 + {a}*cos(2*pi*x)")
    level = still_water_level(simulation.grid, simulation.state.water, simulation.solid.fraction)
    assert level == pytest.approx(0.5, abs=1e-6)
    potential, kinetic = energies(simulation)
    assert potential == pytest.approx(RHO * G * a * a * L / 4, rel=2e-3)
    assert kinetic == 0.0


def read_series(path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, names=True, delimiter=",")
    return {name: data[name] for name in data.dtype.names}


FALLING_DISC = """
name = "falling-disc-in-air"
[domain]
size = [0.4, 0.8]
cells = [16, 32]
[time]
end = 0.1
dt_max = 0.002
[solver]
augmentation = 1e6
[output]
fields = false
[[body]]
shape = "disc"
radius = 0.05
center = [0.2, 0.6]
density = 2500.0
"""


def test_free_fall_kinetic_gain_equals_potential_loss_to_the_time_step_error():
    """Bodies in free fall stepped as the solver steps them (implicit Euler: V += g dt, then
    X += V dt): after n steps the potential loss m g² dt² n(n+1)/2 exceeds the kinetic gain
    ½ m (g n dt)² by exactly the factor (n+1)/n, the time-step error. Bound: round-off."""
    bodies = RigidBodies.discs([[0.2, 0.6], [0.5, 0.9]], [0.05, 0.03], 2500.0, spins=[0.0, 0.0])
    start, gravity, n, dt = bodies.X.copy(), np.array([0.0, -G]), 50, 0.002
    for _ in range(n):
        bodies.accelerate(gravity, dt)
        bodies.move(dt)
    kinetic = body_kinetic_energies(bodies).sum()
    released = -slide_potential_energy(bodies, start, gravity)
    assert kinetic == pytest.approx(0.5 * bodies.mass.sum() * (G * n * dt) ** 2, rel=1e-12)
    assert released / kinetic == pytest.approx((n + 1) / n, rel=1e-12)


def test_free_fall_in_air_through_the_solver(tmp_path):
    """A dense disc falling in air, through the solver: ``slide_kinetic`` and ``slide_potential``
    are ½ m v² and m g (y⁰ − y) of the logged body to round-off, and no water means no
    wave energy. The kinetic gain is below the potential loss by more than the time-step
    factor n/(n+1) = 0.980: measured 0.939, because the disc, 2 cells in radius, falls 2.9 %
    slower than g t at t = 0.1 s (as much at 1e5 kg/m³: not air drag but the penalised
    body's coupling to the grid, README's known limits); bound 0.05 on the difference."""
    summary = Simulation(Case.from_text(FALLING_DISC), out_dir=tmp_path, quiet=True).run()
    series = read_series(tmp_path / "series.csv")
    body = read_series(tmp_path / "bodies.csv")
    assert list(series) == SERIES_COLUMNS
    mass = 2500.0 * math.pi * 0.05**2
    n = len(series["t"])
    kinetic, released = series["slide_kinetic"], -series["slide_potential"]
    np.testing.assert_allclose(kinetic, 0.5 * mass * (body["u"][1:] ** 2 + body["v"][1:] ** 2), rtol=1e-12)
    np.testing.assert_allclose(released, mass * G * (0.6 - body["y"][1:]), rtol=1e-12)
    assert abs(kinetic[-1] / released[-1] - n / (n + 1)) <= 0.05
    assert np.all(series["wave_kinetic"] == 0.0) and np.all(series["wave_potential"] == 0.0)
    energy = json.loads((tmp_path / "summary.json").read_text(), parse_constant=_refuse)["energy"]
    assert energy["wave_energy_max"] == summary["energy"]["wave_energy_max"] == 0.0
    assert math.isnan(summary["energy"]["energy_transfer_ratio"])  # undefined: the file says null
    assert energy["bodies_reaching_water"] == 0 and energy["energy_transfer_ratio"] is None
    assert energy["slide_potential_released"] == pytest.approx(released[-1], rel=1e-12)


def test_series_columns_keep_the_existing_ones_first():
    """The energy columns come after the documented ones (scripts index by name or position)."""
    assert SERIES_COLUMNS[:7] == ["t", "dt", "water_volume", "kinetic_energy", "front_x", "max_div", "iterations"]
    assert SERIES_COLUMNS[7:] == ["slide_kinetic", "slide_potential", "wave_kinetic", "wave_potential"]


def _refuse(constant: str):
    raise ValueError(f"summary.json is not strict JSON: {constant}")


def test_the_weighted_speed_sum_is_that_of_the_centred_velocities():
    """Σ w |u_c|² of the one-pass kernel against NumPy's average of the faces to the centres; the
    sums differ only in the order of their additions (1e-13 of a sum of 1200 positive terms)."""
    random = np.random.default_rng(3)
    weight, u, v = random.random((40, 30)), random.normal(size=(41, 30)), random.normal(size=(40, 31))
    uc, vc = 0.5 * (u[:-1] + u[1:]), 0.5 * (v[:, :-1] + v[:, 1:])
    assert weighted_speed_squared(weight, u, v) == pytest.approx(np.sum(weight * (uc**2 + vc**2)), rel=1e-13)
