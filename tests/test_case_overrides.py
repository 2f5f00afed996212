"""Overrides ``--set key.path=value``."""

import pytest

from blockwave.case import Case
from case_texts import DESIGN_EXAMPLE, MINIMAL, error_of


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
        ("=1", '--set = "=1": expected key.path=value'),
        ("time..end=1", "expected key.path=value"),
    ],
)
def test_bad_overrides_name_the_key(override, expected):
    assert expected in error_of(MINIMAL, [override])


def test_override_of_a_missing_array_entry():
    assert "fluid.2: no such entry: there are 2 (indices from 0)" in error_of(DESIGN_EXAMPLE, ["fluid.2.density=1"])
