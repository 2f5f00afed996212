"""The collision step of the CFD loop (bodies/collision/contact_model.py), without a flow solve.

The bodies of a case (``Case.from_text`` → ``Ensemble``) are moved by a stand-in for the
flow: each step the model's drive force is applied to the rigid body, a fraction
``response`` of it taking effect (1: a free rigid body, as a dense disc in air; < 1: fluid
and penalty taking part of the push), plus the predicted gravity and buoyancy, then the body
moves with its new velocity (the implicit step's ``X += V^{n+1} dt``) and is rasterised
again. This is the CFD loop's sequence (rasterise → forces → flow → bodies → after_step)
with the flow replaced by Newton's law.

Tolerances: sums of face forces against ``m ΔV / dt`` differ by round-off of sums of a few
hundred terms (≈1e-15 relative), so 1e-10 (the issue's bound) has five orders of margin;
post-collision velocities against the closed form of two-disc-collision.md are O(1) numbers
from the same formulas, 1e-12.
"""

from __future__ import annotations

import numpy as np
import pytest

from blockwave.bodies.collision.contact_model import PUSH_OUT_RATE, ContactModel
from blockwave.bodies.collision.face_forces import face_forces
from blockwave.bodies.collision.log import COLLISION_COLUMNS
from blockwave.bodies.ensemble import Ensemble
from blockwave.case import Case
from blockwave.simulation import Simulation

R = 0.1
H = 0.01  # cell size of the cases below
DT = 1.9e-3  # a disc at 1 m/s moves 0.19 cell per step (the time loop allows 0.25)
X1 = (0.2, 0.2)  # D1's start; D2 at (X1 + 0.5, X1 + y): the paper's Fig. 4

TWO_DISCS = """
name = "two-discs"
[domain]
size = [1.0, 0.6]
cells = [100, 60]
[boundary]
left = "free-slip"
right = "free-slip"
bottom = "free-slip"
top = "free-slip"
[physics]
gravity = [0.0, 0.0]
[time]
end = 1.0
[collision]
restitution = {e}
detection = "{detection}"
zone_cells = {zone}
distance_margin = {margin}
[[body]]
shape = "disc"
radius = 0.1
center = [0.2, 0.2]
density = 2500.0
velocity = [1.0, 0.0]
[[body]]
shape = "disc"
radius = 0.1
center = [0.7, {y2}]
density = 2500.0
"""


def two_discs(y: float, e: float = 1.0, detection: str = "distance", zone: int = 2, margin: float = 0.0):
    """The paper's set-up, detection by the case defaults unless asked."""
    case = Case.from_text(TWO_DISCS.format(e=e, detection=detection, zone=zone, margin=margin, y2=X1[1] + y))
    ensemble = Ensemble(case, case.grid(), case.fluid_air.viscosity, DT)
    return case, ensemble, ContactModel(case, case.grid(), ensemble)


def step(model: ContactModel, ensemble: Ensemble, t: float, dt: float = DT, response: float = 1.0):
    """One step of the stand-in loop; returns the solid and the drives it applied."""
    solid = ensemble.rasterise()
    state = ensemble.state
    drive = model.forces(solid, dt, t)
    state.V = state.V + response * (model.accel + drive.body_force / state.mass[:, None]) * dt
    state.move(dt)
    model.after_step(dt, t + dt)
    return solid, drive


def run(model, ensemble, steps: int, response: float = 1.0, until_rows: int | None = None):
    t = 0.0
    for n in range(steps):
        step(model, ensemble, t, response=response)
        t += DT
        if until_rows is not None and len(model.log) >= until_rows and not model.driving:
            return n + 1
    return steps


def reference(y: float, e: float):
    """two-disc-collision.md, equal masses, V1 = (1, 0), V2 = 0."""
    sin = y / (2 * R)
    cos = np.sqrt(1 - sin**2)
    k = (1 + e) / 2 * cos
    return np.array([1 - k * cos, -k * sin]), k * np.array([cos, sin]), np.array([cos, sin]), 0.5 - 2 * R * cos


ACT_GAP = 4.75 * H  # two discs: 2 cells of clearance each, plus 3 steps at a quarter cell


def first_action_step(t_contact: float, approach: float, act_gap: float = ACT_GAP) -> int:
    """The first step n (t = n dt) where the gap along the contact normal, v_n (t_c - t), is at
    most the acting gap."""
    n = int(np.ceil((t_contact - act_gap / approach) / DT - 1e-9))
    slack = (t_contact - n * DT) * approach - act_gap
    assert slack < -1e-6 * H, "configuration sits on the step boundary"
    return n


@pytest.mark.parametrize("y", [0.0, 0.07, 0.14])
def test_paper_contact_is_acted_on_at_the_predicted_step_with_the_paper_velocities(y):
    case, ensemble, model = two_discs(y, e=1.0)
    V1, V2, normal, t_contact = reference(y, 1.0)
    expected = first_action_step(t_contact, approach=normal[0])
    t = 0.0
    for n in range(expected + 1):  # noqa: B007 (the step it stopped at is read below)
        step(model, ensemble, t)
        t += DT
        if model.log:
            break
    assert n == expected
    (row,) = model.log
    assert row.t_detect == pytest.approx(expected * DT, abs=1e-12)
    assert row.t == pytest.approx(t_contact, rel=1e-12)  # the predicted instant of contact
    assert (row.id_a, row.id_b) == (1, 2)
    np.testing.assert_allclose(row.normal, normal, atol=1e-12)
    np.testing.assert_allclose(row.va, [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(row.vb, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(row.va_plus, V1, atol=1e-12)
    np.testing.assert_allclose(row.vb_plus, V2, atol=1e-12)
    # a free rigid body reaches its target in the forced step: the drive ends after 1 step
    assert row.steps == 1 and row.finished
    np.testing.assert_allclose(ensemble.state.V, [V1, V2], atol=1e-12)


def test_clearance_in_metres_sets_the_acting_gap():
    """``[collision] clearance = 0.04`` (4 cells here): two discs are acted on at twice it plus
    the 3 steps of travel (a quarter cell each), 8.75 cells, not at the default 4.75."""
    text = TWO_DISCS.format(e=1.0, detection="distance", zone=2, margin=0.0, y2=X1[1])
    case = Case.from_text(text, ["collision.clearance=0.04"])
    ensemble = Ensemble(case, case.grid(), case.fluid_air.viscosity, DT)
    model = ContactModel(case, case.grid(), ensemble)
    _, _, normal, t_contact = reference(0.0, 1.0)
    expected = first_action_step(t_contact, approach=normal[0], act_gap=2 * 0.04 + 0.75 * H)
    assert expected < first_action_step(t_contact, approach=normal[0]) - 10
    t = 0.0
    for n in range(expected + 1):  # noqa: B007 (the step it stopped at is read below)
        step(model, ensemble, t)
        t += DT
        if model.log:
            break
    assert n == expected


def test_face_forces_integrate_to_the_momentum_change_on_the_body_cells_only():
    case, ensemble, model = two_discs(0.09, e=0.5)
    _, _, _, t_contact = reference(0.09, 0.5)
    t = 0.0
    while not model.log:
        state = ensemble.state
        V_before = state.V.copy()
        solid, drive = step(model, ensemble, t)
        t += DT
    mass = ensemble.state.mass
    V_target = np.array([model.log[0].va_plus, model.log[0].vb_plus])
    expected = mass[:, None] * (V_target - V_before) / DT
    assert np.all(np.abs(expected) > 1e3)  # both discs are driven, hard
    np.testing.assert_allclose(drive.body_force, expected, rtol=1e-10)
    dv = case.grid().cell_area
    total = np.array([drive.force_u.sum(), drive.force_v.sum()]) * dv
    np.testing.assert_allclose(total, expected.sum(axis=0), rtol=1e-10, atol=1e-10 * np.abs(expected).max())
    # each disc on its own: the faces of its own cells carry exactly its m ΔV / dt
    linear = ensemble.density[:, None] * (V_target - V_before) / DT
    for k in range(2):
        only = np.zeros_like(linear)
        only[k] = linear[k]
        gu, gv, force, _ = face_forces(
            case.grid(), solid.footprints, solid_centres(solid, ensemble, V_before), only, np.zeros(2)
        )
        np.testing.assert_allclose([gu.sum() * dv, gv.sum() * dv], expected[k], rtol=1e-10)
        touched = np.zeros((case.grid().nx, case.grid().ny), bool)
        fp = solid.footprints[k]
        touched[fp.window] = fp.values > 0
        on_u = np.zeros(gu.shape, bool)
        on_u[:-1] |= touched
        on_u[1:] |= touched
        on_v = np.zeros(gv.shape, bool)
        on_v[:, :-1] |= touched
        on_v[:, 1:] |= touched
        assert np.all(gu[~on_u] == 0) and np.all(gv[~on_v] == 0)  # nothing outside the body's cells' faces
    # and the two discs' forces are opposite: momentum is exchanged, not created
    np.testing.assert_allclose(expected.sum(axis=0), 0.0, atol=1e-10 * np.abs(expected).max())


def solid_centres(solid, ensemble, V_before):
    """Centres at the start of the step the solid was rasterised at."""
    return ensemble.state.X - ensemble.state.V * DT


@pytest.mark.parametrize(
    "response, steps, converged", [(1.0, 1, True), (0.7, 4, True), (0.85, 3, True), (0.1, 10, False)]
)
def test_drives_stop_within_one_percent_or_after_ten_steps(response, steps, converged):
    # error after s forced steps = (1 - f)^s of the change: the first s with (1 - f)^s <= 0.01
    case, ensemble, model = two_discs(0.05, e=0.5)
    run(model, ensemble, 400, response=response, until_rows=1)
    (row,) = model.log
    assert row.finished and row.steps == steps
    records = model.forcing.log
    assert sorted(r.body for r in records) == [1, 2]
    assert all(r.steps == steps and r.converged == converged for r in records)
    assert not model.active_pairs  # the pair is released when its drives end


def test_log_rows_follow_the_collisions_csv_contract():
    assert COLLISION_COLUMNS == (
        "t",
        "id_a",
        "id_b",
        "nx",
        "ny",
        "ua",
        "va",
        "ub",
        "vb",
        "ua_plus",
        "va_plus",
        "ub_plus",
        "vb_plus",
        "steps",
        "t_detect",
    )
    case, ensemble, model = two_discs(0.11, e=0.5)
    run(model, ensemble, 200, response=0.7)
    assert model.log.drain() == model.log[:1] and model.log.drain() == []  # each row once, when final
    (row,) = model.log
    values = row.as_dict()
    assert list(values) == list(COLLISION_COLUMNS)
    assert all(isinstance(v, float) for k, v in values.items() if k not in ("id_a", "id_b", "steps"))
    assert values["steps"] == 4 and values["id_a"] == 1 and values["id_b"] == 2
    before = np.array([values["ua"], values["va"], values["ub"], values["vb"]])
    after = np.array([values["ua_plus"], values["va_plus"], values["ub_plus"], values["vb_plus"]])
    mass = ensemble.state.mass
    np.testing.assert_allclose(
        mass[0] * after[:2] + mass[1] * after[2:], mass[0] * before[:2] + mass[1] * before[2:], atol=1e-12 * mass[0]
    )


@pytest.mark.slow
@pytest.mark.parametrize("zone, margin", [(2, 0.0), (12, 0.12)])
def test_both_detection_modes_give_the_same_contacts(zone, margin):
    # The scans reach at least what the acting gap needs (the case defaults, 2 cells, are
    # widened to 9 cells for the array and 7.25 for the distance), so both see the pair before
    # it is due and the horizon alone decides: identical rows, whatever the case asks.
    for y in (0.0, 0.06, 0.12, 0.18):
        logs = []
        for detection in ("array", "distance"):
            _, ensemble, model = two_discs(y, e=0.5, detection=detection, zone=zone, margin=margin)
            run(model, ensemble, 300, until_rows=1)
            logs.append(model.log)
        (a,), (d,) = logs
        np.testing.assert_allclose(a.values(), d.values(), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("y, closest", [(0.0, 4.25), (0.1, 4.25), (0.17, 4.25), (0.19, 3.75)])
def test_discs_are_acted_on_outside_the_range_where_penalised_bodies_lock(y, closest):
    # Two penalised discs lock together below a gap of about 1.9 cells (see the module
    # docstring); the pair is acted on at a normal gap of 4.75 cells, less one step of travel,
    # and with e = 0 then slides at that normal gap, so the identification arrays keep several
    # free cells between them. Near grazing (y = 0.19) the pair is still beyond the scan's
    # reach (7.25 cells of centre distance) when the normal gap passes 4.75 cells, and is acted
    # on when seen, at 4.05 cells: still outside the locking range.
    _, ensemble, model = two_discs(y, e=0.0)
    t, smallest, free = 0.0, np.inf, np.inf
    for _ in range(300):
        solid, _ = step(model, ensemble, t)
        t += DT
        X = ensemble.state.X
        smallest = min(smallest, np.hypot(*(X[1] - X[0])) - 2 * R)
        free = min(free, free_cells_between(solid.ident, 1, 2))
    assert [(row.id_a, row.id_b) for row in model.log if row.id_b > 0] == [(1, 2)]
    assert smallest >= closest * H and free >= 3


def free_cells_between(ident: np.ndarray, a: int, b: int) -> int:
    """Least number of free cells between cells of ids a and b (Chebyshev distance - 1)."""
    ia = np.argwhere(ident == a)
    ib = np.argwhere(ident == b)
    return int(np.abs(ia[:, None, :] - ib[None, :, :]).max(axis=2).min()) - 1


def test_a_retried_step_recomputes_the_force_without_detecting_again():
    case, ensemble, model = two_discs(0.0)
    t = 0.0
    while True:
        solid = ensemble.rasterise()
        fu, fv, _, _ = model.forces(solid, DT, t)
        if model.log:
            break
        model.after_step(DT, t + DT)
        ensemble.state.move(DT)
        t += DT
    fu2, fv2, _, _ = model.forces(solid, DT / 2, t)  # the time loop halved the step
    assert len(model.log) == 1
    np.testing.assert_allclose(fu2, 2 * fu, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(fv2, 2 * fv, rtol=1e-12, atol=1e-9)


WALLS = """
name = "walls"
[domain]
size = [0.6, 0.6]
cells = [60, 60]
[boundary]
left = "no-slip"
right = "free-slip"
bottom = "no-slip"
top = "open"
[physics]
gravity = [0.0, {g}]
[time]
end = 1.0
[collision]
restitution = 0.5
[[body]]
shape = "disc"
radius = 0.05
center = [{x}, {y}]
density = 2500.0
velocity = [{u}, {v}]
restitution = {e}
{obstacles}
"""


def single_disc(x, y, u, v, g=0.0, e=0.5, obstacles=""):
    case = Case.from_text(WALLS.format(x=x, y=y, u=u, v=v, g=g, e=e, obstacles=obstacles))
    ensemble = Ensemble(case, case.grid(), case.fluid_air.viscosity, DT)
    return ensemble, ContactModel(case, case.grid(), ensemble)


def test_walls_bounce_with_the_body_restitution_and_open_sides_are_not_walls():
    ensemble, model = single_disc(0.3, 0.3, 1.0, 0.0, e=0.8)
    run(model, ensemble, 150)
    (row,) = model.log
    assert row.id_b == -2
    np.testing.assert_allclose(row.normal, [1.0, 0.0])
    np.testing.assert_allclose(row.va_plus, [-0.8, 0.0], atol=1e-12)
    np.testing.assert_allclose(row.vb, [0, 0]) and np.testing.assert_allclose(row.vb_plus, [0, 0])
    ensemble, model = single_disc(0.3, 0.3, 0.0, 1.0)
    run(model, ensemble, 150)
    assert list(model.log) == []  # the top is open: the disc leaves


def test_obstacles_of_the_case_are_partners_with_the_ids_after_the_bodies():
    obstacles = """
[[obstacle]]
shape = "disc"
radius = 0.05
center = [0.45, 0.3]
[[obstacle]]
shape = "polygon"
vertices = [[0.05, 0.2], [0.15, 0.2], [0.15, 0.4], [0.05, 0.4]]
"""
    ensemble, model = single_disc(0.3, 0.3, 1.0, 0.0, e=1.0, obstacles=obstacles)
    run(model, ensemble, 150, until_rows=2)
    rows = model.log
    assert [(r.id_a, r.id_b) for r in rows[:2]] == [(1, 2), (1, 3)]
    np.testing.assert_allclose(rows[0].va_plus, [-1.0, 0.0], atol=1e-12)  # head-on, infinite mass
    np.testing.assert_allclose(rows[1].normal, [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(rows[1].va_plus, [1.0, 0.0], atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("response", [1.0, 0.5])
def test_a_disc_resting_on_the_floor_neither_jitters_nor_sinks(response):
    # Dropped from 5 cm with e = 0.5 under gravity: it bounces, then rests; the resting
    # contact (approach below 2 g dt) is driven to zero normal speed every step, and the
    # prediction includes this step's gravity, so the disc then stays put exactly. With a
    # half response (a body in water: added mass) a drive takes 7 steps; its target then
    # follows the ballistic motion after the impact, else holding V+ for those steps would
    # lift the disc every bounce and the bounces would never die out.
    ensemble, model = single_disc(0.3, 0.1, 0.0, 0.0, g=-9.81, e=0.5)
    heights = []
    t = 0.0
    for _ in range(1500):
        step(model, ensemble, t, response=response)
        t += DT
        heights.append(ensemble.state.X[0, 1])
    heights = np.array(heights)
    late = heights[-500:]
    assert np.ptp(late) < 1e-12  # no jitter, no sinking
    # at rest within its clearance at rest (a tenth of a cell) and the horizon's travel at the
    # rest speed (0.08 cell here): closer than any cell, outside the floor
    assert 0.0 < late[0] - 0.05 <= 0.2 * H
    assert np.abs(ensemble.state.V).max() < 1e-12
    assert all(row.id_b == -3 for row in model.log)
    assert 1 <= len(model.log) <= 10  # bounces logged; the resting contact is not
    # the bounces die out: the fast ones each slower than the last; the last few turn round at
    # levels up to one step of travel apart (response 1) or lose height to the drive's lag (0.5)
    speeds = np.array([-row.va[1] for row in model.log])
    fast = speeds[speeds > 0.1]
    assert np.all(np.diff(fast) < 0) and speeds[-1] < 0.5 * speeds[0]


def test_a_stack_on_the_floor_stays_still_from_resting_contact():
    """Two discs stacked on the floor, each within its clearance at rest of what it rests on (0.05
    cell off the floor, 0.17 cell apart): under gravity neither moves nor jitters, to round-off,
    for 500 steps, and no impact is logged. The top disc's contact is at rest under the
    predicted motion (both discs fall at g dt) and closes only once the floor holds the lower
    one, so it must be resolved with the floor's contact."""
    top = """
[[body]]
shape = "disc"
radius = 0.05
center = [0.3, 0.1522]
density = 2500.0
"""
    ensemble, model = single_disc(0.3, 0.0505, 0.0, 0.0, g=-9.81, e=0.5, obstacles=top)
    X0 = ensemble.state.X.copy()
    t = 0.0
    for _ in range(500):
        step(model, ensemble, t)
        t += DT
    assert np.abs(ensemble.state.X - X0).max() < 1e-12
    assert np.abs(ensemble.state.V).max() < 1e-12
    assert list(model.log) == []


def test_a_resting_disc_pushed_by_a_force_the_prediction_leaves_out_does_not_sink():
    """A disc on the floor under an extra 2 m/s² downwards that the model does not predict (the
    fluid's forces beyond buoyancy): the resting contact holds it to the predicted motion, the extra
    force moves it down by a dt² a step, and the overlap's push-out, 0.2 of the overlap a step,
    holds it where the two balance, an overlap of a dt² / 0.2 (3.6e-5 m, 0.004 cell), to 1e-3 (the
    drive's force is the rasterised disc's, 7e-5 off the exact mass's). Without the push-out it
    would sink by a dt² every step, 0.36 cell over the 500 steps."""
    extra = -2.0
    ensemble, model = single_disc(0.3, 0.0505, 0.0, 0.0, g=-9.81, e=0.5)
    t, overlaps = 0.0, []
    for _ in range(500):
        solid = ensemble.rasterise()
        drive = model.forces(solid, DT, t)
        state = ensemble.state
        state.V = state.V + (model.accel + drive.body_force / state.mass[:, None]) * DT + [0.0, extra * DT]
        state.move(DT)
        model.after_step(DT, t + DT)
        t += DT
        overlaps.append(0.05 - ensemble.state.X[0, 1])
    balance = -extra * DT**2 / PUSH_OUT_RATE
    assert max(overlaps) <= balance * (1.0 + 1e-3)
    assert overlaps[-1] == pytest.approx(balance, rel=1e-3)


BOUNCE = """
name = "bounce"
[domain]
size = [{width}, 0.5]
cells = [{nx}, 32]
[boundary]
top = "open"
[time]
end = 0.62
dt_max = 0.002
[collision]
restitution = 0.8
[[body]]
shape = "disc"
radius = 0.05
center = [{x}, 0.3]
density = 2500.0
velocity = [{u}, 0.0]
[output]
fields = false
"""


def floor_impacts(tmp_path, width=0.5, nx=32, x=0.25, u=0.0):
    """The collisions.csv rows of a dense disc (2500 kg/m³, e = 0.8) dropped from 0.3 m in air
    with horizontal speed ``u``, through the full solver, that hit the floor."""
    case = Case.from_text(BOUNCE.format(width=width, nx=nx, x=x, u=u))
    Simulation(case, out_dir=tmp_path, quiet=True).run()
    rows = np.genfromtxt(tmp_path / "collisions.csv", delimiter=",", names=True, ndmin=1)
    floor = rows[rows["id_b"] == -3]
    assert len(floor) >= 2
    return floor


@pytest.mark.slow
def test_disc_bounces_on_the_floor_with_the_restitution_ratio(tmp_path):
    """A dense disc (2500 kg/m³) dropped in air through the full solver: the second
    impact speed over the first equals e within the issue's 5 %. Between the impacts
    the disc flies up and down through air, whose drag is O(ρ_a/ρ_s) = 5e-4 of its
    weight, so the ratio measures the collision model (measured 0.797 for e = 0.8)."""
    floor = floor_impacts(tmp_path)
    ratio = floor["va"][1] / floor["va"][0]
    assert abs(ratio / 0.8 - 1.0) <= 0.05, ratio


@pytest.mark.slow
def test_oblique_bounce_keeps_the_restitution_ratio_and_the_horizontal_speed(tmp_path):
    """The same disc thrown at 0.9 m/s across a 1 m box: frictionless impacts leave the
    horizontal speed alone and the vertical ratio is e. Air changes either by O(rho_a/rho_s)
    = 5e-4, so both are held to 2 % (docs/measurements.md has the measured values)."""
    floor = floor_impacts(tmp_path, width=1.0, nx=64, x=0.15, u=0.9)
    assert abs(floor["va"][1] / floor["va"][0] / 0.8 - 1.0) <= 0.02, floor["va"][:2]
    assert abs(floor["ua"][1] / 0.9 - 1.0) <= 0.02, floor["ua"][:2]


def test_overlaps_measure_the_deepest_overlap_and_penetration():
    """ContactModel.overlaps, which summary.json reports in cells: two discs of radius 0.1 m with
    centres 0.19 m apart overlap by 0.01 m; a disc 0.03 m above the floor penetrates it by 0.02 m
    (discs apart and clear of the walls: both 0). Exact geometry, so to round-off."""
    _, ensemble, model = two_discs(0.0)
    assert model.overlaps() == (0.0, 0.0)
    ensemble.state.X[1] = ensemble.state.X[0] + (0.19, 0.0)
    overlap, penetration = model.overlaps()
    assert overlap == pytest.approx(0.01, abs=1e-12) and penetration == 0.0
    ensemble.state.X[0, 1] = 0.08
    assert model.overlaps()[1] == pytest.approx(0.02, abs=1e-12)


BOX_ON_INCLINE = """
name = "incline"
[domain]
size = [1.0, 0.3]
cells = [100, 30]
[boundary]
top = "open"
[physics]
gravity = [{gx}, {gy}]
[time]
end = 1.0
[collision]
restitution = 0.0
friction = {mu}
[[body]]
shape = "polygon"
vertices = [[0.2, 0.0005], [0.3, 0.0005], [0.3, 0.0505], [0.2, 0.0505]]
density = 2500.0
"""


@pytest.mark.parametrize(("degrees", "mu"), [(20.0, 0.5), (35.0, 0.5), (35.0, 0.3)])
def test_a_box_on_an_incline_rests_below_its_friction_angle_and_slides_above(degrees, mu):
    """A box on the floor under gravity tilted by theta (an incline), in the stand-in loop (a
    rigid response): the resting contact's friction cone holds it where tan theta <= mu, else
    it slides at g (sin theta - mu cos theta), the rigid answer, to round-off (1e-9 of it)."""
    theta = np.radians(degrees)
    gx, gy = 9.81 * np.sin(theta), -9.81 * np.cos(theta)
    case = Case.from_text(BOX_ON_INCLINE.format(gx=gx, gy=gy, mu=mu))
    ensemble = Ensemble(case, case.grid(), case.fluid_air.viscosity, DT)
    model = ContactModel(case, case.grid(), ensemble)
    X0 = ensemble.state.X.copy()
    run(model, ensemble, 50)
    state = ensemble.state
    expected = max(0.0, 9.81 * (np.sin(theta) - mu * np.cos(theta)))
    # the buoyancy of air (1.2 / 2500) is in the predicted motion: the rigid answer less it
    expected *= 1.0 - 1.2 / 2500.0 if expected else 1.0
    assert state.V[0, 0] == pytest.approx(expected * 50 * DT, rel=1e-9, abs=1e-12)
    assert abs(state.V[0, 1]) < 1e-12 and abs(state.X[0, 1] - X0[0, 1]) < 1e-12


@pytest.mark.slow
def test_the_box_stack_rests_through_the_full_solver():
    """The shipped box-stack (five boxes, friction 0.5, in air) for 0.2 s: every contact is a
    resting one from the start and the stack holds still; the issue asks for 1e-3 of a box's
    size over 2 s (measured 4.7e-12 over the 2 s, docs/measurements.md), held here over 0.2 s."""
    simulation = Simulation(Case.load("box-stack", ["time.end=0.2"]), quiet=True)
    state = simulation.ensemble.state
    X0, angle0 = state.X.copy(), state.angle.copy()
    while simulation.state.t < 0.2 - 1e-12:
        simulation.advance(simulation.next_dt())
    assert np.abs(state.X - X0).max() <= 1e-3 * 0.2
    assert np.abs(state.angle - angle0).max() <= 1e-3
    assert list(simulation.contacts.log) == []  # no impact: it rests


@pytest.mark.parametrize("y", [0.0, 0.07])
def test_a_free_disc_rebounds_off_a_held_disc_as_off_a_fixed_one(y):
    """The paper's pair with D2 held (``motion = "held"``): D2 is a partner of infinite mass
    with the id after the obstacles', so D1 leaves with ``V − (1 + e)(V·N) N`` (a disc obstacle's
    closed form, 1e-12 as the paper's velocities above) and D2 never moves."""
    text = TWO_DISCS.format(e=0.5, detection="distance", zone=2, margin=0.0, y2=X1[1] + y) + 'motion = "held"\n'
    case = Case.from_text(text)
    ensemble = Ensemble(case, case.grid(), case.fluid_air.viscosity, DT)
    model = ContactModel(case, case.grid(), ensemble)
    run(model, ensemble, 250, until_rows=1)
    (row,) = model.log
    sin = y / (2 * R)
    normal = np.array([np.sqrt(1 - sin**2), sin])
    assert (row.id_a, row.id_b) == (1, 3)
    np.testing.assert_allclose(row.normal, normal, atol=1e-12)
    np.testing.assert_allclose(row.va_plus, [1.0, 0.0] - 1.5 * normal[0] * normal, atol=1e-12)
    assert np.array_equal(ensemble.state.X[1], [0.7, X1[1] + y]) and not ensemble.state.V[1].any()


@pytest.mark.slow
def test_a_disc_bounces_on_a_held_disc_as_on_a_disc_obstacle(tmp_path):
    """The floor bounce's disc dropped in air onto a held disc of its size, through the full
    solver: the held disc is the partner (id 3, after the two bodies) of every impact and never
    moves; the first impact leaves with −e times its speed (the closed form, 1e-12) and matches
    the impact on a disc obstacle in the same place within 1e-3 (the runs differ only in the
    held body's cells holding its density where the obstacle's hold air: O(ρ_a/ρ_s) = 5e-4)."""
    solid = 'shape = "disc"\nradius = 0.05\ncenter = [0.25, 0.1]\n'
    first = {}
    for kind, section in (
        ("held", f"[[body]]\n{solid}density = 2500.0\nmotion = 'held'\n"),
        ("fixed", f"[[obstacle]]\n{solid}"),
    ):
        case = Case.from_text(BOUNCE.format(width=0.5, nx=32, x=0.25, u=0.0) + section)
        simulation = Simulation(case, out_dir=tmp_path / kind, quiet=True)
        simulation.run()
        rows = np.genfromtxt(tmp_path / kind / "collisions.csv", delimiter=",", names=True, ndmin=1)
        first[kind] = rows[0]
        if kind == "held":
            assert set(rows["id_b"]) == {3}
            assert (
                np.array_equal(simulation.ensemble.state.X[1], [0.25, 0.1]) and not simulation.ensemble.state.V[1].any()
            )
    assert first["held"]["va_plus"] == pytest.approx(-0.8 * first["held"]["va"], rel=1e-12)
    for key in ("t", "va", "va_plus"):
        assert first["held"][key] == pytest.approx(first["fixed"][key], rel=1e-3)
