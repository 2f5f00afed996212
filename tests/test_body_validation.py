"""Moving penalised bodies against physics: settling in the falling-disc channel, floating.

The shipped falling-disc case is the sedimentation benchmark of Glowinski et al. (2001): a disc
of diameter d = 0.25 cm in a closed 2 cm x 6 cm channel. Its settling speed at the published
Reynolds number takes minutes to compute (validation/falling_disc.py); here the same channel,
disc and cheapest resolution (6 cells per diameter, 48 x 144 cells) are run in the Stokes
regime, where an analytic answer exists: a cylinder midway between two plane walls a distance
2l apart, translating parallel to them, has the drag (Faxen 1946; Happel & Brenner, "Low
Reynolds number hydrodynamics", the cylinder between two parallel walls)

    F = 4 pi mu U / (ln(l/a) - 0.9157 + 1.7244 k^2 - 1.7302 k^4 + 2.4056 k^6 - 4.5913 k^8),  k = a/l,

so the terminal speed is U_F = (rho_s - rho_f) g pi a^2 / (F / U). With mu = 1 Pa s and
rho_s - rho_f = 1000 kg/m^3, U_F = 4.6 mm/s and Re = 0.011; the flow is established across the
channel in l^2/nu = 0.1 s and the disc's inertial time is ~2 ms, so the speed averaged over
0.05-0.15 s is the terminal one. The ends of the channel are 8 d and 16 d away, where a Stokes
disturbance between walls has decayed by exp(-pi x / 2l) < 1e-3.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.simulation import Simulation

RADIUS = 0.00125
HALF_WIDTH = 0.01
G = 9.81
RHO_F = 1000.0


def faxen_speed(delta_rho: float, mu: float) -> float:
    k = RADIUS / HALF_WIDTH
    denominator = math.log(1 / k) - 0.9157 + 1.7244 * k**2 - 1.7302 * k**4 + 2.4056 * k**6 - 4.5913 * k**8
    return delta_rho * G * math.pi * RADIUS**2 * denominator / (4 * math.pi * mu)


def settle(rho_s: float, mu: float, end: float = 0.15) -> tuple[np.ndarray, np.ndarray, Simulation]:
    """Times and vertical velocities of the disc, every step, in the falling-disc channel at 6 cells per diameter."""
    overrides = [
        "domain.cells=[48,144]",
        f"fluid.0.viscosity={mu}",
        f"body.0.density={rho_s}",
        f"time.end={end}",
        "time.dt_max=0.01",
        "output.fields=false",
    ]
    simulation = Simulation(Case.load("falling-disc", overrides), quiet=True)
    times, speeds = [], []
    while simulation.state.t < end * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        times.append(simulation.state.t)
        speeds.append(simulation.ensemble.state.V[0, 1])
    return np.array(times), np.array(speeds), simulation


def terminal(times: np.ndarray, speeds: np.ndarray) -> float:
    return float(np.mean(speeds[times >= 0.05 - 1e-12]))


@pytest.fixture(scope="module")
def heavy():
    return settle(rho_s=2000.0, mu=1.0)


def test_stokes_settling_speed_against_faxen(heavy):
    """Terminal speed of the disc at Re = 0.01 within 5 % of Faxen's channel value.

    Measured: 0.978 of U_F at 6 cells per diameter. The body is rigid on the cells it holds
    at least half of, or where its solid carries most of the cell's mass (here φ ≥ 1/3; see
    materials.py), and the shear at its edge is the fluid's; with φ ≥ 1/2 alone, a staircase
    with the disc's area and no bias, it was 0.998. U_F grows like a^1.16 here, so 5 % is a
    rigid region whose effective radius is the disc's to 0.13 dx. The rule rigid in
    every cell the disc cuts, with an arithmetic corner mean, dragged like a disc 0.8 dx larger and
    gave 0.81. Wrong physics lands outside: a buoyancy built on rho_s instead of
    rho_s - rho_f doubles the speed, a wrong sign of gravity or of the buoyancy makes it
    negative.
    """
    times, speeds, simulation = heavy
    expected = faxen_speed(2000.0 - RHO_F, 1.0)
    ratio = -terminal(times, speeds) / expected
    assert 0.95 <= ratio <= 1.05, f"U / U_Faxen = {ratio:.3f} (U_Faxen = {expected:.4e} m/s)"
    assert abs(simulation.ensemble.state.V[0, 0]) < 1e-6 * expected  # centred disc: no lateral drift
    assert abs(simulation.ensemble.state.X[0, 0] - 0.01) < 1e-9


def test_stokes_speed_scales_with_buoyancy_over_viscosity(heavy):
    """Stokes flow is linear: U ∝ (rho_s - rho_f) g / mu. Doubling both the excess density and
    the viscosity keeps the speed; the same excess density with the opposite sign (a light disc,
    rho_s = 100 kg/m^3, mu = 0.9 Pa s) rises at the same speed. Within 3 %, not to round-off: the
    cells that move with the body depend on its density ratio (materials.py: φ ≥ 1/3 at 2000,
    1/4 at 3000, 1/2 for the light disc), which shifts its effective radius by a fraction of a
    cell; measured 1.1 % and 2.1 %. A buoyancy built on rho_s rather than the density difference
    fails both by 25-100 %."""
    times, speeds, _ = heavy
    reference = terminal(times, speeds)
    times2, speeds2, _ = settle(rho_s=3000.0, mu=2.0)
    assert terminal(times2, speeds2) == pytest.approx(reference, rel=0.03)
    times3, speeds3, _ = settle(rho_s=100.0, mu=0.9)
    assert terminal(times3, speeds3) == pytest.approx(-reference, rel=0.03)


@pytest.mark.slow
def test_dense_disc_keeps_sinking_after_water_entry():
    """disc-water-entry at half its resolution (40 x 40): a disc 1.5 times denser than water, once in the
    water, sinks until it nears the floor: its velocity stays downward while its lowest point is more than
    5 cm above the floor. (It stopped 16 cm deep and rose back while the cells the disc cut were rigid with
    it: it carried their air down, 1.2-2 disc areas of it at 40 x 40.)"""
    overrides = ["domain.cells=[40,40]", "time.end=0.6", "output.fields=false", "output.frames=false"]
    simulation = Simulation(Case.load("disc-water-entry", overrides), quiet=True)
    radius = simulation.case.body[0].radius
    while simulation.state.t < 0.6 * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        lowest = simulation.ensemble.state.X[0, 1] - radius
        if simulation.state.t > 0.25 and lowest > 0.05:
            assert simulation.ensemble.state.V[0, 1] < 0.0, (
                f"t = {simulation.state.t:.3f} s: the disc rises at {simulation.ensemble.state.V[0, 1]:.3f} m/s,"
                f" lowest point {lowest:.3f} m above the floor"
            )


@pytest.mark.slow
def test_floating_box_settles_at_half_immersion():
    """floating-box at 40 x 40 (the box 12 x 6 cells): a 0.3 m x 0.15 m box of density 500 released with
    its base 5 cm under the surface heaves about half immersion, upright (it is stable: wider than 1.22
    times its height). Half immersed, its centre is on the waterline H = (water area + half the box) /
    tank width = 0.5075 m, the water area being conserved (to 1e-12). Over t = 2-4 s the time mean of
    the centre's height is within 2 % of the box height of H (a floating body's bound); the heave decays
    (its half range over each second below the second's before: measured 1.61, 1.25, 1.10, 0.81 cm
    over 0-1 to 3-4 s; at 80 x 80 1.66, 1.32, 1.23, 0.96: the closed tank returns the radiated waves,
    so the decay is slow at either grid) and the box stays upright (tilt below 0.1 rad; measured 0.053).
    With every cell the box cuts made rigid (a coarser viscosity rule) a box floated 4-6 % of its
    height high."""
    overrides = ["domain.cells=[40,40]", "time.end=4.0", "output.fields=false", "output.frames=false"]
    simulation = Simulation(Case.load("floating-box", overrides), quiet=True)
    width, height = 0.3, 0.15
    waterline = (float(np.sum(simulation.state.water)) * simulation.grid.cell_area + 0.5 * width * height) / 1.0
    times, heights, tilts = [], [], []
    while simulation.state.t < 4.0 * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        times.append(simulation.state.t)
        heights.append(simulation.ensemble.state.X[0, 1])
        tilts.append(abs(simulation.ensemble.state.angle[0]))
    times, heights = np.array(times), np.array(heights)
    late = times >= 2.0
    mean_height = np.trapezoid(heights[late], times[late]) / (times[late][-1] - times[late][0])
    assert abs(mean_height - waterline) <= 0.02 * height, f"centre {mean_height:.4f} m, waterline {waterline:.4f} m"
    half_ranges = [np.ptp(heights[(times >= t) & (times < t + 1.0)]) / 2 for t in (0.0, 1.0, 2.0, 3.0)]
    assert all(later < earlier for earlier, later in zip(half_ranges, half_ranges[1:])), half_ranges
    assert max(tilts) < 0.1
