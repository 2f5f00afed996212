"""A floating disc pushed sideways: does its sway decay, as a neutral body's should, or grow?

A disc of radius 0.05 m and density s ρ_w floats at Archimedes' draft (the exact segment area,
the air's buoyancy counted) in the middle of a 0.4 m × 0.3 m tank of still water ``--depth`` deep
(no-slip walls, open top), at ``--cells-per-diameter``; ``--centre`` places it instead (e.g. deep
under water, with s = 1). It starts with ``--push`` m/s sideways and nothing else moving. A free
body neutral in sway loses that speed to the water's added mass and viscosity and does not gain
it back; printed every tenth of the run: its offset, velocity, spin and the largest fluid speed.

    python tools/floating_sway.py --ratio 0.5 --depth 0.155 --end 1
"""

from __future__ import annotations

import argparse

import numpy as np

from blockwave.case import Case
from blockwave.simulation import Simulation
from blockwave.validation.floating import RADIUS, RHO_WATER, archimedes_draft

WIDTH, HEIGHT = 0.4, 0.3  # m: the small tank of tests/test_held_mass.py


def sway_case(ratio, depth, cells_per_diameter, scheme, end, push, centre=None) -> Case:
    dx = 2.0 * RADIUS / cells_per_diameter
    y = depth + RADIUS - archimedes_draft(ratio) if centre is None else centre
    return Case.from_dict(
        {
            "name": "floating-sway",
            "domain": {"size": [WIDTH, HEIGHT], "cells": [round(WIDTH / dx), round(HEIGHT / dx)]},
            "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
            "water": {"region": f"y < {depth}"},
            "time": {"end": end, "cfl": 0.3, "dt_max": 0.002},
            "solver": {"scheme": scheme},
            "output": {"every": end, "fields": False},
            "body": [
                {
                    "shape": "disc",
                    "radius": RADIUS,
                    "center": [WIDTH / 2, y],
                    "density": ratio * RHO_WATER,
                    "velocity": [push, 0.0],
                }
            ],
        }
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ratio", type=float, default=0.5, help="the disc's density over the water's")
    parser.add_argument("--depth", type=float, default=0.15, help="m of still water")
    parser.add_argument("--centre", type=float, default=None, help="m: the disc's centre height (default: afloat)")
    parser.add_argument("--cells-per-diameter", type=int, default=10)
    parser.add_argument("--scheme", default="projection", choices=["augmented-lagrangian", "projection"])
    parser.add_argument("--push", type=float, default=1e-3, help="m/s sideways at the start")
    parser.add_argument("--end", type=float, default=1.0, help="s simulated")
    args = parser.parse_args(argv)
    case = sway_case(args.ratio, args.depth, args.cells_per_diameter, args.scheme, args.end, args.push, args.centre)
    simulation = Simulation(case, quiet=True)
    log = []

    def watch(simulation, report) -> None:
        bodies, state = simulation.ensemble.state, simulation.state
        fluid = max(np.abs(state.u).max(), np.abs(state.v).max())
        log.append((state.t, bodies.X[0, 0] - WIDTH / 2, *bodies.V[0], bodies.omega[0], fluid))

    simulation.observe(watch)
    simulation.run()
    rows = np.array(log)
    print(f"{'t (s)':>6} {'offset (m)':>11} {'U (m/s)':>10} {'V (m/s)':>10} {'ω (rad/s)':>10} {'fluid (m/s)':>11}")
    for t in np.linspace(args.end / 10, args.end, 10):
        row = rows[np.argmin(np.abs(rows[:, 0] - t))]
        print(f"{row[0]:>6.3f} {row[1]:>+11.3e} {row[2]:>+10.3e} {row[3]:>+10.3e} {row[4]:>+10.3e} {row[5]:>11.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
