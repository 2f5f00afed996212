"""The augmented Lagrangian's Uzawa iteration on the damBreak tank: counts, time split, accuracy.

    .venv/bin/python benchmarks/bench_uzawa.py speed [--cells 48] [--end 0.3] [--repeats 2]
        [--variants "solver.acceleration=0 solver.linear=pardiso-refined" "" ...]
    .venv/bin/python benchmarks/bench_uzawa.py accuracy [--case dam-break-obstacle] [--steps 1 10 30]
        [--variants "solver.augmentation=1e5" ...]

``speed``: ``dam-break-obstacle`` at ``--cells``², ``time.cfl=0.9 time.dt_max=0.01``, to
``--end`` s, once per variant (case overrides separated by spaces; "" is the defaults), the
variants interleaved ``--repeats`` times in one process; per variant the fastest repeat's
time loop, steps, Uzawa iterations a step (mean, largest) and the seconds in assembly,
factorisation and iterations, and the time an iteration. ``accuracy``: the case with the
previous defaults (no mixing, one PARDISO refinement step), with the current ones, and with
the previous ones stopped at max|div u|·dt ≤ 1e-14 (the fixed point); after each of
``--steps`` steps the largest velocity and pressure differences relative to their maxima; each
of ``--variants`` (case overrides) is measured against that fixed point as well.
The machine may be shared, so only ratios within one run count.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from blockwave.case import Case
from blockwave.flow import lagrangian
from blockwave.simulation import Simulation

PREVIOUS = ("solver.acceleration=0", "solver.linear='pardiso-refined'")
FIXED_POINT = ("solver.tolerance=1e-14", "solver.max_iterations=400")


def _simulation(case: str, overrides) -> Simulation:
    overrides = ["output.fields=false", "output.frames=false", "solver.scheme='augmented-lagrangian'", *overrides]
    return Simulation(Case.load(case, overrides), out_dir=None, quiet=True)


class StepLog:
    """Wraps ``lagrangian.al_step`` and keeps (iterations, assembly, factorisation, iterations' seconds) a step."""

    def __init__(self):
        self.rows: list[tuple] = []
        self._step = lagrangian.al_step
        lagrangian.al_step = self

    def __call__(self, *args, **kwargs):
        result = self._step(*args, **kwargs)
        self.rows.append((result.iterations, result.t_assembly, result.t_factor, result.t_iterations))
        return result


def speed(args) -> None:
    tank = [f"domain.cells=[{args.cells},{args.cells}]", f"time.end={args.end}", "time.cfl=0.9", "time.dt_max=0.01"]
    warm = _simulation("dam-break-obstacle", ["domain.cells=[8,8]", "time.end=1e-3"])
    warm.advance(warm.next_dt())
    log, best = StepLog(), {}
    for _ in range(args.repeats):
        for variant in args.variants:
            log.rows.clear()
            run = _simulation("dam-break-obstacle", [*tank, *variant.split()])
            started = time.perf_counter()
            while run.state.t < args.end - 1e-12:
                run.advance(min(run.next_dt(), args.end - run.state.t))
            wall = time.perf_counter() - started
            if variant not in best or wall < best[variant][0]:
                best[variant] = (wall, run.state.step, np.array(log.rows))
    print(f"dam-break-obstacle {args.cells}², 0 -> {args.end} s, fastest of {args.repeats}")
    print(
        "| variant | time loop (s) | steps | its/step (max) | assembly | factorisation | iterations | ms an iteration |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for variant, (wall, steps, rows) in best.items():
        its, assembly, factor, iterating = rows[:, 0], rows[:, 1].sum(), rows[:, 2].sum(), rows[:, 3].sum()
        print(
            f"| {variant or 'defaults'} | {wall:.2f} | {steps} | {its.mean():.2f} ({its.max():.0f}) | {assembly:.2f} |"
            f" {factor:.2f} | {iterating:.2f} | {1e3 * iterating / its.sum():.3f} |"
        )


def _states(case: str, overrides, checkpoints) -> dict:
    run, states = _simulation(case, overrides), {}
    for step in range(1, max(checkpoints) + 1):
        run.advance(run.next_dt())
        if step in checkpoints:
            states[step] = (np.concatenate((run.state.u.ravel(), run.state.v.ravel())), run.state.p.copy())
    return states


def _difference(state, reference) -> str:
    (x, p), (x_ref, p_ref) = state, reference
    return f"{np.abs(x - x_ref).max() / np.abs(x_ref).max():.1e}, {np.abs(p - p_ref).max() / np.abs(p_ref).max():.1e}"


def accuracy(args) -> None:
    before, after = _states(args.case, PREVIOUS, args.steps), _states(args.case, [], args.steps)
    fixed = _states(args.case, [*PREVIOUS, *FIXED_POINT], args.steps)
    variants = {variant: _states(args.case, variant.split(), args.steps) for variant in args.variants}
    print(f"{args.case}: max|Δu|/max|u|, max|Δp|/max|p| against the run stopped at 1e-14")
    print(
        "| step | previous defaults | current defaults | previous vs current |" + "".join(f" {v} |" for v in variants)
    )
    print("| --- | --- | --- | --- |" + " --- |" * len(variants))
    for step in args.steps:
        print(
            f"| {step} | {_difference(before[step], fixed[step])} | {_difference(after[step], fixed[step])} |"
            f" {_difference(after[step], before[step])} |"
            + "".join(f" {_difference(states[step], fixed[step])} |" for states in variants.values())
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    timing = commands.add_parser("speed")
    timing.add_argument("--cells", type=int, default=48)
    timing.add_argument("--end", type=float, default=0.3)
    timing.add_argument("--repeats", type=int, default=2)
    timing.add_argument("--variants", nargs="+", default=[" ".join(PREVIOUS), ""])
    checking = commands.add_parser("accuracy")
    checking.add_argument("--case", default="dam-break-obstacle")
    checking.add_argument("--steps", type=int, nargs="+", default=[1, 10, 30])
    checking.add_argument("--variants", nargs="*", default=[], help="case overrides of further runs, each one string")
    args = parser.parse_args()
    speed(args) if args.command == "speed" else accuracy(args)


if __name__ == "__main__":
    main()
