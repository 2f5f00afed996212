"""A cached kernel is stamped by every module of its package it is compiled from (blockwave.kernel_stamps).

The end-to-end check builds a package of two modules in a temporary folder, ``a`` whose kernel
calls ``b``'s, runs it in a fresh interpreter (compiling both into the in-tree cache), edits ``b``
alone and runs it again: with the package's stamps the second process recompiles ``a``'s kernel
and answers with the new ``b``; with Numba's own stamps (the control) it loads the stale entry of
``a`` and answers with the old one, which is the failure the stamps exist to prevent.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from blockwave.kernel_stamps import PACKAGE, imported_closure, sources_digest

INIT = """
import os
from pathlib import Path
if os.environ.get("STAMPS") == "package":
    from blockwave.kernel_stamps import stamp_kernels_by_their_sources
    stamp_kernels_by_their_sources(Path(__file__).resolve().parent)
"""
CALLER = """
from numba import njit
from .b import offset

@njit(cache=True)
def shifted(x):
    return x + offset()
"""
CALLEE = """
from numba import njit

@njit(cache=True)
def offset():
    return {value}
"""
RUN = "from pkg.a import shifted; print(shifted(1.0))"


def _package(folder: Path, value: float) -> Path:
    package = folder / "pkg"
    package.mkdir(exist_ok=True)
    (package / "__init__.py").write_text(INIT)
    (package / "a.py").write_text(CALLER)
    (package / "b.py").write_text(CALLEE.format(value=value))
    (package / "c.py").write_text("UNRELATED = 1\n")
    return package


def _shifted(folder: Path, stamps: str) -> float:
    environment = {"PYTHONPATH": f"{folder}:{PACKAGE.parent}", "STAMPS": stamps, "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-c", RUN], env=environment, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return float(done.stdout)


@pytest.mark.parametrize("stamps, after_the_edit", [("package", 3.0), ("numba", 2.0)])
def test_an_edit_of_a_called_module_recompiles_the_caller(tmp_path, stamps, after_the_edit):
    _package(tmp_path, 1.0)
    assert _shifted(tmp_path, stamps) == 2.0
    _package(tmp_path, 2.0)  # b edited, a unchanged
    assert _shifted(tmp_path, stamps) == after_the_edit


def test_the_stamp_follows_the_imported_modules_and_nothing_else(tmp_path):
    package = _package(tmp_path, 1.0)
    caller = (package / "a.py").resolve()
    before = sources_digest(caller, package.resolve())
    assert imported_closure(str(caller), str(package.resolve())) == {str(caller), str((package / "b.py").resolve())}
    (package / "c.py").write_text("UNRELATED = 2\n")
    sources_digest.cache_clear()
    assert sources_digest(caller, package.resolve()) == before


def test_the_multigrid_solver_is_stamped_by_its_sweeps_and_constants():
    """The package's own closure: the solver's kernels inline the sweeps and read the constants."""
    closure = imported_closure(str(PACKAGE / "flow" / "multigrid.py"), str(PACKAGE))
    names = {Path(path).relative_to(PACKAGE).as_posix() for path in closure}
    assert {"flow/multigrid_sweeps.py", "flow/multigrid_levels.py", "constants.py", "reductions.py"} <= names
    assert "simulation.py" not in names and "flow/projection.py" not in names


def test_the_package_kernels_are_stamped_so():
    from blockwave.flow import multigrid

    locator = multigrid._pcg._cache._impl.locator
    assert type(locator).__name__.startswith("Stamped")
    assert locator.get_source_stamp() == sources_digest(PACKAGE / "flow" / "multigrid.py")


# argv[1] "blockwave-first": import the package, then Numba; "numba-first": the other way round
ORDER = """
import sys
first, second = ("blockwave", "numba") if sys.argv[1] == "blockwave-first" else ("numba", "blockwave")
__import__(first)
numba_with_the_package = "numba" in sys.modules
__import__(second)
from numba.core import caching
names = [locator.__name__ for locator in caching.CacheImpl._locator_classes]
print(numba_with_the_package, names.count("StampedInTreeCacheLocator"), names.index("StampedInTreeCacheLocator"))
"""


@pytest.mark.parametrize("order", ["blockwave-first", "numba-first"])
def test_the_stamps_are_registered_without_importing_numba_early(order):
    """Importing the package does not import Numba (0.2 s that the light commands never need); the
    package's locators join Numba's cache, once and in front, whichever is imported first."""
    environment = {"PYTHONPATH": str(PACKAGE.parent), "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-c", ORDER, order], env=environment, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [str(order == "numba-first"), "1", "1"]
