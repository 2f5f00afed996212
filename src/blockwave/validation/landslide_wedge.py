"""Heinrich (1992)-type wedge slide (`landslide-wedge`): wedge displacement and free surface.

Runs the shipped case (``--set`` overrides pass through) into ``out/validation/landslide-wedge``
and writes ``landslide_wedge.png``: left, the wedge's displacement along the 45° slope against
time, with the frictionless slide in air ``s = ½ g sin θ t²`` for scale; right, the free
surface (the gauge definition of :mod:`blockwave.output.gauges`: water plus submerged solid) at
t = 0.5, 1.0, 1.5 s. Prints the displacement table and the gauge maxima.

Published data: Heinrich, P. (1992), J. Waterway, Port, Coastal, Ocean Eng. 118(3), 249-266,
measured the wedge's motion and free-surface profiles; later studies reproduce them (Abadie
et al. 2010, Coastal Eng. 57, 779-794, Figs. on the 2D wedge). Neither the paper nor a
digitised table of its curves was found in the sources searched for this script, so nothing
is plotted against it yet: when found, put the curves as CSV under ``src/blockwave/validation/data/``
(``t,s`` for the displacement; ``t,x,eta`` for the profiles) with their source in a header
comment, and add them to the two panels.

Usage: ``blockwave validate landslide-wedge [--set domain.cells=[90,40] ...]``
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from blockwave.case import Case  # noqa: E402
from blockwave.output.gauges import column_heights  # noqa: E402
from blockwave.output.vtk import read_cell_data, read_pvd  # noqa: E402
from blockwave.simulation import Simulation  # noqa: E402

SLOPE = math.radians(45.0)
PROFILE_TIMES = (0.5, 1.0, 1.5)
OUT = Path("out/validation/landslide-wedge")


def displacement_along_slope(run_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """Time and the wedge centroid's travel down the slope (m) from ``bodies.csv`` (body 1)."""
    rows = np.loadtxt(run_dir / "bodies.csv", delimiter=",", skiprows=1, ndmin=2)
    wedge = rows[rows[:, 1] == 1]
    down_slope = np.array([math.cos(SLOPE), -math.sin(SLOPE)])
    travel = (wedge[:, 2:4] - wedge[0, 2:4]) @ down_slope
    return wedge[:, 0], travel


def surface_profiles(run_dir: Path, grid) -> list[tuple[float, np.ndarray]]:
    """(t, free-surface elevation per cell column, the gauges' definition: water plus the
    solid below the surface) of the snapshots nearest to PROFILE_TIMES."""
    snapshots = read_pvd(run_dir / "fields.pvd")
    times = np.array([t for t, _ in snapshots])
    profiles = []
    for wanted in PROFILE_TIMES:
        if wanted <= times[-1] + 1e-9:
            t, path = snapshots[int(np.argmin(np.abs(times - wanted)))]
            cells = read_cell_data(path)
            profiles.append((t, column_heights(grid, cells["water"], cells["solid"])))
    return profiles


def plot(run_dir: Path, grid, gravity: float) -> Path:
    t, travel = displacement_along_slope(run_dir)
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    left.plot(t, travel, label="blockwave")
    left.plot(t, 0.5 * gravity * math.sin(SLOPE) * t**2, "k--", lw=0.8, label="frictionless, in air")
    left.set(xlabel="t (s)", ylabel="displacement along the slope (m)", title="wedge")
    left.legend()
    for time, heights in surface_profiles(run_dir, grid):
        right.plot(grid.xc, heights, label=f"t = {time:.2f} s")
    right.set(xlabel="x (m)", ylabel="free-surface elevation (m)", title="free surface", ylim=(0.6, 1.4))
    right.legend()
    figure.tight_layout()
    target = run_dir / "landslide_wedge.png"
    figure.savefig(target, dpi=120)
    plt.close(figure)
    return target


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="blockwave validate landslide-wedge", description=__doc__.splitlines()[0])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="case override")
    args = parser.parse_args(argv)
    case = Case.load("landslide-wedge", args.set)
    summary = Simulation(case, out_dir=OUT).run()
    t, travel = displacement_along_slope(OUT)
    print("t (s)   travel (m)   frictionless in air (m)")
    for wanted in np.arange(0.1, t[-1] + 1e-9, 0.1):
        k = int(np.argmin(np.abs(t - wanted)))
        print(f"{t[k]:6.3f}  {travel[k]:9.4f}  {0.5 * 9.81 * math.sin(SLOPE) * t[k] ** 2:9.4f}")
    print(f"status {summary['status']}, energy transfer ratio {summary['energy']['energy_transfer_ratio']:.3g}")
    print(f"wrote {plot(OUT, case.grid(), -case.physics.gravity[1])}")
    return 0 if summary["status"] == "ok" else 1
