"""Numba compiling kernels while a run goes on: one note when it begins, and the wall time it takes.

Every kernel is ``@njit(cache=True)``: a process loads it from Numba's on-disk cache at its first
call, in milliseconds, and compiles it only where the cache holds no entry for it — the first run
after an install, an empty or new ``NUMBA_CACHE_DIR``, a kernel whose sources changed (its module or
one its module imports, :mod:`blockwave.kernel_stamps`) —, tens of
seconds for the kernels of a run. Numba announces each compilation (a cache miss) as a
``numba:compile`` event (``numba.core.event``). One listener per process hears them: it prints
:data:`NOTE` once, at the first, inside :func:`announce_compiling` (``blockwave run``), and sums
the wall time of the outermost compilations (a kernel compiles the kernels it calls inside its
own event), which :mod:`blockwave.output.progress` leaves out of a run's rate and ETA: the time
spent compiling says nothing about how long the rest of the run takes.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from typing import TextIO

from numba.core import event

NOTE = "blockwave: compiling kernels, first run only (later runs load them from Numba's cache)"


class _CompileWatch(event.Listener):
    """The process's compilations: their count, their wall time and the note at the first."""

    def __init__(self):
        self.seconds = 0.0  # wall time of the finished outermost compilations
        self.count = 0  # outermost compilations finished
        self.stream: TextIO | None = None  # where the note goes (None: no note)
        self.noted = False
        self._depth = 0
        self._started = 0.0
        self._registered = False

    def register(self) -> None:
        if not self._registered:
            event.register("numba:compile", self)
            self._registered = True

    def on_start(self, _event) -> None:
        if self._depth == 0:
            self._started = time.perf_counter()
            if self.stream is not None and not self.noted:
                self.noted = True
                print(NOTE, file=self.stream, flush=True)
        self._depth += 1

    def on_end(self, _event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._started
            self.count += 1


_WATCH = _CompileWatch()


@contextlib.contextmanager
def announce_compiling(stream: TextIO | None) -> Iterator[None]:
    """Within this context, the process's first compilation prints :data:`NOTE` on ``stream``
    (None: nothing), once per process however many runs it makes."""
    _WATCH.register()
    _WATCH.stream = stream
    try:
        yield
    finally:
        _WATCH.stream = None


def compile_seconds() -> float:
    """Wall seconds this process has spent compiling kernels since its first call of this function
    (or of :func:`announce_compiling`); a compilation under way counts once it ends."""
    _WATCH.register()
    return _WATCH.seconds
