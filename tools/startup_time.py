"""Start-up of ``blockwave run``: a one-step 16 x 12 run, timed as a user feels it.

    python tools/startup_time.py [TREE] [--runs 5]

For each of three runs of ``dam-break-obstacle`` at 16 x 12 cells to t = 1 ms (the augmented
Lagrangian with the case's outputs; the projection with them; the projection with no frames,
fields or gauges), ``--runs`` processes of ``blockwave run`` from the source tree ``TREE``
(default: this one, its Numba cache as it is: run once first to time a warm start), and prints
the medians of: the wall time from the start of the process to its first step (a wrapper
around ``Simulation.advance`` records it), the whole process's wall time, and its CPU time
(user + sys), with the load average at the end.

Beside them, the floor any Numba program of this kind stands on: a process that imports
NumPy and Numba and calls one ``@njit(cache=True)`` kernel of three lines from a warm cache
(``numba floor``; its first step is the kernel's call), the same process loading the kernel
as a run does, through :mod:`blockwave.kernel_cache` (``numba floor, light loader``: without
the typing and lowering registries that Numba's own loader refreshes first, where
``numba.np.arraymath`` imports ``scipy.linalg`` for BLAS), and the process importing NumPy
alone (``numpy alone``). The floor processes end as ``blockwave`` does, freezing the heap first
(``gc.freeze()``, :func:`blockwave.cli.command_line`), so that the interpreter's finalisation
does not collect it. The trees' modules are timed with the bytecode they have: ``make`` compiles
it at install, which an environment with ``PYTHONDONTWRITEBYTECODE`` set never writes itself.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FIRST_STEP = """
import sys, time
from blockwave import cli, simulation
advance = simulation.Simulation.advance
def first(self, dt):
    if not hasattr(first, "at"):
        first.at = time.time()
        print(f"FIRST STEP {first.at!r}", file=sys.stderr)
    return advance(self, dt)
simulation.Simulation.advance = first
cli.command_line()
"""
FLOOR_KERNEL = """
import numba
@numba.njit(cache=True)
def total(a):
    s = 0.0
    for x in a:
        s += x
    return s
"""
FLOOR = """
import sys, time
import numpy as np
if sys.argv[1] == "light":
    from blockwave.kernel_cache import load_kernels_lightly
    load_kernels_lightly()
if sys.argv[1] in ("numba", "light"):
    import kernel
    kernel.total(np.ones(3))
print(f"FIRST STEP {time.time()!r}", file=sys.stderr)
import gc
gc.freeze()
"""
NO_OUTPUTS = ["output.frames=false", "output.fields=false", "output.gauges=[]"]
RUNS = {
    "augmented Lagrangian, the case's outputs": [],
    "projection, the case's outputs": ["solver.scheme=projection"],
    "projection, no frames, fields or gauges": ["solver.scheme=projection", *NO_OUTPUTS],
}


def timed_run(tree: Path, overrides: list[str], out: Path) -> tuple[float, float, float]:
    """(to the first step, whole process, CPU) of one run, in seconds."""
    settings = ["domain.cells=[16,12]", "time.end=1e-3", *overrides]
    arguments = ["run", "dam-break-obstacle", "--out", str(out), "--quiet"]
    arguments += [item for setting in settings for item in ("--set", setting)]
    environment = {**os.environ, "PYTHONPATH": str(tree / "src")}
    return _timed([sys.executable, "-c", FIRST_STEP, *arguments], environment)


def timed_floor(folder: Path, which: str, tree: Path) -> tuple[float, float, float]:
    """(to the kernel's call, whole process, CPU) of the floor process (module docstring)."""
    (folder / "kernel.py").write_text(FLOOR_KERNEL)
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(folder), str(tree / "src")])}
    return _timed([sys.executable, "-c", FLOOR, which], environment)


def _timed(command: list[str], environment: dict) -> tuple[float, float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.time()
    done = subprocess.run(command, capture_output=True, text=True, env=environment, check=True)
    whole = time.time() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    first = float(done.stderr.split("FIRST STEP ")[1].split()[0]) - started
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return first, whole, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tree", nargs="?", type=Path, default=Path(__file__).resolve().parent.parent)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="startup-") as out:
        timed_floor(Path(out), "numba", args.tree)  # compiles the kernel into its cache
        runs = {
            label: lambda overrides=overrides: timed_run(args.tree, overrides, Path(out))
            for label, overrides in RUNS.items()
        }
        runs["numba floor"] = lambda: timed_floor(Path(out), "numba", args.tree)
        if (args.tree / "src" / "blockwave" / "kernel_cache.py").is_file():
            runs["numba floor, light loader"] = lambda: timed_floor(Path(out), "light", args.tree)
        runs["numpy alone"] = lambda: timed_floor(Path(out), "numpy", args.tree)
        for label, run in runs.items():
            first, whole, cpu = (statistics.median(column) for column in zip(*(run() for _ in range(args.runs))))
            load = " ".join(Path("/proc/loadavg").read_text().split()[:3])
            record = {"run": label, "first_step_s": first, "whole_s": whole, "cpu_s": cpu, "load": load}
            print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
