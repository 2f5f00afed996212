"""The whole time loop against physics: still water, Martin & Moyce's dam break, sloshing.

These are the core solver's validations at the coarsest resolutions the
acceptance criteria allow, so that the suite stays within its time budget.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from blockwave.case import Case
from blockwave.flow.linsolve import NotConverged
from blockwave.simulation import Simulation

SCHEMES = ["augmented-lagrangian", "projection"]

REFERENCE = Path(__file__).parent / "data" / "martin-moyce-1952.csv"  # copy of shared/reference/


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path) as handle:
        rows = list(csv.DictReader(row for row in handle if not row.startswith("#")))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


@pytest.mark.parametrize("scheme", SCHEMES)
def test_still_water_stays_still(scheme):
    """Closed tank, 1000:1 air/water, flat surface: 10 s with max|u| ≤ 1e-6 m/s.

    The face density multiplies both ρg and ∂u/∂t, and the initial pressure is the
    discrete hydrostatic balance, so any velocity is round-off (≈1e-12 m/s here);
    1e-6 m/s is the issue's bound, six orders above that noise and far below any
    spurious current a mismatched ∇p/ρg would create (≈ g·dt ≈ 1e-2 m/s in one step).
    """
    case = Case.from_text(
        """
        name = "still-water"
        [domain]
        size = [0.5, 0.5]
        cells = [24, 24]
        [boundary]
        left = "no-slip"
        right = "no-slip"
        bottom = "no-slip"
        top = "no-slip"
        [water]
        region = "y < 0.2604"
        [time]
        end = 10.0
        dt_max = 0.02
        [output]
        fields = false
        """,
        [f"solver.scheme={scheme}"],
    )
    simulation = Simulation(case, quiet=True)
    worst = 0.0
    while simulation.state.t < case.time.end * (1 - 1e-12):
        simulation.advance(simulation.next_dt())
        worst = max(worst, float(np.abs(simulation.state.u).max()), float(np.abs(simulation.state.v).max()))
    assert simulation.state.t == pytest.approx(10.0)
    assert worst <= 1e-6, worst


@pytest.mark.slow
@pytest.mark.parametrize(("scheme", "cells_across"), [("projection", 32), ("augmented-lagrangian", 16)])
def test_dam_break_front_follows_martin_moyce(tmp_path, scheme, cells_across):
    """Front position Z/a against τ = t √(2g/a), 32 cells across the column with the
    projection, 16 with the augmented Lagrangian (about a fifth of its 32-cell run time).

    Martin & Moyce's column was released by pulling a membrane away, so their τ
    origin lags a numerical (instantaneous) release: computed fronts lead the
    measured ones by a near-constant Δτ. We take the one offset that minimises the
    largest relative misfit over τ ∈ [1, 3], require it to be small (|Δτ| ≤ 0.3,
    i.e. ≤ 16 ms of release time at a = 5.7 cm; measured −0.263 with the projection,
    −0.244 with the augmented Lagrangian), and then require front_x/a within the issue's
    10 % of the experiment (measured 2.6 % and 2.0 %).
    """
    a = 0.05715
    nx, ny = 4 * cells_across, int(2.5 * cells_across)
    out = tmp_path / "dam"
    case = Case.load(
        "dam-break",
        [
            "time.end=0.17",
            "output.fields=false",
            "domain.size=[0.2286,0.142875]",
            f"domain.cells=[{nx},{ny}]",
            f"solver.scheme={scheme}",
        ],
    )
    summary = Simulation(case, out_dir=out, quiet=True).run()
    assert summary["status"] == "ok"
    series = read_csv(out / "series.csv")
    tau = series["t"] * np.sqrt(2 * 9.81 / a)
    front = series["front_x"] / a
    reference = read_csv(REFERENCE)
    window = (reference["tau"] >= 1.0) & (reference["tau"] <= 3.0)
    tau_ref, front_ref = reference["tau"][window], reference["front"][window]
    offsets = np.linspace(-0.6, 0.6, 1201)
    misfit = [np.max(np.abs(np.interp(tau_ref + s, tau, front) / front_ref - 1.0)) for s in offsets]
    offset = offsets[int(np.argmin(misfit))]
    relative = np.abs(np.interp(tau_ref + offset, tau, front) / front_ref - 1.0)
    print(f"dam break ({scheme}): time offset Δτ = {offset:+.3f}, max relative front error {relative.max():.3f}")
    assert abs(offset) <= 0.3
    assert relative.max() <= 0.10
    assert abs(summary["water_volume_error"]) <= 1e-10


@pytest.mark.slow
@pytest.mark.parametrize("scheme", SCHEMES)
def test_sloshing_period_and_volume(tmp_path, scheme):
    """First mode of a 1 m × 0.5 m deep tank: period within 2 % of ω² = g k tanh(k h).

    Linear theory holds to O((ka)²) ≈ 1e-3 for a/h = 0.02; viscous boundary layers
    shift ω by O(√(ν/ω)/h) ≈ 3e-4; so the issue's 2 % bound tests the discrete
    dynamics, not the theory. The period is read from the mode-1 amplitude
    A₁(t) = 2/L ∫ η(x, t) cos(πx/L) dx, the surface projected on the first mode, which
    filters out the second harmonic that nonlinearity and the grid excite. Volume over
    10 periods: 1e-10 relative (the VOF conserves to round-off; the augmented-
    Lagrangian tolerance 1e-11 on max|∇·u|Δt bounds the rest: measured 5e-12).
    """
    g, k, h, length = 9.81, np.pi, 0.5, 1.0
    period = 2 * np.pi / np.sqrt(g * k * np.tanh(k * h))
    nx = 32
    gauges = ",".join(f"{(i + 0.5) / nx:.6f}" for i in range(nx))
    # the implicit scheme's step is bounded by the case's dt_max alone: 0.01 s is ω dt = 0.053,
    # a period shift O((ω dt)²) ~ 1e-3, well inside the 2 %; the explicit one keeps 0.005 s
    dt_max = 0.01 if scheme == "augmented-lagrangian" else 0.005
    out = tmp_path / "slosh"
    case = Case.load(
        "sloshing",
        [
            f"domain.cells=[{nx},24]",
            f"time.end={10 * period}",
            f"time.dt_max={dt_max}",
            "output.fields=false",
            f"output.gauges=[{gauges}]",
            f"solver.scheme={scheme}",
        ],
    )
    summary = Simulation(case, out_dir=out, quiet=True).run()
    assert summary["status"] == "ok"
    table = np.genfromtxt(out / "gauges.csv", delimiter=",", skip_header=1)
    t, heights = table[:, 0], table[:, 1:]
    x = (np.arange(nx) + 0.5) / nx
    mode = 2.0 / nx * heights @ np.cos(np.pi * x / length)
    falling = np.where((mode[:-1] > 0) & (mode[1:] <= 0))[0]
    crossings = t[falling] - mode[falling] * (t[falling + 1] - t[falling]) / (mode[falling + 1] - mode[falling])
    measured = np.mean(np.diff(crossings))
    print(
        f"sloshing ({scheme}): period {measured:.4f} s against {period:.4f} s,"
        f" volume error {summary['water_volume_error']:.2e}"
    )
    assert len(crossings) >= 9
    assert abs(measured / period - 1) <= 0.02
    assert abs(summary["water_volume_error"]) <= 1e-10


def test_a_run_that_cannot_converge_stops_itself_and_keeps_its_last_state(tmp_path):
    """One augmented-Lagrangian iteration cannot reach max|∇·u|·dt ≤ 1e-15 on a dam
    break: after 20 such steps the run stops with status "diverged", says why, and
    leaves its last accepted state in the fields and the logs."""
    case = Case.load(
        "dam-break", ["domain.cells=[20,10]", "time.end=1.0", "solver.max_iterations=1", "solver.tolerance=1e-15"]
    )
    summary = Simulation(case, out_dir=tmp_path, quiet=True).run()
    assert summary["status"] == "diverged"
    assert "augmented Lagrangian" in summary["reason"] and "20 steps" in summary["reason"]
    assert summary["steps"] == 20 and summary["time"] < 1.0
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["status"] == "diverged"
    series = read_csv(tmp_path / "series.csv")
    assert len(series["t"]) == 20 and series["t"][-1] == pytest.approx(summary["time"])
    assert (tmp_path / "fields.pvd").read_text().count("<DataSet") >= 2  # t = 0 and the last state


TINY = """
name = "tiny"
[domain]
size = [0.4, 0.2]
cells = [8, 4]
[water]
region = "x < 0.2 and y < 0.1"
[time]
end = 0.01
dt_max = 1e-3
"""


def _strict_json(path: Path) -> dict:
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(path.read_text(), parse_constant=refuse)


def _failing_after(simulation: Simulation, steps: int, error: Exception) -> None:
    """Make the flow step raise ``error`` once ``steps`` steps have been committed."""
    step = simulation.scheme.step

    def failing(state, *arguments):
        if state.step >= steps:
            raise error
        return step(state, *arguments)

    simulation.scheme.step = failing


@pytest.mark.parametrize(
    "error, status, reason",
    [
        (ZeroDivisionError("float division by zero"), "failed", "ZeroDivisionError: float division by zero"),
        (
            NotConverged("GMRES did not reach 1e-11"),
            "diverged",
            "NotConverged: GMRES did not reach 1e-11",
        ),
    ],
)
def test_an_exception_in_a_step_ends_the_run_in_one_line_keeping_the_last_state(tmp_path, error, status, reason):
    """Any exception of a step ends the run: its reason one line with type, message, time
    and step in a strict-JSON summary, the fields of the last committed step written."""
    simulation = Simulation(Case.from_text(TINY), out_dir=tmp_path, quiet=True)
    _failing_after(simulation, 3, error)
    summary = simulation.run()
    written = _strict_json(tmp_path / "summary.json")
    assert summary["status"] == written["status"] == status and written["steps"] == 3
    assert written["reason"] == f"{reason} at t = {summary['time']:.6g} s, step 4"
    assert (tmp_path / "fields" / "fields_00001.vtr").exists() and not (tmp_path / "checkpoint.h5").exists()
