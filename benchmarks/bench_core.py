"""Core-solver throughput: cell-steps per second on the dam break, and where the time goes.

    .venv/bin/python benchmarks/bench_core.py [--sizes 128 256] [--steps 30]

For each square grid n x n (the Martin & Moyce column in a 5a x 5a tank), the
script runs the shipped `dam-break` case for a fixed number of steps after a
warm-up step (Numba compilation excluded) and prints cell-steps per second with
the split among matrix assembly, factorisation, augmented-Lagrangian iterations
and VOF advection. Absolute times drift on shared machines, so the same run
also times a yardstick: one SuperLU factorisation of the 5-point Laplacian on
the same grid, and reports the solver's cost per step in yardsticks.
"""

from __future__ import annotations

import argparse
import time

import scipy.sparse as sp
import scipy.sparse.linalg as spla

from blockwave.case import Case
from blockwave.simulation import Simulation

COLUMN = 0.05715  # Martin & Moyce column width a (m)


def laplacian_factor_seconds(n: int) -> float:
    one_d = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    eye = sp.identity(n)
    laplacian = (sp.kron(one_d, eye) + sp.kron(eye, one_d)).tocsc()
    started = time.perf_counter()
    spla.splu(laplacian)
    return time.perf_counter() - started


def measure(n: int, steps: int) -> dict:
    side = 5 * COLUMN
    case = Case.load("dam-break", [f"domain.cells=[{n},{n}]", f"domain.size=[{side},{side}]", "output.fields=false"])
    simulation = Simulation(case, out_dir=None, quiet=True)
    simulation.advance(simulation.next_dt())  # compile and warm up
    for key in simulation.timings:
        simulation.timings[key] = 0.0
    started = time.perf_counter()
    for _ in range(steps):
        simulation.advance(simulation.next_dt())
    wall = time.perf_counter() - started
    yardstick = min(laplacian_factor_seconds(n) for _ in range(3))
    return {
        "n": n,
        "steps": steps,
        "wall": wall,
        "cell_steps_per_second": n * n * steps / wall,
        "yardsticks_per_step": wall / steps / yardstick,
        **{key: value / wall for key, value in simulation.timings.items()},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[128, 256])
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()
    print(
        f"{'grid':>9} {'steps':>5} {'wall s':>8} {'cell-steps/s':>13} {'per step / LU(Laplacian)':>25}"
        f" {'assembly':>9} {'factor':>7} {'AL iter':>8} {'VOF':>6}"
    )
    for n in args.sizes:
        r = measure(n, args.steps)
        print(
            f"{n:>4}x{n:<4} {r['steps']:>5} {r['wall']:>8.2f} {r['cell_steps_per_second']:>13.3e} "
            f"{r['yardsticks_per_step']:>25.2f} {r['assembly']:>9.1%} {r['factorisation']:>7.1%} "
            f"{r['iterations']:>8.1%} {r['vof']:>6.1%}"
        )


if __name__ == "__main__":
    main()
