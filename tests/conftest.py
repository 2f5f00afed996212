"""Test-suite settings.

Hypothesis draws its examples from a seed fixed per test (``derandomize``): the property
tests run the same examples here and on CI's fresh machine, so CI cannot turn red on an
example nobody has seen. ``HYPOTHESIS_PROFILE=explore`` draws new random examples (and
more of them) to look for failures.
"""

import os

from hypothesis import settings

settings.register_profile("fixed", derandomize=True, database=None)
settings.register_profile("explore", max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))
