"""Cached kernels loaded without Numba's context refresh (blockwave.kernel_cache).

Each check runs fresh interpreters on a module of kernels in a temporary folder, with its own
Numba cache: the first process compiles them into the cache, the next loads them through
:func:`load_kernels_lightly` and must get the same answers from cache hits, without Numba's
target context ever refreshing — the parallel runtime, the NRT (arrays made in a kernel),
exceptions raised in a kernel and hashing all work without it — and must still compile a new
kernel that calls a loaded one.
"""

import json
import os
import subprocess
import sys
import textwrap

import pytest

KERNELS = """
import numpy as np
from numba import njit, prange

@njit(cache=True)
def total(a):
    s = 0.0
    for x in a:
        s += x
    return s

@njit(cache=True, parallel=True)
def row_sums(a):
    out = np.empty(a.shape[0])
    for i in prange(a.shape[0]):
        out[i] = a[i].sum()
    return out

@njit(cache=True)
def checked_sqrt(x):
    if x < 0.0:
        raise ValueError("negative")
    return np.sqrt(x)

@njit(cache=True)
def distinct(words):
    return len(set(words.split(" ")))
"""

LOAD = """
import json, sys
import numpy as np
from numba.core import base
refreshes = []
refresh = base.BaseContext.refresh
def counted(self):
    refreshes.append(1)
    refresh(self)
base.BaseContext.refresh = counted
if sys.argv[1] == "light":
    from blockwave.kernel_cache import load_kernels_lightly
    load_kernels_lightly()
    load_kernels_lightly()
import kernels
a = np.arange(12.0).reshape(3, 4)
result = {
    "total": kernels.total(a.ravel()),
    "row_sums": kernels.row_sums(a).tolist(),
    "sqrt": kernels.checked_sqrt(9.0),
    "distinct": kernels.distinct("wave block wave"),
}
try:
    kernels.checked_sqrt(-1.0)
except ValueError as error:
    result["raised"] = str(error)
loaded = (kernels.total, kernels.row_sums, kernels.checked_sqrt, kernels.distinct)
result["cache_hits"] = [sum(kernel.stats.cache_hits.values()) for kernel in loaded]
result["refreshes_before_compiling"] = len(refreshes)
from numba import njit
@njit
def twice_total(a):
    return 2.0 * kernels.total(a)
result["compiled_after"] = twice_total(a.ravel())
print(json.dumps(result))
"""


def _run(folder, mode):
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(folder / "cache"),
        "PYTHONPATH": os.pathsep.join([str(folder), *sys.path]),
    }
    done = subprocess.run(
        [sys.executable, str(folder / "load.py"), mode], capture_output=True, text=True, env=env, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])


def test_cached_kernels_load_without_a_refresh_and_give_the_same_answers(tmp_path):
    (tmp_path / "kernels.py").write_text(textwrap.dedent(KERNELS))
    (tmp_path / "load.py").write_text(textwrap.dedent(LOAD))
    compiled = _run(tmp_path, "numba")  # an empty cache: compiles and saves
    numba_loaded = _run(tmp_path, "numba")
    light = _run(tmp_path, "light")

    assert compiled["cache_hits"] == [0, 0, 0, 0]
    assert numba_loaded["cache_hits"] == light["cache_hits"] == [1, 1, 1, 1]
    assert numba_loaded["refreshes_before_compiling"] > 0  # Numba's own loader refreshes
    assert light["refreshes_before_compiling"] == 0
    for key in ("total", "row_sums", "sqrt", "distinct", "raised", "compiled_after"):
        assert light[key] == compiled[key] == numba_loaded[key], key
    assert light["total"] == 66.0 and light["row_sums"] == [6.0, 22.0, 38.0] and light["distinct"] == 2
    assert light["raised"] == "negative" and light["compiled_after"] == 132.0


RUN_AND_REPORT = """
import json, sys
from blockwave import cli
code = cli.main(sys.argv[1:])
loaded = [name for name in ("numba.np.arraymath", "scipy.linalg") if name in sys.modules]
print(json.dumps({"code": code, "modules": loaded}))
"""


@pytest.mark.parametrize(
    "case, overrides",
    [("dam-break-obstacle", ["domain.cells=[16,12]", "time.end=2e-3"]), ("landslide-blocks", ["time.end=2e-3"])],
)
def test_a_projection_run_never_imports_scipy_linalg(tmp_path, case, overrides):
    """A projection run with the case's gauges (and, for the blocks, their contacts) loads its
    kernels without ``numba.np.arraymath`` and ``scipy.linalg`` (blockwave.kernel_cache): the
    second of two runs, the first having put any kernel not yet cached into the cache (a
    compilation loads both)."""
    settings = ["solver.scheme=projection", "output.frames=false", "output.fields=false", "output.movie=false"]
    arguments = ["run", case, "--quiet"] + [item for s in [*settings, *overrides] for item in ("--set", s)]
    for attempt in range(2):
        done = subprocess.run(
            [sys.executable, "-c", RUN_AND_REPORT, *arguments, "--out", str(tmp_path / f"run{attempt}")],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.splitlines()[-1])
    assert report == {"code": 0, "modules": []}
