"""Acceptance measurements of a landslide run, read from its output folder.

From ``case.toml``, ``bodies.csv``, ``gauges.csv`` and ``summary.json`` of a finished run of
a case with disc bodies and polygon obstacles (``landslide-discs``):

* ``overlap_cells``: the largest overlap of two discs over the run,
  ``max_t max_pairs (r_a + r_b − |X_a − X_b|)`` in cells (negative: they never touched);
* ``obstacle_penetration_cells``: the largest depth a disc reaches into an obstacle,
  ``max_t max_k (r_k − d_k)`` with ``d_k`` the signed distance of its centre to the polygon,
  in cells (negative: a gap remains); ``crossed_obstacle``: whether a centre ever lay inside;
* ``water_volume_error``, the energy entry and the first gauge's largest elevation above
  its initial value (``gauge_max_rise``, m) from the logs.

A cell is the larger of dx and dy. Everything is read from the logs at every step.
"""

from __future__ import annotations

import json
from itertools import combinations
from pathlib import Path

import numpy as np

from ..bodies.collision.partners import Obstacle
from ..case import Case


def _columns(path: Path) -> dict[str, np.ndarray]:
    """A CSV log as name → column (names as in the header, ``x=1.3`` included)."""
    with open(path, encoding="utf-8") as log:
        names = log.readline().strip().split(",")
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: values[:, k] for k, name in enumerate(names)}


def disc_tracks(run_dir: Path, count: int) -> np.ndarray:
    """Centres of the ``count`` moving bodies at every logged instant, shape (steps, count, 2)."""
    rows = _columns(run_dir / "bodies.csv")
    moving = rows["id"] <= count
    return np.stack((rows["x"][moving], rows["y"][moving]), axis=-1).reshape(-1, count, 2)


def worst_overlap(centres: np.ndarray, radii: np.ndarray) -> float:
    """``max (r_a + r_b − |X_a − X_b|)`` over instants and pairs (m)."""
    return max(
        float(np.max(radii[a] + radii[b] - np.linalg.norm(centres[:, a] - centres[:, b], axis=1)))
        for a, b in combinations(range(len(radii)), 2)
    )


def worst_penetration(centres: np.ndarray, radii: np.ndarray, obstacle: Obstacle) -> tuple[float, bool]:
    """Largest ``r − d`` (m) over instants and discs, and whether a centre was inside (d < 0)."""
    distance = obstacle.signed_distance(centres.reshape(-1, 2))[0].reshape(centres.shape[:2])
    return float(np.max(radii[None, :] - distance)), bool(np.any(distance < 0.0))


def acceptance(run_dir: str | Path) -> dict:
    """The measurements of the module docstring for the run in ``run_dir``."""
    folder = Path(run_dir)
    case = Case.load(folder / "case.toml")
    grid = case.grid()
    cell = max(grid.dx, grid.dy)
    radii = np.array([body.radius for body in case.body])
    centres = disc_tracks(folder, len(radii))
    penetration = [worst_penetration(centres, radii, Obstacle(entry.placed_vertices())) for entry in case.obstacle]
    gauges = _columns(folder / "gauges.csv")
    first = f"x={case.output.gauges[0]:g}"
    summary = json.loads((folder / "summary.json").read_text())
    return {
        "cells": summary["cells"],
        "steps": summary["steps"],
        "wall_seconds": summary["wall_seconds"],
        "status": summary["status"],
        "overlap_cells": worst_overlap(centres, radii) / cell,
        "obstacle_penetration_cells": max(depth for depth, _ in penetration) / cell,
        "crossed_obstacle": any(crossed for _, crossed in penetration),
        "water_volume_error": summary["water_volume_error"],
        "gauge": first,
        "gauge_max_rise": float(np.max(gauges[first]) - gauges[first][0]),
        "energy": summary["energy"],
    }
