"""The command line, in process: bad input gives one line on stderr, exit 2, no files."""

import signal

import pytest

from blockwave import cli
from blockwave.case import shipped_cases

GOOD = """
name = "cli-test"
[domain]
size = [1.0, 0.5]
cells = [8, 4]
[water]
region = "x < 0.5 and y < 0.25"
[time]
end = 0.01
[output]
gauges = [0.25]
"""


def run_cli(capsys, *arguments):
    code = cli.main(list(arguments))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def case_file(tmp_path):
    def write(text):
        path = tmp_path / "case.toml"
        path.write_text(text)
        return str(path)

    return write


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if a bad case ever reaches the simulation."""

    def refuse(*arguments, **keywords):
        raise AssertionError("a bad case reached the simulation")

    monkeypatch.setattr(cli, "_simulation", refuse)


BAD_CASES = [
    ("wrong type", GOOD.replace("end = 0.01", 'end = "soon"'), [], 'case error: time.end = "soon": must be a number'),
    ("unknown key", GOOD + "colour = 'blue'\n", [], 'case error: output.colour = "blue": unknown key'),
    (
        "negative size",
        GOOD.replace("[1.0, 0.5]", "[-1.0, 0.5]"),
        [],
        "case error: domain.size = [-1.0, 0.5]: each must be > 0",
    ),
    (
        "unparsable expression",
        GOOD.replace("y < 0.25", "y <"),
        [],
        'case error: water.region = "x < 0.5 and y <": does not parse',
    ),
    ("unsafe expression", GOOD.replace("y < 0.25", "__import__('os')"), [], "case error: water.region = "),
    (
        "gauge outside",
        GOOD.replace("[0.25]", "[1.5]"),
        [],
        "case error: output.gauges = [1.5]: each must be within the domain",
    ),
    (
        "non-convex polygon",
        GOOD + "[[obstacle]]\nshape = 'polygon'\nvertices = [[0, 0], [1, 0], [0.5, 0.1], [0.5, 0.5]]\n",
        [],
        "case error: obstacle.0.vertices = [[0, 0], [1, 0], [0.5, 0.1], [0.5, 0.5]]: must be a convex polygon",
    ),
    ("bad --set syntax", GOOD, ["--set", "time.end"], 'case error: --set = "time.end": expected key.path=value'),
    ("unknown --set key", GOOD, ["--set", "time.finish=1"], "case error: time.finish = 1: unknown key"),
    (
        "bad --set value",
        GOOD,
        ["--set", "domain.cells=[64,-1]"],
        "case error: domain.cells = [64, -1]: each must be ≥ 4",
    ),
    ("toml syntax", GOOD + "end = = 1\n", [], "case error: case.toml: line 12, column 7: invalid TOML"),
    (
        "unknown scheme",
        GOOD,
        ["--set", "solver.scheme=lbm"],
        "case error: solver.scheme = \"lbm\": must be one of 'augmented-lagrangian' or 'projection'",
    ),
    (
        "movie without fields",
        GOOD,
        ["--set", "output.movie=true", "--set", "output.fields=false"],
        "case error: output.movie = true: needs output.fields = true",
    ),
    (
        "inflow beyond the incompressible range",
        GOOD,
        ["--set", "boundary.left=inflow", "--set", 'boundary.inflow={side="left", u="1.6e16"}'],
        'case error: boundary.inflow.u = "1.6e16": reaches 1.6e+16 m/s',
    ),
]


@pytest.mark.parametrize("label, text, extra, expected", BAD_CASES, ids=[case[0] for case in BAD_CASES])
def test_bad_case_is_one_line_exit_2_and_writes_nothing(
    capsys, case_file, tmp_path, no_simulation, label, text, extra, expected
):
    out = tmp_path / "out"
    code, stdout, stderr = run_cli(capsys, "run", case_file(text), "--out", str(out), *extra)
    assert code == cli.EXIT_BAD_INPUT
    assert stderr.startswith(expected)
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_unknown_shipped_case(capsys, tmp_path, no_simulation, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, stderr = run_cli(capsys, "run", "no-such-case")
    assert code == cli.EXIT_BAD_INPUT
    assert stderr.startswith('case error: case = "no-such-case": no such file, nor a shipped case (')
    assert len(stderr) <= 201
    assert "dam-break" in stderr and stderr.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_bad_override_on_a_shipped_case_writes_no_default_folder(capsys, tmp_path, no_simulation, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, stderr = run_cli(capsys, "run", "dam-break", "--set", "domain.cells=[2,2]")
    assert code == cli.EXIT_BAD_INPUT and stderr.startswith("case error: domain.cells = [2, 2]")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("arguments", [[], ["bogus"], ["run"], ["plot"], ["run", "dam-break", "--frobnicate"]])
def test_usage_errors_exit_2_in_one_line(capsys, arguments, no_simulation):
    with pytest.raises(SystemExit) as caught:
        cli.main(arguments)
    stderr = capsys.readouterr().err
    assert caught.value.code == cli.EXIT_BAD_INPUT
    assert stderr.startswith("blockwave") and stderr.count("\n") == 1


def test_good_case_reaches_the_simulation_with_its_out_dir(capsys, case_file, tmp_path, monkeypatch):
    calls = {}

    class FakeSimulation:
        stopped_by = signal.SIGINT

        def run(self, figures=None):
            return {"status": calls["status"]}

    def fake(case, out_dir, quiet):
        calls.update(case=case, out_dir=out_dir, quiet=quiet)
        return FakeSimulation()

    monkeypatch.setattr(cli, "_simulation", fake)
    path = case_file(GOOD)
    for status, expected_code in [("ok", 0), ("diverged", 1), ("interrupted", 130)]:
        calls["status"] = status
        code, _, _ = run_cli(capsys, "run", path, "--out", str(tmp_path / "o"), "--set", "time.end=0.5", "--quiet")
        assert code == expected_code
    assert calls["case"].time.end == 0.5 and calls["quiet"] is True and str(calls["out_dir"]) == str(tmp_path / "o")
    monkeypatch.chdir(tmp_path)
    run_cli(capsys, "run", path)
    assert str(calls["out_dir"]) == "out/cli-test" and calls["quiet"] is False


def test_cases_lists_every_shipped_case(capsys):
    code, stdout, _ = run_cli(capsys, "cases")
    assert code == 0
    lines = stdout.splitlines()
    assert len(lines) == len(shipped_cases())
    for name, description in shipped_cases().items():
        assert any(line.startswith(name + " ") and line.endswith(description) for line in lines)


def test_python_dash_m_runs_the_command_line():
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "blockwave", "cases"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and "dam-break" in result.stdout


def _out_refusal(capsys, case_file, out, *extra):
    code, _, stderr = run_cli(capsys, "run", case_file(GOOD), *(["--out", str(out)] if out else []), *extra)
    assert code == cli.EXIT_BAD_INPUT and stderr.count("\n") == 1 and "Traceback" not in stderr
    return stderr.strip()


def test_an_out_folder_that_is_a_file_is_one_run_error(capsys, case_file, tmp_path, no_simulation):
    (tmp_path / "taken").write_text("x")
    assert _out_refusal(capsys, case_file, tmp_path / "taken") == (
        f"run error: {tmp_path / 'taken'}: exists and is not a folder; --out names a folder for the outputs"
    )
    assert _out_refusal(capsys, case_file, tmp_path / "taken" / "run") == (
        f"run error: {tmp_path / 'taken' / 'run'}: a part of the path is a file, not a folder;"
        " --out names a folder for the outputs"
    )


def test_an_out_folder_that_cannot_be_created_is_one_run_error(capsys, case_file, no_simulation):
    line = _out_refusal(capsys, case_file, "/proc/blockwave-out")
    assert line.startswith("run error: /proc/blockwave-out: cannot be created")


def test_a_name_too_long_for_the_file_system_is_one_run_error(capsys, case_file, tmp_path, no_simulation, monkeypatch):
    line = _out_refusal(capsys, case_file, tmp_path / ("o" * 300))
    assert line.startswith("run error: ") and line.endswith(
        "a name in the path has 300 bytes, the file system allows 255; shorten --out or the case name"
    )
    monkeypatch.chdir(tmp_path)
    line = _out_refusal(capsys, case_file, None, "--set", f"name={'n' * 300}")
    assert (
        line.startswith("run error: out/nnnn") and " … " in line and "has 300 bytes, the file system allows 255" in line
    )
    assert len(line) <= 200


def test_a_failure_while_setting_up_the_run_is_one_line_exit_1(capsys, case_file, tmp_path, monkeypatch):
    def failing(case, out_dir, quiet):
        raise MemoryError("Unable to allocate 7.3 EiB")

    monkeypatch.setattr(cli, "_simulation", failing)
    code, _, stderr = run_cli(capsys, "run", case_file(GOOD), "--out", str(tmp_path / "o"))
    assert code == cli.EXIT_RUN_FAILED
    assert stderr == "blockwave: run failed: MemoryError: Unable to allocate 7.3 EiB\n"


def test_a_warning_is_one_line(capsys):
    import warnings

    cli.main(["cases"])
    warnings.warn("polygon bodies meet walls\nby their outline", UserWarning, stacklevel=1)
    assert capsys.readouterr().err == "blockwave: warning: UserWarning: polygon bodies meet walls by their outline\n"


RECORD_IMPORTS = """
import json, sys
from blockwave import cli, simulation

HEAVY = ("matplotlib", "h5py", "dask", "distributed", "xarray", "pyevtk", "pypardiso", "scipy.sparse", "scipy.ndimage")
seen = {}
advance = simulation.Simulation.advance

def advance_recording(self, dt):  # what is loaded when the first step starts
    seen.setdefault("first step", [name for name in HEAVY if name in sys.modules])
    return advance(self, dt)

simulation.Simulation.advance = advance_recording
code = cli.main(sys.argv[1:])
print(json.dumps({"code": code, **seen, "exit": [name for name in HEAVY if name in sys.modules]}))
"""


def test_a_run_without_outputs_loads_no_library_of_outputs_before_its_first_step(tmp_path):
    """A projection run with no frames, fields or gauges: no study engine (Dask, xarray) and no
    sparse solver (scipy.sparse, pypardiso) ever; of the libraries of outputs (matplotlib, h5py,
    pyevtk, scipy.ndimage for the gauges) only h5py, for the checkpoint its end writes."""
    import json
    import subprocess
    import sys

    settings = ["solver.scheme=projection", "domain.cells=[16,8]", "time.end=0.002", "output.gauges=[]"]
    settings += ["output.frames=false", "output.fields=false"]
    arguments = ["run", "dam-break", "--out", str(tmp_path / "out"), "--quiet"]
    arguments += [item for setting in settings for item in ("--set", setting)]
    done = subprocess.run(
        [sys.executable, "-c", RECORD_IMPORTS, *arguments], capture_output=True, text=True, timeout=300
    )
    record = json.loads(done.stdout)
    assert record["code"] == cli.EXIT_OK, done.stderr
    assert record["first step"] == []
    assert record["exit"] == ["h5py"]
