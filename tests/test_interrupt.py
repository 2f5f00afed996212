"""Stop signals: recorded, not raised, while the block runs; the old handlers come back."""

import os
import signal

from blockwave.interrupt import StopOnSignals


def test_first_signal_is_recorded_and_the_handlers_are_restored():
    before = {number: signal.getsignal(number) for number in (signal.SIGINT, signal.SIGTERM)}
    with StopOnSignals() as stop:
        assert stop.signal is None
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.signal == signal.SIGTERM and stop.name == "SIGTERM"
        assert signal.getsignal(signal.SIGTERM) is before[signal.SIGTERM]  # a second SIGTERM acts as before
    assert {number: signal.getsignal(number) for number in before} == before
