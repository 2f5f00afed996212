"""Floating discs and boxes (blockwave.validation.floating): Archimedes' draft, the pass bounds."""

from __future__ import annotations

import json
import math

import pytest

from blockwave.validation import floating


@pytest.mark.parametrize("shape", ["disc", "box"])
def test_the_draft_solves_archimedes(shape):
    """The submerged area at the draft carries the body less the air it displaces, to 1e-12; the
    segment is half the disc at d = r and all of it at d = 2r."""
    r = floating.RADIUS
    assert floating.segment_area(r) == pytest.approx(0.5 * math.pi * r**2, rel=1e-14)
    assert floating.segment_area(2.0 * r) == pytest.approx(math.pi * r**2, rel=1e-14)
    ratio = 0.3
    draft = floating.archimedes_draft(ratio, shape)
    area = floating.segment_area(draft) if shape == "disc" else 2.0 * floating.BOX_ASPECT * floating.RADIUS * draft
    body = math.pi * floating.RADIUS**2 if shape == "disc" else 4.0 * floating.BOX_ASPECT * floating.RADIUS**2
    buoyant = (ratio * floating.RHO_WATER - floating.RHO_AIR) / (floating.RHO_WATER - floating.RHO_AIR)
    assert area == pytest.approx(buoyant * body, rel=1e-12)


def row(**changes):
    base = {"cells_per_diameter": 10, "error_over_diameter": 0.015, "body_speed_after_periods": 5e-4}
    return {**base, "water_volume_error": 1e-12, **changes}


def test_the_bounds_a_floating_body_is_held_to():
    """2 % of D at 10 cells per diameter, 1 % at 20; 1 mm/s after 20 T (unknown on a shorter run);
    the volume to 1e-10."""
    assert floating.passes(row())
    assert not floating.passes(row(cells_per_diameter=20))
    assert not floating.passes(row(error_over_diameter=-0.021))
    assert not floating.passes(row(body_speed_after_periods=1.1e-3))
    assert floating.passes(row(body_speed_after_periods=math.nan))
    assert not floating.passes(row(water_volume_error=2e-10))


def test_a_box_at_its_draft_passes(tmp_path):
    """A box of 0.5 at its draft, 0.1 s at 10 cells per diameter (about 3 s): exit status 0, its
    draft Archimedes' to 1e-6 of D (the surface on a grid line: measured 1e-10 over 4 s)."""
    argv = ["--shape", "box", "--ratios", "0.5", "--scheme", "projection", "--end", "0.1", "--out", str(tmp_path)]
    assert floating.main(argv) == 0
    (result,) = json.loads((tmp_path / "floating-equilibrium.json").read_text())
    assert abs(result["error_over_diameter"]) < 1e-6
