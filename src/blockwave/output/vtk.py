"""Field snapshots for ParaView: VTK XML rectilinear grids plus a PVD collection.

Each :meth:`FieldWriter.write` makes ``fields/fields_NNNNN.vtr`` (NNNNN counts the
snapshots from 00000): a VTK XML ``RectilinearGrid`` file (VTK file formats,
"XML File Formats", https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html)
written by pyevtk's :class:`~pyevtk.vtk.VtkFile`, as its ``gridToVTK`` writes one. Its
node coordinates are the cell edges ``xf``, ``yf`` and ``z = [0, 1e-3]`` (one cell
thick, so ParaView shows a 2D slab); every field is ``CellData``, scalars as given,
vectors with components ``(ux, uy, 0)``. The arrays are raw binary in an
``AppendedData`` block (``header_type="UInt64"``: each array is preceded by its byte
count), x fastest (Fortran order), native byte order. A vector is handed to pyevtk
already interleaved (ux, uy, 0 per cell) as one array: its tuple form packs the
components value by value in Python, most of a snapshot's time (docs/measurements.md).

After every snapshot ``fields.pvd`` is rewritten atomically: a ParaView data
collection (https://www.paraview.org/Wiki/ParaView/Data_formats#PVD_File_Format)
with one ``<DataSet timestep="t" file="fields/fields_NNNNN.vtr"/>`` per snapshot,
so the series of a crashed run still opens. A ``.vtr`` is written under a
temporary name and renamed when complete, so the collection never lists a
partial file. A restart gives the writer back its list of snapshots
(:meth:`FieldWriter.load_state_dict`); numbering continues from there.

:func:`read_pvd` and :func:`read_cell_data` read these files back (the figures of
``blockwave plot`` are drawn from them): the XML header gives each ``DataArray``'s name,
type, components and offset into the appended block.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from blockwave.grid import Grid
from blockwave.output.series import write_text_atomic

SLAB_Z = np.array([0.0, 1e-3])
VTK_TYPES = {"Float64": "f8", "Float32": "f4", "Int32": "i4", "Int64": "i8", "UInt8": "u1"}
APPENDED_MARKER = b'<AppendedData encoding="raw">'


def cell_centred_velocity(u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face velocities u (nx+1, ny), v (nx, ny+1) averaged to cell centres, (nx, ny) each."""
    return 0.5 * (u[:-1, :] + u[1:, :]), 0.5 * (v[:, :-1] + v[:, 1:])


def _slab(name: str, values: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """A cell array as pyevtk wants it: (nx, ny, 1), contiguous, a VTK numeric type."""
    array = np.asarray(values)
    if array.shape != shape:
        raise ValueError(f"field {name!r} has shape {array.shape}, expected {shape}")
    if array.dtype == np.bool_:
        array = array.astype(np.uint8)
    return np.ascontiguousarray(array).reshape(shape + (1,))


def _interleaved(name: str, ux: np.ndarray, uy: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """A cell vector (ux, uy, 0) as one array, the components of each cell together, x fastest."""
    components = np.zeros(shape[::-1] + (3,))
    components[..., 0] = _slab(name, ux, shape)[..., 0].T
    components[..., 1] = _slab(name, uy, shape)[..., 0].T
    return components.ravel()


def pvd_text(entries: list[tuple[float, str]]) -> str:
    """A ParaView collection listing ``(time, relative file)`` entries."""
    datasets = "".join(
        f'    <DataSet timestep="{float(t)!r}" group="" part="0" file={quoteattr(file)}/>\n' for t, file in entries
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1">\n'
        "  <Collection>\n"
        f"{datasets}"
        "  </Collection>\n"
        "</VTKFile>\n"
    )


class FieldWriter:
    """Writes numbered ``.vtr`` snapshots under ``out_dir/fields`` and ``out_dir/fields.pvd``."""

    def __init__(self, out_dir: str | os.PathLike, grid: Grid):
        self.out_dir = Path(out_dir)
        self.grid = grid
        self.fields_dir = self.out_dir / "fields"
        self.fields_dir.mkdir(parents=True, exist_ok=True)
        self.entries: list[tuple[float, str]] = []

    @property
    def pvd_path(self) -> Path:
        return self.out_dir / "fields.pvd"

    def _write_vtr(self, stem: Path, scalars: dict, vectors: dict | None) -> Path:
        """The ``.vtr`` of cell ``scalars`` ((nx, ny) each) and cell ``vectors`` ((ux, uy) each) at
        ``stem`` + ``.vtr``; returns its path."""
        from pyevtk.vtk import VtkFile, VtkRectilinearGrid  # with the first snapshot: a run without fields skips it

        shape = (self.grid.nx, self.grid.ny)
        arrays = {name: _slab(name, values, shape) for name, values in scalars.items()}
        interleaved = {name: _interleaved(name, ux, uy, shape) for name, (ux, uy) in (vectors or {}).items()}
        end = (*shape, 1)
        vtr = VtkFile(str(stem), VtkRectilinearGrid)
        vtr.openGrid(start=(0, 0, 0), end=end)
        vtr.openPiece(start=(0, 0, 0), end=end)
        vtr.openElement("Coordinates")
        for axis, nodes in zip("xyz", (self.grid.xf, self.grid.yf, SLAB_Z), strict=True):
            vtr.addData(f"{axis}_coordinates", nodes)
        vtr.closeElement("Coordinates")
        vtr.openData("Cell", scalars=next(iter(arrays), None), vectors=next(iter(interleaved), None))
        for name, array in arrays.items():
            vtr.addData(name, array)
        for name, array in interleaved.items():
            vtr.addHeader(name, array.dtype.name, array.size // 3, 3)
        vtr.closeData("Cell")
        vtr.closePiece()
        vtr.closeGrid()
        for array in (self.grid.xf, self.grid.yf, SLAB_Z, *arrays.values(), *interleaved.values()):
            vtr.appendData(array)
        vtr.save()
        return Path(vtr.getFileName())

    def write(
        self,
        t: float,
        cell_fields: dict[str, np.ndarray],
        vectors: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    ) -> Path:
        """Write one snapshot at time ``t`` (s); returns the path of the ``.vtr``.

        ``cell_fields`` maps names to (nx, ny) cell arrays; ``vectors`` maps names
        to cell-centred ``(ux, uy)`` pairs (see :func:`cell_centred_velocity`).
        """
        name = _snapshot_name(len(self.entries))
        written = self._write_vtr(self.fields_dir / f".{name}.partial", cell_fields, vectors)
        final = self.fields_dir / f"{name}.vtr"
        os.replace(written, final)
        self.entries.append((float(t), f"fields/{name}.vtr"))
        write_text_atomic(self.pvd_path, pvd_text(self.entries))
        return final

    def state_dict(self) -> dict:
        """The snapshot times so far (the file names follow from their order)."""
        return {"times": np.array([t for t, _ in self.entries], dtype=float)}

    def load_state_dict(self, state: dict) -> None:
        """Continue after the snapshots of ``state``; ``fields.pvd`` is rewritten to list just them."""
        self.entries = [(float(t), f"fields/{_snapshot_name(k)}.vtr") for k, t in enumerate(state["times"])]
        write_text_atomic(self.pvd_path, pvd_text(self.entries))


def _snapshot_name(index: int) -> str:
    return f"fields_{index:05d}"


def read_pvd(path: str | os.PathLike) -> list[tuple[float, Path]]:
    """``(time, .vtr path)`` of every snapshot a ``fields.pvd`` lists, in its order."""
    source = Path(path)
    root = ElementTree.parse(source).getroot()
    return [(float(entry.get("timestep")), source.parent / entry.get("file")) for entry in root.iter("DataSet")]


def read_cell_data(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The cell arrays of a ``.vtr`` this module wrote: scalars (nx, ny); vectors as
    ``(ux, uy)``, each (nx, ny)."""
    raw = Path(path).read_bytes()
    marker = raw.index(APPENDED_MARKER)
    header = raw[:marker].decode("ascii")
    start = raw.index(b"_", marker) + 1
    order = "<" if 'byte_order="LittleEndian"' in header else ">"
    extent = re.search(r'WholeExtent="0 (\d+) 0 (\d+)', header)
    nx, ny = int(extent[1]), int(extent[2])
    cell_header = header[header.index("<CellData") :]
    data = {}
    for name, components, kind, offset in re.findall(
        r'<DataArray Name="([^"]+)" NumberOfComponents="(\d+)" type="(\w+)" format="appended" offset="(\d+)"',
        cell_header,
    ):
        position = start + int(offset)
        count = int(np.frombuffer(raw, dtype=order + "u8", count=1, offset=position)[0])
        values = np.frombuffer(
            raw, dtype=order + VTK_TYPES[kind], count=count // np.dtype(VTK_TYPES[kind]).itemsize, offset=position + 8
        )
        per_cell = values.reshape(nx * ny, int(components))
        cells = [per_cell[:, c].reshape((nx, ny), order="F") for c in range(int(components))]
        data[name] = cells[0] if len(cells) == 1 else (cells[0], cells[1])
    return data
