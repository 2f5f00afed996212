"""Numerical constants that more than one module relies on, each defined here once.

* ``DIVERGENCE_TOLERANCE``: both flow schemes stop their pressure iterations when
  ``max|∇·u| Δt`` — the volume change of a cell in one step, relative to the cell — is at
  most this; it keeps the water volume of the sloshing case to 1e-11 over its 2364 steps
  (``[solver] tolerance`` overrides it).
* ``BODY_CELL_FRACTION``: the time step lets no point of a body move more than this
  fraction of a cell, so the rasterised bodies change smoothly from step to step and the
  collision model's horizon (a few steps) is a known distance.
* ``TIME_ROUNDING``: times within this fraction of a run's end time are the same instant
  (the end itself, an output or checkpoint time), so sums of steps that miss a time by
  round-off neither add a sliver step nor skip a snapshot.

The defaults of the ``[solver]`` section, which the flow schemes' settings share:

* ``AUGMENTATION``: K of the per-cell augmentation ``r = K (ρ dx dy/Δt + μ)``; 1e4 takes 3-5
  Uzawa iterations a step on the dam break, and larger K costs round-off
  (:mod:`blockwave.flow.lagrangian`, measured in docs/measurements.md);
* ``ANDERSON_DEPTH``: the iterates the augmented Lagrangian's Anderson mixing keeps; 3 takes
  about a third fewer Uzawa iterations than none on the dam break, and 5 no fewer
  (:mod:`blockwave.flow.anderson`, docs/measurements.md);
* ``UZAWA_ITERATIONS``, ``MULTIGRID_ITERATIONS``: the caps of the two schemes' pressure
  iterations per step, far above the counts they need (3-20 and 6-17);
* ``LIMITER``: van Leer's, TVD and second order in smooth flow;
* ``CORRECTION``: the augmented Lagrangian takes its deferred correction from u^n, once a step
  ("lagged"), which halves its Uzawa iterations against one taken from each iterate ("iterated";
  :mod:`blockwave.flow.lagrangian`, docs/measurements.md);
* ``LINEAR_BACKEND``: MKL PARDISO, the fastest direct solver of the augmented Lagrangian's
  velocity matrix measured here (:mod:`blockwave.flow.linsolve`).
* ``PARALLEL_CELLS``: a parallel kernel over fewer cells runs its serial form, since waking the
  threads costs a few microseconds a parallel loop, and a multigrid iteration has about fifteen:
  on the 2-core machine the dam break with its obstacle stepped at 0.65-0.84× its serial rate on
  2 threads at 95² and 128² cells, 1.0-1.2× at 150² and 1.0-1.4× at 181²
  (docs/measurements.md; :mod:`blockwave.threads`).
"""

from __future__ import annotations

DIVERGENCE_TOLERANCE = 1e-11
BODY_CELL_FRACTION = 0.25
TIME_ROUNDING = 1e-12
PARALLEL_CELLS = 20000

AUGMENTATION = 1e4
ANDERSON_DEPTH = 3
UZAWA_ITERATIONS = 50
MULTIGRID_ITERATIONS = 100
LIMITER = "van-leer"
CORRECTION = "lagged"
LINEAR_BACKEND = "pardiso"


def time_tolerance(end_time: float) -> float:
    """The span (s) within which two times of a run ending at ``end_time`` are one instant."""
    return TIME_ROUNDING * end_time
