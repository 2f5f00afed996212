"""Schäfer & Turek DFG 2D-2 (time-periodic flow past a cylinder, Re = 100): the wake's Strouhal
number and the largest drag and lift coefficients on a sequence of grids, against the
benchmark's bands.

The geometry, fluid and boundaries of the shipped case ``cylinder-dfg`` (2.2 x 0.41 channel,
disc r = 0.05 at (0.2, 0.2), ρ = 1, μ = 1e-3, open outflow) with the benchmark's inflow
``u = 4 Um y (0.41 − y) / 0.41²``, Um = 1.5 m/s: mean inflow U = 1 m/s and
Re = U D / ν = 100, where the wake sheds vortices periodically (Schäfer & Turek 1996,
"Benchmark computations of laminar flow around a cylinder", Notes Numer. Fluid Mech. 52, 547).
Each run starts from rest at D/dx = n (cells [22 n, 4.1 n], :func:`~.dfg_cylinder.cells_for`)
and measures, from the obstacle's force in ``bodies.csv`` (the momentum the Brinkman term takes
out of the fluid):

* cD(t) = 2 F_x / (ρ U² D), cL(t) = 2 F_y / (ρ U² D);
* the periodic window: the whole lift periods, zero up-crossing to zero up-crossing of
  cL − mean(cL), after ``--settle`` seconds (the shedding has set in by 2–3 s from rest);
* St = D f / U with f the inverse of the mean period, cD_max, cL_max, the mean cD and the lift
  amplitude (max − min)/2 over the window.

:data:`BANDS` are the benchmark's intervals (its Table 4, from the participants' converged
results): cD_max 3.22–3.24, cL_max 0.99–1.01, St 0.295–0.305. Writes ``wake.csv`` (one row per
resolution), ``wake.png`` (the coefficients over time and St, cD_max, cL_max against D/dx
with the bands) and the runs under ``runs/`` in ``--out``, and prints the table; exits 0 when
every run finished.

    blockwave validate cylinder-wake --resolutions 10 20 40
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

from ..case import Case
from ..simulation import Simulation
from .dfg_cylinder import cells_for

U_MEAN, DIAMETER, DENSITY = 1.0, 0.1, 1.0
INFLOW = '{ side = "left", u = "4*1.5*y*(0.41-y)/0.41**2", v = "0" }'
BANDS = {"cD_max": (3.22, 3.24), "cL_max": (0.99, 1.01), "St": (0.295, 0.305)}
COLUMNS = [
    "D/dx",
    "nx",
    "ny",
    "scheme",
    "steps",
    "wall_s",
    "periods",
    "St",
    "cD_max",
    "cD_mean",
    "cL_max",
    "cL_amplitude",
]


def periodic_coefficients(t: np.ndarray, cd: np.ndarray, cl: np.ndarray, settle: float) -> dict:
    """St, cD_max, cD_mean, cL_max and the lift amplitude over the whole lift periods after
    ``settle`` (module docstring); NaN with ``periods`` 0 when fewer than two periods."""
    after = t >= settle
    t, cd, cl = t[after], cd[after], cl[after]
    lift = cl - cl.mean()
    rising = np.where((lift[:-1] < 0.0) & (lift[1:] >= 0.0))[0]
    crossings = t[rising] - lift[rising] * (t[rising + 1] - t[rising]) / (lift[rising + 1] - lift[rising])
    if len(crossings) < 3:
        return {"periods": 0, **{key: float("nan") for key in ("St", "cD_max", "cD_mean", "cL_max", "cL_amplitude")}}
    window = (t >= crossings[0]) & (t <= crossings[-1])
    period = (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    sampled = t[window]
    return {
        "periods": len(crossings) - 1,
        "St": float(DIAMETER / (period * U_MEAN)),
        "cD_max": float(cd[window].max()),
        "cD_mean": float(np.trapezoid(cd[window], sampled) / (sampled[-1] - sampled[0])),
        "cL_max": float(cl[window].max()),
        "cL_amplitude": float(0.5 * (cl[window].max() - cl[window].min())),
    }


def force_coefficients(run_dir: Path, obstacle_id: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t, cD(t), cL(t) of the obstacle ``obstacle_id`` from the run's ``bodies.csv``."""
    with open(run_dir / "bodies.csv", newline="") as handle:
        rows = [row for row in csv.DictReader(handle) if int(row["id"]) == obstacle_id and float(row["t"]) > 0.0]
    scale = 2.0 / (DENSITY * U_MEAN**2 * DIAMETER)
    t = np.array([float(row["t"]) for row in rows])
    return t, scale * np.array([float(row["fx"]) for row in rows]), scale * np.array([float(row["fy"]) for row in rows])


def measure(resolution: int, out_dir: Path, scheme: str, end: float, settle: float) -> dict:
    """Run the benchmark at D/dx = ``resolution`` and return its row of the table (COLUMNS)."""
    nx, ny = cells_for(resolution)
    overrides = [
        f"boundary.inflow={INFLOW}",
        f"domain.cells=[{nx},{ny}]",
        f"solver.scheme={scheme}",
        f"time.end={end}",
        "time.dt_max=0.01",
        "output.fields=false",
        "output.movie=false",
    ]
    case = Case.load("cylinder-dfg", overrides)
    run_dir = out_dir / "runs" / f"{scheme}-{resolution}"
    simulation = Simulation(case, out_dir=run_dir, quiet=True)
    started = time.perf_counter()
    summary = simulation.run()
    wall = time.perf_counter() - started
    t, cd, cl = force_coefficients(run_dir, simulation.ensemble.count + 1)
    np.savez_compressed(run_dir / "coefficients.npz", t=t, cD=cd, cL=cl)
    row = {"D/dx": resolution, "nx": nx, "ny": ny, "scheme": scheme, "steps": summary["steps"], "wall_s": wall}
    return {**row, **periodic_coefficients(t, cd, cl, settle), "status": summary["status"]}


def format_table(rows: list[dict]) -> str:
    head = f"{'D/dx':>4} {'cells':>9} {'steps':>6} {'wall s':>7} {'periods':>7} {'St':>7} {'cD max':>7} {'cD mean':>7}"
    head += f" {'cL max':>7} {'cL amp':>7}"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['D/dx']:>4} {r['nx']:>4}x{r['ny']:<4} {r['steps']:>6} {r['wall_s']:>7.1f} {r['periods']:>7}"
            f" {r['St']:>7.4f} {r['cD_max']:>7.4f} {r['cD_mean']:>7.4f} {r['cL_max']:>7.4f} {r['cL_amplitude']:>7.4f}"
        )
    bands = ", ".join(f"{key} {low}-{high}" for key, (low, high) in BANDS.items())
    lines.append(f"Schäfer & Turek (1996) bands: {bands}")
    return "\n".join(lines)


def plot(rows: list[dict], out_dir: Path, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 5, figsize=(19, 3.8))
    for r in rows:
        series = np.load(out_dir / "runs" / f"{r['scheme']}-{r['D/dx']}" / "coefficients.npz")
        axes[0].plot(series["t"], series["cD"], lw=0.8, label=f"D/dx = {r['D/dx']}")
        axes[1].plot(series["t"], series["cL"], lw=0.8, label=f"D/dx = {r['D/dx']}")
    axes[0].set_ylim(2.5, 4.5)
    for axis, name in zip(axes[:2], ("cD", "cL"), strict=True):
        axis.set_xlabel("t (s)")
        axis.set_ylabel(name)
        axis.legend(fontsize=8)
    n = [r["D/dx"] for r in rows]
    for axis, key in zip(axes[2:], ("St", "cD_max", "cL_max"), strict=True):
        axis.plot(n, [r[key] for r in rows], "o-", label="blockwave")
        axis.axhspan(*BANDS[key], color="0.85", label="benchmark band")
        axis.set_xlabel("D/dx")
        axis.set_ylabel(key)
        axis.legend(fontsize=8)
    fig.suptitle("DFG 2D-2, Re = 100: the periodic wake")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="blockwave validate cylinder-wake",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--resolutions", type=int, nargs="+", default=[10, 20, 40], help="D/dx, multiples of 10")
    parser.add_argument("--scheme", choices=("projection", "augmented-lagrangian"), default="projection")
    parser.add_argument("--end", type=float, default=6.0, help="simulated seconds from rest (default 6)")
    parser.add_argument("--settle", type=float, default=3.0, help="seconds left out before the periodic window")
    parser.add_argument("--out", type=Path, default=Path("out/validation/cylinder-wake"), help="output folder")
    args = parser.parse_args(argv)
    for resolution in args.resolutions:
        if resolution <= 0 or resolution % 10:
            parser.error(f"--resolutions {resolution}: D/dx must be a positive multiple of 10 (square cells)")
    if not 0.0 <= args.settle < args.end:
        parser.error(f"--settle {args.settle}: must lie in [0, --end = {args.end})")
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for resolution in args.resolutions:
        rows.append(measure(resolution, args.out, args.scheme, args.end, args.settle))
        print(format_table(rows[-1:]).splitlines()[2], flush=True)
    with open(args.out / "wake.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=[*COLUMNS, "status"])
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, args.out, args.out / "wake.png")
    print(format_table(rows))
    print(f"wrote {args.out / 'wake.csv'} and {args.out / 'wake.png'}")
    return 0 if all(r["status"] == "ok" for r in rows) else 1
