"""Linear-solver backends of the augmented Lagrangian on real dam-break matrices.

    .venv/bin/python benchmarks/bench_linear.py [--grids 128x128 256x128 256x256] [--steps 8]
        [--backends pardiso superlu ...] [--front-cells 64] [--front-end 0.1]

For each grid (the shipped ``dam-break`` case, Martin & Moyce column in a 5a x 5a tank
scaled to the grid's aspect) and each backend of :mod:`blockwave.flow.linsolve`, the
script runs one warm-up step (Numba compilation), then ``--steps`` steps from the same
start, and prints the time per step spent in the factorisation and the Uzawa
iterations (the solves and the divergence/pressure updates around them, the same work
for every backend), its ratio to ``superlu`` in the same run, the Uzawa iterations per
step, numerical factorisations and Krylov iterations, the largest relative residual
``|b - A x| / |b|`` over all solves, and how far the final velocity and water volume
are from ``superlu``'s. A second, longer run (``--front-cells``, to ``--front-end`` s)
compares the water front (largest x of a cell centre with C >= 0.5) and the volume.
The machine is shared, so only the ratios within one run mean anything.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from blockwave.case import Case
from blockwave.flow.linsolve import BACKENDS
from blockwave.simulation import Simulation

COLUMN = 0.05715  # Martin & Moyce column width a (m)
REFERENCE = "superlu"


class ResidualWatch:
    """Wraps a backend's solver and records the relative residual of every solve."""

    def __init__(self, solver):
        self.solver = solver
        self.worst = 0.0

    def factorize(self, matrix):
        factors = self.solver.factorize(matrix)
        watch = self

        class Checked:
            def solve(self, b, x0=None):
                x = factors.solve(b, x0)
                watch.worst = max(watch.worst, float(np.linalg.norm(matrix @ x - b) / np.linalg.norm(b)))
                return x

        return Checked()


def dam_break(nx: int, ny: int, backend: str) -> Simulation:
    side = 5 * COLUMN
    size = [side * nx / max(nx, ny), side * ny / max(nx, ny)]
    case = Case.load(
        "dam-break",
        [
            f"domain.cells=[{nx},{ny}]",
            f"domain.size=[{size[0]},{size[1]}]",
            "output.fields=false",
            f"solver.linear='{backend}'",
        ],
    )
    return Simulation(case, out_dir=None, quiet=True)


def front(simulation: Simulation) -> float:
    """Largest x of a cell centre holding at least half water."""
    grid = simulation.grid
    wet = np.nonzero(simulation.state.water.max(axis=1) >= 0.5)[0]
    return float(grid.xc[wet.max()]) if wet.size else float("nan")


def steps_run(nx: int, ny: int, backend: str, steps: int) -> dict:
    simulation = dam_break(nx, ny, backend)
    solver = simulation.scheme.settings.solver
    simulation.advance(simulation.next_dt())  # compile and warm up
    watch = simulation.scheme.settings.solver = ResidualWatch(solver)
    factorizations, krylov = solver.factorizations, solver.krylov_iterations
    spent = simulation.timings["factorisation"] + simulation.timings["iterations"]
    iterations = [simulation.advance(simulation.next_dt()).iterations for _ in range(steps)]
    spent = simulation.timings["factorisation"] + simulation.timings["iterations"] - spent
    return {
        "seconds": spent / steps,
        "uzawa": float(np.mean(iterations)),
        "factorizations": solver.factorizations - factorizations,
        "krylov": solver.krylov_iterations - krylov,
        "residual": watch.worst,
        "u": np.concatenate([simulation.state.u.ravel(), simulation.state.v.ravel()]),
        "volume": float(simulation.state.water.sum()),
    }


def front_run(cells: int, backend: str, end: float) -> tuple[float, float, float]:
    simulation = dam_break(cells, cells, backend)
    started = time.perf_counter()
    while simulation.state.t < end - 1e-12:
        simulation.advance(min(simulation.next_dt(), end - simulation.state.t))
    return (
        front(simulation),
        float(simulation.state.water.sum() * simulation.grid.dx * simulation.grid.dy),
        time.perf_counter() - started,
    )


def compare_grid(nx: int, ny: int, backends: list[str], steps: int) -> None:
    results = {backend: steps_run(nx, ny, backend, steps) for backend in backends}
    reference = results.get(REFERENCE, results[backends[0]])
    print(f"\n{nx}x{ny} ({(nx + 1) * ny + nx * (ny + 1)} unknowns), {steps} steps after one warm-up")
    print(
        f"{'backend':>14} {'s/step':>8} {'/superlu':>9} {'Uzawa':>6} {'LUs':>4} {'Krylov':>7} {'max residual':>13}"
        f" {'|du|/|u| vs ref':>16} {'dV/V vs ref':>12}"
    )
    for backend, r in results.items():
        du = np.max(np.abs(r["u"] - reference["u"])) / np.max(np.abs(reference["u"]))
        dv = abs(r["volume"] - reference["volume"]) / reference["volume"]
        print(
            f"{backend:>14} {r['seconds']:>8.3f} {r['seconds'] / reference['seconds']:>9.2f} {r['uzawa']:>6.1f}"
            f" {r['factorizations']:>4} {r['krylov']:>7} {r['residual']:>13.1e} {du:>16.1e} {dv:>12.1e}"
        )


def compare_fronts(cells: int, backends: list[str], end: float) -> None:
    print(f"\nfront and volume at t = {end:g} s, {cells}x{cells}")
    print(f"{'backend':>14} {'front x (m)':>12} {'water area (m^2)':>18} {'wall s':>8}")
    for backend in backends:
        x, area, wall = front_run(cells, backend, end)
        print(f"{backend:>14} {x:>12.5f} {area:>18.12f} {wall:>8.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", nargs="+", default=["128x128", "256x128", "256x256"])
    parser.add_argument("--steps", type=int, default=8)
    parser.add_argument("--backends", nargs="+", default=list(BACKENDS), choices=list(BACKENDS))
    parser.add_argument("--front-cells", type=int, default=64)
    parser.add_argument("--front-end", type=float, default=0.1)
    args = parser.parse_args()
    for grid in args.grids:
        nx, ny = (int(k) for k in grid.split("x"))
        compare_grid(nx, ny, args.backends, args.steps)
    compare_fronts(args.front_cells, args.backends, args.front_end)


if __name__ == "__main__":
    main()
