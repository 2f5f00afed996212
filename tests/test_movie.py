"""movie.mp4 from field snapshots: an MP4 with one frame per snapshot, small and fast."""

import subprocess

import imageio_ffmpeg
import numpy as np

from blockwave.grid import Grid
from blockwave.output.movie import write_movie
from blockwave.output.vtk import FieldWriter


def test_movie_has_a_frame_per_snapshot(tmp_path):
    grid = Grid(nx=16, ny=8, lx=1.0, ly=0.5)
    X, Y = grid.centres()
    writer = FieldWriter(tmp_path, grid)
    for k in range(4):
        water = (Y < 0.2 + 0.05 * np.sin(6 * X + k)).astype(float)
        solid = ((X - 0.2 * (k + 1)) ** 2 + (Y - 0.35) ** 2 < 0.06**2).astype(float)
        writer.write(0.1 * k, {"water": water, "solid": solid})
    path = write_movie(tmp_path / "fields.pvd", grid, tmp_path / "movie.mp4")
    assert path.read_bytes()[4:8] == b"ftyp"
    probe = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-i", str(path), "-map", "0:v", "-f", "null", "-"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "frame=    4" in probe.stderr or "frame=4" in probe.stderr.replace(" ", "")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
