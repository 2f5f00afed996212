"""VTK XML snapshots and the PVD collection, read back without VTK.

The ``.vtr`` files hold raw appended data: after ``<AppendedData encoding="raw">``
and an underscore, each array is a UInt64 byte count followed by its values, at
the ``offset`` its ``DataArray`` tag states. The reader below follows that layout.
"""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from blockwave.grid import Grid
from blockwave.output.vtk import (
    FieldWriter,
    cell_centred_velocity,
    read_cell_data,
    read_pvd,
)

GRID = Grid(nx=6, ny=4, lx=0.6, ly=0.2)
VTK_TYPES = {"Float64": "f8", "Float32": "f4", "Int64": "i8", "Int32": "i4", "UInt8": "u1"}


def read_vtr(path):
    """(header text, {name: array}) of a pyevtk ``.vtr``; cell arrays as (nx, ny[, 3])."""
    raw = path.read_bytes()
    start = raw.index(b'<AppendedData encoding="raw">')
    base = raw.index(b"_", start) + 1
    header = raw[:start].decode()
    order = "<" if 'byte_order="LittleEndian"' in header else ">"
    arrays = {}
    for tag in re.findall(r"<DataArray[^>]*>", header):
        attributes = dict(re.findall(r'(\w+)="([^"]*)"', tag))
        position = base + int(attributes["offset"])
        size = int(np.frombuffer(raw, order + "u8", 1, position)[0])
        values = np.frombuffer(
            raw,
            order + VTK_TYPES[attributes["type"]],
            offset=position + 8,
            count=size // np.dtype(VTK_TYPES[attributes["type"]]).itemsize,
        )
        arrays[attributes["Name"]] = values
    return header, arrays


def cell_array(values, components=1):
    """VTK order (x fastest, components innermost) to [i, j] or [i, j, component]."""
    if components == 1:
        return values.reshape(GRID.ny, GRID.nx).T
    return values.reshape(GRID.ny, GRID.nx, components).transpose(1, 0, 2)


@pytest.fixture
def fields():
    X, Y = GRID.centres()
    return {"p": X + 10 * Y, "Cw": (Y < 0.1).astype(float), "id": (X > 0.3).astype(np.int32)}


def test_snapshots_and_collection(tmp_path, fields):
    writer = FieldWriter(tmp_path, GRID)
    times = [0.0, 0.01, 0.1 + 0.2]
    for t in times:
        writer.write(t, fields)
    files = sorted(p.name for p in (tmp_path / "fields").iterdir())
    assert files == ["fields_00000.vtr", "fields_00001.vtr", "fields_00002.vtr"]
    collection = ET.parse(tmp_path / "fields.pvd").getroot()
    assert collection.get("type") == "Collection"
    datasets = collection.findall("./Collection/DataSet")
    assert [float(d.get("timestep")) for d in datasets] == times
    assert [d.get("file") for d in datasets] == [f"fields/{name}" for name in files]


def test_values_read_back(tmp_path, fields):
    u = np.arange((GRID.nx + 1) * GRID.ny, dtype=float).reshape(GRID.nx + 1, GRID.ny)
    v = -np.arange(GRID.nx * (GRID.ny + 1), dtype=float).reshape(GRID.nx, GRID.ny + 1)
    uc, vc = cell_centred_velocity(u, v)
    path = FieldWriter(tmp_path, GRID).write(0.5, fields, vectors={"velocity": (uc, vc)})
    header, arrays = read_vtr(path)
    assert '<VTKFile type="RectilinearGrid"' in header
    assert f'WholeExtent="0 {GRID.nx} 0 {GRID.ny} 0 1"' in header
    assert set(arrays) == {"x_coordinates", "y_coordinates", "z_coordinates", "p", "Cw", "id", "velocity"}
    np.testing.assert_array_equal(arrays["x_coordinates"], GRID.xf)
    np.testing.assert_array_equal(arrays["y_coordinates"], GRID.yf)
    for name, values in fields.items():
        np.testing.assert_array_equal(cell_array(arrays[name]), values)
    velocity = cell_array(arrays["velocity"], components=3)
    np.testing.assert_array_equal(velocity[..., 0], uc)
    np.testing.assert_array_equal(velocity[..., 1], vc)
    np.testing.assert_array_equal(velocity[..., 2], 0.0)


def test_cell_centred_velocity_averages_faces():
    u = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])  # nx = 2, ny = 2
    v = np.array([[0.0, 2.0, 4.0], [1.0, 3.0, 5.0]])
    uc, vc = cell_centred_velocity(u, v)
    np.testing.assert_array_equal(uc, [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(vc, [[1.0, 3.0], [2.0, 4.0]])


def test_wrong_shape_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="'p'"):
        FieldWriter(tmp_path, GRID).write(0.0, {"p": np.zeros((GRID.nx + 1, GRID.ny))})


def test_snapshots_read_back_exactly_and_a_restored_writer_continues_the_numbering(tmp_path):
    grid = Grid(nx=6, ny=4, lx=0.6, ly=0.4)
    rng = np.random.default_rng(3)
    water, ident = rng.random((6, 4)), rng.integers(0, 3, (6, 4)).astype(np.int32)
    ux, uy = rng.random((6, 4)), rng.random((6, 4))
    writer = FieldWriter(tmp_path, grid)
    writer.write(0.0, {"water": water, "id": ident}, {"velocity": (ux, uy)})
    writer.write(0.1, {"water": 2 * water, "id": ident}, {"velocity": (uy, ux)})
    cells = read_cell_data(tmp_path / "fields" / "fields_00000.vtr")
    assert np.array_equal(cells["water"], water) and np.array_equal(cells["id"], ident)
    assert np.array_equal(cells["velocity"][0], ux) and np.array_equal(cells["velocity"][1], uy)
    restored = FieldWriter(tmp_path, grid)
    restored.load_state_dict({"times": writer.state_dict()["times"][:1]})  # a checkpoint after the first
    assert [t for t, _ in read_pvd(tmp_path / "fields.pvd")] == [0.0]
    assert restored.write(0.05, {"water": water}).name == "fields_00001.vtr"
    assert [(t, p.name) for t, p in read_pvd(tmp_path / "fields.pvd")] == [
        (0.0, "fields_00000.vtr"),
        (0.05, "fields_00001.vtr"),
    ]


def test_a_snapshot_is_byte_for_byte_what_pyevtk_grid_to_vtk_writes(tmp_path, fields):
    """The writer hands pyevtk each vector already interleaved; the file is the one pyevtk's
    own ``gridToVTK`` writes from the components (its oracle here)."""
    from pyevtk.hl import gridToVTK

    X, Y = GRID.centres()
    uc, vc = np.sin(X) * Y, X - Y
    path = FieldWriter(tmp_path, GRID).write(0.5, fields, vectors={"velocity": (uc, vc)})
    shape = (GRID.nx, GRID.ny, 1)
    cell_data = {name: np.ascontiguousarray(values).reshape(shape) for name, values in fields.items()}
    cell_data["velocity"] = (uc.reshape(shape).copy(), vc.reshape(shape).copy(), np.zeros(shape))
    reference = gridToVTK(str(tmp_path / "reference"), GRID.xf, GRID.yf, np.array([0.0, 1e-3]), cellData=cell_data)
    assert path.read_bytes() == (tmp_path / "reference.vtr").read_bytes() and reference.endswith(".vtr")
