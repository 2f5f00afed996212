"""Test-suite settings.

Hypothesis draws its examples from a seed fixed per test (``derandomize``): the property
tests run the same examples here and on CI's fresh machine, so CI cannot turn red on an
example nobody has seen. ``HYPOTHESIS_PROFILE=explore`` draws new random examples (and
more of them) to look for failures.

Test files run in order of how many slow tests they hold, most first (ties in name order):
``make test`` hands whole files to its workers (pytest-xdist ``--dist loadfile``) in that
order, so the long files start first and the short ones fill the gaps at the end, instead of
the workers waiting on the one long file that happens to come last by name.

The ``threads`` fixture runs a test on one thread and on all of Numba's, for the kernels whose
answers must not depend on the thread count (blockwave.threads).
"""

import os
from collections import Counter

import numba
import pytest
from hypothesis import settings

from blockwave.kernel_cache import load_kernels_lightly
from blockwave.threads import available_threads

load_kernels_lightly()  # the kernels load as in a run (blockwave.kernel_cache)

settings.register_profile("fixed", derandomize=True, database=None)
settings.register_profile("explore", max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))


def pytest_collection_modifyitems(items):
    slow_tests = Counter(item.path for item in items if item.get_closest_marker("slow"))
    items.sort(key=lambda item: (-slow_tests[item.path], str(item.path)))


@pytest.fixture(params=sorted({1, available_threads()}))
def threads(request):
    before = numba.get_num_threads()
    numba.set_num_threads(request.param)
    yield request.param
    numba.set_num_threads(before)
