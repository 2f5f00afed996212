"""Numba's cache of a kernel kept fresh with every source of the package the kernel is compiled from.

Numba stamps a cached kernel with the SHA-256 of the one file that defines it and loads the entry
while that file is unchanged (``numba.core.caching``). A kernel's object code also holds every
kernel it calls, compiled into it from the modules its module imports, and every global constant
it reads, frozen at its value: after an edit of ``flow/multigrid_sweeps.py`` alone, the cached
``flow/multigrid.py`` solver would go on running the old sweeps, and after an edit of
``constants.py`` every kernel would keep the old constants. A new version of the package
installed over an old one, or a checkout moved to another commit, would run stale code without a
word.

:func:`stamp_kernels_by_their_sources` makes the package's kernels (those of the files under its
folder) cached with a locator whose stamp is the SHA-256 of the kernel's file and of every module
of the package that file imports, transitively (:func:`sources_digest`): an edit of any of them
recompiles the kernel at its next call, and an edit elsewhere leaves it loaded. Numba's own three
locators of a source file keep their places (a ``NUMBA_CACHE_DIR``, the ``__pycache__`` beside the
module, the user's cache where that is not writable); only the stamp differs. A module's imports
are read from its text, once a process per file: the statements at the start of a line (``from .x
import y``, ``from ..x import y``, ``from blockwave.x import y``, ``import blockwave.x``, each
imported name that is a module of its own too). A kernel sees only its module's globals, and the
package's modules import at their top, unindented; an indented import (in a function, under
``if TYPE_CHECKING``) gives a kernel nothing.

Numba picks a kernel's locator, and its stamp, when the kernel is decorated, so the locators must
be in place before any module of kernels is imported, and registering them needs Numba, whose
import takes 0.2 s that ``blockwave cases`` or ``blockwave --help`` never need. So the package, as
it is imported (``blockwave/__init__.py``), calls :func:`stamp_kernels_once_numba_loads`: where
Numba's cache module is loaded already it registers them at once, else right after that module's
own code has run, inside the import of Numba that the first module of kernels makes.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.abc
import importlib.util
import os
import re
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
CACHING = "numba.core.caching"  # the module whose locators the stamps join
_COMMENT = re.compile(r"#[^\n]*")


def stamp_kernels_once_numba_loads() -> None:
    """:func:`stamp_kernels_by_their_sources` now if ``numba.core.caching`` is loaded, else as soon
    as it is (module docstring)."""
    if CACHING in sys.modules:
        stamp_kernels_by_their_sources()
    elif not any(isinstance(finder, _AfterImport) for finder in sys.meta_path):
        sys.meta_path.insert(0, _AfterImport(CACHING, stamp_kernels_by_their_sources))


class _AfterImport(importlib.abc.MetaPathFinder):
    """Finds module ``name`` as the other finders do, once, with a loader that calls ``then()``
    when the module's code has run."""

    def __init__(self, name: str, then):
        self.name, self.then = name, then

    def find_spec(self, fullname, path, target=None):
        if fullname != self.name:
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is not None and spec.loader is not None:
            spec.loader = _ThenLoader(spec.loader, self.then)
        return spec


class _ThenLoader(importlib.abc.Loader):
    """``loader``, calling ``then()`` after the module's code has run."""

    def __init__(self, loader, then):
        self.loader, self.then = loader, then

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module):
        self.loader.exec_module(module)
        self.then()

    def __getattr__(self, name):  # get_source, get_filename, ...: the module's own loader answers
        return getattr(self.loader, name)


def stamp_kernels_by_their_sources(root: Path = PACKAGE) -> None:
    """From now on, the kernels decorated in files under ``root`` are cached with the stamp of
    :func:`sources_digest` (module docstring); a second call for the same root changes nothing.
    Where this Numba lacks the cache's locators (a version that reorganised its cache), its own
    stamps stay."""
    from numba.core import caching

    root = Path(root).resolve()
    # Numba's names, which its older versions spell with a leading underscore
    impl, *bases = (
        getattr(caching, name, None) or getattr(caching, "_" + name, None)
        for name in ("CacheImpl", "UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    )
    if impl is None or None in bases or not hasattr(impl, "_locator_classes"):
        return  # a Numba whose cache is laid out otherwise keeps its own stamps
    if any(getattr(locator, "root", None) == root for locator in impl._locator_classes):
        return
    impl._locator_classes = [_stamped(base, root) for base in bases] + list(impl._locator_classes)


def _stamped(base: type, root: Path) -> type:
    """``base``, one of Numba's locators of a source file, for the files under ``root`` alone and
    with the stamp of :func:`sources_digest`."""
    prefix = str(root) + os.sep

    class Stamped(base):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not _real_path(py_file).startswith(prefix):
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return sources_digest(Path(_real_path(self._py_file)), root)

    Stamped.root = root
    Stamped.__name__ = Stamped.__qualname__ = f"Stamped{base.__name__}"
    return Stamped


@functools.cache
def _real_path(path: str) -> str:
    return os.path.realpath(path)


@functools.cache
def sources_digest(path: Path, root: Path = PACKAGE) -> str:
    """SHA-256 over the file ``path`` and the modules under ``root`` it imports, transitively: of
    each, in the order of their paths, its path under ``root`` and the SHA-256 of its bytes."""
    digest = hashlib.sha256()
    start = len(str(root)) + 1
    for source in sorted(imported_closure(str(path), str(root))):
        digest.update(source[start:].replace(os.sep, "/").encode() + b"\0" + _file_digest(source))
    return digest.hexdigest()


def imported_closure(path: str, root: str) -> set[str]:
    """``path`` and every module file under ``root`` it imports, and they import, and so on."""
    found, pending = {path}, [path]
    while pending:
        for module in _imported_modules(pending.pop(), root):
            if module not in found:
                found.add(module)
                pending.append(module)
    return found


@functools.cache
def _source(path: str) -> bytes:
    with open(path, "rb") as file:
        return file.read()


@functools.cache
def _file_digest(path: str) -> bytes:
    return hashlib.sha256(_source(path)).digest()


@functools.cache
def _imported_modules(path: str, root: str) -> frozenset[str]:
    """The module files under ``root`` that the top-level imports of ``path`` name (module
    docstring)."""
    package, top = os.path.dirname(path), os.path.basename(root)
    found = set()
    for statement in _top_level_imports(_source(path).decode("utf-8", errors="replace")):
        words = re.findall(r"[\w.]+", _COMMENT.sub("", statement))
        if words[0] == "import":
            modules = [name for name in words[1:] if name.split(".")[0] == top]
            found.update(file for name in modules for file in _module_files(os.path.dirname(root), name))
            continue
        dotted = words[1].lstrip(".")
        dots = len(words[1]) - len(dotted)  # "from ..x import y": 2
        if dots:
            base = package
            for _ in range(dots - 1):
                base = os.path.dirname(base)
        elif dotted.split(".")[0] == top:
            base = os.path.dirname(root)
        else:
            continue
        found.update(_module_files(base, dotted))
        for name in words[3:]:
            found.update(_module_files(base, f"{dotted}.{name}" if dotted else name))
    prefix = root + os.sep
    return frozenset(file for file in found if file.startswith(prefix) and file != path)


def _top_level_imports(text: str) -> list[str]:
    """The import statements at the start of a line, a parenthesised one joined into one line."""
    statements, lines = [], iter(text.splitlines())
    for line in lines:
        if line.startswith(("from ", "import ")):
            while "(" in line and ")" not in line:
                line += " " + next(lines, ")")
            statements.append(line)
    return statements


@functools.cache
def _module_files(base: str, dotted: str) -> tuple[str, ...]:
    """The file of the module ``dotted`` under the folder ``base``: its ``.py`` or its package's
    ``__init__.py``; none where neither exists (an imported name that is not a module)."""
    module = os.path.join(base, *dotted.split(".")) if dotted else base
    candidates = (module + ".py", os.path.join(module, "__init__.py"))
    return tuple(os.path.normpath(file) for file in candidates if os.path.isfile(file))
