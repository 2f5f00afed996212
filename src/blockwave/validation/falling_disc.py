"""Falling disc: the sedimentation benchmark of Glowinski et al. (2001) at several resolutions.

Set-up (src/blockwave/cases/falling-disc.toml, SI): a disc of diameter d = 0.25 cm and density
ratio 1.01 released from rest at (1 cm, 4 cm) in a closed 2 cm x 6 cm channel of a fluid with
rho = 1 g/cm^3 and nu = 0.01 cm^2/s (Glowinski, Pan, Hesla, Joseph & Periaux 2001, J. Comput.
Phys. 169, 363-426; repeated by Wan & Turek 2006, Int. J. Numer. Meth. Fluids 51, 531-566).

For every resolution (cells per diameter, the grid is 8n x 24n) the script runs the case (or
reads a previous run with --reuse), then prints: the maximum settling speed and the particle
Reynolds number Re = U d / nu built on the *diameter*, when and where it is reached, the
lateral drift, the wall time, and the change against the next finer resolution. It also prints
the initial acceleration against the inviscid value (rho_s - rho_f) g / (rho_s + C_a rho_f),
C_a = 1 for a circular cylinder, which measures the body's effective (added) mass directly.
A plot of v(t) goes to <out>/falling-disc-v.png.

    blockwave validate falling-disc --cells-per-diameter 6 12
    blockwave validate falling-disc --cells-per-diameter 6 12 --reuse   # re-analyse only

Reference value: Re_max ~ 17.3 for this set-up (Glowinski et al. 2001; Wan & Turek 2006),
printed as PUBLISHED_RE_MAX; the papers could not be read here, so whether it is built on the
diameter or the radius is not checked (U d / nu = 17.3 needs a drag coefficient three times a
cylinder's, U r / nu = 17.3 a cylinder's). The measured speeds are in docs/measurements.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

from blockwave.case import Case
from blockwave.simulation import Simulation

DIAMETER = 0.0025  # m
NU = 1.0e-6  # m^2/s
RHO_F = 1000.0
RHO_S = 1010.0
G = 9.81
X0, Y0 = 0.01, 0.04
PUBLISHED_RE_MAX = 17.3  # as quoted for Glowinski et al. 2001 and Wan & Turek 2006, read as Re = U d / nu
INVISCID_A0 = (RHO_S - RHO_F) * G / (RHO_S + 1.0 * RHO_F)  # added-mass coefficient 1 (circular cylinder)
PLATEAU = (2.0, 3.0)  # s: the disc settles steadily, more than 3 d above the floor at every resolution run
SAMPLES = (0.02, 0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0)  # s: v(t) compared between resolutions


def read_bodies(path: Path) -> dict[str, np.ndarray]:
    with open(path) as handle:
        rows = [row for row in csv.DictReader(handle) if row["id"] == "1"]
    return {key: np.array([float(row[key]) for row in rows]) for key in ("t", "x", "y", "u", "v")}


def run(cpd: int, end: float, dt_max: float, out: Path, reuse: bool) -> tuple[dict, float]:
    """Run (or reuse) one resolution; returns its summary and the wall time of the run.

    With ``reuse`` a previous run of the same grid is taken as it is, also when it stopped before
    ``end`` (a fine grid run over the transient only): its statistics then cover its own time."""
    cells = [8 * cpd, 24 * cpd]
    folder = out / f"cpd{cpd}"
    summary_path = folder / "summary.json"
    if reuse and summary_path.exists():
        summary = json.loads(summary_path.read_text())
        if summary["cells"] == cells:
            return summary, float(summary["wall_seconds"])
        print(f"cpd {cpd}: the run in {folder} has cells {summary['cells']}; rerunning", file=sys.stderr)
    elif reuse and (folder / "bodies.csv").exists() and Case.load(folder / "case.toml").domain.cells == cells:
        # a run stopped before its end (no summary.json): its log up to there
        steps = sum(1 for _ in open(folder / "bodies.csv")) - 2
        print(
            f"cpd {cpd}: {folder} has no summary.json (run stopped); using its bodies.csv ({steps} steps)",
            file=sys.stderr,
        )
        return {"cells": cells, "steps": steps, "status": "stopped"}, float("nan")
    overrides = [f"domain.cells=[{cells[0]},{cells[1]}]", f"time.end={end}", f"time.dt_max={dt_max}"]
    started = time.perf_counter()
    summary = Simulation(Case.load("falling-disc", overrides), out_dir=folder, quiet=True).run()
    return summary, time.perf_counter() - started


def analyse(bodies: dict[str, np.ndarray]) -> dict[str, float]:
    t, x, y, v = bodies["t"], bodies["x"], bodies["y"], bodies["v"]
    speed = -v
    k = int(np.argmax(speed))
    early = (t > 0) & (t <= 0.02 + 1e-12)
    a0 = float(np.mean(speed[early] / t[early])) if np.any(early) else float("nan")
    window = (t >= PLATEAU[0]) & (t <= PLATEAU[1])
    complete = t[-1] >= PLATEAU[1] - 1e-9
    return {
        "u_max": float(speed[k]),
        "re_max": float(speed[k] * DIAMETER / NU),
        "t_max": float(t[k]),
        "y_at_max": float(y[k]),
        "u_plateau": float(np.mean(speed[window])) if complete else float("nan"),
        "t_end": float(t[-1]),
        "drift": float(np.max(np.abs(x - X0))),
        "a0": a0,
        "finite": bool(np.all(np.isfinite(speed))),
    }


def plot(results: list[tuple[int, dict[str, np.ndarray]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for cpd, bodies in results:
        ax.plot(bodies["t"], -100.0 * bodies["v"], label=f"{cpd} cells per diameter")
    u_pub = PUBLISHED_RE_MAX * NU / DIAMETER * 100.0
    ax.axhline(u_pub, color="k", ls="--", lw=0.8, label=f"Re = {PUBLISHED_RE_MAX} (quoted value, d-based)")
    ax.axhline(2.0 * u_pub, color="k", ls=":", lw=0.8, label=f"Re = {2 * PUBLISHED_RE_MAX:.1f} (same, if radius-based)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("settling speed -v (cm/s)")
    ax.set_title("Falling disc, d = 0.25 cm, rho_s/rho_f = 1.01, 2 x 6 cm channel")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="blockwave validate falling-disc", description=__doc__.splitlines()[0])
    parser.add_argument("--cells-per-diameter", type=int, nargs="+", default=[6, 12], help="resolutions (default 6 12)")
    parser.add_argument("--end", type=float, default=3.5, help="simulated time in s (default 3.5)")
    parser.add_argument("--dt-max", type=float, default=0.005, help="largest time step in s (default 0.005)")
    parser.add_argument("--out", type=Path, default=Path("out/validation/falling-disc"), help="output folder")
    parser.add_argument("--reuse", action="store_true", help="analyse existing runs in --out instead of rerunning")
    args = parser.parse_args(argv)

    args.out.mkdir(parents=True, exist_ok=True)
    rows, curves = [], []
    for cpd in sorted(args.cells_per_diameter):
        summary, wall = run(cpd, args.end, args.dt_max, args.out, args.reuse)
        bodies = read_bodies(args.out / f"cpd{cpd}" / "bodies.csv")
        rows.append((cpd, summary, wall, analyse(bodies)))
        curves.append((cpd, bodies))

    u_pub = PUBLISHED_RE_MAX * NU / DIAMETER
    print(f"Falling disc (Glowinski et al. 2001 set-up), t_end = {args.end} s, dt_max = {args.dt_max} s")
    print(f"quoted published value: Re_max = {PUBLISHED_RE_MAX} (U = {100 * u_pub:.3f} cm/s if Re = U d/nu)")
    print(f"inviscid initial acceleration (C_a = 1): {INVISCID_A0:.4f} m/s^2")
    header = (
        f"{'cpd':>4} {'cells':>9} {'t_end':>5} {'steps':>6} {'wall s':>7} {'status':>7} {'U_max cm/s':>10}"
        f" {'Re_max(d)':>9} {'t_max s':>7} {'y_max cm':>8} {'U_plat':>7} {'Re_plat':>7} {'vs pub.':>8}"
        f" {'vs 2x res':>9} {'drift mm':>8} {'a0 m/s2':>8} {'C_a':>5}"
    )
    print(header)
    by_cpd = {cpd: result for cpd, _, _, result in rows}
    for cpd, summary, wall, result in rows:
        finer = by_cpd.get(2 * cpd)
        measure = "u_plateau" if np.isfinite(result["u_plateau"]) else "u_max"
        versus_finer = (
            f"{100 * (result[measure] / finer[measure] - 1):+8.1f}%"
            if finer and np.isfinite(finer[measure])
            else f"{'-':>9}"
        )
        added = (RHO_S - RHO_F) * G / result["a0"] / RHO_F - RHO_S / RHO_F if result["a0"] > 0 else float("nan")
        cells = f"{summary['cells'][0]}x{summary['cells'][1]}"
        print(
            f"{cpd:>4} {cells:>9} {result['t_end']:>5.2f} {summary['steps']:>6} {wall:>7.0f} {summary['status']:>7}"
            f" {100 * result['u_max']:>10.3f} {result['re_max']:>9.2f} {result['t_max']:>7.3f}"
            f" {100 * result['y_at_max']:>8.3f} {100 * result['u_plateau']:>7.3f}"
            f" {result['u_plateau'] * DIAMETER / NU:>7.2f} {100 * (result[measure] / u_pub - 1):>+7.1f}%"
            f" {versus_finer} {1e3 * result['drift']:>8.3f} {result['a0']:>8.4f} {added:>5.2f}"
        )
    print(
        f"U_plat: mean settling speed over {PLATEAU[0]}-{PLATEAU[1]} s (nan: run too short); 'vs' columns compare"
        " U_plat, or U_max when U_plat is missing"
    )
    print()
    print("settling speed -v (cm/s) against time")
    print(f"{'t s':>5}" + "".join(f" {f'{cpd} cpd':>8}" for cpd, _ in curves))
    for ts in SAMPLES:
        line = f"{ts:>5.2f}"
        for _, bodies in curves:
            line += (
                f" {-100 * np.interp(ts, bodies['t'], bodies['v']):>8.3f}"
                if ts <= bodies["t"][-1] + 1e-9
                else f" {'':>8}"
            )
        print(line)
    figure = args.out / "falling-disc-v.png"
    plot(curves, figure)
    print(f"v(t) plot: {figure}")
    return 0 if all(r[1]["status"] == "ok" and r[3]["finite"] for r in rows) else 1
