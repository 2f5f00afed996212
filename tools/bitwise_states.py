"""Bit-for-bit check of the solver's states across a change of code.

Runs ``STEPS`` steps of each captured case with both flow schemes and digests (SHA-256)
the raw bytes of everything that evolves: u, v, p, the water fraction, the clock, and
every body's centre, velocity, angle and spin. Two revisions give the same numbers bit
for bit when their digests are equal.

    python tools/bitwise_states.py                     # print the digests of this tree
    python tools/bitwise_states.py --base REV          # the same for REV (a git worktree) and compare
    python tools/bitwise_states.py --json > FILE       # keep the digests ...
    python tools/bitwise_states.py --base FILE         # ... and compare with them later

Digests depend on the machine (CPU kernels, MKL build), so compare two revisions on one
machine, as ``--base`` does; the linear solver runs on one thread (``MKL_NUM_THREADS=1``)
since PARDISO's bits depend on its thread count, so digests made on machines of different
cores still compare.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parent.parent
# label → case: a shipped case by name, or a frozen copy where the shipped case has moved on. The
# labels key the digests, so a stored digest file keeps comparing the same numerics. The
# landslide's short tank (120 x 60 cells, 12 discs, the augmented Lagrangian's penalty and
# collisions from resting contact) is frozen in tests/data: the shipped landslide-discs is a flume.
CASES = {
    "dam-break-obstacle": "dam-break-obstacle",
    "disc-water-entry": "disc-water-entry",
    "landslide-discs": str(REPOSITORY / "tests" / "data" / "landslide-discs-tank.toml"),
}
SCHEMES = ("augmented-lagrangian", "projection")
STEPS = 100


def _digest(arrays) -> str:
    import numpy as np

    digest = hashlib.sha256()
    for array in arrays:
        digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return digest.hexdigest()


def capture(steps: int) -> dict[str, str]:
    """Digest of the state after ``steps`` steps, per ``case/scheme``."""
    from blockwave.case import Case
    from blockwave.simulation import Simulation

    digests = {}
    for name, source in CASES.items():
        for scheme in SCHEMES:
            simulation = Simulation(Case.load(source, [f"solver.scheme={scheme!r}".replace("'", '"')]), quiet=True)
            for _ in range(steps):
                simulation.advance(simulation.next_dt())
            flow, bodies = simulation.state, simulation.ensemble.state
            digests[f"{name}/{scheme}"] = _digest(
                [flow.u, flow.v, flow.p, flow.water, [flow.t, flow.dt], bodies.X, bodies.V, bodies.angle, bodies.omega]
            )
    return digests


def capture_in(revision: str, steps: int) -> dict[str, str]:
    """The digests of ``revision``, run from a temporary git worktree by this script."""
    with tempfile.TemporaryDirectory() as folder:
        tree = Path(folder) / "tree"
        subprocess.run(
            ["git", "-C", str(REPOSITORY), "worktree", "add", "--detach", str(tree), revision],
            check=True,
            capture_output=True,
        )
        try:
            environment = {**os.environ, "PYTHONPATH": str(tree / "src")}
            run = subprocess.run(
                [sys.executable, __file__, "--steps", str(steps), "--json"],
                env=environment,
                check=True,
                capture_output=True,
                text=True,
                cwd=tree,
            )
            return json.loads(run.stdout)
        finally:
            subprocess.run(["git", "-C", str(REPOSITORY), "worktree", "remove", "--force", str(tree)], check=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--base", help="git revision (run from a temporary worktree) or JSON file of digests to compare with"
    )
    parser.add_argument("--steps", type=int, default=STEPS)
    parser.add_argument("--json", action="store_true", help="print the digests as JSON only")
    arguments = parser.parse_args()
    os.environ.setdefault("MKL_NUM_THREADS", "1")
    here = capture(arguments.steps)
    if arguments.json:
        print(json.dumps(here))
        return 0
    base = None
    if arguments.base:
        stored = Path(arguments.base)
        base = json.loads(stored.read_text()) if stored.is_file() else capture_in(arguments.base, arguments.steps)
    same = True
    for key, digest in here.items():
        verdict = ""
        if base is not None:
            verdict = "same bits" if base.get(key) == digest else f"DIFFERS from {arguments.base}"
            same &= base.get(key) == digest
        print(f"{key:40s} {digest[:16]}  {verdict}")
    if base is not None:
        print(f"{len(here)} states after {arguments.steps} steps:", "all bit for bit" if same else "some differ")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
