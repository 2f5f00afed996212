"""Scaling of both flow schemes on the dam break: cell-steps per second, iterations per
step and the time split per stage, from 64 x 32 to 1024 x 512 cells.

The shipped dam-break case (5a x 2.5a tank, so nx = 2 ny and square cells) is run for
``--warmup`` steps (compilation, first steps from rest), then ``--steps`` timed steps,
at each size. The augmented Lagrangian factorises a coupled velocity matrix every step
(SuperLU, ~N^1.5): it is run only up to ``--al-max`` cells in x (default 256, i.e.
256 x 128, ~1 s per factorisation; 512 x 256 takes ~10 s per step). Stages:

* predictor/assembly: projection — explicit convection, viscosity and the Poisson
  right-hand side; AL — assembly of the momentum matrix;
* setup/factor: projection — multigrid coupling restriction and coarsest factor; AL —
  the SuperLU factorisation;
* iterations: projection — multigrid-preconditioned CG and the correction; AL — the
  Uzawa iterations;
* vof, bodies: as the time loop records them; other: the rest of a step (materials
  mixing, time-step choice, bookkeeping).

Measured (2 cores, one run, 20 steps each after 3): projection 64 x 32 2.8e6, 128 x 64 1.8e6,
256 x 128 3.5e6, 512 x 256 3.1e6, 1024 x 512 2.9e6 cell-steps/s, 6.0-8.3 multigrid iterations a
step (bounded as the cells grow, so the cost per step is linear in the cells); at 512 x 256
predictor 8 %, multigrid set-up 3 %, CG iterations 71 %, VOF 8 %, other 10 %. Augmented
Lagrangian 64 x 32 1.8e5, 128 x 64 2.0e5, 256 x 128 1.3e5 cell-steps/s, 6-10 Uzawa iterations;
at 256 x 128 factorisation 45 %, iterations 50 % (PARDISO's substitutions).

    .venv/bin/python benchmarks/bench_scaling.py                     # full table
    .venv/bin/python benchmarks/bench_scaling.py --sizes 512 --schemes projection
"""

from __future__ import annotations

import argparse
import time

from blockwave.case import Case
from blockwave.simulation import Simulation

STAGES = ("assembly", "factorisation", "iterations", "vof", "bodies")
LABELS = ("predict/asm", "setup/factor", "iterations", "vof", "bodies", "other")


def measure(scheme: str, nx: int, steps: int, warmup: int) -> dict:
    ny = nx // 2
    case = Case.load(
        "dam-break",
        [
            f"domain.cells=[{nx},{ny}]",
            f"solver.scheme={scheme}",
            "time.end=10",
            "output.fields=false",
            "output.frames=false",
        ],
    )
    simulation = Simulation(case, quiet=True)
    for _ in range(warmup):
        simulation.advance(simulation.next_dt())
    before = dict(simulation.timings)
    iterations = 0
    started = time.perf_counter()
    for _ in range(steps):
        iterations += simulation.advance(simulation.next_dt()).iterations
    wall = time.perf_counter() - started
    split = [simulation.timings[name] - before[name] for name in STAGES]
    split.append(wall - sum(split))
    return {
        "scheme": scheme,
        "cells": nx * ny,
        "size": f"{nx}x{ny}",
        "rate": nx * ny * steps / wall,
        "iterations": iterations / steps,
        "step_s": wall / steps,
        "split": [s / wall for s in split],
    }


def format_row(row: dict) -> str:
    split = " ".join(f"{100 * s:>11.1f}%" for s in row["split"])
    return (
        f"{row['scheme']:>20} {row['size']:>10} {row['cells']:>8} {row['rate']:>12.3e} {row['step_s']:>9.4f}"
        f" {row['iterations']:>7.1f} {split}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 128, 256, 512, 1024], help="nx (ny = nx/2)")
    parser.add_argument("--schemes", nargs="+", default=["projection", "augmented-lagrangian"])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--warmup", type=int, default=3)
    parser.add_argument("--al-max", type=int, default=256, help="largest nx run with the augmented Lagrangian")
    args = parser.parse_args()
    head = f"{'scheme':>20} {'cells':>10} {'N':>8} {'cell-st/s':>12} {'s/step':>9} {'its':>7} " + " ".join(
        f"{label:>12}" for label in LABELS
    )
    print(head)
    print("-" * len(head))
    for scheme in args.schemes:
        for nx in args.sizes:
            if scheme == "augmented-lagrangian" and nx > args.al_max:
                continue
            print(format_row(measure(scheme, nx, args.steps, args.warmup)), flush=True)


if __name__ == "__main__":
    main()
