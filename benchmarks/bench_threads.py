"""Projection throughput on 1 and 2 threads: cell-steps per second of the dam break at 512 x 256
from two run lengths, so the start-up (imports, the cached kernels' loading, the first steps from
rest) cancels, and the speed-up from 1 to 2 threads.

For each thread count, each threading layer of ``--layers`` (``NUMBA_THREADING_LAYER``:
``default``, TBB where it loads (blockwave.threads), ``omp``, ``workqueue``) and each OpenMP wait
policy of ``--wait-policies`` (OpenMP's alone) a child process with ``NUMBA_NUM_THREADS`` set
runs the shipped ``dam-break`` case on ``--cells`` and times the wall clock at ``--steps`` N1
and N2 steps from the start of its time loop; the rate is
``cells (N2 - N1) / (t(N2) - t(N1))``. The children run one after another, ``--repeats`` times
each, interleaved, and the best of each is kept (the least disturbed by other processes). The
answers are the same on every thread count (blockwave.threads): the children's final digests are
printed to show it. On a loaded machine the speed-up says more about the load than the code: the
load average is printed with the table.

    .venv/bin/python benchmarks/bench_threads.py
    .venv/bin/python benchmarks/bench_threads.py --threads 1 2 4 --layers default omp --wait-policies passive active
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = """
import hashlib, json, sys, time
import numpy as np
from blockwave.case import Case
from blockwave.simulation import Simulation
nx, ny, short, long = (int(a) for a in sys.argv[1:5])
case = Case.load("dam-break", [f"domain.cells=[{nx},{ny}]", 'solver.scheme="projection"', "time.end=10",
                               "output.fields=false", "output.frames=false"])
simulation = Simulation(case, quiet=True)
started, marks = time.perf_counter(), {}
for step in range(1, long + 1):
    simulation.advance(simulation.next_dt())
    if step in (short, long):
        marks[step] = time.perf_counter() - started
flow = simulation.state
digest = hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in (flow.u, flow.v, flow.p, flow.water)))
import numba
print(json.dumps({"threads": numba.get_num_threads(), "layer": numba.threading_layer(), "marks": marks,
                  "digest": digest.hexdigest()[:16]}))
"""


def measure(threads: int, layer: str, policy: str, cells: tuple[int, int], steps: tuple[int, int]) -> dict:
    environment = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "NUMBA_THREADING_LAYER": layer}
    environment["OMP_WAIT_POLICY"] = policy
    arguments = [str(n) for n in (*cells, *steps)]
    child = subprocess.run([sys.executable, "-c", CHILD, *arguments], capture_output=True, text=True, env=environment)
    if child.returncode != 0:
        raise SystemExit(f"bench_threads: the child on {threads} threads failed: {child.stderr.strip()[-500:]}")
    row = json.loads(child.stdout.splitlines()[-1])
    short, long = steps
    row["rate"] = cells[0] * cells[1] * (long - short) / (row["marks"][str(long)] - row["marks"][str(short)])
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--layers", nargs="+", default=["default"], help="NUMBA_THREADING_LAYER of the children")
    parser.add_argument("--wait-policies", nargs="+", default=["passive"], help="OMP_WAIT_POLICY of the children")
    parser.add_argument("--cells", type=int, nargs=2, default=[512, 256])
    parser.add_argument("--steps", type=int, nargs=2, default=[10, 40], help="the two run lengths N1 < N2")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    variants = [(layer, policy) for layer in args.layers for policy in args.wait_policies]
    best: dict[tuple[str, str, int], dict] = {}
    for _ in range(args.repeats):
        for layer, policy in variants:
            for threads in args.threads:
                row = measure(threads, layer, policy, tuple(args.cells), tuple(args.steps))
                key = (layer, policy, threads)
                if key not in best or row["rate"] > best[key]["rate"]:
                    best[key] = row
    print(f"{'layer':>9} {'policy':>8} {'threads':>7} {'cell-steps/s':>13} {'speed-up':>9} {'digest':>17}")
    for (layer, policy, threads), row in best.items():
        speed_up = row["rate"] / best[layer, policy, args.threads[0]]["rate"]
        used = f"{layer}={row['layer']}" if layer == "default" else layer
        print(f"{used:>9} {policy:>8} {threads:>7} {row['rate']:>13.3e} {speed_up:>9.2f} {row['digest']:>17}")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
