"""Schäfer & Turek DFG 2D-1 (steady flow past a cylinder, Re = 20): cD, cL and ΔP on a
sequence of grids, against the benchmark's reference values.

Runs the shipped case ``cylinder-dfg`` (2.2 x 0.41 channel, parabolic inflow with
Um = 0.3 m/s, open outflow, disc r = 0.05 at (0.2, 0.2), ρ = 1, μ = 1e-3; implicit steps of
dt_max = 0.2 s to t = 8 s) at D/dx = n for each ``--resolutions`` n, i.e. cells
[22 n, 4.1 n] (n a multiple of 10: square cells, dx = dy = D/n), and measures

* cD = 2 F_x / (ρ U² D), cL = 2 F_y / (ρ U² D), U = 0.2 m/s (mean inflow), D = 0.1 m, with
  F the force on the obstacle logged in bodies.csv (the momentum the Brinkman term takes
  out of the fluid, ``F = Σ_f λ_f u_f dV``, :func:`~blockwave.bodies.brinkman.brinkman_force`);
* ΔP = p(0.15, 0.2) − p(0.25, 0.2), bilinear interpolation of the cell-centred pressure
  (the benchmark's definition, used for the acceptance); and, as a diagnostic, ``ΔP_fluid``:
  the same points reached by linear extrapolation along y = 0.2 from the two nearest cell
  centres on the fluid side that hold no solid (the pressure inside a Brinkman body is
  the Darcy pressure of the penalised region, not the fluid's, and bilinear
  interpolation across the surface mixes the two);
* steady state: the relative change of cD over the last step and over the last 5 steps;
  AL iterations per step (first, last, max) from series.csv.

Writes ``dfg.csv`` (one row per resolution), ``dfg_convergence.png`` (errors against D/dx)
and each run's outputs under ``runs/`` in ``--out`` (default out/validation/dfg), and
prints the table. ``--rule`` selects the face rule of the Brinkman coefficients: "touch"
(the default of :func:`~blockwave.bodies.penalty.brinkman_coefficients`), "mean" (the mean
of the two cells' fractions), or one of the variants kept here only to reproduce the evidence in that
docstring ("half", "blend", "blend-diag", "segment-blend", "segment-blend-diag"; they
replace the coefficient function the ensemble uses for the run; the segment ones take the
exact fraction of each face segment inside the case's disc).

    blockwave validate dfg-cylinder --resolutions 10 20 30 40
    blockwave validate dfg-cylinder --resolutions 10 20 --rule mean --out out/validation/dfg-mean
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import functools
import json
import math
import time
from pathlib import Path

import numpy as np

from blockwave.bodies import ensemble as ensemble_module
from blockwave.bodies.brinkman import brinkman_coefficients
from blockwave.bodies.footprint import face_fractions
from blockwave.case import Case
from blockwave.simulation import Simulation

REFERENCE = {"cD": 5.57953523384, "cL": 0.010618948146, "dP": 0.11752016697}
BANDS = {"cD": (5.57, 5.59), "cL": (0.0104, 0.0110), "dP": (0.1172, 0.1176)}
U_MEAN, DIAMETER, DENSITY = 0.2, 0.1, 1.0
FRONT, BACK = (0.15, 0.2), (0.25, 0.2)
RULES = ("touch", "mean", "half", "blend", "blend-diag", "segment-blend", "segment-blend-diag")
COLUMNS = [
    "D/dx",
    "nx",
    "ny",
    "rule",
    "steps",
    "wall_s",
    "cD",
    "cL",
    "dP",
    "dP_fluid",
    "err_cD",
    "err_cL",
    "err_dP",
    "err_dP_fluid",
    "dcD_last",
    "dcD_last5",
    "iters_first",
    "iters_last",
    "iters_max",
    "status",
]


def cells_for(resolution: int) -> tuple[int, int]:
    """Cells [22 n, 4.1 n] for D/dx = n (n a multiple of 10)."""
    if resolution <= 0 or resolution % 10:
        raise ValueError(f"D/dx must be a positive multiple of 10 (square cells), got {resolution}")
    return 22 * resolution, 41 * resolution // 10


def bilinear(grid, p: np.ndarray, x: float, y: float) -> float:
    """Bilinear interpolation of the cell-centred p (nx, ny) at (x, y)."""
    fx, fy = x / grid.dx - 0.5, y / grid.dy - 0.5
    i, j = int(math.floor(fx)), int(math.floor(fy))
    a, b = fx - i, fy - j
    return float(
        (1 - a) * (1 - b) * p[i, j] + a * (1 - b) * p[i + 1, j] + (1 - a) * b * p[i, j + 1] + a * b * p[i + 1, j + 1]
    )


def fluid_side(grid, p: np.ndarray, solid: np.ndarray, x: float, y: float, direction: int) -> float:
    """p at (x, y) extrapolated linearly in x from the two nearest cell centres on the side
    ``direction`` (-1: x smaller, +1: larger) whose cells on both rows around y hold no
    solid; the rows are interpolated linearly in y."""
    fy = y / grid.dy - 0.5
    j = int(math.floor(fy))
    b = fy - j
    column = (1 - b) * p[:, j] + b * p[:, j + 1]
    free = (solid[:, j] == 0.0) & (solid[:, j + 1] == 0.0)
    i = int(math.floor(x / grid.dx - 0.5)) + (1 if direction > 0 else 0)
    while not free[i]:
        i += direction
    x1, x2 = (i + 0.5) * grid.dx, (i + direction + 0.5) * grid.dx
    p1, p2 = column[i], column[i + direction]
    return float(p1 + (p1 - p2) * (x - x1) / (x1 - x2))


# ------------------------------------------------------------------ sub-cell variants (evidence only)
def _blend(chi_f, scale, cap):
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(chi_f < 1.0, chi_f / (1.0 - chi_f), np.inf)
    return np.minimum(ratio * scale, cap)


def segment_fractions(grid, centre, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact fraction of each u-face segment (x_i, [y_j, y_j+1]) and v-face segment
    ([x_i, x_i+1], y_j) inside the disc."""

    def inside(across, along_lo, h, c_across, c_along):
        half2 = radius**2 - (across - c_across) ** 2
        half = np.sqrt(np.maximum(half2, 0.0))
        length = np.minimum(along_lo + h, c_along + half) - np.maximum(along_lo, c_along - half)
        return np.where(half2 > 0.0, np.clip(length, 0.0, None) / h, 0.0)

    xu, yu = grid.u_points()
    xv, yv = grid.v_points()
    return (
        inside(xu, yu - 0.5 * grid.dy, grid.dy, centre[0], centre[1]),
        inside(yv, xv - 0.5 * grid.dx, grid.dx, centre[1], centre[0]),
    )


def _variant(rule: str, viscosity: float, disc=None):
    """A replacement for brinkman_coefficients(grid, chi, rho_u, rho_v, dt, strength);
    ``disc`` = (centre, radius) for the segment rules."""
    if rule in ("touch", "mean"):
        return functools.partial(brinkman_coefficients, faces=rule)

    def coefficients(grid, chi, rho_u, rho_v, dt, strength=1e8):
        if rule.startswith("segment-"):
            chi_u, chi_v = segment_fractions(grid, *disc)
        else:
            chi_u, chi_v = face_fractions(chi)
        if rule == "half":  # closed where the mean fraction is at least 1/2
            return strength * (chi_u >= 0.5) * rho_u / dt, strength * (chi_v >= 0.5) * rho_v / dt
        if rule in ("blend", "segment-blend"):  # λ = (ρ/dt) χ/(1 − χ)
            return _blend(chi_u, rho_u / dt, strength * rho_u / dt), _blend(chi_v, rho_v / dt, strength * rho_v / dt)
        # "blend-diag": λ = a χ/(1 − χ), a the fluid row's diagonal ρ/dt + μ(4/dx² + 2/dy²)
        a_u = rho_u / dt + viscosity * (4.0 / grid.dx**2 + 2.0 / grid.dy**2)
        a_v = rho_v / dt + viscosity * (2.0 / grid.dx**2 + 4.0 / grid.dy**2)
        return _blend(chi_u, a_u, strength * rho_u / dt), _blend(chi_v, a_v, strength * rho_v / dt)

    return coefficients


@contextlib.contextmanager
def face_rule(rule: str, viscosity: float, disc=None):
    """Make the ensemble build its Brinkman coefficients with ``rule`` for the duration."""
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    original = ensemble_module.brinkman_coefficients
    ensemble_module.brinkman_coefficients = _variant(rule, viscosity, disc)
    try:
        yield
    finally:
        ensemble_module.brinkman_coefficients = original


# ------------------------------------------------------------------ one run
def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def relative_change(series: list[float], steps: int) -> float:
    """|x_last − x_{last−steps}| / |x_last| (nan if the series is too short)."""
    if len(series) <= steps:
        return float("nan")
    return abs(series[-1] - series[-1 - steps]) / abs(series[-1])


def measure(resolution: int, out_dir: Path, rule: str = "touch", overrides=()) -> dict:
    """Run the case at D/dx = ``resolution`` and return one row of the table (COLUMNS)."""
    nx, ny = cells_for(resolution)
    case = Case.load("cylinder-dfg", [f"domain.cells=[{nx},{ny}]", "output.fields=false", *overrides])
    run_dir = out_dir / "runs" / f"{rule}-{resolution}"
    obstacle = case.obstacle[0]
    with face_rule(rule, case.fluid_water.viscosity, (obstacle.center, obstacle.radius)):
        sim = Simulation(case, out_dir=run_dir, quiet=True)
        started = time.perf_counter()
        summary = sim.run()
        wall = time.perf_counter() - started
    scale = 2.0 / (DENSITY * U_MEAN**2 * DIAMETER)
    obstacle_id = str(sim.ensemble.count + 1)
    loads = [row for row in _read_csv(run_dir / "bodies.csv") if row["id"] == obstacle_id and float(row["t"]) > 0.0]
    cd_series = [scale * float(row["fx"]) for row in loads]
    iterations = [int(row["iterations"]) for row in _read_csv(run_dir / "series.csv")]
    grid, p = sim.grid, sim.state.p
    solid = sim.solid.obstacle
    dp = bilinear(grid, p, *FRONT) - bilinear(grid, p, *BACK)
    dp_fluid = fluid_side(grid, p, solid, *FRONT, -1) - fluid_side(grid, p, solid, *BACK, +1)
    np.savez_compressed(run_dir / "final.npz", p=p, u=sim.state.u, v=sim.state.v, obstacle=solid)
    cd, cl = scale * float(loads[-1]["fx"]), scale * float(loads[-1]["fy"])
    return {
        "D/dx": resolution,
        "nx": nx,
        "ny": ny,
        "rule": rule,
        "steps": summary["steps"],
        "wall_s": round(wall, 1),
        "cD": cd,
        "cL": cl,
        "dP": dp,
        "dP_fluid": dp_fluid,
        "err_cD": cd / REFERENCE["cD"] - 1.0,
        "err_cL": cl / REFERENCE["cL"] - 1.0,
        "err_dP": dp / REFERENCE["dP"] - 1.0,
        "err_dP_fluid": dp_fluid / REFERENCE["dP"] - 1.0,
        "dcD_last": relative_change(cd_series, 1),
        "dcD_last5": relative_change(cd_series, 5),
        "iters_first": iterations[0],
        "iters_last": iterations[-1],
        "iters_max": max(iterations),
        "status": summary["status"],
    }


# ------------------------------------------------------------------ table, csv, plot
def format_table(rows: list[dict]) -> str:
    head = (
        f"{'D/dx':>4} {'cells':>9} {'rule':>18} {'steps':>5} {'wall s':>7} {'cD':>8} {'err':>7} {'cL':>8} {'err':>7}"
        f" {'dP':>8} {'err':>7} {'dP_fl':>8} {'err':>7} {'dcD/step':>8} {'AL its':>8}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['D/dx']:>4} {r['nx']:>4}x{r['ny']:<4} {r['rule']:>18} {r['steps']:>5} {r['wall_s']:>7.1f}"
            f" {r['cD']:>8.4f} {100 * r['err_cD']:>+6.2f}% {r['cL']:>8.5f} {100 * r['err_cL']:>+6.1f}%"
            f" {r['dP']:>8.5f} {100 * r['err_dP']:>+6.2f}% {r['dP_fluid']:>8.5f} {100 * r['err_dP_fluid']:>+6.2f}%"
            f" {r['dcD_last']:>8.1e} {r['iters_first']:>2}/{r['iters_max']:>2}/{r['iters_last']:>2}"
        )
    lines.append(
        f"reference: cD {REFERENCE['cD']:.5f}, cL {REFERENCE['cL']:.5f}, dP {REFERENCE['dP']:.5f};"
        " AL its = first/max/last step; dP_fl: fluid-side extrapolation (diagnostic)"
    )
    return "\n".join(lines)


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = np.array([r["D/dx"] for r in rows], dtype=float)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.plot(n, [r["cD"] for r in rows], "o-", label="cD")
    left.axhline(REFERENCE["cD"], color="k", lw=0.8, label="reference")
    left.axhspan(REFERENCE["cD"] * 0.98, REFERENCE["cD"] * 1.02, color="0.9", label="±2 %")
    left.set_xlabel("D/dx")
    left.set_ylabel("cD")
    left.legend()
    for key, marker in (("err_cD", "o-"), ("err_dP", "s-"), ("err_dP_fluid", "^--"), ("err_cL", "x:")):
        right.loglog(n, [max(abs(r[key]), 1e-6) for r in rows], marker, label=f"|{key[4:]}|")
    right.loglog(n, 0.5 / n, "k-", lw=0.6, label="O(h)")
    right.loglog(n, 5.0 / n**2, "k--", lw=0.6, label="O(h²)")
    right.axhline(0.02, color="0.6", lw=0.6)
    right.axhline(0.03, color="0.6", lw=0.6, ls=":")
    right.set_xlabel("D/dx")
    right.set_ylabel("relative error")
    right.legend(fontsize=8)
    fig.suptitle(f"DFG 2D-1, Re = 20, face rule {rows[0]['rule']!r}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="blockwave validate dfg-cylinder",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--resolutions",
        type=int,
        nargs="+",
        default=[10, 20, 30, 40],
        help="D/dx values (multiples of 10; default 10 20 30 40)",
    )
    parser.add_argument("--out", type=Path, default=Path("out/validation/dfg"), help="output folder")
    parser.add_argument("--rule", choices=RULES, default="touch", help="Brinkman face rule (default: touch)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        help="extra case override key=value (e.g. time.end=16), repeatable",
    )
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for resolution in args.resolutions:
        rows.append(measure(resolution, args.out, args.rule, args.overrides))
        print(format_table(rows[-1:]).splitlines()[-2], flush=True)
    write_csv(rows, args.out / "dfg.csv")
    (args.out / "dfg.json").write_text(json.dumps(rows, indent=1))
    plot(rows, args.out / "dfg_convergence.png")
    print(format_table(rows))
    print(f"wrote {args.out / 'dfg.csv'} and {args.out / 'dfg_convergence.png'}")
    return 0 if all(r["status"] == "ok" for r in rows) else 1
