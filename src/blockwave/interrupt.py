"""Stop requests by signal: SIGINT (Ctrl-C) and SIGTERM end a run between two steps.

While a :class:`StopOnSignals` block is active (in the main thread; elsewhere Python
cannot take signals and it does nothing), the first SIGINT or SIGTERM only records its
number in :attr:`StopOnSignals.signal`: the time loop finishes the step it is in, writes
its checkpoint and ends with ``status: "interrupted"``; the command line then exits with
``128 + signal number`` (130 for SIGINT, 143 for SIGTERM, the shell's convention). A second
signal of the same kind meets the previous handler (Ctrl-C twice stops at once). The
previous handlers are restored when the block ends.
"""

from __future__ import annotations

import signal
import threading

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopOnSignals:
    """Context manager; ``signal`` is the number of the first stop signal received, or None."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> StopOnSignals:
        if threading.current_thread() is threading.main_thread():
            for number in STOP_SIGNALS:
                previous = signal.signal(number, self._handle)
                self._previous[number] = signal.SIG_DFL if previous is None else previous  # None: set outside Python
        return self

    def _handle(self, number: int, frame) -> None:
        self.signal = number
        signal.signal(number, self._previous[number])

    def __exit__(self, *exc_info: object) -> None:
        for number, previous in self._previous.items():
            signal.signal(number, previous)
        self._previous = {}

    @property
    def name(self) -> str:
        return signal.Signals(self.signal).name if self.signal is not None else ""
