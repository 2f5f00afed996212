"""The flow: incompressible two-phase Navier–Stokes on the MAC grid, one step at a time.

:mod:`.scheme` is the interface every flow scheme implements and the registry by name;
:mod:`.lagrangian` (the paper's augmented Lagrangian) and :mod:`.projection` (explicit
predictor, multigrid pressure) are the two schemes; the rest are their shared operators.
"""
