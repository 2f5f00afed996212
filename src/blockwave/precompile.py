"""``python -m blockwave.precompile``: fill Numba's cache with the kernels the shipped runs use.

A kernel compiles the first time a process calls it with no entry for it in Numba's cache
(:mod:`blockwave.compiling`): without this step, the first run after an install spends its
first minute or two compiling. The install step of ``make demo`` and ``make test`` runs this
module, which runs the first steps of shipped cases that together reach the kernels of a run:

* ``landslide-discs`` (``make demo``'s case) to 0.35 s, past the first collision drive: the
  projection, discs in resting contact on a slope, polygon obstacles, an absorbing zone,
  gauges, fields, frames and the movie;
* ``dam-break-obstacle`` with the augmented Lagrangian (the paper's scheme, the default of a
  case that names none).

Each case runs in a child process (``blockwave run ... --quiet`` into a temporary folder), as
many at once as there are cores: kernels compile on one core, so two children on two cores
take the time of the longer one. A case that fails prints its error and the exit status
is 1; the cache keeps whatever compiled.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

RUNS = {  # shipped case -> overrides: the first steps, with every output on
    "landslide-discs": ["time.end=0.35"],  # to the first drive of a collision (t = 0.14-0.31 s)
    "dam-break-obstacle": ["solver.scheme=augmented-lagrangian", "domain.cells=[24,24]", "time.end=0.005"],
}


def _run(name: str, overrides: list[str], folder: str) -> tuple[str, subprocess.CompletedProcess]:
    settings = [item for override in overrides for item in ("--set", override)]
    command = [sys.executable, "-m", "blockwave", "run", name, "--out", os.path.join(folder, name), "--quiet"]
    return name, subprocess.run([*command, *settings], capture_output=True, text=True)


def main() -> int:
    print("blockwave: compiling kernels into Numba's cache, once per install", file=sys.stderr, flush=True)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="blockwave-precompile-") as folder:
        with ThreadPoolExecutor(max_workers=max(1, min(len(RUNS), os.cpu_count() or 1))) as pool:
            done = list(pool.map(lambda item: _run(*item, folder), RUNS.items()))
    failed = [(name, run) for name, run in done if run.returncode != 0]
    for name, run in failed:
        print(f"blockwave: precompile: {name} exited {run.returncode}: {run.stderr.strip()[-300:]}", file=sys.stderr)
    print(f"blockwave: kernels compiled in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
