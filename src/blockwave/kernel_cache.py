"""Kernels loaded from Numba's on-disk cache without first loading all of Numba's compiler.

Before it loads a cached kernel, Numba refreshes its CPU target context
(``numba.core.caching.Cache.load_overload`` calls ``target_context.refresh()``): it imports and
registers every typing template and lowering implementation it has (NumPy's array functions, the
linear algebra with ``scipy.linalg``, the typed containers, the random generators, ...),
0.35-0.45 s on the project's machines, a third of a one-step run of a small case, and all of it
for compiling, which a warm run does not do. A cached kernel is object code: to run it needs
only the symbols its code calls — Numba's C helpers, the C math functions and the Python
exception objects, which the context adds to LLVM's symbol table when it is built; the parallel
runtime's, which a parallel kernel's library adds itself when it is loaded (its
``reload_init``); the hash secret's, which ``numba.cpython.hashing`` adds when it is imported,
as unpickling a hashing kernel's cached types does; and the NRT's (memory management), which the
refresh adds first (``rtsys.initialize``).

:func:`load_kernels_lightly` makes a cache load do just that: initialise the NRT, then load the
kernel as Numba does. Everything else the refresh did still happens before anything compiles:
Numba's compiler refreshes both contexts itself at the start of every compilation
(``numba.core.compiler.CompilerBase``). A process that loads cached kernels skips the refresh
altogether; one that compiles pays it once, as before. The kernels and their answers are the
same: it is the same object code, loaded the same way. Measured in docs/measurements.md ("Cached
kernels without the compiler's registries").

A kernel that calls one of NumPy's reductions (``np.any``, ``a.max()``, ``a.min()``, ``np.sum``,
...) makes its load import ``numba.np.arraymath``, whose check for BLAS imports ``scipy.linalg``:
0.14 s, the largest import of a run. The kernels of a projection run take their reductions by
loops (or ``np.minimum``, a ufunc) instead, so that such a run never imports ``scipy.linalg``
(``tests/test_kernel_cache.py``); the augmented Lagrangian imports it anyway, with SciPy's sparse
solvers and for its mixing's least squares.
"""

from __future__ import annotations


def load_kernels_lightly() -> None:
    """From now on, this process loads cached kernels without Numba's context refresh
    (module docstring); calling it again changes nothing. Where this Numba lacks the loader's
    parts (a version that reorganised its cache), the process keeps Numba's own loader."""
    from numba.core import caching

    loader = getattr(caching, "Cache", None)
    if loader is not None and all(
        hasattr(loader, name) for name in ("_load_overload", "_guard_against_spurious_io_errors")
    ):
        loader.load_overload = _load_overload


def _load_overload(cache, signature, target_context):
    """``Cache.load_overload`` with the NRT initialised in place of the whole refresh."""
    from numba.core.runtime import rtsys

    rtsys.initialize(target_context)
    with cache._guard_against_spurious_io_errors():
        return cache._load_overload(signature, target_context)
    # None where the guard swallowed a spurious I/O error, as in Numba's own loader
