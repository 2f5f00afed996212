"""The recorder's schedules: output and checkpoint times, met one interval or one jump at a time."""

import math

from blockwave.output.recorder import next_scheduled


def test_a_schedule_steps_as_repeated_addition_while_the_run_meets_it():
    """Within a few intervals the next time is the sum of the intervals, bit for bit as a
    run meeting each output time in turn accumulates it."""
    scheduled = 0.0
    for _ in range(3):
        expected = scheduled + 0.01
        scheduled = next_scheduled(scheduled, 0.01, scheduled, 1.0)
        assert scheduled == expected


def test_a_tiny_interval_or_a_long_gap_jumps_to_the_next_multiple_at_once():
    assert next_scheduled(0.0, 0.25, 1e6 + 0.1, 1.0) == 1e6 + 0.25
    assert 0.5 + 1e-12 < next_scheduled(0.0, 1e-30, 0.5, 1.0) <= math.nextafter(0.5 + 1e-12, math.inf) + 1e-15
    jumped = next_scheduled(0.0, 1e-9, 0.5, 1.0)
    assert 0.5 + 1e-12 < jumped <= 0.5 + 1e-12 + 2e-9
