"""Progress of a run over simulated time, on stderr.

In a terminal (stderr is a tty) a tqdm bar over simulated seconds shows t, dt,
the step number and tqdm's ETA (estimated from the rate in simulated seconds per
wall second). Otherwise (a log file, a batch job) one plain line is printed every
``interval`` wall seconds (10 s by default), for example::

    t = 0.1234 s / 1 s (12 %), dt = 3.20e-04 s, step 345, 1.20e+05 cell-steps/s, ETA 0:01:20

where cell-steps/s counts the steps since the start of this run (times ``cells``,
left out when ``cells`` is 0) and the ETA assumes the mean simulated-time rate so
far holds. Both leave out the wall time Numba spent compiling kernels
(:mod:`blockwave.compiling`: the first run after an install), and so does the bar's
rate. Closing prints nothing more: the simulation prints its final line.
"""

from __future__ import annotations

import sys
import time
from datetime import timedelta
from typing import TextIO

from tqdm import tqdm

from ..compiling import compile_seconds

BAR_FORMAT = "{l_bar}{bar}| {n:.4g}/{total:g} s [{elapsed}<{remaining}{postfix}]"


def _eta_text(seconds: float | None) -> str:
    return "?" if seconds is None else str(timedelta(seconds=round(seconds)))


class Progress:
    """Reports ``update(t, dt, step)`` calls; use as a context manager.

    ``t_start`` and ``step_start`` are where this run begins (non-zero on a
    restart), so rates and the ETA count only this run's work.
    """

    def __init__(
        self,
        t_end: float,
        enabled: bool = True,
        *,
        cells: int = 0,
        interval: float = 10.0,
        t_start: float = 0.0,
        step_start: int = 0,
        stream: TextIO | None = None,
    ):
        self.t_end = float(t_end)
        self.enabled = enabled
        self.cells = cells
        self.interval = interval
        self.t_start = float(t_start)
        self.step_start = step_start
        self.stream = sys.stderr if stream is None else stream
        self.wall_start = time.monotonic()
        self.last_print = self.wall_start
        self.compiled_at_start = self.compiled = compile_seconds()
        self.bar = self._open_bar() if enabled and self.stream.isatty() else None

    def _open_bar(self) -> tqdm:
        return tqdm(
            total=self.t_end, initial=self.t_start, file=self.stream, unit="s", bar_format=BAR_FORMAT, mininterval=0.5
        )

    def update(self, t: float, dt: float, step: int) -> None:
        """Report that step ``step`` (of size ``dt``) reached simulated time ``t``."""
        if not self.enabled:
            return
        compiled, self.compiled = self.compiled, compile_seconds()
        if self.bar is not None:
            self.bar.last_print_t += self.compiled - compiled  # the rate's next sample: no compiling
            self.bar.set_postfix_str(f"dt={dt:.2e} s, step {step}", refresh=False)
            self.bar.update(min(t, self.t_end) - self.bar.n)
            return
        now = time.monotonic()
        if now - self.last_print >= self.interval:
            self.last_print = now
            computing = now - self.wall_start - (self.compiled - self.compiled_at_start)
            print(self.line(t, dt, step, computing), file=self.stream, flush=True)

    def line(self, t: float, dt: float, step: int, elapsed: float) -> str:
        """The plain progress line after ``elapsed`` wall seconds of this run (compiling left out)."""
        percent = 100.0 * t / self.t_end if self.t_end > 0.0 else 100.0
        parts = [f"t = {t:.4g} s / {self.t_end:g} s ({percent:.0f} %)", f"dt = {dt:.2e} s", f"step {step}"]
        if self.cells and elapsed > 0.0:
            parts.append(f"{self.cells * (step - self.step_start) / elapsed:.2e} cell-steps/s")
        advanced = t - self.t_start
        eta = max(0.0, self.t_end - t) * elapsed / advanced if advanced > 0.0 else None
        parts.append(f"ETA {_eta_text(eta)}")
        return ", ".join(parts)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
