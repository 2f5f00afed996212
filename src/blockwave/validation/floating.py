"""Floating discs and boxes released at Archimedes' equilibrium: how deep they settle and how still.

A disc of radius r = 0.05 m (or, ``--shape box``, a box D = 2r high and 2D wide, stable upright
at every density: its metacentre is above its centre of mass) of density s ρ_w is placed at rest
with its bottom at the exact draft d (or ``--lift`` sizes above it) below the still surface of a
1 m wide tank of water 0.3 m deep (no-slip walls, open top). Archimedes with the air's buoyancy
counted gives the submerged area

    A(d) = (s ρ_w − ρ_a) / (ρ_w − ρ_a) · A_body,    disc: A(d) = r² acos((r − d)/r) − (r − d) √(2rd − d²),
                                                    box:  A(d) = 2D d

(the area of the circular segment of height d), solved for d by Brent's method. Measured on
every step: the draft, the surface far from the body (columns more than 4 r beyond its side where
it is then, which the displaced water raises) minus the body's bottom; its vertical velocity; the largest
fluid speed. Printed per run: the first step's acceleration over g (zero for a body at
equilibrium), the mean draft over the last second against d (over the size D and in cells),
the heave period T (twice the mean time between the vertical velocity's first sign changes)
and, for the half-submerged disc, the linear estimate with its high-frequency added mass,
the largest |V| of the body and the largest fluid speed over the last second, the largest
|V| from ``--periods`` heave periods (20 T) to the end (nan when the run is shorter), and the
water volume error. It passes when every draft is within 2 % of D of Archimedes' at fewer than 20
cells per diameter (1 % from 20), every |V| after 20 T below 1 mm/s (where the run reaches 20 T) and
every water volume error within 1e-10.

    blockwave validate floating --shape disc --ratios 0.1 0.3 0.5 0.7 0.9 --cells-per-diameter 10 \
        --scheme projection --lift 0.1 --absorbing 0.5 --end 18
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ..case import Case
from ..output.gauges import column_heights
from ..simulation import Simulation

RADIUS, DEPTH, WIDTH, HEIGHT = 0.05, 0.3, 1.0, 0.6  # m
RHO_WATER, RHO_AIR, G = 1000.0, 1.2, 9.81
FAR = 4.0  # radii beyond the body's side from which a column gives the undisturbed level
SHAPES = ("disc", "box")
BOX_ASPECT = 2.0  # the box's width over its height D
LAST = 1.0  # s at the end over which the draft is averaged and the motion measured
PERIODS = 20  # heave periods after which the body should be at rest
HEAVE_FLOOR = 1e-3  # of the largest heave speed: below it the heave has ended
HEAVE_CROSSINGS = 7  # sign changes of the heave velocity the period is taken over (three periods)
REST_SPEED = 1e-3  # m/s: a body's largest speed after PERIODS heave periods, at most
VOLUME_ERROR = 1e-10  # relative water volume error, at most


def segment_area(draft: float, radius: float = RADIUS) -> float:
    """The area of the disc below a line ``draft`` above its bottom."""
    return radius**2 * math.acos((radius - draft) / radius) - (radius - draft) * math.sqrt(
        max(2.0 * radius * draft - draft**2, 0.0)
    )


def archimedes_draft(ratio: float, shape: str = "disc") -> float:
    """The draft at which the displaced water and air carry a body of density ``ratio`` ρ_w."""
    buoyant = (ratio * RHO_WATER - RHO_AIR) / (RHO_WATER - RHO_AIR)
    if shape == "box":
        return buoyant * 2.0 * RADIUS
    return brentq(lambda d: segment_area(d) - buoyant * math.pi * RADIUS**2, 0.0, 2.0 * RADIUS, xtol=1e-14)


def half_width(shape: str) -> float:
    return BOX_ASPECT * RADIUS if shape == "box" else RADIUS


def body_table(shape: str, ratio: float, centre: tuple[float, float]) -> dict:
    """The case's ``[[body]]`` of the shape at ``centre``."""
    if shape == "disc":
        return {"shape": "disc", "radius": RADIUS, "center": list(centre), "density": ratio * RHO_WATER}
    (x, y), a = centre, half_width(shape)
    vertices = [[x - a, y - RADIUS], [x + a, y - RADIUS], [x + a, y + RADIUS], [x - a, y + RADIUS]]
    return {"shape": "polygon", "vertices": vertices, "density": ratio * RHO_WATER}


def heave_period(t: np.ndarray, v: np.ndarray) -> float:
    """Twice the mean time between the first :data:`HEAVE_CROSSINGS` sign changes of v while the
    heave lasts (until |v| last exceeds :data:`HEAVE_FLOOR` of its largest value): the free
    oscillation's first cycles, before what a body keeps up or the jitter of a body at rest cross
    zero at their own rate; nan with fewer than three."""
    lasting = t <= t[np.flatnonzero(np.abs(v) > HEAVE_FLOOR * np.abs(v).max())[-1]]
    t, v = t[lasting], v[lasting]
    crossings = t[1:][np.signbit(v[1:]) != np.signbit(v[:-1])][:HEAVE_CROSSINGS]
    return 2.0 * float(np.mean(np.diff(crossings))) if len(crossings) > 2 else math.nan


def linear_heave_period(ratio: float, shape: str) -> float:
    """The linear heave period 2π √((M + A) / (ρ_w g b)) of a body of mass M per length whose
    waterline is b wide, where an added mass A is known: the half-submerged disc (s = 1/2), with
    the high-frequency limit A = ρ_w π r² / 2, half a circle's in unbounded fluid (the free
    surface then a plane where φ = 0, the image of the circle moving in unbounded fluid; Newman
    1977, Marine Hydrodynamics, ch. 6); nan for the other bodies."""
    if shape != "disc" or not math.isclose(ratio, 0.5):
        return math.nan
    mass = added = 0.5 * RHO_WATER * math.pi * RADIUS**2
    return 2.0 * math.pi * math.sqrt((mass + added) / (RHO_WATER * G * 2.0 * RADIUS))


def floating_case(
    ratio: float,
    cells_per_diameter: int,
    scheme: str,
    end: float,
    dt_max: float,
    lift: float = 0.0,
    shape="disc",
    absorbing: float = 0.0,
) -> Case:
    """The tank of the module docstring, the body ``lift`` sizes above its draft; with
    ``absorbing`` (m) > 0 the tank is that much longer at each end, an absorbing zone there."""
    dx = 2.0 * RADIUS / cells_per_diameter
    draft = archimedes_draft(ratio, shape)
    width = WIDTH + 2.0 * absorbing
    zones = {"absorbing": {"left": absorbing, "right": absorbing, "level": DEPTH}} if absorbing > 0.0 else {}
    return Case.from_dict(
        {
            "name": f"floating-{shape}-s{ratio:g}-n{cells_per_diameter}-{scheme}-lift{lift:g}-absorbing{absorbing:g}",
            "domain": {"size": [width, HEIGHT], "cells": [round(width / dx), round(HEIGHT / dx)]},
            "boundary": {"left": "no-slip", "right": "no-slip", "bottom": "no-slip", "top": "open"},
            "water": {"region": f"y < {DEPTH}"},
            "time": {"end": end, "cfl": 0.3, "dt_max": dt_max},
            "solver": {"scheme": scheme},
            "body": [body_table(shape, ratio, (width / 2, DEPTH + RADIUS - draft + 2.0 * RADIUS * lift))],
            "output": {"every": end, "fields": False},
            **zones,
        }
    )


def measure(
    ratio: float,
    cells_per_diameter: int,
    scheme: str,
    end: float,
    dt_max: float,
    lift: float,
    out: Path,
    shape: str = "disc",
    periods: float = PERIODS,
    absorbing: float = 0.0,
) -> dict:
    """Run one body and return the numbers of the module docstring."""
    case = floating_case(ratio, cells_per_diameter, scheme, end, dt_max, lift, shape, absorbing)
    simulation = Simulation(case, out_dir=out / case.name, quiet=True)
    grid = simulation.grid
    inside_zones = np.abs(grid.xc - grid.lx / 2) < WIDTH / 2  # the tank less its absorbing zones
    log = {"t": [], "y": [], "v": [], "level": [], "fluid": []}

    def watch(simulation, report) -> None:
        bodies, state = simulation.ensemble.state, simulation.state
        far = inside_zones & (np.abs(grid.xc - bodies.X[0, 0]) > half_width(shape) + FAR * RADIUS)  # as it drifts
        log["t"].append(state.t)
        log["y"].append(float(bodies.X[0, 1]))
        log["v"].append(float(bodies.V[0, 1]))
        log["level"].append(float(column_heights(grid, state.water)[far].mean()))
        log["fluid"].append(float(max(np.abs(state.u).max(), np.abs(state.v).max())))

    simulation.observe(watch)
    summary = simulation.run()
    t, y, v, level, fluid = (np.array(log[key]) for key in ("t", "y", "v", "level", "fluid"))
    np.savetxt(
        out / case.name / "heave.csv",
        np.column_stack((t, y, v, level, fluid)),
        delimiter=",",
        header="t,y,v,level,fluid_speed",
        comments="",
    )
    draft = archimedes_draft(ratio, shape)
    last = t >= t[-1] - LAST
    settled = float(np.mean(level[last] - (y[last] - RADIUS)))
    period = heave_period(t, v)
    late = t >= periods * period
    return {
        "shape": shape,
        "ratio": ratio,
        "cells_per_diameter": cells_per_diameter,
        "scheme": scheme,
        "archimedes_draft": draft,
        "draft": settled,
        "error_over_diameter": (settled - draft) / (2.0 * RADIUS),
        "error_cells": (settled - draft) / grid.dx,
        "first_acceleration_over_g": v[0] / t[0] / G,
        "heave_period": period,
        "linear_heave_period": linear_heave_period(ratio, shape),
        "body_speed_last": float(np.max(np.abs(v[last]))),
        "body_speed_after_periods": float(np.max(np.abs(v[late]))) if late.any() else math.nan,
        "fluid_speed_last": float(np.max(fluid[last])),
        "water_volume_error": summary["water_volume_error"],
        "steps": summary["steps"],
        "wall_seconds": summary["wall_seconds"],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--shape", default="disc", choices=SHAPES)
    parser.add_argument("--ratios", type=float, nargs="+", default=[0.1, 0.3, 0.5, 0.7, 0.9])
    parser.add_argument("--cells-per-diameter", type=int, nargs="+", default=[10])
    parser.add_argument("--scheme", default="augmented-lagrangian", choices=["augmented-lagrangian", "projection"])
    parser.add_argument("--end", type=float, default=3.0, help="s simulated")
    parser.add_argument("--dt-max", type=float, default=0.002, help="s")
    parser.add_argument("--lift", type=float, default=0.0, help="release height above the draft, in sizes D")
    parser.add_argument("--periods", type=float, default=PERIODS, help="heave periods before the late |V|")
    parser.add_argument(
        "--absorbing", type=float, default=0.0, help="m of absorbing zone added at each end of the tank (0: closed)"
    )
    parser.add_argument("--out", type=Path, default=Path("out/floating-equilibrium"))
    args = parser.parse_args(argv)
    print(
        f"{'s':>4} {'n/D':>4} {'d exact':>8} {'draft':>8} {'err/D':>7} {'cells':>6} {'a0/g':>8} {'T (s)':>6}"
        f" {'T lin':>6} {'|V| last':>9} {'|V| late':>9} {'fluid':>7} {'vol err':>9} {'wall s':>7}"
    )
    rows = []
    for n in args.cells_per_diameter:
        for ratio in args.ratios:
            row = measure(
                ratio,
                n,
                args.scheme,
                args.end,
                args.dt_max,
                args.lift,
                args.out,
                args.shape,
                args.periods,
                args.absorbing,
            )
            rows.append(row)
            print(
                f"{ratio:>4g} {n:>4d} {row['archimedes_draft']:>8.5f} {row['draft']:>8.5f}"
                f" {100 * row['error_over_diameter']:>+6.2f}% {row['error_cells']:>+6.2f}"
                f" {row['first_acceleration_over_g']:>+8.4f} {row['heave_period']:>6.3f}"
                f" {row['linear_heave_period']:>6.3f} {row['body_speed_last']:>9.2e}"
                f" {row['body_speed_after_periods']:>9.2e}"
                f" {row['fluid_speed_last']:>7.3f} {row['water_volume_error']:>9.1e} {row['wall_seconds']:>7.1f}",
                flush=True,
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "floating-equilibrium.json").write_text(json.dumps(rows, indent=2))
    return 0 if all(passes(row) for row in rows) else 1


def passes(row: dict) -> bool:
    """The module docstring's bounds on one run."""
    draft_bound = 0.01 if row["cells_per_diameter"] >= 20 else 0.02
    late = row["body_speed_after_periods"]
    return (
        abs(row["error_over_diameter"]) <= draft_bound
        and (math.isnan(late) or late < REST_SPEED)
        and abs(row["water_volume_error"]) <= VOLUME_ERROR
    )
