"""The install step's precompile runs: shipped cases with overrides the case schema accepts.

The runs themselves compile every kernel (a minute or more), so they are not run here; a case
renamed or a key changed would make ``make demo``'s install fail, and that is what this catches.
"""

import pytest

from blockwave.case import Case
from blockwave.precompile import RUNS


@pytest.mark.parametrize("name", sorted(RUNS))
def test_every_precompile_run_is_a_runnable_shipped_case(name):
    case = Case.load(name, RUNS[name])
    case.check_runnable()
    assert case.time.end <= 0.35  # the first steps only: the install step stays short


def test_the_demo_case_and_both_schemes_are_precompiled():
    schemes = {Case.load(name, overrides).solver.scheme for name, overrides in RUNS.items()}
    assert "landslide-discs" in RUNS and schemes == {"projection", "augmented-lagrangian"}
