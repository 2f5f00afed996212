"""Post-collision velocities: frictionless Newton impacts of N bodies, and resting contacts (§2.2.2).

Two discs, the paper's eqs. (16)-(19): momentum ``m1 V1+ + m2 V2+ = m1 V1- + m2 V2-``, no
tangential change ``V1+.T = V1-.T``, restitution ``(V1+ - V2+).N = -e (V1- - V2-).N``: a
4 x 4 system ``A U = B`` solved by Gaussian elimination (:func:`two_disc_gauss`). Its closed
form is the impulse

    J = (1 + e) (V1 - V2).N / (1/m1 + 1/m2),   V1+ = V1 - J N / m1,   V2+ = V2 + J N / m2

(:func:`pair_impulse`); a wall or an obstacle has infinite mass (``1/m = 0``, velocity 0).

N bodies, eq. (20) written in impulses (:func:`solve_simultaneous`): unknowns ``V+`` per
body and ``lambda >= 0`` per contact,

    m_i (V_i+ - V_i-) = sum_c lambda_c G_ci       (G_ci = -N_c for a, +N_c for b),
    (V_b+ - V_a+).N_c = -e_c (V_b- - V_a-).N_c    per active contact.

A contact with ``lambda < 0`` would pull the bodies together: it is dropped, and a dropped
contact that then approaches is taken back, one change at a time with the least index
first. This is Murty's principal pivoting for the linear complementarity problem (K. G.
Murty, "Note on a Bard-type scheme for solving the complementarity problem", Opsearch 11
(1974) 123-130), finite for a positive-definite Delassus matrix.

Impacts as a sequence (:func:`resolve_contacts`). Solved simultaneously, a chain of three
equal touching discs hit at speed ``v`` with ``e = 1`` leaves with ``(-v/3, 2v/3, 2v/3)``,
not Newton's cradle's ``(0, 0, v)``. Impacts are therefore applied as two-body collisions,
fastest approach first (a Gauss-Seidel sweep over the contacts in largest-violation order),
until no contact approaches: the binary-collision assumption of event-driven granular
dynamics (T. Poschel and T. Schwager, *Computational Granular Dynamics*, Springer 2005; its
limits: P. Muller and T. Poschel, "Three balls problem revisited", arXiv:1009.6153), the
sequential treatment of multiple impacts of B. Brogliato, *Nonsmooth Mechanics*, 3rd ed.,
Springer 2016, and the sequential impulses of physics engines (E. Catto, "Iterative
dynamics with temporal coherence", GDC 2005). Every step is a two-body collision, so
momentum is conserved to round-off and, for ``e = 1``, energy too; cradles of any length
give the textbook answer. The order matters only for truly simultaneous, symmetric impacts
(a disc striking two at once), where the binary-collision model has no unique answer.

Resting contacts. A contact approaching slower than ``rest_speed`` (about ``g dt``: the
speed gravity adds in one step) is resting, not an impact: after the impacts, all such
contacts are solved together by the eq. (20) LCP with ``e = 0`` (the contact step of
E. Guendelman, R. Bridson and R. Fedkiw, "Nonconvex rigid bodies with stacking",
ACM TOG 22 (2003) 871-878). A disc on the floor or a stack then stops exactly, with no
micro-bounces and no sinking.

Impulses act through the centres, along the contact normal: frictionless discs keep their
spins. For a polygon body this is exact when a face rests or slides on a face whose centre
lies over it (the landslide block's contact) and an approximation for a corner impact.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from blockwave.bodies.collision.prediction import Contacts

# Relative tolerance of the LCP and of "approaching": far above round-off (1e-16), far
# below any physical velocity change of interest.
REL_TOL = 1e-12


class Impact(NamedTuple):
    """One two-body collision of :func:`resolve_contacts` (static partners have velocity 0)."""

    contact: int  # index into the Contacts
    impulse: float  # lambda >= 0, N s per unit depth; +lambda N on b, -lambda N on a
    va_before: np.ndarray
    vb_before: np.ndarray
    va_after: np.ndarray
    vb_after: np.ndarray


def pair_impulse(inv_mass_a, inv_mass_b, normal_speed, restitution):
    """Normal impulse of a two-body frictionless Newton collision,
    ``lambda = -(1 + e) v_n / (1/m_a + 1/m_b)`` with ``v_n = (V_b - V_a).N`` (0 for a static b's mass term)."""
    return -(1.0 + restitution) * normal_speed / (inv_mass_a + inv_mass_b)


def two_disc_gauss(m1: float, m2: float, V1, V2, normal, e: float) -> tuple[np.ndarray, np.ndarray]:
    """Post-collision velocities of two discs from the paper's system (16)-(19),
    ``A U = B``, solved by Gaussian elimination with partial pivoting (LAPACK gesv)."""
    V1, V2, N = (np.asarray(v, dtype=np.float64) for v in (V1, V2, normal))
    T = np.array([-N[1], N[0]])
    A = np.array(
        [
            [m1, 0.0, m2, 0.0],
            [0.0, m1, 0.0, m2],
            [T[0], T[1], 0.0, 0.0],
            [N[0], N[1], -N[0], -N[1]],
        ]
    )
    B = np.array([m1 * V1[0] + m2 * V2[0], m1 * V1[1] + m2 * V2[1], V1 @ T, -e * (V1 - V2) @ N])
    U = np.linalg.solve(A, B)
    return U[:2], U[2:]


def _indices(contacts: Contacts, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Body indices of a and b (-1 where b is a wall or an obstacle)."""
    ib = np.where((contacts.b >= 1) & (contacts.b <= n), contacts.b - 1, -1)
    return contacts.a - 1, ib


def normal_speeds(V: np.ndarray, contacts: Contacts) -> np.ndarray:
    """Relative normal velocities ``(V_b - V_a).N`` (k,); negative means approaching."""
    ia, ib = _indices(contacts, V.shape[0])
    Vb = np.where((ib >= 0)[:, None], V[ib], 0.0)
    return np.einsum("kd,kd->k", Vb - V[ia], contacts.normal)


def _jacobian(contacts: Contacts, n: int) -> np.ndarray:
    """G (k, 2n): normal_speeds = G @ V.ravel()."""
    ia, ib = _indices(contacts, n)
    G = np.zeros((len(contacts), n, 2))
    rows = np.arange(len(contacts))
    G[rows, ia] -= contacts.normal
    G[rows[ib >= 0], ib[ib >= 0]] += contacts.normal[ib >= 0]
    return G.reshape(len(contacts), 2 * n)


def _solve_active(mass2, V, G, target, active):
    """Eq. (20) in impulses for the active contacts: [[M, -G^T], [G, 0]] [V+; lambda] = [M V-; target]."""
    Ga = G[active]
    na, nv = Ga.shape[0], mass2.shape[0]
    K = np.zeros((nv + na, nv + na))
    K[:nv, :nv] = np.diag(mass2)
    K[:nv, nv:] = -Ga.T
    K[nv:, :nv] = Ga
    rhs = np.concatenate((mass2 * V, target[active]))
    try:
        solution = np.linalg.solve(K, rhs)  # Gaussian elimination, partial pivoting
    except np.linalg.LinAlgError:  # redundant contacts (more than a body's freedoms)
        solution = np.linalg.lstsq(K, rhs)[0]
    lam = np.zeros(G.shape[0])
    lam[active] = solution[nv:]
    return solution[:nv], lam


def solve_simultaneous(
    mass: np.ndarray,
    V: np.ndarray,
    contacts: Contacts,
    restitution: np.ndarray | None = None,
    floor: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """All contacts at once (eq. 20 with ``lambda >= 0``): returns ``V+`` (n, 2) and ``lambda`` (k,).

    The complementarity: ``lambda_c >= 0``, ``w_c = v_n,c+ - max(-e_c v_n,c-, s_c) >= 0``,
    ``lambda_c w_c = 0`` (a touching contact that already separates needs only ``v_n+ >= s_c``).
    ``restitution`` overrides the contacts' values (e.g. zeros for resting contacts); ``floor``
    gives the separating speeds ``s_c`` (default 0: an overlap's push-out,
    :mod:`blockwave.bodies.collision.friction`).
    """
    n = mass.shape[0]
    e = contacts.restitution if restitution is None else np.asarray(restitution, dtype=np.float64)
    G = _jacobian(contacts, n)
    v = V.ravel()
    target = np.maximum(-e * (G @ v), 0.0 if floor is None else floor)
    mass2 = np.repeat(mass, 2)
    tol_v = REL_TOL * max(np.abs(v).max(initial=0.0), np.finfo(float).tiny)
    tol_lam = tol_v * mass.max()
    active = G @ v < target - tol_v
    for _ in range(10 * len(contacts) + 10):
        v_plus, lam = _solve_active(mass2, v, G, target, active)
        w = G @ v_plus - target
        wrong = (active & (lam < -tol_lam)) | (~active & (w < -tol_v))
        if not wrong.any():
            return v_plus.reshape(n, 2), lam
        first = np.argmax(wrong)
        active[first] = not active[first]
    raise RuntimeError(f"contact LCP did not converge for {len(contacts)} contacts")


def resolve_contacts(
    mass: np.ndarray,
    V: np.ndarray,
    contacts: Contacts,
    rest_speed: float = 0.0,
    max_impulses: int | None = None,
) -> tuple[np.ndarray, list[Impact]]:
    """Post-collision velocities of all bodies (n, 2) and the impacts applied, in order.

    Impacts (closing faster than ``rest_speed``) are applied one two-body collision at a
    time, fastest approach first, until none is left or ``max_impulses`` (default
    ``10 (k + 1)**2``, beyond a cradle's ``k (k + 1) / 2``) is reached; contacts that still
    approach are then resting and solved together by eq. (20) with ``e = 0``.
    """
    V = np.array(V, dtype=np.float64)
    k = len(contacts)
    if k == 0:
        return V, []
    ia, ib = _indices(contacts, mass.shape[0])
    inv_a = 1.0 / mass[ia]
    inv_b = np.where(ib >= 0, 1.0 / mass[np.maximum(ib, 0)], 0.0)
    tol = REL_TOL * np.abs(V).max()
    impacts: list[Impact] = []
    for _ in range(10 * (k + 1) ** 2 if max_impulses is None else max_impulses):
        vn = normal_speeds(V, contacts)
        c = int(np.argmin(vn))
        if vn[c] >= -max(rest_speed, tol):
            break
        lam = pair_impulse(inv_a[c], inv_b[c], vn[c], contacts.restitution[c])
        before = _velocity_of(V, ia[c]), _velocity_of(V, ib[c])
        V[ia[c]] -= lam * inv_a[c] * contacts.normal[c]
        if ib[c] >= 0:
            V[ib[c]] += lam * inv_b[c] * contacts.normal[c]
        impacts.append(Impact(c, lam, *before, _velocity_of(V, ia[c]), _velocity_of(V, ib[c])))
    if normal_speeds(V, contacts).min() < -tol:
        V, _ = solve_simultaneous(mass, V, contacts, restitution=np.zeros(k))
    return V, impacts


def _velocity_of(V: np.ndarray, index: int) -> np.ndarray:
    """A copy of a body's velocity; zero for a static partner (index -1)."""
    return V[index].copy() if index >= 0 else np.zeros(2)
