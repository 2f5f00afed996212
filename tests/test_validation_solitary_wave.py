"""A solitary wave in a flume with an absorbing end (blockwave validate solitary-wave), quick form."""

import json

import pytest

from blockwave.cli import main


@pytest.mark.slow
def test_solitary_wave_at_ten_cells_per_depth(tmp_path):
    """a/h = 0.1 at 10 cells per depth (the coarsest of the validation's resolutions; 20 cells
    per depth meet the issue's 1 % and 3 %): celerity within 2 % of √(g(h + a)) (measured
    0.986), amplitude loss after 20 h below 5 % (measured 3.2 %), reflection from the 12 h
    absorbing zone below the issue's 5 % (measured 1.9 %), and the water balance with the zone's
    removal counted closing to 1e-10 (measured 1.8e-13)."""
    args = ["validate", "solitary-wave", "--cells-per-depth", "10", "--out", str(tmp_path)]
    assert main(args) == 0
    (row,) = json.loads((tmp_path / "solitary-wave.json").read_text())
    assert abs(row["celerity_ratio"] - 1.0) <= 0.02
    assert row["amplitude_loss"] <= 0.05
    assert row["reflection"] <= 0.05
    assert abs(row["water_volume_error"]) <= 1e-10
    assert row["water_added_by_absorbing_zones"] < 0.0
