"""The TOML writer: a resolved case loads back equal."""

from blockwave.case import Case
from case_texts import DESIGN_EXAMPLE


def test_resolved_case_round_trips_through_toml():
    text = DESIGN_EXAMPLE.replace(
        'left = "no-slip"', 'left = "inflow"\ninflow = { side = "left", u = "y*(0.3-y)", v = "0" }'
    )
    text = text.replace("spin = 0.0", "spin = 1.5\nrestitution = 0.8")
    case = Case.from_text(text, ["time.dt_initial=1e-4", "output.checkpoint_every=0.1"])
    again = Case.from_text(case.to_toml())
    assert again == case
    assert again.to_dict() == case.to_dict()
