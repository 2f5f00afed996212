"""A floating disc at a mirror position of the grid: does the step keep the mirror symmetry, and
does the fluid push the disc on when it is moved a little sideways?

Two measurements a floating body at rest depends on, with the set-ups of ``blockwave validate
floating`` and ``tools/floating_sway.py``.

``asymmetry``: the disc (``--ratio`` of the water's density) of ``blockwave validate floating``
(1 m tank, 0.5 m absorbing zones, the disc at the tank's middle, a grid line) released ``--lift``
sizes above its draft. The problem is
mirror-symmetric about that line, so u(x) = −u(−x), v(x) = v(−x) and C(x) = C(−x) hold for the
exact solution; printed per step, the largest departure from them after each stage of the step:
the flow step (predictor and projections), the VOF advection and the redistribution of
``vof/capacity.py``. What a stage adds above round-off is the seed a sway or roll instability
grows from.

``stiffness``: the disc of ``tools/floating_sway.py`` (0.4 m × 0.3 m tank) at its draft, moved
``--offset`` m off the mirror position and released at rest: the sideways force over the first
three steps, ``F = m U / t``, and ``k = F / offset``. A floating disc is neutral in sway (k = 0);
k > 0 pushes it further off, a negative stiffness that makes its sway grow at √(k/m'), m' the
disc's mass with its added mass.

    python tools/floating_symmetry.py asymmetry --end 0.3 [--ratio 0.5] [--depth 0.305]
    python tools/floating_symmetry.py stiffness --offset 1e-4 [--depth 0.155]
"""

from __future__ import annotations

import argparse
import math
import tempfile

import numpy as np

import blockwave.simulation as simulation_module
from blockwave.case import Case
from blockwave.simulation import Simulation
from blockwave.validation import floating
from floating_sway import sway_case

STEPS = 3  # steps over which the stiffness's force is taken


def velocity_gaps(u, v):
    """The largest departures of u and v from the mirror symmetry about the middle grid line."""
    return float(np.abs(u + u[::-1]).max()), float(np.abs(v - v[::-1]).max())


def water_gap(water):
    """The largest departure of C from the mirror symmetry about the middle grid line."""
    return float(np.abs(water - water[::-1]).max())


def asymmetry(args) -> None:
    floating.DEPTH = args.depth
    case = floating.floating_case(args.ratio, 10, "projection", args.end, 0.002, lift=args.lift, absorbing=0.5)
    simulation = Simulation(case, out_dir=tempfile.mkdtemp(), quiet=True)
    rows = []
    redistribute = simulation_module.redistribute_excess

    def watched(water, room, grid, **keywords):
        out, moved = redistribute(water, room, grid, **keywords)
        rows[-1] += [water_gap(water), water_gap(out)]
        return out, moved

    flow_step = Simulation._flow_step

    def watched_flow(self, materials, brinkman, drive, dt):
        result = flow_step(self, materials, brinkman, drive, dt)
        rows.append([self.state.t, *velocity_gaps(result.u, result.v)])
        return result

    simulation_module.redistribute_excess, Simulation._flow_step = watched, watched_flow
    try:
        simulation.run()
    finally:
        simulation_module.redistribute_excess, Simulation._flow_step = redistribute, flow_step
    print("       t   flow |u+u'|   flow |v-v'|   advected |C-C'|   redistributed |C-C'|")
    every = max(1, len(rows) // 20)
    for row in rows[:5] + rows[5::every]:
        print(f"{row[0]:8.3f}   {row[1]:11.2e}   {row[2]:11.2e}   {row[3]:15.2e}   {row[4]:20.2e}")


def stiffness(args) -> None:
    table = sway_case(0.5, args.depth, 10, "projection", 1.0, 0.0).to_dict()
    table["body"][0]["center"][0] += args.offset
    simulation = Simulation(Case.from_dict(table), out_dir=tempfile.mkdtemp(), quiet=True)
    for _ in range(STEPS):
        simulation.advance(simulation.next_dt())
    mass = 0.5 * floating.RHO_WATER * math.pi * floating.RADIUS**2
    push = mass * simulation.ensemble.state.V[0, 0] / simulation.state.t
    stiff = push / args.offset
    print(f"offset {args.offset:.2e} m, depth {args.depth} m: F = {push:+.3e} N/m, k = F/offset = {stiff:+.3f} N/m²")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    first = sub.add_parser("asymmetry", help="mirror asymmetry per stage of a lifted disc's steps")
    first.add_argument("--ratio", type=float, default=0.5, help="the disc's density over the water's")
    first.add_argument("--end", type=float, default=0.3, help="s simulated")
    first.add_argument("--lift", type=float, default=0.1, help="release height above the draft, in sizes D")
    first.add_argument("--depth", type=float, default=floating.DEPTH, help="m of still water")
    second = sub.add_parser("stiffness", help="the sideways push on a disc moved off the mirror position")
    second.add_argument("--offset", type=float, default=1e-4, help="m sideways")
    second.add_argument("--depth", type=float, default=0.15, help="m of still water")
    args = parser.parse_args(argv)
    (asymmetry if args.command == "asymmetry" else stiffness)(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
