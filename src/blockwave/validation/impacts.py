"""Impacts with friction through the full solver in air, against the rigid-only path.

Two kinds of scene, in air without gravity (so the motion after an impact is free), at 100
cells per metre (a disc of radius 0.05 m, boxes of 0.1 m: 5 and 10 cells):

* ``oblique``: a spinless disc (2500 kg/m³) strikes the floor at 1 m/s, ``incidence`` degrees
  from the normal, with ``e = 0.8`` and Coulomb coefficient ``μ``. Rigid theory (Newton's
  restitution, Coulomb's law, ``I = m R² / 2``): with ``v_n``, ``v_t`` the normal and
  tangential speeds before it, the disc slides throughout when ``3 μ (1 + e) v_n <= v_t``,
  ``v_t' = v_t - μ (1 + e) v_n``, ``ω' R = 2 μ (1 + e) v_n``; otherwise it leaves rolling,
  ``v_t' = ω' R = 2/3 v_t``. The issue's bound: 3 % of ``|V|``.
* ``box``: a box strikes a resting one edge-on (faces parallel) or corner-first (turned 30°),
  ``e = 0.5``, ``μ = 0.4``. The post-impact velocities and spins of both against the rigid path
  (:func:`blockwave.bodies.rigidsim.simulate`, exact contacts) from the same start; the issue's
  bound: 5 % (of the striker's speed, and of its speed over its size for the spins).

And a check of how a penalised disc's spin is carried by the flow (``spin``): a disc spinning
in still air, away from walls, keeps its spin but for the air's viscous torque
``4 π μ_a R² ω`` (a decay rate of 2e-5 /s); the scheme's rate is printed per spin.

Each scene is read as soon as the drives of its impact have ended (within ten steps of it), the
rigid path once it has struck too (the contact model acts early, at its acting gap): after that
the free motion is the flow's, and a penalised spinning body in air loses spin to the
convection of momentum through its cells (``docs/measurements.md``).

``blockwave validate impacts [--incidence DEG ...] [--mu μ ...] [--turn DEG ...] [--spin RAD/S ...]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

SPEED = 1.0  # m/s
RADIUS = 0.05
BOX = 0.1
CELLS_PER_METRE = 100
RESTITUTION_DISC = 0.8
OBLIQUE_TOLERANCE = 0.03  # of |V|: the issue's
BOX_TOLERANCE = 0.05  # of the striker's speed (and speed over size for spins): the issue's

CASE = """name = "impact"
[domain]
size = [{lx}, {ly}]
cells = [{nx}, {ny}]
[physics]
gravity = [0.0, 0.0]
[time]
end = {end}
dt_max = 0.002
[solver]
augmentation = 1e6
[collision]
restitution = {e}
friction = {mu}
[output]
fields = false
"""


def oblique_theory(incidence: float, mu: float, e: float = RESTITUTION_DISC) -> tuple[float, float]:
    """Rigid Coulomb theory for a spinless disc on a wall: ``(v_t', ω' R)`` per unit speed."""
    vn, vt = math.cos(math.radians(incidence)), math.sin(math.radians(incidence))
    if 3.0 * mu * (1.0 + e) * vn <= vt:
        return vt - mu * (1.0 + e) * vn, 2.0 * mu * (1.0 + e) * vn
    return 2.0 / 3.0 * vt, 2.0 / 3.0 * vt


def _polygon(centre, half: float, turn: float) -> str:
    c, s = math.cos(turn), math.sin(turn)
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    points = [[centre[0] + c * x - s * y, centre[1] + s * x + c * y] for x, y in corners]
    return ", ".join(f"[{x:.9f}, {y:.9f}]" for x, y in points)


def oblique_case(incidence: float, mu: float) -> str:
    """The disc six cells above the floor, moving down at ``incidence``, to strike it at x = 0.6 m."""
    cell = 1.0 / CELLS_PER_METRE
    vx, vy = SPEED * math.sin(math.radians(incidence)), -SPEED * math.cos(math.radians(incidence))
    height = RADIUS + 6 * cell
    arrival = (height - RADIUS) / -vy
    text = CASE.format(lx=1.0, ly=0.3, nx=CELLS_PER_METRE, ny=30, end=arrival + 0.1, e=RESTITUTION_DISC, mu=mu)
    x = 0.6 - vx * arrival
    return text + (
        f'[[body]]\nshape = "disc"\nradius = {RADIUS}\ncenter = [{x:.9f}, {height:.9f}]\ndensity = 2500.0\n'
        f"velocity = [{vx:.12f}, {vy:.12f}]\n"
    )


def box_case(turn_degrees: float) -> str:
    """A striker at 1 m/s along x into a resting box, six cells apart (nearest points)."""
    cell = 1.0 / CELLS_PER_METRE
    turn = math.radians(turn_degrees)
    reach = 0.5 * BOX * (abs(math.cos(turn)) + abs(math.sin(turn)))  # the turned box's half width along x
    struck = (0.6, 0.25)
    striker = (struck[0] - 0.5 * BOX - reach - 6 * cell, 0.25)
    end = 6 * cell / SPEED + 0.1
    text = CASE.format(lx=1.0, ly=0.5, nx=CELLS_PER_METRE, ny=50, end=end, e=0.5, mu=0.4)
    return text + (
        f'[[body]]\nshape = "polygon"\nvertices = [{_polygon(striker, 0.5 * BOX, turn)}]\ndensity = 2500.0\n'
        f"velocity = [{SPEED}, 0.0]\n"
        f'[[body]]\nshape = "polygon"\nvertices = [{_polygon(struck, 0.5 * BOX, 0.0)}]\ndensity = 2500.0\n'
    )


def both_paths(text: str, closing_speed: float):
    """The bodies' final states through the full solver and the rigid path, from the same start;
    ``closing_speed`` (m/s) along the impact's normal."""
    from blockwave.bodies.collision.partners import obstacles_of_case
    from blockwave.bodies.rigidsim import simulate
    from blockwave.case import Case
    from blockwave.simulation import Simulation

    case = Case.from_text(text)
    simulation = Simulation(case, quiet=True)
    start = simulation.ensemble.state.copy()
    model = simulation.contacts
    while simulation.state.t < case.time.end - 1e-12 and not (len(model.log) and not model.driving):
        simulation.advance(simulation.next_dt())
    end = simulation.state.t
    friction = model.friction
    # the contact model acts on an impact up to its acting gap early; without gravity the motion
    # after the impact is free, so the rigid path is read later, once it has struck too
    later = 1.5 * model.gaps.widest / closing_speed
    trajectory, _ = simulate(
        start, model.box, obstacles_of_case(case), case.physics.gravity, end + later, 1e-4,
        shapes=simulation.ensemble.shapes, friction=friction[:, 0], kinetic_friction=friction[:, 1],
    )  # fmt: skip
    full = simulation.ensemble.state
    return (full.V.copy(), full.omega.copy()), (trajectory.V[-1], trajectory.omega[-1])


def run_oblique(incidence: float, mu: float) -> dict:
    """The disc's ``(v_t', ω' R)`` through both paths against theory; errors per unit speed."""
    closing = SPEED * math.cos(math.radians(incidence))
    (V, omega), (V_rigid, omega_rigid) = both_paths(oblique_case(incidence, mu), closing)
    vt, spin = oblique_theory(incidence, mu)
    # the disc moves along +x and spins clockwise (ω < 0) after striking the floor
    errors = (abs(V[0, 0] - vt * SPEED), abs(-omega[0] * RADIUS - spin * SPEED))
    rigid = (abs(V_rigid[0, 0] - vt * SPEED), abs(-omega_rigid[0] * RADIUS - spin * SPEED))
    return {
        "scene": f"disc {incidence:g}°, μ {mu:g}",
        "full": (V[0, 0], -omega[0] * RADIUS),
        "rigid": (V_rigid[0, 0], -omega_rigid[0] * RADIUS),
        "theory": (vt * SPEED, spin * SPEED),
        "error": max(errors) / SPEED,
        "rigid_error": max(rigid) / SPEED,
        "pass": max(errors) <= OBLIQUE_TOLERANCE * SPEED,
    }


def run_box(turn_degrees: float) -> dict:
    """Both boxes' velocities and spins through both paths; the error per unit speed (spins per
    unit speed over size)."""
    (V, omega), (V_rigid, omega_rigid) = both_paths(box_case(turn_degrees), SPEED)
    spin_scale = SPEED / BOX
    error = max(float(np.abs(V - V_rigid).max()) / SPEED, float(np.abs(omega - omega_rigid).max()) / spin_scale)
    return {
        "scene": "box on box " + ("edge-on" if turn_degrees == 0 else f"corner-first ({turn_degrees:g}°)"),
        "full": (*V.ravel(), *omega),
        "rigid": (*V_rigid.ravel(), *omega_rigid),
        "error": error,
        "pass": error <= BOX_TOLERANCE,
    }


def spin_decay(spin: float, duration: float = 0.2) -> float:
    """The decay rate (1/s) of a disc's spin ``spin`` (rad/s) in still air without gravity: the
    slope of ``log |ω|`` over ``duration``."""
    from blockwave.case import Case
    from blockwave.simulation import Simulation

    text = CASE.format(lx=1.0, ly=0.3, nx=CELLS_PER_METRE, ny=30, end=duration, e=0.0, mu=0.0)
    text += f'[[body]]\nshape = "disc"\nradius = {RADIUS}\ncenter = [0.5, 0.15]\ndensity = 2500.0\nspin = {spin}\n'
    simulation = Simulation(Case.from_text(text), quiet=True)
    t, omega = [], []
    while simulation.state.t < duration - 1e-12:
        simulation.advance(simulation.next_dt())
        t.append(simulation.state.t), omega.append(abs(simulation.ensemble.state.omega[0]))
    return float(-np.polyfit(t, np.log(omega), 1)[0])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="blockwave validate impacts", description=__doc__.splitlines()[0])
    parser.add_argument("--incidence", type=float, nargs="*", default=[10.0, 30.0, 50.0, 80.0])
    parser.add_argument("--mu", type=float, nargs="*", default=[0.1, 0.5])
    parser.add_argument("--turn", type=float, nargs="*", default=[0.0, 30.0], help="striker's turn, degrees")
    parser.add_argument("--spin", type=float, nargs="*", default=[1.5, 15.0], help="free spins to follow, rad/s")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    results = [run_oblique(incidence, mu) for mu in args.mu for incidence in args.incidence]
    results += [run_box(turn) for turn in args.turn]
    print("| scene | full solver | rigid path | theory | error | pass |")
    print("|---|---|---|---|---|---|")
    for r in results:
        show = ", ".join(f"{x:+.4f}" for x in r["full"]), ", ".join(f"{x:+.4f}" for x in r["rigid"])
        theory = ", ".join(f"{x:.4f}" for x in r["theory"]) if "theory" in r else "—"
        print(
            f"| {r['scene']} | {show[0]} | {show[1]} | {theory} | {r['error']:.4f} | {'yes' if r['pass'] else 'NO'} |"
        )
    for spin in args.spin:
        print(f"free spin {spin:g} rad/s in still air: decays at {spin_decay(spin):.4g} /s (air's torque: 2e-5 /s)")
    passed = sum(r["pass"] for r in results)
    print(f"impacts: {passed}/{len(results)} pass; {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0 if passed == len(results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
