"""Impulses at contact points, with torque and Coulomb friction: impacts and resting contacts.

At a contact point (:class:`~blockwave.bodies.collision.outline.PointContacts`) with unit
normal ``N`` from ``a`` to ``b``, tangent ``T = (-N_y, N_x)`` and arms ``r_a``, ``r_b`` from
the centres, the impulse ``P = J_n N + J_t T`` acts ``+P`` on ``b`` and ``-P`` on ``a``:

    m_b dV_b = P,   I_b dω_b = r_b x P,   m_a dV_a = -P,   I_a dω_a = -r_a x P,

with ``I = ρ J`` (``J`` the shape's polar moment). The point's relative velocity
``v = V_b + ω_b x r_b - V_a - ω_a x r_a`` has components ``v_n = (V_b - V_a).N + ω_b (r_b x N)
- ω_a (r_a x N)`` (and ``v_t`` with ``T``) and responds to impulses as ``dv = K P``:

    K_nn = 1/m_a + 1/m_b + (r_a x N)^2/I_a + (r_b x N)^2/I_b,   K_tt (T for N),
    K_nt = (r_a x N)(r_a x T)/I_a + (r_b x N)(r_b x T)/I_b        (1/m = 1/I = 0: wall, obstacle).

Laws. Newton's restitution on the normal: ``v_n+ = -e v_n-`` where ``J_n > 0``, otherwise
``v_n+ >= 0`` (the paper's eqs. 16-19, so that ``μ = 0`` gives its frictionless numbers, and
a velocity law, which is what the CFD drive targets; Poisson's law, the impulse of
restitution ``e`` times that of compression, needs the impact's compression phase and
coincides with Newton's wherever ``K_nt = 0``: discs, and a face on a face under its centre).
Coulomb's law with static ``μ_s`` and kinetic ``μ_k``: sticking (``v_t+ = 0``) when the
tangential impulse that stops the slip is within ``μ_s J_n``, else sliding with
``J_t = -μ_k J_n sign(v_t)`` (Wang & Mason 1992's sticking / sliding / reversed-sliding
cases, at the level of the total impulse). Newton's law with friction can create energy
where ``K_nt != 0`` and the slip reverses (Kane's paradox, T. R. Kane and D. A. Levinson,
*Dynamics*, 1985; W. J. Stronge, *Impact Mechanics*, 2000); an impact that would is solved
again with its restitution lowered (halved, down to 0): at ``e = 0`` the solution
dissipates (``P.v+ = J_t v_t+ <= 0``, so ``dE = P.v+ - P K P / 2 <= 0``).

Solver: projected Gauss-Seidel on the accumulated impulses (sequential impulses, E. Catto,
"Iterative dynamics with temporal coherence", GDC 2005; the nonsmooth contact dynamics of
M. Jean, J.-J. Moreau): per point, ``J_n <- max(J_n - (v_n - v_target)/K_nn, 0)``, then the
impulse that stops the slip ``J_t - v_t/K_tt``, kept if within ``μ_s J_n``, else
``±μ_k J_n``; sweeps until no body's velocity (``V``, and ``ω`` times the arm of its farthest
point) changes over a sweep by more than ``SWEEP_TOL`` of the speed scale. The velocities are the
solution: where a pile has more contact points than its bodies have freedoms, the impulses that
give them are not unique, and Gauss-Seidel drifts along that null space by round-off-sized
steps long after the velocities have converged (a 15-block slide with 70 points: velocities to
1e-10 in 1000 sweeps, impulses still moving by 1e-11 a sweep after 20 000). Where such a pile
jams (a block squeezed between neighbours whose frictions nearly cancel) its normal impulses grow
without bound and the velocities creep by a constant step, 2e-12 to 3e-11 of the speed scale a
sweep, along the jam: past ``CREEP_SWEEPS`` sweeps a change below ``CREEP_TOL`` ends the sweeps
too, and so does one that has stopped falling, still above ``STALL_FALL`` of the change
``STALL_WINDOW`` sweeps before (a converging solve's falls by orders of magnitude over that
window; a creeping one's stays the same, and further sweeps only carry the velocities further
along the jam: 15 blocks, 70 points, the change 2.92e-11 of the scale from sweep 500 to 40 000,
the velocities after 2000 sweeps within 1.4e-7 m/s of those after 40 000). The frictional
problem is not a positive-definite LCP, so a pivoting method has no finiteness guarantee;
Gauss-Seidel converges on it and its fixed point is the complementarity solution. Without
friction and torque (discs) the exact LCP of :mod:`.impulses` is used.

Sequence (as :func:`~blockwave.bodies.collision.impulses.resolve_contacts`): impacts one
pair at a time, the pair of the fastest approaching point first, all the pair's points
together (an edge landing flat gets both corners at once); then points still approaching
slower than ``rest_speed`` are resting and solved together with ``e = 0``: a stack is held
with its friction cone.

Overlap. A resting point the outlines overlap at may be given a separating speed ``s >= 0``
(``push_out``): it is held to ``v_n+ >= s`` instead of ``v_n+ >= 0``, so that an overlap the
velocities alone would keep is removed over a few steps (J. Baumgarte 1972, Comput. Methods
Appl. Mech. Eng. 1, 1-16, the velocity-level stabilisation of a position constraint; Catto
2005 likewise; the CFD loop asks ``s = 0.2 (-g) / dt`` for an overlap ``-g``, at most the rest
speed, so that an overlap is undone as a resting contact, never as an impact: a pile's 0.3-cell
overlaps pushed apart at 1 m/s drive its penalised blocks beyond rigidity). The loop needs it:
its predicted motion ``V*`` leaves out the fluid's forces beyond buoyancy (drag, the pressure of
the water between a body and its support), and a resting body they push moves into its support
by their ``dt²`` every step, which nothing else undoes (docs/measurements.md, "Resting overlaps
pushed out, and the symmetric redistribution on main"). Only the resting solve takes it: an
impact's restitution already separates the pair.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from blockwave.bodies.collision.impulses import pair_impulse, solve_simultaneous
from blockwave.bodies.collision.outline import PointContacts
from blockwave.bodies.collision.prediction import Contacts

__all__ = ["PointImpact", "point_speeds", "solve_points", "resolve_point_contacts"]

# Relative tolerances of "approaching" and of the energy an impact may not create: far above
# round-off (1e-16), far below any physical velocity change of interest.
REL_TOL = 1e-12
# The sweeps end once one changes no velocity by SWEEP_TOL of the speed scale, or, past
# CREEP_SWEEPS, by CREEP_TOL (a jammed pile's creep, 2e-12, stays above SWEEP_TOL; a stack of five
# boxes solved from rest needs 4000-5000 sweeps to reach SWEEP_TOL and rests to 1e-13 m over 2 s).
SWEEP_TOL = 1e-13
CREEP_TOL, CREEP_SWEEPS = 1e-11, 2000
STALL_WINDOW, STALL_FALL = 500, 0.9  # past CREEP_SWEEPS: a change above 0.9 of that 500 sweeps before ends them
MAX_SWEEPS = 20_000
RESTITUTION_HALVINGS = 30  # e / 2**30 ~ 1e-9: then e = 0, which dissipates


class PointImpact(NamedTuple):
    """One pair's impact of :func:`resolve_point_contacts` (static partners: velocity, spin 0)."""

    points: np.ndarray  # rows of the PointContacts of this pair
    normal_impulse: np.ndarray  # J_n per point, N s per unit depth
    tangent_impulse: np.ndarray  # J_t per point
    va_before: np.ndarray
    vb_before: np.ndarray
    va_after: np.ndarray
    vb_after: np.ndarray
    spins_before: tuple[float, float]
    spins_after: tuple[float, float]


def _indices(contacts: PointContacts, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Body indices of a and b (-1 where b is a wall or an obstacle)."""
    ib = np.where((contacts.b >= 1) & (contacts.b <= n), contacts.b - 1, -1)
    return contacts.a - 1, ib


def point_speeds(V: np.ndarray, omega: np.ndarray, contacts: PointContacts) -> tuple[np.ndarray, np.ndarray]:
    """Relative normal and tangential velocities ``(v_n, v_t)`` (k,) of the points; ``v_n < 0``: approaching."""
    ia, ib = _indices(contacts, V.shape[0])
    N = contacts.normal
    T = np.column_stack((-N[:, 1], N[:, 0]))
    dV = np.where((ib >= 0)[:, None], V[ib], 0.0) - V[ia]
    wb = np.where(ib >= 0, omega[ib], 0.0)
    vn = np.einsum("kd,kd->k", dV, N) + (wb * contacts.arm_b[:, 0] - omega[ia] * contacts.arm_a[:, 0])
    vt = np.einsum("kd,kd->k", dV, T) + (wb * contacts.arm_b[:, 1] - omega[ia] * contacts.arm_a[:, 1])
    return vn, vt


@njit(cache=True)
def _relative(c, ia, ib, normal, arm_a, arm_b, V, omega):
    nx, ny = normal[c, 0], normal[c, 1]
    a, b = ia[c], ib[c]
    dvx, dvy, wb, wa = -V[a, 0], -V[a, 1], 0.0, omega[a]
    if b >= 0:
        dvx, dvy, wb = V[b, 0] + dvx, V[b, 1] + dvy, omega[b]
    vn = dvx * nx + dvy * ny + (wb * arm_b[c, 0] - wa * arm_a[c, 0])
    vt = -dvx * ny + dvy * nx + (wb * arm_b[c, 1] - wa * arm_a[c, 1])
    return vn, vt


@njit(cache=True)
def _apply(c, jn, jt, ia, ib, normal, arm_a, arm_b, inv_m, inv_i, V, omega):
    """Impulse jn N + jt T at point c: +P on b, -P on a."""
    nx, ny = normal[c, 0], normal[c, 1]
    px, py = jn * nx - jt * ny, jn * ny + jt * nx
    a, b = ia[c], ib[c]
    V[a, 0] -= px * inv_m[a]
    V[a, 1] -= py * inv_m[a]
    omega[a] -= (jn * arm_a[c, 0] + jt * arm_a[c, 1]) * inv_i[a]
    if b >= 0:
        V[b, 0] += px * inv_m[b]
        V[b, 1] += py * inv_m[b]
        omega[b] += (jn * arm_b[c, 0] + jt * arm_b[c, 1]) * inv_i[b]


@njit(cache=True)
def _diagonal(ia, ib, arm, column, inv_m, inv_i):
    k = ia.shape[0]
    out = np.empty(k)
    for c in range(k):
        a, b = ia[c], ib[c]
        out[c] = inv_m[a] + arm[0][c, column] ** 2 * inv_i[a]
        if b >= 0:
            out[c] += inv_m[b] + arm[1][c, column] ** 2 * inv_i[b]
    return out


@njit(cache=True)
def _sweeps(ia, ib, normal, arm_a, arm_b, target, mu_s, mu_k, inv_m, inv_i, V, omega, jn, jt, tols, max_sweeps):
    """Projected Gauss-Seidel (module docstring) from the impulses jn, jt already applied; updates
    V, omega, jn, jt in place and returns the sweeps taken."""
    knn = _diagonal(ia, ib, (arm_a, arm_b), 0, inv_m, inv_i)
    ktt = _diagonal(ia, ib, (arm_a, arm_b), 1, inv_m, inv_i)
    reach = _reach(ia, ib, arm_a, arm_b, V.shape[0])
    window_start = math.inf  # the change STALL_WINDOW sweeps before
    for sweep in range(max_sweeps):
        V_before, omega_before = V.copy(), omega.copy()
        for c in range(ia.shape[0]):
            vn, _ = _relative(c, ia, ib, normal, arm_a, arm_b, V, omega)
            new = max(jn[c] - (vn - target[c]) / knn[c], 0.0)
            _apply(c, new - jn[c], 0.0, ia, ib, normal, arm_a, arm_b, inv_m, inv_i, V, omega)
            jn[c] = new
            if mu_s[c] == 0.0 and mu_k[c] == 0.0:
                continue
            _, vt = _relative(c, ia, ib, normal, arm_a, arm_b, V, omega)
            need = jt[c] - vt / ktt[c]
            new = need if abs(need) <= mu_s[c] * jn[c] else math.copysign(mu_k[c] * jn[c], need)
            _apply(c, 0.0, new - jt[c], ia, ib, normal, arm_a, arm_b, inv_m, inv_i, V, omega)
            jt[c] = new
        change = _velocity_change(V, omega, V_before, omega_before, reach)
        if change <= tols[0] or (sweep >= CREEP_SWEEPS and change <= tols[1]):
            return sweep + 1
        if (sweep + 1) % STALL_WINDOW == 0:
            if sweep >= CREEP_SWEEPS and change > STALL_FALL * window_start:
                return sweep + 1
            window_start = change
    return max_sweeps


@njit(cache=True)
def _reach(ia, ib, arm_a, arm_b, n):
    """Per body, the largest arm of its contact points: the lever that turns a spin into a speed."""
    out = np.zeros(n)
    for c in range(ia.shape[0]):
        out[ia[c]] = max(out[ia[c]], math.hypot(arm_a[c, 0], arm_a[c, 1]))
        if ib[c] >= 0:
            out[ib[c]] = max(out[ib[c]], math.hypot(arm_b[c, 0], arm_b[c, 1]))
    return out


@njit(cache=True)
def _velocity_change(V, omega, V_before, omega_before, reach):
    change = 0.0
    for b in range(V.shape[0]):
        change = max(change, abs(V[b, 0] - V_before[b, 0]), abs(V[b, 1] - V_before[b, 1]))
        change = max(change, abs(omega[b] - omega_before[b]) * reach[b])
    return change


def _inverse(values: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(1.0 / values, dtype=np.float64)


def solve_points(
    mass: np.ndarray,
    inertia: np.ndarray,
    V: np.ndarray,
    omega: np.ndarray,
    contacts: PointContacts,
    target: np.ndarray,
    warm: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """All points at once: returns ``V+`` (n, 2), ``ω+`` (n,), ``J_n``, ``J_t`` (k,) with
    ``v_n+ >= target`` (complementary to ``J_n >= 0``) and Coulomb's law at each point.

    ``warm``: impulses ``(J_n, J_t)`` to start from (applied first), e.g. the last step's.
    """
    V, omega = np.array(V, dtype=np.float64), np.array(omega, dtype=np.float64)
    k = len(contacts)
    ia, ib = _indices(contacts, V.shape[0])
    inv_m, inv_i = _inverse(mass), _inverse(inertia)
    jn, jt = (np.zeros(k), np.zeros(k)) if warm is None else (np.array(warm[0], float), np.array(warm[1], float))
    args = (ia, ib, np.ascontiguousarray(contacts.normal), np.ascontiguousarray(contacts.arm_a))
    args += (np.ascontiguousarray(contacts.arm_b),)
    for c in np.nonzero((jn != 0.0) | (jt != 0.0))[0]:
        _apply(c, jn[c], jt[c], *args, inv_m, inv_i, V, omega)
    arms = max(np.hypot(*arm.T).max(initial=0.0) for arm in (contacts.arm_a, contacts.arm_b))  # |r| of the points
    spin = float(np.abs(omega).max(initial=0.0)) * float(arms)
    scale = max(float(np.abs(V).max(initial=0.0)), float(np.abs(target).max(initial=0.0)), spin, np.finfo(float).tiny)
    tols = (SWEEP_TOL * scale, CREEP_TOL * scale)
    target = np.ascontiguousarray(target, dtype=np.float64)
    mu_s, mu_k = np.ascontiguousarray(contacts.static_friction), np.ascontiguousarray(contacts.kinetic_friction)
    _sweeps(*args, target, mu_s, mu_k, inv_m, inv_i, V, omega, jn, jt, tols, MAX_SWEEPS)
    return V, omega, jn, jt


def _energy(mass, inertia, V, omega, bodies) -> float:
    return 0.5 * sum(mass[k] * float(V[k] @ V[k]) + inertia[k] * omega[k] ** 2 for k in bodies)


def _frictionless_discs(contacts: PointContacts) -> bool:
    return not (contacts.static_friction.any() or contacts.kinetic_friction.any()) and not (
        contacts.arm_a[:, 0].any() or contacts.arm_b[:, 0].any()
    )


def _pair_impact(mass, inertia, V, omega, pair: PointContacts):
    """V, ω, J_n, J_t after one pair's impact (Newton, Coulomb; restitution lowered if it would create energy)."""
    vn, _ = point_speeds(V, omega, pair)
    ia, ib = _indices(pair, V.shape[0])
    if len(pair) == 1 and _frictionless_discs(pair):  # the paper's closed form, eqs. (16)-(19)
        inv_b = 1.0 / mass[ib[0]] if ib[0] >= 0 else 0.0
        lam = pair_impulse(1.0 / mass[ia[0]], inv_b, vn[0], pair.restitution[0])
        V = V.copy()
        V[ia[0]] -= lam * (1.0 / mass[ia[0]]) * pair.normal[0]
        if ib[0] >= 0:
            V[ib[0]] += lam * inv_b * pair.normal[0]
        return V, omega.copy(), np.array([lam]), np.zeros(1)
    bodies = [ia[0]] + ([ib[0]] if ib[0] >= 0 else [])
    before = _energy(mass, inertia, V, omega, bodies)
    factor = 1.0
    for _ in range(RESTITUTION_HALVINGS + 1):
        target = np.maximum(-factor * pair.restitution * vn, 0.0)
        V1, w1, jn, jt = solve_points(mass, inertia, V, omega, pair, target)
        if _energy(mass, inertia, V1, w1, bodies) <= before * (1.0 + REL_TOL) or factor == 0.0:
            return V1, w1, jn, jt
        factor = 0.0 if factor < 2.0**-RESTITUTION_HALVINGS else 0.5 * factor
    return V1, w1, jn, jt


def _velocity_of(V: np.ndarray, index: int) -> np.ndarray:
    return V[index].copy() if index >= 0 else np.zeros(2)


def resolve_point_contacts(
    mass: np.ndarray,
    inertia: np.ndarray,
    V: np.ndarray,
    omega: np.ndarray,
    contacts: PointContacts,
    rest_speed: float = 0.0,
    max_impacts: int | None = None,
    warm: tuple[np.ndarray, np.ndarray] | None = None,
    push_out: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, list[PointImpact]]:
    """Post-collision ``V`` (n, 2) and ``ω`` (n,) of all bodies and the impacts applied, in order.

    Pairs with a point closing faster than ``rest_speed`` are impacts, one pair at a time, fastest
    first, until none is left or ``max_impacts`` (default ``10 (k + 1)**2``) is reached; points
    that still approach are resting and solved together with ``e = 0`` (module docstring).
    ``warm``: arrays ``(J_n, J_t)`` (k,) the resting solve starts from (e.g. the last step's at the
    same points: a resting stack then needs one sweep instead of thousands); overwritten with the
    resting impulses (zeros where there was no resting solve). ``push_out``: (k,) the separating
    speeds of the resting points (module docstring, "Overlap"; default zeros).
    """
    V, omega = np.array(V, dtype=np.float64), np.array(omega, dtype=np.float64)
    k = len(contacts)
    if k == 0:
        return V, omega, []
    ia, ib = _indices(contacts, mass.shape[0])
    arm = np.hypot(contacts.arm_a[:, 0], contacts.arm_a[:, 1])
    tol = REL_TOL * max(float(np.abs(V).max()), float(np.max(np.abs(omega[ia]) * arm)))
    impacts: list[PointImpact] = []
    for _ in range(10 * (k + 1) ** 2 if max_impacts is None else max_impacts):
        vn, _ = point_speeds(V, omega, contacts)
        c = int(np.argmin(vn))
        if vn[c] >= -max(rest_speed, tol):
            break
        rows = np.nonzero(contacts.pair == contacts.pair[c])[0]
        a, b = ia[c], ib[c]
        va, vb, spins = _velocity_of(V, a), _velocity_of(V, b), (omega[a], omega[b] if b >= 0 else 0.0)
        V, omega, jn, jt = _pair_impact(mass, inertia, V, omega, contacts.subset(rows))
        after = (omega[a], omega[b] if b >= 0 else 0.0)
        impacts.append(PointImpact(rows, jn, jt, va, vb, _velocity_of(V, a), _velocity_of(V, b), spins, after))
    vn, _ = point_speeds(V, omega, contacts)
    push = np.zeros(k) if push_out is None else np.asarray(push_out, dtype=np.float64)
    if (vn - push).min() < -tol:
        V, omega, jn, jt = _resting(mass, inertia, V, omega, contacts, warm, push)
    else:
        jn = jt = np.zeros(k)
    if warm is not None:
        warm[0][:], warm[1][:] = jn, jt
    return V, omega, impacts


def _resting(mass, inertia, V, omega, contacts: PointContacts, warm, push):
    """The resting points together with e = 0, each held to separate at least at its ``push``: the
    exact LCP without friction and torque, else the sweeps from ``warm``; returns V, ω, J_n, J_t."""
    k = len(contacts)
    if _frictionless_discs(contacts):
        as_centres = Contacts(contacts.a, contacts.b, contacts.time, contacts.normal, contacts.restitution)
        V, jn = solve_simultaneous(mass, V, as_centres, restitution=np.zeros(k), floor=push)
        return V, omega, jn, np.zeros(k)
    return solve_points(mass, inertia, V, omega, contacts, push, warm)
