"""Case texts and helpers shared by the tests of the case package (tests/test_case_*.py)."""

import pytest

from blockwave.case import Case, CaseError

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


def with_section(text):
    return MINIMAL + text
