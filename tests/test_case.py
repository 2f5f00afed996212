"""Case files: loading, defaults, overrides, one-line errors, solver helpers."""
import math

import numpy as np
import pytest

from blockwave.case import Case, CaseError, shipped_cases
from blockwave.grid import FREE_SLIP, INFLOW, LEFT, NO_SLIP, OPEN, TOP, Grid

MINIMAL = """
name = "minimal"
[domain]
size = [1.0, 0.5]
cells = [20, 10]
[time]
end = 0.1
"""

DESIGN_EXAMPLE = """
name = "dam-break"
[domain]
size  = [0.6, 0.3]
cells = [192, 96]
[boundary]
left = "no-slip"
right = "no-slip"
bottom = "no-slip"
top = "open"
[[fluid]]
name = "air"
density = 1.2
viscosity = 1.8e-5
[[fluid]]
name = "water"
density = 1000.0
viscosity = 1.0e-3
[water]
region = "x < 0.1 and y < 0.2"
[physics]
gravity = [0.0, -9.81]
[time]
end = 1.0
cfl = 0.3
dt_max = 1e-3
[solver]
scheme = "augmented-lagrangian"
[collision]
restitution = 0.5
detection = "distance"
[[body]]
shape = "disc"
radius = 0.02
center = [0.3, 0.25]
density = 2500.0
velocity = [0.0, 0.0]
spin = 0.0
[[obstacle]]
shape = "polygon"
vertices = [[0.4, 0.0], [0.6, 0.0], [0.6, 0.1]]
[output]
every = 0.01
gauges = [0.2, 0.4]
fields = true
frames = false
movie = false
"""


def error_of(text, overrides=()):
    with pytest.raises(CaseError) as caught:
        Case.from_text(text, overrides)
    message = str(caught.value)
    assert message.startswith("case error: ") and "\n" not in message
    return message


def test_minimal_case_takes_the_defaults():
    case = Case.from_text(MINIMAL)
    assert case.boundary.left == case.boundary.right == case.boundary.bottom == "no-slip"
    assert case.boundary.top == "open" and case.boundary.inflow is None
    assert (case.fluid_air.density, case.fluid_water.density) == (1.2, 1000.0)
    assert case.water is None and case.body == [] and case.obstacle == []
    assert case.physics.gravity == [0.0, -9.81]
    assert (case.time.cfl, case.time.dt_max, case.time.dt_initial) == (0.3, 1e-3, None)
    assert case.solver.scheme == "augmented-lagrangian"
    assert (case.solver.tolerance, case.solver.max_iterations, case.solver.augmentation) == (1e-11, 50, 1e4)
    assert (case.solver.limiter, case.solver.linear) == ("van-leer", "pardiso")
    assert case.collision.detection == "distance" and case.collision.zone_cells >= 1
    assert case.output.gauges == [] and case.output.fields and not case.output.movie
    assert case.output.checkpoint_every is None
    assert case.description == ""


def test_design_example_loads():
    case = Case.from_text(DESIGN_EXAMPLE)
    assert case.domain.cells == [192, 96] and case.water.region == "x < 0.1 and y < 0.2"
    disc = case.body[0]
    assert disc.shape == "disc" and disc.center == [0.3, 0.25] and disc.density == 2500.0
    assert disc.restitution is None
    slope = case.obstacle[0]
    assert slope.shape == "polygon" and math.isclose(slope.area, 0.5 * 0.2 * 0.1)
    assert np.allclose(slope.center, [(0.4 + 0.6 + 0.6) / 3, 0.1 / 3])


def test_every_shipped_case_loads_and_has_a_description():
    cases = shipped_cases()
    assert "dam-break" in cases
    for name, description in cases.items():
        assert Case.load(name).name == name
        assert description and "\n" not in description


def test_load_from_a_path(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(MINIMAL)
    assert Case.load(path).name == "minimal"
    assert Case.load(str(path), ["time.end=2"]).time.end == 2.0


def test_unknown_source_lists_the_shipped_cases():
    with pytest.raises(CaseError, match=r'case = "no-such-case": no such case file.*dam-break'):
        Case.load("no-such-case")


def test_resolved_case_round_trips_through_toml():
    text = DESIGN_EXAMPLE.replace('left = "no-slip"', 'left = "inflow"\ninflow = { side = "left", u = "y*(0.3-y)", v = "0" }')
    text = text.replace("spin = 0.0", "spin = 1.5\nrestitution = 0.8")
    case = Case.from_text(text, ["time.dt_initial=1e-4", "output.checkpoint_every=0.1"])
    again = Case.from_text(case.to_toml())
    assert again == case
    assert again.to_dict() == case.to_dict()


# --------------------------------------------------------------- overrides
def test_overrides_of_the_design_examples():
    case = Case.from_text(
        DESIGN_EXAMPLE,
        ["domain.cells=[64,32]", "body.0.velocity=[1,0]", "time.end=0.5", "boundary.top=free-slip"],
    )
    assert case.domain.cells == [64, 32] and case.body[0].velocity == [1.0, 0.0]
    assert case.time.end == 0.5 and case.boundary.top == "free-slip"


def test_override_strings_and_new_sections():
    case = Case.from_text(MINIMAL, ["water.region=x < 0.5", 'name="renamed"', "description = some words"])
    assert case.water.region == "x < 0.5" and case.name == "renamed" and case.description == "some words"


@pytest.mark.parametrize(
    "override, expected",
    [
        ("domain.cell=[4,4]", "domain.cell = [4, 4]: unknown key; allowed here: size, cells"),
        ("time.end=-1", "time.end = -1: must be > 0"),
        ("time.end=soon", 'time.end = "soon": must be a number'),
        ("body.0.velocity=[1,0]", "body.0: no such entry"),
        ("fluid.0.density=1", "fluid.0: no such entry: the case file has no [[fluid]] tables"),
        ("name.first=1", 'name = "minimal": is a value, not a table'),
        ("time.end", '--set = "time.end": expected key.path=value'),
        ("=1", "--set = \"=1\": expected key.path=value"),
        ("time..end=1", "expected key.path=value"),
    ],
)
def test_bad_overrides_name_the_key(override, expected):
    assert expected in error_of(MINIMAL, [override])


def test_override_of_a_missing_array_entry():
    assert "fluid.2: no such entry: there are 2 (indices from 0)" in error_of(DESIGN_EXAMPLE, ["fluid.2.density=1"])


# --------------------------------------------------------------- refusals
def with_section(text):
    return MINIMAL + text


@pytest.mark.parametrize(
    "text, expected",
    [
        (MINIMAL.replace("[20, 10]", "[-4, 8]"), "domain.cells = [-4, 8]: each must be ≥ 4"),
        (MINIMAL.replace("[20, 10]", "[4.5, 8]"), "domain.cells = [4.5, 8]: each must be an integer"),
        (MINIMAL.replace("[20, 10]", "[20]"), "domain.cells = [20]: must have at least 2 items"),
        (MINIMAL.replace("[1.0, 0.5]", "[-1.0, 0.5]"), "domain.size = [-1.0, 0.5]: each must be > 0"),
        (MINIMAL.replace("[1.0, 0.5]", '"big"'), 'domain.size = "big": must be a list'),
        (MINIMAL.replace("end = 0.1", 'end = "0.1"'), 'time.end = "0.1": must be a number'),
        (MINIMAL.replace("end = 0.1", "end = inf"), "time.end = inf: must be a finite number"),
        (MINIMAL.replace("end = 0.1", "end = 0.1\ncfl = 1.5"), "time.cfl = 1.5: must be ≤ 1"),
        (MINIMAL.replace("end = 0.1", "end = 0.1\ndt_initial = 0.1"), "time.dt_initial = 0.1: must be ≤ dt_max"),
        (MINIMAL.replace('"minimal"', '"../up"'), 'name = "../up": must start with a letter or digit'),
        (MINIMAL.replace('name = "minimal"', ""), "name: required key missing"),
        (MINIMAL + "colour = 1\n", "time.colour = 1: unknown key"),
        (with_section("[solver]\nscheme = 'multigrid'\n"), "solver.scheme = \"multigrid\": must be one of"),
        (with_section("[solver]\nmax_iterations = 0\n"), "solver.max_iterations = 0: must be ≥ 1"),
        (with_section("[solver]\nlimiter = 'minmod'\n"), "solver.limiter"),
        (with_section("[collision]\nrestitution = 1.5\n"), "collision.restitution = 1.5: must be ≤ 1"),
        (with_section("[collision]\nzone_cells = 0\n"), "collision.zone_cells = 0: must be ≥ 1"),
        (with_section("[output]\nfields = 1\n"), "output.fields = 1: must be true or false"),
        (with_section("[output]\nevery = 0\n"), "output.every = 0: must be > 0"),
        (with_section("[output]\ngauges = [0.5, 1.5]\n"), "output.gauges = [0.5, 1.5]: each must be within the domain, 0 ≤ x ≤ 1"),
        (with_section("[boundary]\nleft = 'wall'\n"), "boundary.left = \"wall\": must be one of 'no-slip', 'free-slip', 'open' or 'inflow'"),
        (with_section("[boundary]\nleft = 'inflow'\n"), "boundary.inflow: required: left is inflow"),
        (with_section("[boundary]\ninflow = { side = 'left', u = '1' }\n"), 'boundary.inflow.side = "left": must name a side of kind inflow'),
        (with_section("[boundary]\nleft = 'inflow'\nright = 'inflow'\ninflow = { side = 'left' }\n"), "boundary.right = \"inflow\": only one side"),
        (with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = 'x' }\n"), "boundary.inflow.u = \"x\": refused the name 'x'"),
        (with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = 'y < 1' }\n"), "must be a numeric profile"),
        (with_section("[water]\nregion = 'x < 0.1 and'\n"), 'water.region = "x < 0.1 and": does not parse'),
        (with_section("[water]\nregion = 'x + y'\n"), "water.region = \"x + y\": must be a condition"),
        (with_section("[water]\nregion = 'x > 2'\n"), "water.region = \"x > 2\": holds no water inside the domain"),
        (with_section("[[fluid]]\nname = 'air'\ndensity = 1.2\nviscosity = 0.0\n"), "fluid = [{ name = \"air\""),
        (with_section("[[fluid]]\nname = 'oil'\ndensity = 900.0\nviscosity = 0.1\n"), "fluid.0.name = \"oil\": must be one of 'air' or 'water'"),
        (with_section("[[fluid]]\nname = 'air'\ndensity = 0\nviscosity = 0.0\n"), "fluid.0.density = 0: must be > 0"),
        (with_section("[[body]]\nshape = 'square'\n"), "body.0.shape = \"square\": must be one of 'disc', 'polygon'"),
        (with_section("[[body]]\nradius = 0.1\n"), "body.0.shape: required key missing"),
        (with_section("[[body]]\nshape = 'disc'\nradius = 0.1\ncenter = [0.5, 0.25]\n"), "body.0.density: required key missing"),
        (with_section("[[body]]\nshape = 'disc'\nradius = 0.1\ncenter = [0.5, 0.25]\ndensity = 2.0\nmass = 1.0\n"), "body.0.mass = 1.0: unknown key; allowed here: shape, radius, center, angle, density"),
        (with_section("[[body]]\nshape = 'disc'\nradius = 0.1\ncenter = [0.5, 0.45]\ndensity = 2.0\n"), "body.0.center = [0.5, 0.45]: the body must lie inside the domain"),
        (with_section("[[body]]\nshape = 'polygon'\nvertices = [[0, 0], [1, 0], [0.5, 0.1], [0.5, 0.5]]\ndensity = 2.0\n"), "body.0.vertices = [[0, 0], [1, 0], [0.5, 0.1], [0.5, 0.5]]: must be a convex polygon"),
        (with_section("[[obstacle]]\nshape = 'polygon'\nvertices = [[0, 0], [0.5, 0], [1, 0]]\n"), "obstacle.0.vertices = [[0, 0], [0.5, 0], [1, 0]]: the polygon is degenerate"),
        (with_section("[[obstacle]]\nshape = 'polygon'\nvertices = [[0, 0], [1, 0]]\n"), "obstacle.0.vertices = [[0, 0], [1, 0]]: must have at least 3 items"),
        (with_section("[[obstacle]]\nshape = 'polygon'\nvertices = [[0, 0], [1, 0], [1]]\n"), "obstacle.0.vertices = [[0, 0], [1, 0], [1]]: each must have at least 2 items"),
        (with_section("[[obstacle]]\nshape = 'disc'\nradius = 0.1\ncenter = [2.0, 0.2]\n"), "obstacle.0.center = [2.0, 0.2]: the obstacle must overlap the domain"),
        (with_section("[[obstacle]]\nshape = 'disc'\nradius = 0.1\ncenter = [0.5, 0.2]\ndensity = 1.0\n"), "obstacle.0.density = 1.0: unknown key"),
    ],
)
def test_refusals_are_one_line_naming_key_value_and_rule(text, expected):
    assert expected in error_of(text)


def test_several_problems_share_one_line():
    text = MINIMAL.replace("[20, 10]", "[2, 8]").replace("end = 0.1", "end = -1\ncfl = 9")
    message = error_of(text)
    assert message.startswith("case error: domain.cells = [2, 8]: each must be ≥ 4; ")
    assert "time.end = -1: must be > 0" in message and "time.cfl = 9: must be ≤ 1" in message


def test_toml_syntax_error_gives_the_line():
    assert error_of(MINIMAL + "cfl = = 0.3\n").startswith("case error: case: line 8, column 7: invalid TOML (Invalid value)")
    assert "line 3" in error_of('name = "x"\n\nsize = \n')


def test_projection_runs_and_its_keys_are_checked():
    case = Case.from_text(MINIMAL, ["solver.scheme=projection", "solver.multigrid_iterations=30"])
    case.check_runnable()
    assert (case.solver.scheme, case.solver.multigrid_iterations) == ("projection", 30)
    assert Case.from_text(MINIMAL).solver.multigrid_iterations == 100
    assert "solver.multigrid_iterations = 0: must be ≥ 1" in error_of(with_section("[solver]\nmultigrid_iterations = 0\n"))


# --------------------------------------------------------------- polygons
def test_clockwise_polygon_is_reordered_counter_clockwise():
    case = Case.from_text(with_section("[[body]]\nshape = 'polygon'\nvertices = [[0.1, 0.1], [0.1, 0.3], [0.3, 0.1]]\ndensity = 2.0\n"))
    body = case.body[0]
    assert body.vertices == [[0.3, 0.1], [0.1, 0.3], [0.1, 0.1]]
    assert math.isclose(body.area, 0.02) and np.allclose(body.center, [0.5 / 3, 0.5 / 3])
    assert np.allclose(body.local_vertices().sum(axis=0), 0.0)


def test_polygon_angle_turns_about_the_centroid():
    square = "[[obstacle]]\nshape = 'polygon'\nvertices = [[0.4, 0.1], [0.6, 0.1], [0.6, 0.3], [0.4, 0.3]]\nangle = {}\n"
    turned = Case.from_text(with_section(square.format(math.pi / 4))).obstacle[0]
    xmin, xmax, ymin, ymax = turned.extent()
    half_diagonal = 0.1 * math.sqrt(2)
    assert np.allclose([xmin, xmax, ymin, ymax], [0.5 - half_diagonal, 0.5 + half_diagonal, 0.2 - half_diagonal, 0.2 + half_diagonal])


def test_self_intersecting_star_is_refused():
    star = [[0.5 + 0.2 * math.cos(math.pi / 2 + k * 4 * math.pi / 5), 0.25 + 0.2 * math.sin(math.pi / 2 + k * 4 * math.pi / 5)] for k in range(5)]
    assert "must be a convex polygon" in error_of(with_section(f"[[obstacle]]\nshape = 'polygon'\nvertices = {star}\n"))


# --------------------------------------------------------------- solver helpers
def test_grid_from_the_domain():
    assert Case.from_text(MINIMAL).grid() == Grid(nx=20, ny=10, lx=1.0, ly=0.5)


def test_boundary_kinds_and_walls():
    case = Case.from_text(MINIMAL, ["boundary.right=free-slip"])
    boundary = case.boundary_conditions(case.grid())
    assert boundary.kinds.tolist() == [NO_SLIP, FREE_SLIP, NO_SLIP, OPEN]
    assert all(not values.any() for values in boundary.normal + boundary.tangential)


def test_inflow_profile_at_faces_and_corners():
    text = with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '4*y*(0.5-y)/0.5**2', v = '0.1*y' }\n")
    case = Case.from_text(text)
    grid = case.grid()
    boundary = case.boundary_conditions(grid)
    assert boundary.kinds[LEFT] == INFLOW
    assert np.allclose(boundary.normal[LEFT], 4 * grid.yc * (0.5 - grid.yc) / 0.25)
    assert np.allclose(boundary.tangential[LEFT], 0.1 * grid.yf)
    assert boundary.normal[LEFT].shape == (grid.ny,) and boundary.tangential[LEFT].shape == (grid.ny + 1,)


def test_inflow_on_top_is_a_function_of_x():
    text = with_section("[boundary]\ntop = 'inflow'\ninflow = { side = 'top', u = 'x', v = '-1' }\n")
    case = Case.from_text(text)
    grid = case.grid()
    boundary = case.boundary_conditions(grid)
    assert np.array_equal(boundary.normal[TOP], np.full(grid.nx, -1.0))
    assert np.allclose(boundary.tangential[TOP], grid.xf)


def test_non_finite_inflow_is_refused_when_evaluated():
    case = Case.from_text(with_section("[boundary]\nleft = 'inflow'\ninflow = { side = 'left', u = '1/(y - 0.025)' }\n"))
    with pytest.raises(CaseError, match=r'boundary.inflow.u = "1/\(y - 0.025\)": is not finite'):
        case.boundary_conditions(case.grid())


def test_water_fraction_aligned_rectangle_is_exact():
    case = Case.load("dam-break")
    grid = case.grid()
    water = case.water_fraction(grid)
    assert water.shape == (grid.nx, grid.ny) and set(np.unique(water)) <= {0.0, 1.0}
    assert water.sum() * grid.cell_area == pytest.approx(0.05715 * 0.1143, rel=1e-12)


def test_water_fraction_boundary_inside_cells():
    case = Case.from_text(with_section("[water]\nregion = 'x < 0.325 and y <= 0.125'\n"))  # 6.5 cells, 2.5 cells
    water = case.water_fraction(case.grid())
    assert water[6, 0] == 0.5 and water[5, 2] == 0.5 and water[6, 2] == 0.25
    assert water[:6, :2].min() == 1.0 and water[7:].max() == 0.0
    assert water.sum() * case.grid().cell_area == pytest.approx(0.325 * 0.125, rel=1e-12)


def test_water_fraction_of_a_disc_is_close_to_its_area():
    case = Case.from_text(with_section("[water]\nregion = '(x-0.5)**2 + (y-0.25)**2 < 0.15**2'\n"))
    water = case.water_fraction(case.grid())
    assert ((water >= 0) & (water <= 1)).all()
    assert water.sum() * case.grid().cell_area == pytest.approx(math.pi * 0.15**2, rel=2e-3)


def test_no_water_section_means_no_water():
    case = Case.from_text(MINIMAL)
    assert not case.water_fraction(case.grid()).any()


def test_movie_and_checkpoints_are_runnable_and_a_movie_needs_the_fields():
    text = 'name = "x"\n[domain]\nsize = [1.0, 1.0]\ncells = [8, 8]\n[time]\nend = 0.1\n[output]\n'
    Case.from_text(text + "movie = true\ncheckpoint_every = 0.1\n").check_runnable()
    with pytest.raises(CaseError) as error:
        Case.from_text(text + "movie = true\nfields = false\n").check_runnable()
    assert str(error.value) == "case error: output.movie = true: needs output.fields = true (the movie is drawn from the field snapshots)"


def test_collision_clearance_below_one_and_a_half_cells_is_refused():
    """A clearance in metres must stay out of the wall's locking range (about one cell)."""
    text = 'name = "x"\n[domain]\nsize = [1.0, 1.0]\ncells = [10, 10]\n[time]\nend = 0.1\n[collision]\n'
    Case.from_text(text + "clearance = 0.2\n").check_runnable()
    with pytest.raises(CaseError) as error:
        Case.from_text(text + "clearance = 0.1\n").check_runnable()
    assert str(error.value).startswith("case error: collision.clearance = 0.1: at least 1.5 cells (0.15 m")
