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


def test_the_plain_line_leaves_the_time_spent_compiling_out_of_its_rate_and_eta(capsys, monkeypatch):
    """A first run compiles its kernels: 60 s of compiling in a step must not enter the ETA."""
    import blockwave.output.progress as progress_module

    compiled = [0.0]
    monkeypatch.setattr(progress_module, "compile_seconds", lambda: compiled[0])
    clock = [100.0]
    monkeypatch.setattr(progress_module.time, "monotonic", lambda: clock[0])
    with Progress(1.0, cells=100, interval=0.0) as progress:
        compiled[0], clock[0] = 60.0, 170.0  # 70 s of wall time, 60 of them compiling
        progress.update(0.25, 1e-3, 250)
    line = capsys.readouterr().err.strip()
    assert "2.50e+03 cell-steps/s" in line  # 100 cells * 250 steps / the 10 s not compiling
    assert line.endswith("ETA 0:00:30")  # 0.25 s simulated in 10 s of computing, 0.75 s to go
