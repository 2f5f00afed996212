"""The schema of a case file: its sections, their keys, and the whole :class:`Case`.

A case file is TOML with the top-level keys ``name`` and ``description`` and the sections
``[domain]`` (the rectangle ``[0, Lx] × [0, Ly]`` and its cells), ``[boundary]`` (the kind
of each side, and the profile of an inflow side), the ``[[fluid]]`` tables (air and water, or one: :mod:`.fluids`),
``[water]`` (where the water is at t = 0), ``[physics]`` (gravity), ``[time]`` (end time and
time-step control), ``[solver]`` (the flow scheme and its controls), ``[collision]`` (the
collision model), ``[[body]]`` and ``[[obstacle]]`` (the solids, :mod:`.solids`),
``[absorbing]`` (sponge layers along the sides) and ``[output]`` (what a run writes, and
when). Every key is typed, ranged and documented by its field; it has a default or is
required, and unknown keys are refused.

Checks across keys run when a case is validated: one inflow side and its profile; a grid
the machine can hold, an end time and output intervals within the bounds of a run
(:mod:`.limits`); water at least as dense as air, with a viscosity (:mod:`.fluids`); bodies inside the
domain, obstacles overlapping it, bodies wide enough for the grid and apart from each
other and the obstacles (:mod:`.placement`); water inside it; absorbing zones shorter than
the domain (:mod:`.absorbing`). Combinations that are valid key by key but cannot run
together are refused by :meth:`Case.check_runnable`, which a run calls before it starts.
Any problem is one :class:`~blockwave.case.errors.CaseError` line.

Loading (:meth:`Case.load`): the text of a file or a shipped case (:mod:`.sources`), parsed
as TOML, the ``--set`` overrides applied (:mod:`.overrides`), validated, pydantic's errors
translated (:mod:`.errors`). :meth:`Case.to_toml` writes the resolved case (:mod:`.writer`)
so that it loads back to an equal case. For the solver a case gives its grid, its boundary
conditions and its initial water fraction (:mod:`.regions`).
"""

from __future__ import annotations

import copy
import re
import typing
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, ValidationError, field_validator, model_validator

from ..constants import (
    ANDERSON_DEPTH,
    AUGMENTATION,
    CORRECTION,
    DIVERGENCE_TOLERANCE,
    LIMITER,
    LINEAR_BACKEND,
    MULTIGRID_ITERATIONS,
    UZAWA_ITERATIONS,
)
from ..grid import KIND_CODES, LEFT, RIGHT, SIDES, Boundary, Grid
from .absorbing import Absorbing
from .errors import CaseError, case_error_from
from .expressions import Expression, compile_expression
from .fluids import DEFAULT_FLUIDS, Fluid, check_fluids, check_names, fluid_named
from .friction import Coefficients, WallFriction
from .limits import check_domain_size, check_grid_memory, check_schedules
from .overrides import apply_overrides
from .placement import check_fluid_room, check_placement
from .regions import REGION_VARIABLES, region_fraction, region_holds_any
from .section import Pair, Restitution, Section
from .solids import Body, Disc, Obstacle, Polygon
from .sources import check_nesting, parse_toml, read_source
from .writer import toml_document

Side = Literal[SIDES]
BoundaryKind = Literal[tuple(KIND_CODES)]
PositivePair = Annotated[list[Annotated[float, Field(gt=0)]], Field(min_length=2, max_length=2)]
CellCounts = Annotated[list[Annotated[int, Field(ge=4)]], Field(min_length=2, max_length=2)]


MAX_INFLOW_SPEED = 100.0  # m/s: Mach 0.3 in air, where compressibility stays below ~5 % of the density


class Domain(Section):
    """The rectangle ``[0, Lx] × [0, Ly]`` and its grid."""

    size: PositivePair = Field(description="Lx, Ly in m; the origin is the lower-left corner")
    cells: CellCounts = Field(description="cells along x and y")


class InflowProfile(Section):
    """Velocity prescribed on the one side of kind ``inflow``."""

    side: Side = Field(description="the side the profile applies to; its kind must be inflow")
    u: str = Field(default="0", description="x velocity in m/s: expression in y (left/right) or x (bottom/top)")
    v: str = Field(default="0", description="y velocity in m/s: expression in y (left/right) or x (bottom/top)")

    @property
    def variable(self) -> str:
        """The coordinate along the side: y on left/right, x on bottom/top."""
        return "y" if self.side in ("left", "right") else "x"

    def expression(self, component: Literal["u", "v"]) -> Expression:
        return compile_expression(getattr(self, component), (self.variable,), component)

    @model_validator(mode="after")
    def _profiles_are_numeric(self) -> InflowProfile:
        for component in ("u", "v"):
            if self.expression(component).is_boolean:
                raise CaseError(component, getattr(self, component), "must be a numeric profile, not a condition")
        return self


class Boundaries(Section):
    """Kind of each side of the domain, and the inflow profile if a side is inflow."""

    left: BoundaryKind = Field(default="no-slip", description="kind of the side x = 0")
    right: BoundaryKind = Field(default="no-slip", description="kind of the side x = Lx")
    bottom: BoundaryKind = Field(default="no-slip", description="kind of the side y = 0")
    top: BoundaryKind = Field(default="open", description="kind of the side y = Ly")
    inflow: InflowProfile | None = Field(default=None, description="profile of the inflow side")

    @model_validator(mode="after")
    def _inflow_matches_kinds(self) -> Boundaries:
        inflow_sides = [side for side in SIDES if getattr(self, side) == "inflow"]
        if len(inflow_sides) > 1:
            raise CaseError(inflow_sides[1], "inflow", f"only one side may be inflow ({inflow_sides[0]} already is)")
        if inflow_sides and self.inflow is None:
            raise CaseError(
                "inflow",
                CaseError.NO_VALUE,
                f"required: {inflow_sides[0]} is inflow, give inflow = "
                f'{{ side = "{inflow_sides[0]}", u = "...", v = "..." }}',
            )
        if self.inflow is not None and getattr(self, self.inflow.side) != "inflow":
            raise CaseError(
                "inflow.side",
                self.inflow.side,
                f"must name a side of kind inflow ({self.inflow.side} is {getattr(self, self.inflow.side)})",
            )
        return self


class WaterRegion(Section):
    """Where the water is at t = 0."""

    region: str = Field(description='condition in x, y, e.g. "x < 0.1 and y < 0.2"')

    def expression(self) -> Expression:
        return compile_expression(self.region, REGION_VARIABLES, "region")

    @model_validator(mode="after")
    def _region_is_a_condition(self) -> WaterRegion:
        if not self.expression().is_boolean:
            raise CaseError(
                "region", self.region, 'must be a condition (a comparison, and/or/not), e.g. "x < 0.1 and y < 0.2"'
            )
        return self


class Physics(Section):
    """Body forces."""

    gravity: Pair = Field(default=[0.0, -9.81], description="gx, gy in m/s²")


class TimeControl(Section):
    """How long to run, and the time-step limits."""

    end: float = Field(gt=0, description="simulated time in s")
    cfl: float = Field(
        default=0.3,
        gt=0,
        le=1.0,
        description="Courant number of the fluid speed (the VOF splits a step into sub-steps of Courant number ≤ 0.5)",
    )
    dt_max: float = Field(default=1e-3, gt=0, description="largest time step in s")
    dt_initial: float | None = Field(default=None, gt=0, description="first time step in s (≤ dt_max)")

    @model_validator(mode="after")
    def _initial_step_fits(self) -> TimeControl:
        if self.dt_initial is not None and self.dt_initial > self.dt_max:
            raise CaseError("dt_initial", self.dt_initial, f"must be ≤ dt_max = {self.dt_max:g}")
        return self


class Solver(Section):
    """Flow solver settings."""

    scheme: Literal["augmented-lagrangian", "projection"] = Field(
        default="augmented-lagrangian",
        description="flow solver: the paper's implicit augmented Lagrangian, or the explicit projection with a"
        " multigrid pressure solve",
    )
    tolerance: float = Field(
        default=DIVERGENCE_TOLERANCE,
        gt=0,
        le=1e-3,
        description="stop of the augmented Lagrangian (or of the projection's multigrid) on max|div u|·dt,"
        " the volume change of a cell per step relative to the cell"
        " (the default, blockwave.constants.DIVERGENCE_TOLERANCE, says why it is small enough)",
    )
    max_iterations: int = Field(default=UZAWA_ITERATIONS, ge=1, description="augmented-Lagrangian iterations per step")
    multigrid_iterations: int = Field(
        default=MULTIGRID_ITERATIONS, ge=1, description="projection: multigrid-preconditioned CG iterations per step"
    )
    augmentation: float = Field(
        default=AUGMENTATION,
        gt=0,
        description="K in the per-cell augmentation r = K (ρ dx dy / dt + μ), also the pressure step r_p = r",
    )
    acceleration: int = Field(
        default=ANDERSON_DEPTH,
        ge=0,
        le=20,
        description="augmented Lagrangian: iterates kept by the Anderson mixing of the Uzawa iteration"
        " (blockwave.flow.anderson); 0: plain Uzawa",
    )
    limiter: Literal["van-leer", "upwind"] = Field(default=LIMITER, description="convection limiter")
    correction: Literal["lagged", "iterated"] = Field(
        default=CORRECTION,
        description="augmented Lagrangian: the limiter's deferred correction from u^n, once a step (lagged),"
        " or from each Uzawa iterate (iterated, the implicit limited scheme; twice the iterations)",
    )
    linear: Literal["pardiso", "pardiso-refined", "superlu", "superlu-reuse", "ilu-gmres"] = Field(
        default=LINEAR_BACKEND, description="augmented-Lagrangian linear solver backend (blockwave.flow.linsolve)"
    )
    threads: int = Field(
        default=0,
        ge=0,
        description="threads of the parallel kernels (blockwave.threads; the answers are the same for any count);"
        " 0: all that Numba may use (NUMBA_NUM_THREADS, default the cores); blockwave run --threads overrides it",
    )


class Collision(Section):
    """Collision model settings."""

    restitution: Restitution = Field(default=0.5, description="default coefficient of restitution")
    detection: Literal["array", "distance"] = Field(default="distance", description="contact detection")
    zone_cells: int = Field(default=2, ge=1, description="width of the contact zone in cells")
    distance_margin: float = Field(default=0.0, ge=0, description="extra gap in m counted as contact")
    clearance: float = Field(
        default=0.0,
        ge=0,
        description="m the contacts keep between a body and a wall or "
        "obstacle, twice that between two bodies; 0: two cells (a fixed length keeps the "
        "contacts' geometry when the grid is refined)",
    )
    friction: Coefficients = Field(
        default=0.0, description="Coulomb coefficients of every body: μ, or { static = μs, kinetic = μk }; 0: none"
    )
    wall_friction: WallFriction = Field(
        default_factory=WallFriction, description="per side (left, right, bottom, top): overrides the bodies' own"
    )


class Output(Section):
    """What a run writes, and when."""

    every: float = Field(default=0.01, gt=0, description="s between field outputs and frames")
    gauges: list[float] = Field(default=[], description="x positions in m of free-surface gauges, within [0, Lx]")
    fields: bool = Field(default=True, description="write fields/*.vtr and fields.pvd")
    frames: bool = Field(default=False, description="write frames/*.png")
    movie: bool = Field(default=False, description="write movie.mp4 at the end (drawn from the field snapshots)")
    checkpoint_every: float | None = Field(
        default=None, gt=0, description="s of simulated time between checkpoints (checkpoint.h5; always one at the end)"
    )


def _placement_error(section: str, index: int, solid: Disc | Polygon, allowed: str) -> CaseError:
    """A misplaced solid, named by the key that places it."""
    key = "center" if solid.shape == "disc" else "vertices"
    return CaseError(f"{section}.{index}.{key}", getattr(solid, key), allowed)


class Case(Section):
    """A whole case file (module docstring)."""

    name: str = Field(description="names the run (default output folder out/<name>)")
    description: str = Field(default="", description="one line shown by `blockwave cases`")
    domain: Domain = Field(description="the rectangle and its grid")
    boundary: Boundaries = Field(default_factory=Boundaries, description="kind of each side")
    fluid: list[Fluid] = Field(
        default=DEFAULT_FLUIDS, description="air and water, or the one fluid of a single-fluid case"
    )
    water: WaterRegion | None = Field(default=None, description="initial water; omitted: no water")
    physics: Physics = Field(default_factory=Physics, description="gravity")
    time: TimeControl = Field(description="end time and time-step control")
    solver: Solver = Field(default_factory=Solver, description="flow solver settings")
    collision: Collision = Field(default_factory=Collision, description="collision model settings")
    body: list[Body] = Field(default=[], description="moving rigid bodies, ids from 1 in this order")
    obstacle: list[Obstacle] = Field(default=[], description="fixed solids")
    absorbing: Absorbing | None = Field(default=None, description="absorbing zones along the sides; omitted: none")
    output: Output = Field(default_factory=Output, description="what to write and when")

    # ------------------------------------------------------------ checks
    @field_validator("name")
    @classmethod
    def _name_is_a_folder_name(cls, name: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
            raise ValueError("must start with a letter or digit and use only letters, digits, '-', '_', '.'")
        return name

    @field_validator("fluid")
    @classmethod
    def _air_and_water_or_one(cls, fluids: list[Fluid]) -> list[Fluid]:
        return check_names(fluids)

    @model_validator(mode="after")
    def _fits_the_domain(self) -> Case:
        check_domain_size(self.domain.size)
        check_grid_memory(self.domain.cells)
        check_schedules(self.time.end, self.time.dt_max, self.output.every, self.output.checkpoint_every)
        check_fluids(self.fluid, self.water.region if self.water is not None else None)
        self._check_gauges()
        self._check_solids()
        self._check_water_region()
        if self.absorbing is not None:
            self.absorbing.check_fits(self.domain.size)
        return self

    def _check_gauges(self) -> None:
        lx = self.domain.size[0]
        if any(not 0 <= x <= lx for x in self.output.gauges):
            raise CaseError("output.gauges", self.output.gauges, f"each must be within the domain, 0 ≤ x ≤ {lx:g}")

    def _check_solids(self) -> None:
        lx, ly = self.domain.size
        domain = f"the domain [0, {lx:g}] × [0, {ly:g}]"
        for index, body in enumerate(self.body):
            xmin, xmax, ymin, ymax = body.extent()
            if xmin < 0 or ymin < 0 or xmax > lx or ymax > ly:
                spans = f"(it spans x {xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g})"
                raise _placement_error("body", index, body, f"the body must lie inside {domain} {spans}")
            if (start := body.moving_start()) is not None:
                raise CaseError(f"body.{index}.{start[0]}", start[1], 'a held body (motion = "held") starts at rest')
        for index, obstacle in enumerate(self.obstacle):
            xmin, xmax, ymin, ymax = obstacle.extent()
            if xmax <= 0 or ymax <= 0 or xmin >= lx or ymin >= ly:
                raise _placement_error("obstacle", index, obstacle, f"the obstacle must overlap {domain}")
        (nx, ny), (lx, ly) = self.domain.cells, self.domain.size
        check_placement(self.body, self.obstacle, max(lx / nx, ly / ny))
        check_fluid_room(self.obstacle, self.domain.size, self.domain.cells)

    def _check_water_region(self) -> None:
        if self.water is not None and not region_holds_any(self.water.expression(), self.grid()):
            raise CaseError(
                "water.region", self.water.region, "holds no water inside the domain; omit [water] for a dry case"
            )

    def check_runnable(self) -> None:
        """Refuse combinations that are valid key by key but cannot run together."""
        if self.output.movie and not self.output.fields:
            raise CaseError(
                "output.movie", True, "needs output.fields = true (the movie is drawn from the field snapshots)"
            )
        if 0.0 < self.collision.clearance < 1.5 * max(self.grid().dx, self.grid().dy):
            cell = max(self.grid().dx, self.grid().dy)
            raise CaseError(
                "collision.clearance",
                self.collision.clearance,
                f"at least 1.5 cells ({1.5 * cell:.4g} m on this grid) or 0: penalised bodies lock to a"
                " wall within about one cell",
            )
        if self.boundary.inflow is not None:
            self.boundary_conditions(self.grid())  # the inflow profile finite and in range on its side
        from ..threads import check_threads  # Numba's thread limit: loaded with the run, not with the case

        check_threads(self.solver.threads)

    # ------------------------------------------------------------ loading
    @classmethod
    def load(cls, source: str | Path, overrides: typing.Sequence[str] = ()) -> Case:
        """A case file path, or the name of a shipped case (see :func:`shipped_cases`)."""
        text, origin = read_source(source)
        return cls.from_text(text, overrides, origin=origin)

    @classmethod
    def from_text(cls, text: str, overrides: typing.Sequence[str] = (), origin: str = "case") -> Case:
        return cls.from_dict(parse_toml(text, origin), overrides)

    @classmethod
    def from_dict(cls, data: dict, overrides: typing.Sequence[str] = ()) -> Case:
        data = check_nesting(apply_overrides(copy.deepcopy(check_nesting(data)), overrides))
        try:
            return cls.model_validate(data)
        except ValidationError as error:
            raise case_error_from(error, data, cls) from None

    def to_dict(self) -> dict:
        """Plain data, keys as in the case file, unset optional keys left out."""
        return self.model_dump(exclude_none=True)

    def to_toml(self) -> str:
        """The resolved case as a TOML document that loads back to an equal case."""
        return toml_document(self.to_dict())

    # ------------------------------------------------------------ for the solver
    @property
    def fluid_air(self) -> Fluid:
        return fluid_named(self.fluid, "air")

    @property
    def fluid_water(self) -> Fluid:
        return fluid_named(self.fluid, "water")

    def grid(self) -> Grid:
        (nx, ny), (lx, ly) = self.domain.cells, self.domain.size
        return Grid(nx=nx, ny=ny, lx=lx, ly=ly)

    def boundary_conditions(self, grid: Grid) -> Boundary:
        """Kinds per side; the inflow side's normal and tangential velocities.

        On left/right the normal values are u at the face centres ``y = yc`` and the
        tangential values v at the corners ``y = yf``; on bottom/top, v at
        ``x = xc`` and u at ``x = xf`` (velocity components, not inward speeds).
        """
        boundary = Boundary.walls(grid, [KIND_CODES[getattr(self.boundary, side)] for side in SIDES])
        inflow = self.boundary.inflow
        if inflow is not None:
            side = SIDES.index(inflow.side)
            along_y = side in (LEFT, RIGHT)
            normal, tangential = ("u", "v") if along_y else ("v", "u")
            face_points, corner_points = (grid.yc, grid.yf) if along_y else (grid.xc, grid.xf)
            boundary.normal[side] = self._inflow_values(normal, face_points)
            boundary.tangential[side] = self._inflow_values(tangential, corner_points)
        return boundary

    def _inflow_values(self, component: str, points: np.ndarray) -> np.ndarray:
        inflow = self.boundary.inflow
        values = inflow.expression(component)(**{inflow.variable: points}).astype(float)
        if not np.all(np.isfinite(values)):
            raise CaseError(
                f"boundary.inflow.{component}", getattr(inflow, component), "is not finite everywhere on the side"
            )
        fastest = float(np.max(np.abs(values), initial=0.0))
        if fastest > MAX_INFLOW_SPEED:
            raise CaseError(
                f"boundary.inflow.{component}",
                getattr(inflow, component),
                f"reaches {fastest:.3g} m/s; the flow is incompressible only well below the speed of sound:"
                f" at most {MAX_INFLOW_SPEED:g} m/s (Mach 0.3 in air)",
            )
        return values

    def water_fraction(self, grid: Grid, solids=(), room=None) -> np.ndarray:
        """Initial water fraction per cell, shape (nx, ny), from ``water.region`` outside
        ``solids`` (placements of the bodies and obstacles) as its share of each cell's ``room``
        (:func:`.regions.region_fraction`).

        Each cell is sampled on 4×4 points; cells near a disagreement (their own
        samples, or a neighbour's fraction, differ) are sampled again on 32×32
        points. A straight boundary along cell faces, or at a multiple of 1/32 of
        a cell, is exact.
        """
        if self.water is None:
            return np.zeros((grid.nx, grid.ny))
        return region_fraction(self.water.expression(), grid, solids, room)
