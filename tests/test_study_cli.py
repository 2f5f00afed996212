"""blockwave sweep's refusals: one line, exit 2, before any cluster starts."""

import pytest

from blockwave import cli
from blockwave.study import engine
from study_texts import write_study


@pytest.mark.parametrize(
    "study, expected",
    [
        ('base = "tiny.toml"\n[[vary]]\nkey = "body.0.density"\nvalues = [0.0]\n', "point p0 (body.0.density = 0.0)"),
        ('base = "tiny.toml"\n[[vary]]\nkey = "body.3.density"\nvalues = [1.0]\n', "body.3: no such entry"),
        ('base = "tiny.toml"\n[[vary]]\nkey = "body.0.density"\n', "give either values"),
    ],
)
def test_a_bad_study_is_one_line_and_runs_nothing(tmp_path, capsys, study, expected):
    path = write_study(tmp_path, study)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("study error: ") and expected in line
    assert not (tmp_path / "out").exists()


def test_jobs_and_scheduler_exclude_each_other(capsys):
    with pytest.raises(SystemExit) as stopped:
        cli.main(["sweep", "x.toml", "--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"])
    assert stopped.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_an_unreachable_scheduler_is_one_line(tmp_path, capsys, monkeypatch):
    """The client tries for its whole connect timeout, here shortened to one second."""
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", "1s")
    path = write_study(tmp_path, 'base = "tiny.toml"\n[[vary]]\nkey = "body.0.density"\nvalues = [900.0]\n')
    # nothing listens on port 1
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:1"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()[-1:]
    assert line.startswith("sweep error: --scheduler tcp://127.0.0.1:1: cannot connect")
