"""``surface.h5``: the free surface along the domain at every output time, for the x–t plot.

At each snapshot time (``output.every``) the recorder appends the surface elevation of every
cell column, the gauges' definition (:func:`~blockwave.output.gauges.column_heights`: the
water column height plus the solid submerged below the surface), one row of ``nx`` floats:
the whole field of a wave flume's surface costs ``nx`` numbers per output instead of the
``nx × ny`` of a field snapshot, so the space–time plot needs no ``output.fields``.

File format (HDF5, h5py): datasets ``x`` (nx,) the column centres in m, ``t`` (n,) in s and
``elevation`` (n, nx) in m above y = 0, the last two chunked and growing by one row per
append; each append is flushed, so an interrupted run keeps every row it wrote. A restart
(:meth:`SurfaceProfiles.resume`) cuts both back to the row count at the checkpoint and goes on
(a checkpoint of no rows, from a run that wrote no ``surface.h5``, starts the file anew).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..grid import Grid
from .runfolder import RunFolderError

FILE_NAME = "surface.h5"

if TYPE_CHECKING:
    import h5py


class SurfaceProfiles:
    """The growing ``surface.h5`` of one run."""

    def __init__(self, path: str | os.PathLike, grid: Grid, rows: int | None = None):
        import h5py  # loaded by a run with gauges, the one that writes this file

        self.path = Path(path)
        if rows is None or (rows == 0 and not self.path.exists()):
            self._file = h5py.File(self.path, "w")
            self._file.create_dataset("x", data=grid.xc)
            self._file.create_dataset("t", shape=(0,), maxshape=(None,), dtype="f8", chunks=(256,))
            self._file.create_dataset("elevation", shape=(0, grid.nx), maxshape=(None, grid.nx), dtype="f8")
        else:
            self._file = self._reopened(rows, grid.nx)
        self.rows = int(self._file["t"].shape[0])

    @classmethod
    def resume(cls, path: str | os.PathLike, grid: Grid, rows: int) -> SurfaceProfiles:
        """Continue ``path`` from its first ``rows`` rows (:attr:`rows` at a checkpoint)."""
        return cls(path, grid, rows)

    def _reopened(self, rows: int, nx: int) -> h5py.File:
        import h5py

        found = None
        if self.path.is_file():
            with h5py.File(self.path, "r") as existing:
                found = existing["t"].shape[0] if "t" in existing and existing["elevation"].shape[1] == nx else None
        if found is None or found < rows:
            what = "missing or of another grid" if found is None else f"{found} rows"
            raise RunFolderError("restart", self.path, f"{what}; the checkpoint expects at least {rows} rows")
        handle = h5py.File(self.path, "a")
        handle["t"].resize((rows,))
        handle["elevation"].resize((rows, nx))
        return handle

    def append(self, t: float, elevation: np.ndarray) -> None:
        """Add the row of column elevations ``elevation`` (nx,) at time ``t`` and flush it."""
        times, rows = self._file["t"], self._file["elevation"]
        times.resize((self.rows + 1,))
        rows.resize((self.rows + 1, rows.shape[1]))
        times[self.rows], rows[self.rows] = t, elevation
        self.rows += 1
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def read_profiles(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``x`` (nx,), ``t`` (n,) and ``elevation`` (n, nx) of a ``surface.h5``."""
    import h5py

    with h5py.File(path, "r") as handle:
        return handle["x"][...], handle["t"][...], handle["elevation"][...]
