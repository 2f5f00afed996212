"""Solitary wave in a flume: celerity, amplitude after 20 depths, reflection from an absorbing end.

Set-up: still water of depth h in a flume with free-slip walls, open top and an absorbing
zone (:mod:`blockwave.flow.absorbing`) of ``--zone`` depths at its right end. At t = 0 the
Boussinesq/Rayleigh solitary wave of amplitude a (Dean & Dalrymple, *Water Wave Mechanics
for Engineers and Scientists*, 1991, §11.2; Lee, Skjelbreia & Raichlen, J. Waterway Port
Coastal Ocean Div. 108 (1982) 200–218),

    η = a sech²(k (x − x0)),   k = √(3a / (4h³)),   c = √(g (h + a)),

is centred at x0 = 10 h, with the depth-uniform horizontal velocity ``u = c η / (h + η)``
(a wave of permanent form moving at c carries the flux ``(h + η) u = c η`` by continuity,
∂η/∂t + ∂q/∂x = 0) in the water and the vertical velocity from continuity, v = −∫₀^y ∂u/∂x,
integrated face by face so that the initial field is discretely divergence-free.

Measured (an observer on every step, :meth:`~blockwave.simulation.Simulation.observe`): the
crest, the largest water column height and its position refined by a parabola through the
three columns around it; the celerity is the slope of a least-squares line through the
crest positions from x0 + 2 h to x0 + 20 h, compared with c; the amplitude loss is
``1 − η_max / a`` when the crest has travelled 20 h (``--travel-only`` ends the run there).
A gauge 12 h before the zone records the incident crest and, from half the time a wave
takes to go to the zone and back on, the largest |η| that comes back until what the wall
behind the zone reflects has passed the gauge: the reflection coefficient is the ratio of the two.

Pass: every run, reflection coefficient ≤ 5 % and water volume balance (the
zone's removal counted) within 1e-10; at 20 cells per h or more and a/h ≤ 0.1, celerity
within 1 % of c and amplitude loss below 3 % too. The measured table is in
docs/measurements.md. The flow scheme is the projection (a run at 20 cells per h takes
about 200 s on one core).

    blockwave validate solitary-wave --cells-per-depth 10 20 --amplitude 0.1 0.3
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from blockwave.case import Case
from blockwave.output.gauges import column_heights
from blockwave.simulation import Simulation

G = 9.81
DEPTH = 0.5  # m
START = 10.0  # x0 / h
TRAVEL = 20.0  # depths travelled before the amplitude is read
GAUGE_BEFORE_ZONE = 12.0  # depths from the gauge to the zone's inner edge
HEIGHT = 1.8  # domain height / h
COURANT = 0.25  # dt_max = COURANT dx / c
CELERITY_TOLERANCE = 0.01
AMPLITUDE_LOSS_LIMIT = 0.03
REFLECTION_LIMIT = 0.05
VOLUME_TOLERANCE = 1e-10


def solitary_surface(x: np.ndarray, amplitude: float, depth: float, x0: float) -> np.ndarray:
    """η(x) of the solitary wave of ``amplitude`` in ``depth`` centred at ``x0``."""
    k = math.sqrt(3.0 * amplitude / (4.0 * depth**3))
    return amplitude / np.cosh(k * (x - x0)) ** 2


def initial_flow(grid, amplitude: float, depth: float, x0: float, sub: int = 8):
    """(u, v, water) of the solitary wave on ``grid``: water from the surface sampled ``sub`` times
    per cell in x, u = c η/(h + η) on the wet part of each x-face, v by discrete continuity."""
    c = math.sqrt(G * (depth + amplitude))
    xs = grid.xf[:-1, None] + (np.arange(sub) + 0.5) / sub * grid.dx
    surface = depth + solitary_surface(xs, amplitude, depth, x0)  # (nx, sub)
    below = np.clip((surface[:, :, None] - grid.yf[None, None, :-1]) / grid.dy, 0.0, 1.0)
    water = below.mean(axis=1)
    face_surface = depth + solitary_surface(grid.xf, amplitude, depth, x0)
    wet = np.clip((face_surface[:, None] - grid.yf[None, :-1]) / grid.dy, 0.0, 1.0)
    u = (c * (face_surface - depth) / face_surface)[:, None] * wet
    u[0, :] = u[-1, :] = 0.0
    v = np.zeros((grid.nx, grid.ny + 1))
    v[:, 1:] = -np.cumsum((u[1:, :] - u[:-1, :]) * grid.dy / grid.dx, axis=1)
    return u, v, water


def flume_case(cells_per_depth: int, amplitude: float, zone: float, end: float) -> Case:
    """The flume of the module docstring (lengths in depths, ``amplitude`` as a/h)."""
    h = DEPTH
    length = START + TRAVEL + GAUGE_BEFORE_ZONE + zone
    nx, ny = round(length * cells_per_depth), round(HEIGHT * cells_per_depth)
    c = math.sqrt(G * h * (1.0 + amplitude))
    return Case.from_dict(
        {
            "name": f"solitary-wave-a{amplitude:g}-n{cells_per_depth}",
            "domain": {"size": [length * h, HEIGHT * h], "cells": [nx, ny]},
            "boundary": {"left": "free-slip", "right": "free-slip", "bottom": "free-slip", "top": "open"},
            "water": {"region": f"y < {h}"},
            "time": {"end": end, "cfl": 0.3, "dt_max": COURANT * h / cells_per_depth / c},
            "solver": {"scheme": "projection"},
            "absorbing": {"right": zone * h, "level": h},
            "output": {"every": end, "fields": False},
        }
    )


@dataclass
class CrestWatch:
    """Crest position and height after each step, and the surface at the gauge."""

    gauge: float
    stop_at: float = math.inf  # end the run once the crest is past this x
    times: list[float] = field(default_factory=list)
    crest_x: list[float] = field(default_factory=list)
    crest_eta: list[float] = field(default_factory=list)
    gauge_eta: list[float] = field(default_factory=list)

    def __call__(self, simulation: Simulation, report) -> None:
        grid = simulation.grid
        heights = column_heights(grid, simulation.state.water) - DEPTH
        i = int(np.argmax(heights[1:-1])) + 1
        left, top, right = heights[i - 1], heights[i], heights[i + 1]
        curvature = left - 2.0 * top + right
        shift = 0.5 * (left - right) / curvature if curvature < 0.0 else 0.0
        self.times.append(simulation.state.t)
        self.crest_x.append(grid.xc[i] + shift * grid.dx)
        self.crest_eta.append(top - 0.25 * (left - right) * shift)
        self.gauge_eta.append(float(np.interp(self.gauge, grid.xc, heights)))
        if self.crest_x[-1] > self.stop_at:
            simulation.end_run(f"the crest has passed x = {self.stop_at:g} m")


def measure(cells_per_depth: int, amplitude: float, zone: float, out: Path, travel_only: bool = False) -> dict:
    """Run one flume and return its measured numbers (lengths in depths, amplitude as a/h);
    ``travel_only``: end when the crest has travelled 20 h, without the reflection (NaN)."""
    h, a = DEPTH, amplitude * DEPTH
    c = math.sqrt(G * (h + a))
    gauge = (START + TRAVEL) * h
    to_zone = GAUGE_BEFORE_ZONE * h
    end = (TRAVEL * h + 2.0 * (to_zone + zone * h)) / c + 6.0 * h / c  # what the side wall sends back too
    case = flume_case(cells_per_depth, amplitude, zone, end)
    simulation = Simulation(case, out_dir=out / case.name, quiet=True)
    simulation.set_flow(*initial_flow(simulation.grid, a, h, START * h))
    watch = CrestWatch(gauge, stop_at=gauge + 0.5 * h if travel_only else math.inf)
    simulation.observe(watch)
    summary = simulation.run()
    t, x, eta = (np.array(values) for values in (watch.times, watch.crest_x, watch.crest_eta))
    gauge_eta = np.array(watch.gauge_eta)
    np.savetxt(
        out / case.name / "crest.csv",
        np.column_stack((t, x, eta, gauge_eta)),
        delimiter=",",
        header="t,crest_x,crest_eta,gauge_eta",
        comments="",
    )
    arrived = int(np.argmax(x >= (START + TRAVEL) * h))  # the first step the crest is 20 h on
    fit = (x >= (START + 2.0) * h) & (np.arange(len(t)) <= arrived)
    celerity = float(np.polyfit(t[fit], x[fit], 1)[0])
    passed = int(np.argmax(gauge_eta))
    back = t >= t[passed] + to_zone / c
    reflected = float(np.max(np.abs(gauge_eta[back]))) if np.any(back) else float("nan")
    return {
        "cells_per_depth": cells_per_depth,
        "amplitude": amplitude,
        "celerity_ratio": celerity / c,
        "amplitude_loss": 1.0 - float(eta[arrived]) / a,
        "reflection": reflected / float(gauge_eta[passed]),
        "water_volume_error": summary["water_volume_error"],
        "water_added_by_absorbing_zones": summary["water_added_by_absorbing_zones"],
        "steps": summary["steps"],
        "wall_seconds": summary["wall_seconds"],
    }


def passes(row: dict) -> bool:
    """The acceptance of the module docstring for one run: every run, the reflection and the
    volume balance; at 20 cells per depth or more and a/h ≤ 0.1, the celerity and amplitude too."""
    closed = not row["reflection"] > REFLECTION_LIMIT and abs(row["water_volume_error"]) <= VOLUME_TOLERANCE
    if row["cells_per_depth"] < 20 or row["amplitude"] > 0.1:
        return closed
    return (
        closed
        and abs(row["celerity_ratio"] - 1.0) <= CELERITY_TOLERANCE
        and row["amplitude_loss"] <= AMPLITUDE_LOSS_LIMIT
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="blockwave validate solitary-wave", description=__doc__.split("\n")[0])
    parser.add_argument("--cells-per-depth", type=int, nargs="+", default=[10, 20])
    parser.add_argument("--amplitude", type=float, nargs="+", default=[0.1], help="a/h")
    parser.add_argument("--zone", type=float, default=12.0, help="absorbing zone length in depths")
    parser.add_argument(
        "--travel-only", action="store_true", help="end each run after 20 h of travel (no reflection measured)"
    )
    parser.add_argument("--out", type=Path, default=Path("out/validate-solitary-wave"))
    args = parser.parse_args(argv)
    rows = [measure(n, a, args.zone, args.out, args.travel_only) for a in args.amplitude for n in args.cells_per_depth]
    print(f"{'a/h':>5} {'n/h':>4} {'c/c_ref':>8} {'loss 20h':>9} {'R':>7} {'vol err':>9} {'steps':>6} {'wall s':>7}")
    for row in rows:
        print(
            f"{row['amplitude']:>5g} {row['cells_per_depth']:>4d} {row['celerity_ratio']:>8.4f}"
            f" {row['amplitude_loss']:>9.4f} {row['reflection']:>7.4f} {row['water_volume_error']:>9.1e}"
            f" {row['steps']:>6d} {row['wall_seconds']:>7.1f}"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "solitary-wave.json").write_text(json.dumps(rows, indent=2))
    return 0 if all(passes(row) for row in rows) else 1
