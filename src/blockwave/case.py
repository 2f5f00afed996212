"""Case files: TOML text → a validated :class:`Case`.

A case file has the sections of DESIGN.md ("Case file"): ``name``, ``[domain]``,
``[boundary]``, two ``[[fluid]]`` tables, ``[water]``, ``[physics]``, ``[time]``,
``[solver]``, ``[collision]``, ``[[body]]``, ``[[obstacle]]`` and ``[output]``.
Every key is typed, ranged and documented below; a key has a default or is
required, and unknown keys are refused. Any problem becomes one
:class:`CaseError` line ``case error: <key.path> = <value>: <what is allowed>``.

Overrides ``key.path=value`` (``--set`` on the command line) are applied to the
parsed TOML before validation: the value is read as a TOML value (``[64, 32]``,
``0.5``, ``true``) or else taken as a plain string (``open``); integer parts index
arrays of tables (``body.0.velocity=[1,0]``).

Polygons (bodies and obstacles) give their ``vertices`` in metres, at ``angle`` 0;
they must be convex and non-degenerate and are stored counter-clockwise (a
clockwise list is reversed). The body's ``center`` is then the polygon's
centroid, and ``angle`` turns the polygon about it.
"""
from __future__ import annotations

import copy
import math
import re
import tomllib
import typing
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .expressions import CaseError, Expression, compile_expression, format_value
from .grid import KIND_CODES, LEFT, RIGHT, SIDES, Boundary, Grid

__all__ = [
    "Case", "CaseError", "Domain", "Boundaries", "InflowProfile", "Fluid", "WaterRegion", "Physics",
    "TimeControl", "Solver", "Collision", "Disc", "Polygon", "DiscBody", "PolygonBody", "Output",
    "shipped_cases", "apply_overrides",
]

REGION_VARIABLES = ("x", "y")
COARSE_SAMPLES = 4
FINE_SAMPLES = 32
SAMPLE_POINTS_PER_CHUNK = 2**21
MAX_PROBLEMS_SHOWN = 5

Side = Literal["left", "right", "bottom", "top"]
BoundaryKind = Literal["no-slip", "free-slip", "open", "inflow"]
Pair = Annotated[list[float], Field(min_length=2, max_length=2)]
PositivePair = Annotated[list[Annotated[float, Field(gt=0)]], Field(min_length=2, max_length=2)]
CellCounts = Annotated[list[Annotated[int, Field(ge=4)]], Field(min_length=2, max_length=2)]
Restitution = Annotated[float, Field(ge=0, le=1)]


class Section(BaseModel):
    """Common settings: strict types, no unknown keys, finite numbers."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=True)


# ---------------------------------------------------------------- sections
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
    def _profiles_are_numeric(self) -> "InflowProfile":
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
    def _inflow_matches_kinds(self) -> "Boundaries":
        inflow_sides = [side for side in SIDES if getattr(self, side) == "inflow"]
        if len(inflow_sides) > 1:
            raise CaseError(inflow_sides[1], "inflow", f"only one side may be inflow ({inflow_sides[0]} already is)")
        if inflow_sides and self.inflow is None:
            raise CaseError("inflow", CaseError.NO_VALUE, f"required: {inflow_sides[0]} is inflow, give inflow = {{ side = \"{inflow_sides[0]}\", u = \"...\", v = \"...\" }}")
        if self.inflow is not None and getattr(self, self.inflow.side) != "inflow":
            raise CaseError("inflow.side", self.inflow.side, f"must name a side of kind inflow ({self.inflow.side} is {getattr(self, self.inflow.side)})")
        return self


class Fluid(Section):
    """One of the two fluids."""

    name: Literal["air", "water"] = Field(description="which fluid")
    density: float = Field(gt=0, description="kg/m³")
    viscosity: float = Field(ge=0, description="dynamic viscosity in Pa·s")


DEFAULT_FLUIDS = [
    {"name": "air", "density": 1.2, "viscosity": 1.8e-5},
    {"name": "water", "density": 1000.0, "viscosity": 1.0e-3},
]


class WaterRegion(Section):
    """Where the water is at t = 0."""

    region: str = Field(description="condition in x, y, e.g. \"x < 0.1 and y < 0.2\"")

    def expression(self) -> Expression:
        return compile_expression(self.region, REGION_VARIABLES, "region")

    @model_validator(mode="after")
    def _region_is_a_condition(self) -> "WaterRegion":
        if not self.expression().is_boolean:
            raise CaseError("region", self.region, "must be a condition (a comparison, and/or/not), e.g. \"x < 0.1 and y < 0.2\"")
        return self


class Physics(Section):
    """Body forces."""

    gravity: Pair = Field(default=[0.0, -9.81], description="gx, gy in m/s²")


class TimeControl(Section):
    """How long to run, and the time-step limits."""

    end: float = Field(gt=0, description="simulated time in s")
    cfl: float = Field(default=0.3, gt=0, le=1.0, description="Courant number of the fluid speed (the VOF splits a step into sub-steps of Courant number ≤ 0.5)")
    dt_max: float = Field(default=1e-3, gt=0, description="largest time step in s")
    dt_initial: float | None = Field(default=None, gt=0, description="first time step in s (≤ dt_max)")

    @model_validator(mode="after")
    def _initial_step_fits(self) -> "TimeControl":
        if self.dt_initial is not None and self.dt_initial > self.dt_max:
            raise CaseError("dt_initial", self.dt_initial, f"must be ≤ dt_max = {self.dt_max:g}")
        return self


class Solver(Section):
    """Flow solver settings."""

    scheme: Literal["augmented-lagrangian", "projection"] = Field(
        default="augmented-lagrangian",
        description="flow solver: the paper's implicit augmented Lagrangian, or the explicit projection with a multigrid pressure solve",
    )
    tolerance: float = Field(
        default=1e-11, gt=0, le=1e-3,
        description="stop of the augmented Lagrangian (or of the projection's multigrid) on max|div u|·dt, the volume change of a cell per step relative to the cell;"
        " 1e-11 keeps the water volume to 1e-11 over the 2364 steps of the sloshing case",
    )
    max_iterations: int = Field(default=50, ge=1, description="augmented-Lagrangian iterations per step")
    multigrid_iterations: int = Field(default=100, ge=1, description="projection: multigrid-preconditioned CG iterations per step")
    augmentation: float = Field(default=1e4, gt=0, description="K in the per-cell augmentation r = K (ρ dx dy / dt + μ), also the pressure step r_p = r")
    limiter: Literal["van-leer", "upwind"] = Field(default="van-leer", description="convection limiter")
    linear: Literal["pardiso", "superlu", "superlu-reuse", "ilu-gmres"] = Field(
        default="pardiso", description="augmented-Lagrangian linear solver backend (flow/linsolve.py: measured speeds)"
    )


class Collision(Section):
    """Collision model settings."""

    restitution: Restitution = Field(default=0.5, description="default coefficient of restitution")
    detection: Literal["array", "distance"] = Field(default="distance", description="contact detection")
    zone_cells: int = Field(default=2, ge=1, description="width of the contact zone in cells")
    distance_margin: float = Field(default=0.0, ge=0, description="extra gap in m counted as contact")
    clearance: float = Field(default=0.0, ge=0, description="m the contacts keep between a body and a wall or "
                             "obstacle, twice that between two bodies; 0: two cells (a fixed length keeps the "
                             "contacts' geometry when the grid is refined)")


# ---------------------------------------------------------------- shapes
class Disc(Section):
    """A disc; as an ``[[obstacle]]`` it never moves."""

    shape: Literal["disc"] = Field(description="disc")
    radius: float = Field(gt=0, description="m")
    center: Pair = Field(description="x, y of the centre in m")
    angle: float = Field(default=0.0, description="initial angle in rad")

    def extent(self) -> tuple[float, float, float, float]:
        """Bounding box (xmin, xmax, ymin, ymax)."""
        (x, y), r = self.center, self.radius
        return x - r, x + r, y - r, y + r


class Polygon(Section):
    """A convex polygon; as an ``[[obstacle]]`` it never moves."""

    shape: Literal["polygon"] = Field(description="polygon")
    vertices: Annotated[list[Pair], Field(min_length=3)] = Field(
        description="[[x, y], ...] in m at angle 0: convex, counter-clockwise (clockwise is reversed)"
    )
    angle: float = Field(default=0.0, description="rotation in rad about the centroid")

    @field_validator("vertices")
    @classmethod
    def _convex_counter_clockwise(cls, vertices: list[list[float]]) -> list[list[float]]:
        points = np.asarray(vertices, dtype=float)
        area = _signed_area(points)
        scale = np.ptp(points, axis=0).max()
        if abs(area) <= 1e-12 * scale**2:
            raise ValueError("the polygon is degenerate (zero area)")
        if area < 0:
            points = points[::-1]
        if not _strictly_convex(points):
            raise ValueError("must be a convex polygon without repeated or collinear vertices, in order around it")
        return points.tolist()

    @property
    def area(self) -> float:
        return _signed_area(np.asarray(self.vertices))

    @property
    def center(self) -> list[float]:
        """The centroid, in m."""
        origin = np.asarray(self.vertices[0])
        points = np.asarray(self.vertices) - origin  # small coordinates: no cancellation
        following = np.roll(points, -1, axis=0)
        cross = points[:, 0] * following[:, 1] - following[:, 0] * points[:, 1]
        centroid = ((points + following) * cross[:, None]).sum(axis=0) / (3.0 * cross.sum())
        return (centroid + origin).tolist()

    def local_vertices(self) -> np.ndarray:
        """Vertices relative to the centroid at angle 0, shape (n, 2), counter-clockwise."""
        return np.asarray(self.vertices) - np.asarray(self.center)

    def placed_vertices(self) -> np.ndarray:
        """Vertices at the initial angle, in m, shape (n, 2)."""
        cos, sin = math.cos(self.angle), math.sin(self.angle)
        rotation = np.array([[cos, -sin], [sin, cos]])
        return self.local_vertices() @ rotation.T + np.asarray(self.center)

    def extent(self) -> tuple[float, float, float, float]:
        """Bounding box (xmin, xmax, ymin, ymax) at the initial angle."""
        points = self.placed_vertices()
        (xmin, ymin), (xmax, ymax) = points.min(axis=0), points.max(axis=0)
        return float(xmin), float(xmax), float(ymin), float(ymax)


def _signed_area(points: np.ndarray) -> float:
    following = np.roll(points, -1, axis=0)
    return 0.5 * float(np.sum(points[:, 0] * following[:, 1] - following[:, 0] * points[:, 1]))


def _strictly_convex(points: np.ndarray) -> bool:
    """Counter-clockwise points turn left at every vertex and wind around once."""
    edges = np.roll(points, -1, axis=0) - points
    following = np.roll(edges, -1, axis=0)
    cross = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    dot = np.sum(edges * following, axis=1)
    lengths = np.linalg.norm(edges, axis=1) * np.linalg.norm(following, axis=1)
    if np.any(lengths == 0) or np.any(cross <= 1e-12 * lengths):
        return False
    return abs(np.arctan2(cross, dot).sum() - 2 * math.pi) < 1e-6


class Motion(Section):
    """What a moving body adds to its shape."""

    density: float = Field(gt=0, description="kg/m³")
    velocity: Pair = Field(default=[0.0, 0.0], description="initial U, V in m/s")
    spin: float = Field(default=0.0, description="initial angular velocity in rad/s, counter-clockwise")
    restitution: Restitution | None = Field(default=None, description="overrides collision.restitution")


class DiscBody(Motion, Disc):
    """A moving rigid disc."""


class PolygonBody(Motion, Polygon):
    """A moving rigid convex polygon."""


Body = Annotated[Union[DiscBody, PolygonBody], Field(discriminator="shape")]
Obstacle = Annotated[Union[Disc, Polygon], Field(discriminator="shape")]


class Output(Section):
    """What a run writes, and when (see DESIGN.md, "Outputs")."""

    every: float = Field(default=0.01, gt=0, description="s between field outputs and frames")
    gauges: list[float] = Field(default=[], description="x positions in m of free-surface gauges, within [0, Lx]")
    fields: bool = Field(default=True, description="write fields/*.vtr and fields.pvd")
    frames: bool = Field(default=False, description="write frames/*.png")
    movie: bool = Field(default=False, description="write movie.mp4 at the end (drawn from the field snapshots)")
    checkpoint_every: float | None = Field(
        default=None, gt=0, description="s of simulated time between checkpoints (checkpoint.h5; always one at the end)")


def _placement_error(section: str, index: int, solid: Disc | Polygon, allowed: str) -> CaseError:
    """A misplaced solid, named by the key that places it."""
    key = "center" if solid.shape == "disc" else "vertices"
    return CaseError(f"{section}.{index}.{key}", getattr(solid, key), allowed)


# ---------------------------------------------------------------- the case
class Case(Section):
    """A whole case file (see the module docstring and DESIGN.md)."""

    name: str = Field(description="names the run (default output folder out/<name>)")
    description: str = Field(default="", description="one line shown by `blockwave cases`")
    domain: Domain = Field(description="the rectangle and its grid")
    boundary: Boundaries = Field(default_factory=Boundaries, description="kind of each side")
    fluid: list[Fluid] = Field(default=DEFAULT_FLUIDS, description="exactly two: air and water")
    water: WaterRegion | None = Field(default=None, description="initial water; omitted: no water")
    physics: Physics = Field(default_factory=Physics, description="gravity")
    time: TimeControl = Field(description="end time and time-step control")
    solver: Solver = Field(default_factory=Solver, description="flow solver settings")
    collision: Collision = Field(default_factory=Collision, description="collision model settings")
    body: list[Body] = Field(default=[], description="moving rigid bodies, ids from 1 in this order")
    obstacle: list[Obstacle] = Field(default=[], description="fixed solids")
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
    def _air_and_water(cls, fluids: list[Fluid]) -> list[Fluid]:
        if sorted(fluid.name for fluid in fluids) != ["air", "water"]:
            raise ValueError("must be exactly two [[fluid]] tables, named \"air\" and \"water\"")
        return fluids

    @model_validator(mode="after")
    def _fits_the_domain(self) -> "Case":
        self._check_gauges()
        self._check_solids()
        self._check_water_region()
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
        for index, obstacle in enumerate(self.obstacle):
            xmin, xmax, ymin, ymax = obstacle.extent()
            if xmax <= 0 or ymax <= 0 or xmin >= lx or ymin >= ly:
                raise _placement_error("obstacle", index, obstacle, f"the obstacle must overlap {domain}")

    def _check_water_region(self) -> None:
        if self.water is not None and not region_holds_any(self.water.expression(), self.grid()):
            raise CaseError("water.region", self.water.region, "holds no water inside the domain; omit [water] for a dry case")

    def check_runnable(self) -> None:
        """Refuse combinations that are valid key by key but cannot run together."""
        if self.output.movie and not self.output.fields:
            raise CaseError("output.movie", True, "needs output.fields = true (the movie is drawn from the field snapshots)")
        if 0.0 < self.collision.clearance < 1.5 * max(self.grid().dx, self.grid().dy):
            cell = max(self.grid().dx, self.grid().dy)
            raise CaseError("collision.clearance", self.collision.clearance,
                            f"at least 1.5 cells ({1.5 * cell:.4g} m on this grid) or 0: penalised bodies lock to a"
                            " wall within about one cell")

    # ------------------------------------------------------------ loading
    @classmethod
    def load(cls, source: str | Path, overrides: typing.Sequence[str] = ()) -> "Case":
        """A case file path, or the name of a shipped case (see :func:`shipped_cases`)."""
        text, origin = _read_source(source)
        return cls.from_text(text, overrides, origin=origin)

    @classmethod
    def from_text(cls, text: str, overrides: typing.Sequence[str] = (), origin: str = "case") -> "Case":
        return cls.from_dict(parse_toml(text, origin), overrides)

    @classmethod
    def from_dict(cls, data: dict, overrides: typing.Sequence[str] = ()) -> "Case":
        data = apply_overrides(copy.deepcopy(data), overrides)
        try:
            return cls.model_validate(data)
        except ValidationError as error:
            raise case_error_from(error, data) from None

    def to_dict(self) -> dict:
        """Plain data, keys as in the case file, unset optional keys left out."""
        return self.model_dump(exclude_none=True)

    def to_toml(self) -> str:
        """The resolved case as a TOML document that loads back to an equal case."""
        return toml_document(self.to_dict())

    # ------------------------------------------------------------ for the solver
    @property
    def fluid_air(self) -> Fluid:
        return next(fluid for fluid in self.fluid if fluid.name == "air")

    @property
    def fluid_water(self) -> Fluid:
        return next(fluid for fluid in self.fluid if fluid.name == "water")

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
            raise CaseError(f"boundary.inflow.{component}", getattr(inflow, component), "is not finite everywhere on the side")
        return values

    def water_fraction(self, grid: Grid) -> np.ndarray:
        """Initial water fraction per cell, shape (nx, ny), from ``water.region``.

        Each cell is sampled on 4×4 points; cells near a disagreement (their own
        samples, or a neighbour's fraction, differ) are sampled again on 32×32
        points. A straight boundary along cell faces, or at a multiple of 1/32 of
        a cell, is exact.
        """
        if self.water is None:
            return np.zeros((grid.nx, grid.ny))
        return region_fraction(self.water.expression(), grid)


def region_fraction(region: Expression, grid: Grid) -> np.ndarray:
    """Fraction of each cell where the boolean ``region(x, y)`` holds (4×4 samples,
    then 32×32 near the region's edge)."""
    i, j = _all_cells(grid)
    fraction = _sampled_fraction(region, grid, i, j, COARSE_SAMPLES)
    refine = np.flatnonzero(_not_uniform_around(fraction.reshape(grid.nx, grid.ny)))
    fraction[refine] = _sampled_fraction(region, grid, i[refine], j[refine], FINE_SAMPLES)
    return fraction.reshape(grid.nx, grid.ny)


def region_holds_any(region: Expression, grid: Grid) -> bool:
    """Whether some of the 4×4 samples of some cell lie in the region."""
    i, j = _all_cells(grid)
    return bool(_sampled_fraction(region, grid, i, j, COARSE_SAMPLES).any())


def _all_cells(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Indices i, j of every cell, flattened in C order of (nx, ny)."""
    return tuple(index.ravel() for index in np.meshgrid(np.arange(grid.nx), np.arange(grid.ny), indexing="ij"))


def _not_uniform_around(fraction: np.ndarray) -> np.ndarray:
    """Cells whose 3×3 neighbourhood holds different sampled fractions (flattened):
    the region's edge may cross them between the coarse samples."""
    nx, ny = fraction.shape
    padded = np.pad(fraction, 1, mode="edge")
    around = np.stack([padded[a : a + nx, b : b + ny] for a in range(3) for b in range(3)])
    return (around.max(axis=0) > around.min(axis=0)).ravel()


def _sampled_fraction(region: Expression, grid: Grid, i: np.ndarray, j: np.ndarray, samples: int) -> np.ndarray:
    offsets = (np.arange(samples) + 0.5) / samples
    fraction = np.empty(i.size)
    chunk = max(1, SAMPLE_POINTS_PER_CHUNK // samples**2)
    for start in range(0, i.size, chunk):
        cells = slice(start, start + chunk)
        x = (i[cells, None, None] + offsets[None, :, None]) * grid.dx
        y = (j[cells, None, None] + offsets[None, None, :]) * grid.dy
        fraction[cells] = region(x=x, y=y).astype(bool).mean(axis=(1, 2))
    return fraction


# ---------------------------------------------------------------- sources
def shipped_cases() -> dict[str, str]:
    """Name → one-line description of every case file shipped in ``blockwave/cases``."""
    cases = {}
    for name, resource in sorted(_shipped_files().items()):
        data = parse_toml(resource.read_text(encoding="utf-8"), resource.name)
        cases[name] = " ".join(str(data.get("description", "")).split())
    return cases


def _shipped_files() -> dict:
    folder = resources.files("blockwave").joinpath("cases")
    return {entry.name.removesuffix(".toml"): entry for entry in folder.iterdir() if entry.name.endswith(".toml")}


def _read_source(source: str | Path) -> tuple[str, str]:
    """Text and a short origin name of a case file path or a shipped case name."""
    path = Path(source)
    shipped = _shipped_files()
    if path.is_file():
        try:
            return path.read_text(encoding="utf-8"), path.name
        except (OSError, UnicodeDecodeError) as error:
            raise CaseError("case", str(source), f"cannot be read ({error})") from None
    if str(source) in shipped:
        return shipped[str(source)].read_text(encoding="utf-8"), f"{source}.toml"
    raise CaseError(
        "case", str(source),
        f"no such case file, and not a shipped case (shipped: {', '.join(sorted(shipped)) or 'none'})",
    )


def parse_toml(text: str, origin: str = "case") -> dict:
    """Parse TOML; a syntax error becomes one :class:`CaseError` line with its line number."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        where = re.search(r"\(at line (\d+), column (\d+)\)$", message)
        place = f"line {where[1]}, column {where[2]}" if where else "end of file"
        reason = re.sub(r"\s*\(at [^)]*\)$", "", message)
        raise CaseError(f"{origin}: {place}", CaseError.NO_VALUE, f"invalid TOML ({reason})") from None


# ---------------------------------------------------------------- overrides
SET_SYNTAX = "expected key.path=value, e.g. domain.cells=[64,32], body.0.velocity=[1,0], boundary.top=open"


def apply_overrides(data: dict, overrides: typing.Sequence[str]) -> dict:
    """Apply ``key.path=value`` assignments to parsed case data (in place; returned)."""
    for assignment in overrides:
        key, separator, text = assignment.partition("=")
        parts = [part.strip() for part in key.split(".")]
        if not separator or any(not part.strip() for part in parts):
            raise CaseError("--set", assignment, SET_SYNTAX)
        container = data
        for depth, part in enumerate(parts[:-1]):
            container = _child(container, part, ".".join(parts[: depth + 1]))
        _assign(container, parts[-1], parse_override_value(text), ".".join(parts))
    return data


def parse_override_value(text: str):
    """A TOML value (``[64, 32]``, ``0.5``, ``true``, ``"x"``), else the plain string."""
    try:
        parsed = tomllib.loads(f"value = {text}")
    except tomllib.TOMLDecodeError:
        return text.strip()
    return parsed["value"] if list(parsed) == ["value"] else text.strip()


def _child(container, part: str, key: str):
    _refuse_missing_entry(container, part, key)
    if isinstance(container, list):
        return container[_list_index(container, part, key)]
    if not isinstance(container, dict):
        raise CaseError(key.rpartition(".")[0], container, f"is a value, not a table: cannot set {part!r} inside it")
    child = container.setdefault(part, {})
    if not isinstance(child, (dict, list)):
        raise CaseError(key, child, "is a value, not a table: cannot set keys inside it")
    return child


def _assign(container, part: str, value, key: str) -> None:
    _refuse_missing_entry(container, part, key)
    if isinstance(container, list):
        container[_list_index(container, part, key)] = value
    elif isinstance(container, dict):
        container[part] = value
    else:
        raise CaseError(key.rpartition(".")[0], container, f"is a value, not a table: cannot set {part!r} inside it")


def _refuse_missing_entry(container, part: str, key: str) -> None:
    """An index into an array of tables that the case does not have."""
    parent = key.rpartition(".")[0]
    if isinstance(container, dict) and part.isdigit() and parent:
        raise CaseError(key, CaseError.NO_VALUE, f"no such entry: the case file has no [[{parent}]] tables")


def _list_index(container: list, part: str, key: str) -> int:
    if not part.isdigit() or int(part) >= len(container):
        raise CaseError(key, CaseError.NO_VALUE, f"no such entry: there are {len(container)} (indices from 0)")
    return int(part)


# ---------------------------------------------------------------- errors
def case_error_from(error: ValidationError, data: dict) -> CaseError:
    """One :class:`CaseError` line for all problems pydantic found."""
    problems = [_problem(details, data) for details in error.errors()]
    first, *more = problems
    hidden = len(more) - (MAX_PROBLEMS_SHOWN - 1)
    more = more[: MAX_PROBLEMS_SHOWN - 1]
    if hidden > 0:
        more.append(CaseError(f"and {hidden} more", CaseError.NO_VALUE, "fix the above first"))
    return CaseError(first.key, first.value, first.allowed, tuple(more))


def _problem(details: dict, data: dict) -> CaseError:
    """One pydantic error as key, value and what is allowed."""
    kind, context = details["type"], details.get("ctx", {})
    tagged = kind in ("union_tag_invalid", "union_tag_not_found")
    path, item_depth = _field_path((*details["loc"], "shape") if tagged else details["loc"], data)
    raised = context.get("error")
    if isinstance(raised, CaseError):
        return CaseError(".".join(map(str, (*path, raised.key))), raised.value, raised.allowed)
    value = _value_at(data, path)
    requirement = _requirement(kind, context, details["msg"], details["loc"])
    prefix = "each " if item_depth and kind not in ("missing", "extra_forbidden") else ""
    return CaseError(".".join(map(str, path)) or "case", value, prefix + requirement)


def _field_path(loc: tuple, data) -> tuple[list, int]:
    """The case-file path of a pydantic location (discriminator tags removed), and
    how many list indices follow the last key (errors on items of a list)."""
    path, node = [], data
    for part in loc:
        if isinstance(node, dict) and part not in node and node.get("shape") == part:
            continue
        path.append(part)
        node = node[part] if _has(node, part) else None
    keys_end = max((n + 1 for n, part in enumerate(path) if isinstance(part, str)), default=0)
    return path[:keys_end], len(path) - keys_end


def _has(node, part) -> bool:
    if isinstance(node, dict):
        return part in node
    return isinstance(node, list) and isinstance(part, int) and part < len(node)


def _value_at(data, path: list):
    node = data
    for part in path:
        if not _has(node, part):
            return CaseError.NO_VALUE
        node = node[part]
    return node


REQUIREMENTS = {
    "missing": "required key missing",
    "extra_forbidden": "unknown key",
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be ≥ {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be ≤ {le}",
    "int_type": "must be an integer",
    "int_from_float": "must be an integer",
    "float_type": "must be a number",
    "finite_number": "must be a finite number",
    "bool_type": "must be true or false",
    "string_type": "must be a string (in quotes)",
    "list_type": "must be a list [...]",
    "model_type": "must be a table",
    "dict_type": "must be a table",
    "model_attributes_type": "must be a table",
    "too_short": "must have at least {min_length} items",
    "too_long": "must have at most {max_length} items",
    "literal_error": "must be one of {expected}",
    "union_tag_invalid": "must be one of {expected_tags}",
    "union_tag_not_found": "required key missing: one of 'disc', 'polygon'",
}


def _requirement(kind: str, context: dict, message: str, loc: tuple) -> str:
    if kind == "value_error":
        return str(context["error"])
    template = REQUIREMENTS.get(kind)
    if template is None:
        return message
    requirement = template.format(**{name: _plain(value) for name, value in context.items()})
    if kind == "extra_forbidden":
        requirement += f"; allowed here: {', '.join(_model_at(loc[:-1]).model_fields)}"
    return requirement


def _plain(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _model_at(loc: tuple) -> type[BaseModel]:
    """The section model a pydantic location points into (tags pick union members)."""
    model, candidates = Case, [Case]
    for part in loc:
        if isinstance(part, int):
            continue
        tagged = [candidate for candidate in candidates if _shape_tag(candidate) == part]
        if tagged:
            model, candidates = tagged[0], tagged
        elif part in model.model_fields:
            candidates = _models_in(model.model_fields[part].annotation)
            model = candidates[0] if candidates else model
    return model


def _shape_tag(model: type[BaseModel]):
    field = model.model_fields.get("shape")
    return typing.get_args(field.annotation)[0] if field is not None else None


def _models_in(annotation) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [model for argument in typing.get_args(annotation) for model in _models_in(argument)]


# ---------------------------------------------------------------- writing
def toml_document(data: dict) -> str:
    """A TOML document of plain case data: top-level values, tables, arrays of tables."""
    lines = [f"{key} = {format_value(value)}" for key, value in data.items() if not _is_table(value)]
    for key, value in data.items():
        if isinstance(value, dict):
            lines += ["", f"[{key}]", *_toml_pairs(value)]
        elif _is_table(value):
            for table in value:
                lines += ["", f"[[{key}]]", *_toml_pairs(table)]
    return "\n".join(lines) + "\n"


def _is_table(value) -> bool:
    return isinstance(value, dict) or (
        isinstance(value, list) and bool(value) and all(isinstance(item, dict) for item in value)
    )


def _toml_pairs(table: dict) -> list[str]:
    return [f"{key} = {format_value(value)}" for key, value in table.items()]
