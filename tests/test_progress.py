"""Progress reports in non-terminal mode (pytest's capsys: stderr is not a tty)."""

import re

from blockwave.output.progress import Progress

LINE = re.compile(
    r"^t = 0\.25 s / 1 s \(25 %\), dt = 1\.00e-03 s, step 250, [0-9.]+e[+-]\d+ cell-steps/s, ETA \d+:\d\d:\d\d$"
)


def test_periodic_plain_line(capsys):
    with Progress(1.0, cells=1000, interval=0.0) as progress:
        progress.update(0.25, 1e-3, 250)
    captured = capsys.readouterr()
    assert captured.out == ""
    assert LINE.match(captured.err.strip()), captured.err


def test_no_line_before_the_interval_and_none_at_close(capsys):
    with Progress(1.0, interval=3600.0) as progress:
        for step in range(1, 101):
            progress.update(step * 1e-3, 1e-3, step)
    assert capsys.readouterr().err == ""


def test_disabled_prints_nothing(capsys):
    with Progress(1.0, enabled=False, interval=0.0) as progress:
        progress.update(0.5, 1e-3, 10)
    assert capsys.readouterr().err == ""


def test_line_rates_and_eta_count_this_run_only():
    progress = Progress(1.0, cells=100, t_start=0.5, step_start=1000)
    line = progress.line(t=0.75, dt=1e-3, step=1250, elapsed=10.0)
    assert "t = 0.75 s / 1 s (75 %)" in line
    assert "2.50e+03 cell-steps/s" in line  # 100 cells * 250 steps / 10 s
    assert line.endswith("ETA 0:00:10")  # 0.25 s simulated per 10 s wall, 0.25 s to go
