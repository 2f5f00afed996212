"""The note a run prints when Numba compiles, and the compile time the progress line leaves out.

Each test runs in a child process: the note is printed once per process, so a process of its
own is the one whose first compilation the test sees. The compiled functions are fresh
``njit`` lambdas (not cached), so they compile whatever the state of Numba's cache.
"""

import subprocess
import sys

from blockwave.compiling import NOTE

COMPILES_INSIDE = """
import sys
from numba import njit
from blockwave.compiling import announce_compiling, compile_seconds
with announce_compiling(sys.stderr if sys.argv[1] == "loud" else None):
    njit(lambda x: x + 1)(1)
    njit(lambda x: x + 2)(1)
with announce_compiling(sys.stderr):
    njit(lambda x: x + 3)(1)
print(compile_seconds() > 0.0)
"""

CLI_RUN_THAT_COMPILES = """
import sys
from numba import njit
from blockwave import cli

class CompilingRun:  # stands for a run whose kernels are not in Numba's cache yet
    def run(self, figures=None):
        njit(lambda x: x + 1)(1)
        return {"status": "ok"}

cli._simulation = lambda case, out_dir, quiet: CompilingRun()
sys.exit(cli.main(sys.argv[1:]))
"""


def _child(script: str, *arguments: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", script, *arguments], capture_output=True, text=True, timeout=120)


def test_the_first_compilation_prints_the_note_once_and_its_time_is_counted():
    done = _child(COMPILES_INSIDE, "loud")
    assert done.returncode == 0, done.stderr
    assert done.stderr == NOTE + "\n"  # three compilations, two contexts: one note
    assert done.stdout == "True\n"


def test_no_note_where_none_was_asked_for_and_none_after_the_first_context():
    done = _child(COMPILES_INSIDE, "quiet")
    assert done.returncode == 0, done.stderr
    assert done.stderr == NOTE + "\n"  # from the second context's compilation only
    assert "compiling kernels, first run only" in NOTE


def test_blockwave_run_says_it_compiles_unless_quiet(tmp_path):
    loud = _child(CLI_RUN_THAT_COMPILES, "run", "dam-break", "--out", str(tmp_path / "loud"))
    assert loud.returncode == 0, loud.stderr
    assert loud.stderr == NOTE + "\n"
    quiet = _child(CLI_RUN_THAT_COMPILES, "run", "dam-break", "--out", str(tmp_path / "quiet"), "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == ""
