"""The impact log (bodies/collision/log.py): rows wait for their drives, drain in detection
order, and survive a checkpoint exactly."""

from __future__ import annotations

import numpy as np

from blockwave.bodies.collision.log import COLLISION_COLUMNS, CollisionLog, CollisionRow


def row(t: float, a: int, b: int) -> CollisionRow:
    vector = np.array([t, -t])
    return CollisionRow(t, a, b, vector, vector + 1, vector + 2, vector + 3, vector + 4, t - 0.5)


def test_rows_drain_in_detection_order_once_their_drives_end():
    log = CollisionLog()
    log.add(row(1.0, 1, 2), [1, 2])
    log.add(row(2.0, 3, -3), [])  # nothing driven: final at once, after no forced step
    assert log[1].steps == 0 and log[1].finished
    assert log.drain() == []  # the first row still waits, and the second after it
    log.close_drive(1, 3)
    assert log.drain() == []
    log.close_drive(2, 5)
    assert [r.t for r in log.drain()] == [1.0, 2.0] and log[0].steps == 5
    assert log.drain() == []


def test_final_drain_returns_the_unfinished_rows_too():
    log = CollisionLog()
    log.add(row(1.0, 1, 2), [1])
    (last,) = log.drain(final=True)
    assert last.steps == -1 and not last.finished


def test_state_round_trip_keeps_rows_waiting_drives_and_the_drained_count():
    log = CollisionLog()
    log.add(row(1.0, 1, 2), [])
    log.add(row(2.0, 2, 3), [2, 3])
    log.add(row(3.0, 3, -1), [3])
    log.drain()
    log.close_drive(2, 4)
    restored = CollisionLog()
    restored.load_state_dict(log.state_dict())
    assert len(restored) == 3
    for mine, theirs in zip(log, restored, strict=True):
        assert mine.values() == theirs.values() and mine.pending == theirs.pending
    for copy in (log, restored):
        copy.close_drive(3, 6)
        assert [r.values() for r in copy.drain()] == [r.values() for r in log[1:]]
    assert len(row(1.0, 1, 2).values()) == len(COLLISION_COLUMNS)
