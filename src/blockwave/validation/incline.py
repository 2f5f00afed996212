"""A box and a disc on an incline through the full solver in air, against rigid Coulomb theory.

The incline is the floor with gravity tilted by θ, ``g = 9.81 (sin θ, -cos θ)``: the same
mechanics as a slope, with the body's cells aligned with the grid. Every side is a wall: in a
closed box the air's hydrostatic state ``p = ρ_a g · x`` balances the tilted gravity and the air
stays still, while an open top (``p = 0`` along it) cannot hold the pressure rising along the
incline, and the air falls down it, a wind of several m/s past the body by 0.4 s. In still air
(its drag and buoyancy are O(ρ_a/ρ_s) = 5e-4 of the weight):

* a box (0.1 m x 0.05 m, 2500 kg/m³) with Coulomb coefficients μ_s = μ_k = μ rests when
  tan θ <= μ (the issue: drift at most 1e-3 of its size over 1 s) and otherwise slides at
  ``a = g (sin θ - μ cos θ)`` (within 2 %);
* a disc (R = 0.05 m) rolls without slipping at ``a = 2/3 g sin θ``, spinning up at ``a / R``,
  when tan θ <= 3 μ, and slips otherwise, at ``g (sin θ - μ cos θ)`` with the angular
  acceleration ``2 μ g cos θ / R``.

The acceleration is the second coefficient of a parabola fitted to the centre's x(t) after
0.1 s (until the end, or until a fast body's front is within 0.1 m of the lower wall), the
angular one a line fitted to ω(t); at 100 cells per metre (5 cells per radius).

``blockwave validate incline [--box θ,μ ...] [--disc θ,μ ...] [--end T]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

G = 9.81
CELLS_PER_METRE = 100
TOLERANCE = 0.02  # the issue's 2 % on the acceleration
DRIFT = 1e-3  # of the body's size, over the run, at rest
LENGTH = 1.0  # m: the floor, along the incline
STOP_SHORT = 0.1  # m: a fast body is followed until its front is this far from the lower wall

CASE = """name = "incline"
[domain]
size = [{length}, 0.3]
cells = [{nx}, {ny}]
[boundary]
top = "no-slip"
[physics]
gravity = [{gx:.12f}, {gy:.12f}]
[time]
end = {end}
dt_max = 0.002
[solver]
augmentation = 1e6
[collision]
restitution = 0.0
friction = {mu}
[output]
fields = false
[[body]]
{body}density = 2500.0
"""


def body_text(kind: str, cell: float) -> tuple[str, float]:
    """The body's table (0.05 cells off the floor: in resting contact) and its size."""
    if kind == "box":
        y = 0.05 * cell
        return f'shape = "polygon"\nvertices = [[0.2, {y}], [0.3, {y}], [0.3, {y + 0.05}], [0.2, {y + 0.05}]]\n', 0.1
    return f'shape = "disc"\nradius = 0.05\ncenter = [0.2, {0.05 + 0.05 * cell}]\n', 0.1


def expected(kind: str, theta: float, mu: float) -> tuple[float, float]:
    """Rigid Coulomb theory: the acceleration along the incline and the angular acceleration."""
    if kind == "box":
        return (0.0 if math.tan(theta) <= mu else G * (math.sin(theta) - mu * math.cos(theta))), 0.0
    if math.tan(theta) <= 3 * mu:
        a = 2.0 / 3.0 * G * math.sin(theta)
        return a, -a / 0.05
    return G * (math.sin(theta) - mu * math.cos(theta)), -2 * mu * G * math.cos(theta) / 0.05


def run_one(kind: str, degrees: float, mu: float, end: float, cells_per_metre: int = CELLS_PER_METRE) -> dict:
    """One body on one incline over ``end`` s at ``cells_per_metre``: the fitted accelerations, theory,
    and the error (sliding, rolling) or the drift over the body's size (at rest)."""
    from blockwave.case import Case
    from blockwave.simulation import Simulation

    theta = math.radians(degrees)
    cell = 1.0 / cells_per_metre
    body, size = body_text(kind, cell)
    text = CASE.format(
        length=LENGTH, nx=int(LENGTH * cells_per_metre), ny=int(0.3 * cells_per_metre),
        gx=G * math.sin(theta), gy=-G * math.cos(theta), end=end, mu=mu, body=body,
    )  # fmt: skip
    simulation = Simulation(Case.from_text(text), quiet=True)
    state = simulation.ensemble.state
    t, x, spin = [], [], []
    while simulation.state.t < end - 1e-12 and state.X[0, 0] + 0.5 * size < LENGTH - STOP_SHORT:
        simulation.advance(simulation.next_dt())
        t.append(simulation.state.t), x.append(state.X[0, 0]), spin.append(state.omega[0])
    t, x, spin = np.array(t), np.array(x), np.array(spin)
    late = t > 0.1
    a = 2.0 * np.polyfit(t[late], x[late], 2)[0]
    alpha = np.polyfit(t[late], spin[late], 1)[0]
    a_ref, alpha_ref = expected(kind, theta, mu)
    result = {"body": kind, "theta": degrees, "mu": mu, "a": a, "a_ref": a_ref, "alpha": alpha, "alpha_ref": alpha_ref}
    if a_ref == 0.0:
        result["drift"] = float(np.abs(x - x[0]).max() / size)
        result["pass"] = result["drift"] <= DRIFT * max(end, 1.0)
    else:
        result["error"] = (a - a_ref) / a_ref
        result["pass"] = abs(result["error"]) <= TOLERANCE
    return result


def pair(text: str) -> tuple[float, float]:
    degrees, mu = (float(v) for v in text.split(","))
    return degrees, mu


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="blockwave validate incline", description=__doc__.splitlines()[0])
    boxes = [(15.0, 0.3), (25.0, 0.3), (40.0, 0.3), (20.0, 0.5), (35.0, 0.5), (45.0, 0.5)]
    parser.add_argument("--box", type=pair, nargs="*", default=boxes)
    parser.add_argument("--disc", type=pair, nargs="*", default=[(20.0, 0.5), (60.0, 0.3)])
    parser.add_argument("--end", type=float, default=0.6, help="simulated time in s")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    results = [run_one("box", d, mu, args.end) for d, mu in args.box]
    results += [run_one("disc", d, mu, args.end) for d, mu in args.disc]
    print("| body | θ ° | μ | a m/s² | theory | error or drift | α rad/s² | theory | pass |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in results:
        measure = f"drift {r['drift']:.2e}" if "drift" in r else f"{100 * r['error']:+.2f} %"
        print(
            f"| {r['body']} | {r['theta']:g} | {r['mu']:g} | {r['a']:.4f} | {r['a_ref']:.4f} | {measure} |"
            f" {r['alpha']:.3f} | {r['alpha_ref']:.3f} | {'yes' if r['pass'] else 'NO'} |"
        )
    passed = sum(r["pass"] for r in results)
    print(f"incline: {passed}/{len(results)} pass; {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0 if passed == len(results) else 1
