"""blockwave against OpenFOAM interFoam and Gerris on interFoam's damBreak tank, in one run.

    .venv/bin/python benchmarks/peers/run_peers.py [--quick] [--groups 2268 7700 ...]
        [--codes interfoam gerris blockwave] [--scheme augmented-lagrangian projection]
        [--ranks 1 2] [--repeat 3] [--end 1.0] [--timeout 1800] [--set time.cfl=0.5 time.dt_max=0.01 ...]

The case is OpenFOAM's ``multiphase/interFoam/laminar/damBreak`` tutorial: tank 0.584 m
square, water column 0.1461 x 0.292 m at the left, a 0.024 x 0.048 m obstacle on the
floor at x = 0.292 m, water 1000 kg/m^3 / 1e-3 Pa s, air 1 kg/m^3 / 1.48e-5 Pa s, walls
no-slip, top open, 0 -> 1 s. Codes (installed from Debian's packages when missing,
``../shared/peers/README.md``):

* interFoam (OpenFOAM v1912) on each of ``--ranks`` (1: serial; 2: ``decomposePar``, the
  simple split into 2 slabs along x, then ``mpirun -np 2 interFoam -parallel``): the tutorial mesh (2268 cells,
  block-structured, non-uniform), the upstream damBreakFine mesh (7700) and both with every
  block's cell counts doubled in x and y (9072, 30800); the initial time step halves with the
  cell size.
* Gerris 20131206: ``gerris-dambreak.gfs`` (the same case, uniform 2^LEVEL grid) at
  64^2 and 128^2.
* blockwave: the shipped case ``dam-break-obstacle`` with ``domain.cells = [n, n]``, n
  the uniform square grid whose cell count is nearest the peer's (48^2 = 2304 for 2268,
  88^2 = 7744 for 7700, 95^2 = 9025 for 9072, 175^2 = 30625 for 30800, 64^2 and 128^2
  as Gerris), for each ``--scheme``. One 8^2 step first compiles Numba's kernels; the
  time loop (Simulation.advance) is timed in a child process. ``--set``
  passes case overrides to blockwave's runs; the shipped case steps at CFL 0.3 with
  ``dt <= 1 ms``, while the interFoam tutorial runs at its stability limit (maxCo 1,
  maxAlphaCo 1, maxDeltaT 1 s): ``--set time.cfl=0.5 time.dt_max=0.01`` runs blockwave
  at its own (the split VOF's CFL 0.5). The overrides are printed with the results.

Two times per run. ``wall_s``: the time loop — blockwave's ``Simulation.advance`` loop, the
``interFoam`` (or ``mpirun ... interFoam -parallel``) process, the ``gerris2D`` process.
``process_s``: the whole command a user runs, from start to exit, timed around the
subprocess with the Numba cache warm — ``blockwave run dam-break-obstacle --set ...`` (fields
every 0.05 s as interFoam writes them, no frames, the gauge plots and the checkpoint) and
``blockMesh; setFields; interFoam`` (2 ranks: ``blockMesh; setFields; decomposePar; mpirun -np 2
interFoam -parallel``; ``reconstructPar``, for the fronts, is not timed). ``--repeat N`` runs
each timed command N times and keeps the shortest (a shared machine's load only adds).

Each group of equal cell counts is one row per code and scheme: both times; their ratios to
serial interFoam's in the same group (and to interFoam's on 2 ranks: ``*_vs_interfoam_2``;
groups without interFoam, the Gerris grids: the ratio of cell-steps per second to interFoam's
at the nearest cell count); cell-steps per
second (cells x time steps / wall); the water-volume drift (V(end) - V(0)) / V(0) (for
blockwave also the share of V(0) that left through the open top, ``top_outflow``); the
water front at 0.2 and 0.4 s, defined alike for all codes as the largest x of a cell
centre with water fraction >= 0.5 (anywhere in the tank, so a jet over the obstacle
counts). Results: ``results/peers.csv`` and ``results/peers.md``. ``--quick`` runs the
2268 and 4096 groups to 0.4 s, a check of the whole chain in a few minutes.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
TUTORIAL = Path("/usr/share/doc/openfoam-examples/examples/multiphase/interFoam/laminar/damBreak/damBreak")
GERRIS_CASE = HERE / "gerris-dambreak.gfs"
GERRIS_SHIFT = 0.292  # Gerris' box is centred on the origin
FRONT_TIMES = (0.2, 0.4)
SCHEMES = ("augmented-lagrangian", "projection")
APT = {
    "interfoam": (["openfoam"], []),
    "gerris": (["gerris", "m4", "libgfs-dev", "pkg-config", "gcc", "libc6-dev"], ["--no-install-recommends"]),
}


@dataclass(frozen=True)
class Group:
    """Runs of equal cell count: interFoam mesh (refinement, doubling), Gerris level, blockwave n."""

    cells: int
    foam: tuple[str, int] | None
    gerris: int | None
    blockwave: int


GROUPS = {
    g.cells: g
    for g in (
        Group(2268, ("tutorial", 1), None, 48),
        Group(7700, ("fine", 1), None, 88),
        Group(4096, None, 6, 64),
        Group(9072, ("tutorial", 2), None, 95),
        Group(30800, ("fine", 2), None, 175),
        Group(16384, None, 7, 128),
    )
}


# ---------------------------------------------------------------- installing
def installed(code: str) -> bool:
    if code == "interfoam":
        return shutil.which("interFoam") is not None and TUTORIAL.is_dir()
    if shutil.which("gerris2D") is None or shutil.which("pkg-config") is None:
        return False
    return subprocess.run(["pkg-config", "--exists", "gerris2D"]).returncode == 0  # Gerris compiles its expressions


def install(code: str) -> None:
    """apt-get the code's Debian packages unless it is there already."""
    if installed(code):
        return
    packages, options = APT[code]
    print(f"installing {code}: apt-get install {' '.join(packages)}", flush=True)
    environment = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    subprocess.run(["apt-get", "update", "-qq"], check=True, env=environment)
    subprocess.run(["apt-get", "install", "-y", "-qq", *options, *packages], check=True, env=environment)


# ---------------------------------------------------------------- OpenFOAM
def foam_environment() -> dict:
    return {**os.environ, "WM_PROJECT_DIR": "/usr/share/openfoam"}


def foam_mesh(block_mesh: str, refinement: str, doubling: int) -> str:
    """The tutorial's blockMeshDict, with the upstream damBreakFine edits and/or doubled counts."""
    if refinement == "fine":
        for pattern, replacement in (
            (r"23 8", "46 10"),
            (r"19 8", "40 10"),
            (r"23 42(.*) 1 1\)", r"46 76\1 2 1)"),
            (r"4 42(.*) 1 1\)", r"4 76\1 2 1)"),
            (r"19 42(.*) 1 1\)", r"40 76\1 2 1)"),
        ):
            block_mesh = re.sub(pattern, replacement, block_mesh)
    return re.sub(
        r"(hex \([^)]*\)) \((\d+) (\d+) 1\)",
        lambda m: f"{m.group(1)} ({int(m.group(2)) * doubling} {int(m.group(3)) * doubling} 1)",
        block_mesh,
    )


def foam_field(path: Path) -> list:
    """The internalField of an ASCII OpenFOAM field file: floats, or tuples for vectors."""
    text = path.read_text()
    body = text[text.index("internalField") :]
    count = int(re.search(r"\n(\d+)\s*\n\(", body).group(1))
    values = body[body.index("(", body.index(f"\n{count}")) + 1 :]
    if values.lstrip().startswith("("):
        return [tuple(map(float, v.split())) for v in re.findall(r"\(([^()]*)\)", values)[:count]]
    return [float(v) for v in values.split(maxsplit=count)[:count]]


def fraction_summary(x: list[float], alpha: list[float], area: list[float]) -> tuple[float, float]:
    """(water volume, front = largest x of a cell centre with alpha >= 0.5)."""
    wet = [xi for xi, a in zip(x, alpha) if a >= 0.5]
    return sum(a * s for a, s in zip(alpha, area)), (max(wet) if wet else float("nan"))


DECOMPOSITION = """FoamFile {{ version 2.0; format ascii; class dictionary; object decomposeParDict; }}
numberOfSubdomains {ranks};
method simple;
coeffs {{ n ({ranks} 1 1); }}
"""  # Debian's OpenFOAM 1912 has only the stub of scotch: the simple split into slabs along x


def mpi_environment() -> dict:
    """OpenMPI's consent to run as root (the benchmark machine's user) and without a hostfile."""
    return {**foam_environment(), "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def foam_commands(ranks: int) -> list[list[str]]:
    """The commands a user runs for the case on ``ranks`` processes, in order."""
    if ranks == 1:
        return [["blockMesh"], ["setFields"], ["interFoam"]]
    return [
        ["blockMesh"],
        ["setFields"],
        ["decomposePar", "-force"],
        ["mpirun", "-np", str(ranks), "--oversubscribe", "interFoam", "-parallel"],
    ]


def run_foam_chain(case: Path, ranks: int, timeout: float) -> tuple[float, float]:
    """(the whole chain's wall time, the solver's) from a clean case folder."""
    for stale in [*case.glob("processor*"), *(d for d in case.iterdir() if re.fullmatch(r"[0-9.e-]+", d.name))]:
        if stale.name != "0":
            shutil.rmtree(stale)
    shutil.copy(case / "0" / "alpha.water.orig", case / "0" / "alpha.water")
    environment = mpi_environment()
    started = time.perf_counter()
    solver = 0.0
    for command in foam_commands(ranks):
        began = time.perf_counter()
        with open(case / f"log.{command[-1] if ranks == 1 else command[0]}", "w") as log:
            subprocess.run(
                command, cwd=case, env=environment, check=True, stdout=log, stderr=subprocess.STDOUT, timeout=timeout
            )
        if "interFoam" in command:
            solver = time.perf_counter() - began
    return time.perf_counter() - started, solver


def run_interfoam(group: Group, end: float, work: Path, timeout: float, ranks: int = 1, repeat: int = 1) -> dict:
    refinement, doubling = group.foam
    case = work / f"interfoam-{group.cells}-{ranks}"
    shutil.copytree(TUTORIAL, case)
    mesh = case / "system" / "blockMeshDict"
    mesh.write_text(foam_mesh(mesh.read_text(), refinement, doubling))
    control = case / "system" / "controlDict"
    delta = 1e-3 / (2 if refinement == "fine" else 1) / doubling
    text = re.sub(r"(deltaT\s+)[^;]+;", rf"\g<1>{delta:g};", control.read_text())
    control.write_text(re.sub(r"(endTime\s+)[^;]+;", rf"\g<1>{end:g};", text))
    (case / "system" / "decomposeParDict").write_text(DECOMPOSITION.format(ranks=ranks))
    timings = [run_foam_chain(case, ranks, timeout) for _ in range(repeat)]
    process, wall = min(t[0] for t in timings), min(t[1] for t in timings)
    environment = foam_environment()
    for tool in (
        *([["reconstructPar"]] if ranks > 1 else []),
        ["postProcess", "-func", "writeCellCentres", "-time", "0"],
        ["postProcess", "-func", "writeCellVolumes", "-time", "0"],
    ):
        subprocess.run(tool, cwd=case, env=environment, check=True, capture_output=True)
    log = case / ("log.interFoam" if ranks == 1 else "log.mpirun")
    steps = len(re.findall(r"^Time = ", log.read_text(), flags=re.M))
    x = [c[0] for c in foam_field(case / "0" / "C")]
    volume = foam_field(case / "0" / "V")
    depth = 0.146 * 0.1  # the mesh is one cell of 0.0146 m deep: areas are V / depth
    area = [v / depth for v in volume]

    def at(t: float) -> tuple[float, float]:
        return fraction_summary(x, foam_field(case / f"{t:g}" / "alpha.water"), area)

    v0, v1 = at(0)[0], at(end)[0]
    return {
        "cells": len(x),
        "grid": f"{refinement} mesh x{doubling}",
        "ranks": ranks,
        "steps": steps,
        "wall": wall,
        "process": process,
        "volume_drift": (v1 - v0) / v0,
        **{f"front_{t:g}": at(t)[1] for t in FRONT_TIMES if t <= end},
    }


# ---------------------------------------------------------------- Gerris
def run_gerris(group: Group, end: float, work: Path, timeout: float) -> dict:
    case = work / f"gerris-{group.cells}"
    case.mkdir()
    shutil.copy(GERRIS_CASE, case)
    started = time.perf_counter()
    done = subprocess.run(
        ["gerris2D", f"-DLEVEL={group.gerris}", f"-DTEND={end:g}", GERRIS_CASE.name],
        cwd=case,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    wall = time.perf_counter() - started
    (case / "log.gerris").write_text(done.stderr)
    if done.returncode:
        raise RuntimeError(f"gerris2D failed: {done.stderr[-500:]}")
    steps = int(re.search(r"Timing summary: (\d+) timesteps", done.stderr).group(1))
    sums = [float(line.split()[-1]) for line in (case / "water.dat").read_text().splitlines() if "sum:" in line]

    def front(t: float) -> float:
        rows = [
            line.split() for line in (case / f"snap-{t:3.1f}.txt").read_text().splitlines() if not line.startswith("#")
        ]
        wet = [float(r[0]) + GERRIS_SHIFT for r in rows if float(r[3]) >= 0.5]
        return max(wet) if wet else float("nan")

    n = 2**group.gerris
    return {
        "cells": n * n,
        "grid": f"{n}x{n}",
        "steps": steps,
        "wall": wall,
        "volume_drift": (sums[-1] - sums[0]) / sums[0],
        **{f"front_{t:g}": front(t) for t in FRONT_TIMES if t <= end},
    }


# ---------------------------------------------------------------- blockwave
def blockwave_worker(n: int, scheme: str, end: float, extra: list[str]) -> None:
    """Child process: run the case, print one JSON line per front time and at the end."""
    import numpy as np

    from blockwave.case import Case
    from blockwave.simulation import Simulation

    def simulation(cells: int, t_end: float) -> Simulation:
        overrides = [
            f"domain.cells=[{cells},{cells}]",
            f"time.end={t_end}",
            f"solver.scheme='{scheme}'",
            "output.fields=false",
            "output.frames=false",
            *extra,
        ]
        return Simulation(Case.load("dam-break-obstacle", overrides), out_dir=None, quiet=True)

    warm = simulation(8, 1e-3)
    warm.advance(warm.next_dt())  # compile
    run = simulation(n, end)
    grid = run.grid

    def volume() -> float:
        return float(run.state.water.sum() * grid.dx * grid.dy)

    def front() -> float:
        wet = np.nonzero(run.state.water.max(axis=1) >= 0.5)[0]
        return float(grid.xc[wet.max()]) if wet.size else float("nan")

    v0, started = volume(), time.perf_counter()
    for stop in [t for t in FRONT_TIMES if t < end] + [end]:
        while run.state.t < stop - 1e-12:
            run.advance(min(run.next_dt(), stop - run.state.t))
        print(
            json.dumps(
                {
                    "t": stop,
                    "front": front(),
                    "steps": run.state.step,
                    "wall": time.perf_counter() - started,
                    "drift": (volume() - v0) / v0,
                    "outflow": -float(run.water_inflow[0]) / v0,
                }
            ),
            flush=True,
        )


def blockwave_command(n: int, scheme: str, end: float, extra: list[str], out: Path) -> list[str]:
    """``blockwave run`` of the case as a user types it: fields as interFoam writes them, no frames."""
    overrides = [
        f"domain.cells=[{n},{n}]",
        f"solver.scheme={scheme}",
        f"time.end={end:g}",
        "output.frames=false",
        *extra,
    ]
    return [sys.executable, "-m", "blockwave", "run", "dam-break-obstacle", "--out", str(out), "--quiet"] + [
        item for override in overrides for item in ("--set", override)
    ]


def blockwave_process(n: int, scheme: str, end: float, extra: list[str], timeout: float, repeat: int) -> float:
    """The shortest of ``repeat`` wall times of the whole ``blockwave run`` process (Numba's cache warm)."""
    times = []
    with tempfile.TemporaryDirectory(prefix="blockwave-run-") as out:
        for _ in range(repeat):
            started = time.perf_counter()
            subprocess.run(
                blockwave_command(n, scheme, end, extra, Path(out)), check=True, timeout=timeout, capture_output=True
            )
            times.append(time.perf_counter() - started)
    return min(times)


def run_blockwave(group: Group, scheme: str, end: float, timeout: float, extra: list[str], repeat: int = 1) -> dict:
    n = group.blockwave
    command = [sys.executable, __file__, "--worker", str(n), scheme, str(end), *extra]
    runs = []
    for _ in range(repeat):
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
            lines = done.stdout
            note = "" if done.returncode == 0 else f"failed: {done.stderr.strip().splitlines()[-1]}"
        except subprocess.TimeoutExpired as expired:
            lines = (expired.stdout or b"").decode() if isinstance(expired.stdout, bytes) else (expired.stdout or "")
            note = f"stopped at the {timeout:g} s timeout"
        runs.append(([json.loads(line) for line in lines.splitlines() if line.startswith("{")], note))
        if note:
            break
    records, note = min(runs, key=lambda run: run[0][-1]["wall"] if run[0] and not run[1] else math.inf)
    process = None if note else blockwave_process(n, scheme, end, extra, timeout, repeat)
    if not records:
        return {"cells": n * n, "grid": f"{n}x{n}", "note": note or "no output"}
    last = records[-1]
    note = note or ""
    if last["t"] < end:
        note = f"{note}; reached t = {last['t']:g} s" if note else f"reached t = {last['t']:g} s"
    return {
        "cells": n * n,
        "grid": f"{n}x{n}",
        "steps": last["steps"],
        "wall": last["wall"],
        "process": process,
        "volume_drift": last["drift"],
        "top_outflow": last.get("outflow"),
        "end": last["t"],
        "note": note,
        **{f"front_{r['t']:g}": r["front"] for r in records if r["t"] in FRONT_TIMES},
    }


def scheme_runnable(scheme: str) -> str:
    """'' when blockwave accepts the scheme, else why not."""
    from blockwave.case import Case

    try:
        Case.load("dam-break-obstacle", [f"solver.scheme='{scheme}'"]).check_runnable()
    except Exception as error:  # noqa: BLE001 - any refusal is reported and the run goes on
        return str(error)
    return ""


# ---------------------------------------------------------------- table
COLUMNS = [
    "group",
    "code",
    "scheme",
    "grid",
    "cells",
    "end",
    "ranks",
    "steps",
    "wall_s",
    "process_s",
    "wall_vs_interfoam",
    "process_vs_interfoam",
    "wall_vs_interfoam_2",
    "process_vs_interfoam_2",
    "throughput_vs_interfoam",
    "cell_steps_per_s",
    "volume_drift",
    "top_outflow",
    "front_0.2",
    "front_0.4",
    "note",
]


def add_ratios(rows: list[dict]) -> None:
    """Times against serial interFoam's (and 2 ranks') in the same group, else throughput against
    the nearest serial interFoam."""
    foam = {r["group"]: r for r in rows if r["code"] == "interFoam" and r.get("ranks") == 1 and r.get("wall")}
    foam_2 = {r["group"]: r for r in rows if r["code"] == "interFoam" and r.get("ranks") == 2 and r.get("wall")}
    for row in rows:
        if row.get("steps") and row.get("wall"):
            row["cell_steps_per_s"] = row["cells"] * row["steps"] / row["wall"]
        for suffix, peers in (("", foam), ("_2", foam_2)):
            same = peers.get(row["group"])
            if row.get("cell_steps_per_s") and same and row.get("end") == same["end"]:
                row[f"wall_vs_interfoam{suffix}"] = row["wall"] / same["wall"]
                if row.get("process") and same.get("process"):
                    row[f"process_vs_interfoam{suffix}"] = row["process"] / same["process"]
    for row in rows:
        if not row.get("cell_steps_per_s") or not foam:
            continue
        same = foam.get(row["group"])
        nearest = same or min(foam.values(), key=lambda r: abs(r["cells"] - row["cells"]))
        row["throughput_vs_interfoam"] = row["cell_steps_per_s"] / nearest["cell_steps_per_s"]


def formatted(row: dict, key: str) -> str:
    value = row.get(key, "")
    if isinstance(value, float):
        return f"{value:.1e}" if key in ("volume_drift", "top_outflow") else f"{value:.3g}"
    return str(value).replace("|", "\\|")  # notes quote |u|


def write_results(rows: list[dict], stem: str, overrides: list[str]) -> None:
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / f"{stem}.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(formatted(r, k) for k in COLUMNS) + " |" for r in rows]
    if overrides:
        lines.append(f"\nblockwave overrides: `{' '.join(overrides)}`")
    (RESULTS / f"{stem}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


# ---------------------------------------------------------------- driver
def run_group(group: Group, args, work: Path) -> list[dict]:
    rows = []
    common = {"group": group.cells, "end": args.end}
    jobs = []
    if "interfoam" in args.codes and group.foam:
        for ranks in args.ranks:
            jobs.append(
                (
                    "interFoam",
                    f"PIMPLE/MULES, {ranks} rank{'s' if ranks > 1 else ''}",
                    lambda r=ranks: run_interfoam(group, args.end, work, args.timeout, r, args.repeat),
                )
            )
    if "gerris" in args.codes and group.gerris:
        jobs.append(("Gerris", "projection/VOF", lambda: run_gerris(group, args.end, work, args.timeout)))
    if "blockwave" in args.codes:
        for scheme in args.scheme:
            refusal = scheme_runnable(scheme)
            jobs.append(
                (
                    "blockwave",
                    scheme,
                    (lambda s=scheme: run_blockwave(group, s, args.end, args.timeout, args.set, args.repeat))
                    if not refusal
                    else (lambda r=refusal: {"note": f"not runnable yet: {r}"}),
                )
            )
    for code, scheme, job in jobs:
        print(f"[{group.cells} cells] {code} {scheme} ...", flush=True)
        try:
            result = job()
        except (subprocess.SubprocessError, RuntimeError, OSError) as error:
            result = {"note": f"failed: {error}"}
        rows.append({**common, "code": code, "scheme": scheme, "wall_s": None, **result})
        rows[-1]["wall_s"], rows[-1]["process_s"] = rows[-1].get("wall"), rows[-1].get("process")
        print(f"    {json.dumps({k: v for k, v in rows[-1].items() if k in COLUMNS})}", flush=True)
    return rows


def main() -> None:
    if len(sys.argv) >= 5 and sys.argv[1] == "--worker":
        blockwave_worker(int(sys.argv[2]), sys.argv[3], float(sys.argv[4]), sys.argv[5:])
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="groups 2268 and 4096 to 0.4 s")
    parser.add_argument("--groups", type=int, nargs="+", default=list(GROUPS), choices=list(GROUPS))
    parser.add_argument(
        "--codes", nargs="+", default=["interfoam", "gerris", "blockwave"], choices=["interfoam", "gerris", "blockwave"]
    )
    parser.add_argument("--scheme", nargs="+", default=list(SCHEMES), choices=list(SCHEMES))
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2], help="interFoam's MPI ranks, one run each")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each timed command; the shortest is kept")
    parser.add_argument("--end", type=float, default=1.0)
    parser.add_argument("--timeout", type=float, default=1800.0, help="seconds per run")
    parser.add_argument("--name", default="peers", help="results/NAME.csv and .md")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="case overrides for blockwave")
    args = parser.parse_args()
    if args.set:
        print(f"blockwave overrides: {' '.join(args.set)}", flush=True)
    if args.quick:
        args.groups, args.end, args.name = [2268, 4096], 0.4, f"{args.name}-quick"
    for code in {"interfoam", "gerris"} & set(args.codes):
        install(code)
    rows = []
    with tempfile.TemporaryDirectory(prefix="peers-") as work:
        for cells in args.groups:
            rows += run_group(GROUPS[cells], args, Path(work))
            add_ratios(rows)
            write_results(rows, args.name, args.set)  # after every group, so a stopped run keeps what it measured


if __name__ == "__main__":
    main()
