"""A body's mass and weight on the faces it holds: the fluid round it stratified.

The momentum equation's density and body force are ``ρ_f`` and ``ρ_f g`` on every face, ρ_f the
face density of :mod:`blockwave.materials` (the mean of the two cells' volume-mixed densities).
A state at rest is a discrete steady state only if the forces on the faces the fluid moves are a
discrete gradient, ``ρ_f g = G p`` (the projection then returns ``u = 0`` whatever its face
coefficients; Francois et al. 2006, J. Comput. Phys. 213, 141, call a discretisation with this
property balanced): along a horizontal row of fluid faces, joined by the x-faces between them,
ρ_v must not change. Still water without bodies has it (``C`` is uniform along a row). A body's
share of a cell it does not hold (``Materials.rigid`` false) breaks it: a cut cell below the
surface with 30 % of a body of half the water's density is 15 % lighter than its neighbours and
rises, an air cell with 1 % of it weighs five times the air next to it and sinks; the pressure
cannot balance either, and the currents they drive keep a floating disc heaving.

So a cell a body cuts that is fluid by its own contents (not rigid by
:func:`~blockwave.materials.rigid_by_mass`: less than half of it the body's, less of its mass)
holds its fluid alone,

    ρ_g = [(C + χ) ρ_w + (1 − C − φ − χ) ρ_a] / (1 − φ)        (φ the bodies' share, χ the obstacles'),

(``ρ_g = ρ_c`` elsewhere, and in a cell the rule makes rigid but that is parted from another body,
an obstacle or a wall: its mass and weight stay together there). A y-face's momentum volume holds
the upper half of the cell below it and the lower half of the cell above, so next to such a cut
cell it takes the fluid density of the cell's half beside it, the cell's water lying at the bottom
of its room (it does in still water; so the water of a cut cell at the waterline weighs on the face
below it, not half on the air face above):

    R_lo = (1 − φ_lo)/2,  R_hi = (1 − φ_hi)/2,  W = min(C + χ, 1 − φ),  W_lo = min(W, R_lo),  W_hi = W − W_lo,
    ρ_lo = [W_lo ρ_w + (R_lo − W_lo) ρ_a] / R_lo,   ρ_hi the same with R_hi, W_hi,

``φ_lo`` the bodies' share of the cell's lower half (:func:`~blockwave.bodies.rasterise.lower_halves`),
``φ_hi = 2 φ − φ_lo``; a half the bodies fill, and a cell whose body share is below ``FULL_CELL``
(a side on a grid line rounds to 1e-17 of the cell beside it, which is fluid), keep ρ_g. The
x-faces take the mean of ρ_g. The mass this takes from the fluid faces, ``L_k = Σ (ρ_f − ρ'_f)``
over the faces next to the cells of body k (ρ'_f the face's new density; a cell's share to its
owner, :func:`blockwave.bodies.solids.owners`), goes to the faces
k holds (every side of its rigid cells) in proportion to their mass: ``ρ_f (1 + L_k / M_k)`` there,
``M_k`` their sum, per axis. The face density is the momentum's inertia and weight alike, so each
body's mass and weight move together: it weighs and carries what it did with ``ρ_f``, accelerates
at g under its weight alone as its contacts predict (:mod:`blockwave.bodies.collision`), the fluid
faces carry a stratified weight, and a body floating at rest in still water stays so
(docs/measurements.md, "Floating at rest"; released off its draft it comes to rest: "The cut
cells' halves on the y-faces"). Without bodies the densities are ``ρ_f`` exactly.
The grid is uniform, so sums of face densities stand for masses; the total is unchanged to
round-off.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numba import njit

from .grid import Grid
from .materials import NO_WALLS, Materials, Phase, fluid_share, mix, rigid_by_mass

FULL_CELL = 1e-9  # a cell whose fluid share is below this is all body: it keeps its mixed density


def held_materials(grid: Grid, water: np.ndarray, air: Phase, liquid: Phase, solid=None, walls=NO_WALLS) -> Materials:
    """The :func:`~blockwave.materials.mix` of the arguments (``water`` the water fraction (nx, ny),
    ``solid`` a :class:`~blockwave.bodies.solids.SolidField` or None) with the face densities of
    the module docstring."""
    materials = mix(grid, water, air, liquid, solid, walls)
    if solid is None or solid.owner is None or not solid.footprints:
        return materials
    water, bodies, obstacle = _f64(water), _f64(solid.bodies), _f64(solid.obstacle)
    own = rigid_by_mass(water, bodies, obstacle, _f64(solid.rho_sum), air.density, liquid.density)
    rho_g = fluid_density(water, bodies, obstacle, own, _f64(materials.rho_c), air.density, liquid.density)
    lower = bodies if solid.lower is None else _f64(solid.lower)
    rho_low, rho_high = half_densities(water, bodies, lower, obstacle, own, rho_g, air.density, liquid.density)
    count = len(solid.footprints)
    owner = np.ascontiguousarray(solid.owner, dtype=np.int32)
    rigid = np.ascontiguousarray(materials.rigid)
    rho_c = _f64(materials.rho_c)
    return dataclasses.replace(
        materials,
        rho_u=_axis_density(_f64(materials.rho_u), rho_c, rho_g, rho_g, rho_g, rigid, owner, count, 0),
        rho_v=_axis_density(_f64(materials.rho_v), rho_c, rho_g, rho_high, rho_low, rigid, owner, count, 1),
    )


def _axis_density(rho_f, rho_c, rho_g, rho_before, rho_after, rigid, owner, bodies: int, axis: int) -> np.ndarray:
    """The densities of the faces normal to ``axis``; a fluid face takes ``rho_before`` of the cell
    before it and ``rho_after`` of the cell after it."""
    lost, held_mass = np.zeros(bodies + 1), np.zeros(bodies + 1)
    _body_budgets(rho_f, rho_c, rho_before, rho_after, rigid, owner, axis, lost, held_mass)
    scale = np.where(held_mass > 0.0, 1.0 + lost / np.where(held_mass > 0.0, held_mass, 1.0), 1.0)
    carries = held_mass > 0.0  # a body without rigid faces keeps its mass on the fluid faces
    return _weighed_faces(rho_f, rho_c, rho_g, rho_before, rho_after, rigid, owner, axis, scale, carries)


@njit(cache=True)
def fluid_density(water, bodies, obstacle, own, rho_c, rho_air, rho_water):
    """ρ_g of the module docstring on the cells: the fluid's own density where a body cuts a cell
    that is fluid by its own contents (not ``own``)."""
    out = rho_c.copy()
    nx, ny = water.shape
    for i in range(nx):
        for j in range(ny):
            fluid = 1.0 - bodies[i, j]
            if bodies[i, j] > 0.0 and fluid > FULL_CELL and not own[i, j]:
                wet = fluid_share(water[i, j] + obstacle[i, j], bodies[i, j])
                air = max(fluid - wet, 0.0)
                out[i, j] = (wet * rho_water + air * rho_air) / fluid
    return out


@njit(cache=True)
def half_densities(water, bodies, lower, obstacle, own, rho_g, rho_air, rho_water):
    """The fluid densities of the cells' lower and upper halves: a cut cell's (not ``own``, the
    bodies' share more than ``FULL_CELL`` and less than ``1 − FULL_CELL``) water at the bottom of its room, each
    half's room from the bodies' share of it (``lower`` of the lower half, ``2 φ − lower`` of the
    upper); ``rho_g`` elsewhere and in a half the bodies fill."""
    low, high = rho_g.copy(), rho_g.copy()
    nx, ny = water.shape
    for i in range(nx):
        for j in range(ny):
            share = bodies[i, j]
            if share <= FULL_CELL or 1.0 - share <= FULL_CELL or own[i, j]:
                continue
            low_room = 0.5 * (1.0 - min(max(lower[i, j], 0.0), 1.0))
            high_room = 0.5 * (1.0 - min(max(2.0 * share - lower[i, j], 0.0), 1.0))
            wet = fluid_share(water[i, j] + obstacle[i, j], share)
            low_wet = min(wet, low_room)
            high_wet = min(wet - low_wet, high_room)
            if low_room > FULL_CELL:
                low[i, j] = (low_wet * rho_water + (low_room - low_wet) * rho_air) / low_room
            if high_room > FULL_CELL:
                high[i, j] = (high_wet * rho_water + (high_room - high_wet) * rho_air) / high_room
    return low, high


@njit(cache=True)
def _face_cells(i, j, axis, cells):
    """The cells (before, after) next to face (i, j) normal to ``axis``; -1 where the domain ends."""
    face = i if axis == 0 else j
    before = face - 1 if face > 0 else -1
    after = face if face < cells else -1
    return before, after


@njit(cache=True)
def _cell(i, j, axis, k):
    return (k, j) if axis == 0 else (i, k)


@njit(cache=True)
def _body_budgets(rho_f, rho_c, rho_before, rho_after, rigid, owner, axis, lost, held_mass):
    """Per body: ``lost`` the mass its cut cells take from the fluid faces, ``held_mass`` the face
    densities summed over the faces it holds."""
    cells = rho_c.shape[axis]
    for i in range(rho_f.shape[0]):
        for j in range(rho_f.shape[1]):
            before, after = _face_cells(i, j, axis, cells)
            share = 0.5 if before >= 0 and after >= 0 else 1.0
            held = 0
            for k in (before, after):
                if k >= 0:
                    a, b = _cell(i, j, axis, k)
                    if rigid[a, b]:
                        held = owner[a, b]
            if held > 0:
                held_mass[held] += rho_f[i, j]
                continue
            if before >= 0:
                a, b = _cell(i, j, axis, before)
                lost[owner[a, b]] += share * (rho_c[a, b] - rho_before[a, b])
            if after >= 0:
                a, b = _cell(i, j, axis, after)
                lost[owner[a, b]] += share * (rho_c[a, b] - rho_after[a, b])


@njit(cache=True)
def _weighed_faces(rho_f, rho_c, rho_g, rho_before, rho_after, rigid, owner, axis, scale, carries):
    """The faces' densities: ``ρ_f`` times its body's ``scale`` on a held face, on a fluid face next
    to a cut cell the mean of ``rho_before`` of the cell before it and ``rho_after`` of the cell
    after it (``ρ_c`` for the cells of a body that ``carries`` nothing)."""
    out = rho_f.copy()
    cells = rho_c.shape[axis]
    for i in range(rho_f.shape[0]):
        for j in range(rho_f.shape[1]):
            before, after = _face_cells(i, j, axis, cells)
            held, cut = 0, False
            for k in (before, after):
                if k >= 0:
                    a, b = _cell(i, j, axis, k)
                    if rigid[a, b]:
                        held = owner[a, b]
                    elif rho_g[a, b] != rho_c[a, b] and carries[owner[a, b]]:
                        cut = True
            if held > 0:
                out[i, j] = rho_f[i, j] * scale[held]
            elif cut:
                values = np.zeros(2)
                if before >= 0:
                    a, b = _cell(i, j, axis, before)
                    values[0] = rho_before[a, b] if carries[owner[a, b]] else rho_c[a, b]
                if after >= 0:
                    a, b = _cell(i, j, axis, after)
                    values[1] = rho_after[a, b] if carries[owner[a, b]] else rho_c[a, b]
                out[i, j] = 0.5 * (values[0] + values[1]) if before >= 0 and after >= 0 else values[0] + values[1]
    return out


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)
