"""The staggered (MAC) grid and its boundary conditions.

Layout (Harlow & Welch 1965), index ``[i, j]`` with ``i`` along x:

* cell centres ``(nx, ny)``: p, water fraction C, solid fraction Cs, rho, mu, at
  ``x = (i + 1/2) dx, y = (j + 1/2) dy``;
* x-faces ``(nx + 1, ny)``: u, at ``x = i dx, y = (j + 1/2) dy``;
* y-faces ``(nx, ny + 1)``: v, at ``x = (i + 1/2) dx, y = j dy``;
* corners ``(nx + 1, ny + 1)``: shear viscosity, at ``x = i dx, y = j dy``.

The velocity unknown vector of the flow solvers packs ``u.ravel()`` then
``v.ravel()`` (C order), see :func:`Grid.pack` / :func:`Grid.unpack`.

Boundary kinds per side (``LEFT, RIGHT, BOTTOM, TOP``):

* ``NO_SLIP``: normal and tangential velocity equal the wall values (zero);
* ``FREE_SLIP``: normal velocity zero, zero tangential stress;
* ``OPEN``: pressure zero on the boundary, zero normal gradient of velocity;
* ``INFLOW``: normal and tangential velocity prescribed by profiles.

Prescribed values live in :class:`Boundary`: ``normal[side]`` holds the normal
velocity on the boundary faces of that side (length ``ny`` for left/right, ``nx``
for bottom/top) and ``tangential[side]`` the tangential velocity along the side at
the tangential-velocity points (length ``ny + 1`` for left/right, ``nx + 1`` for
bottom/top). Walls hold zeros.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

LEFT, RIGHT, BOTTOM, TOP = 0, 1, 2, 3
SIDES = ("left", "right", "bottom", "top")

NO_SLIP, FREE_SLIP, OPEN, INFLOW = 0, 1, 2, 3
KIND_CODES = {"no-slip": NO_SLIP, "free-slip": FREE_SLIP, "open": OPEN, "inflow": INFLOW}


@dataclass(frozen=True)
class Grid:
    """A uniform Cartesian MAC grid on ``[0, lx] x [0, ly]``."""

    nx: int
    ny: int
    lx: float
    ly: float

    @property
    def dx(self) -> float:
        return self.lx / self.nx

    @property
    def dy(self) -> float:
        return self.ly / self.ny

    @property
    def cell_area(self) -> float:
        return self.dx * self.dy

    @property
    def cells(self) -> int:
        return self.nx * self.ny

    @property
    def xc(self) -> np.ndarray:
        """Cell-centre x coordinates, shape (nx,)."""
        return (np.arange(self.nx) + 0.5) * self.dx

    @property
    def yc(self) -> np.ndarray:
        """Cell-centre y coordinates, shape (ny,)."""
        return (np.arange(self.ny) + 0.5) * self.dy

    @property
    def xf(self) -> np.ndarray:
        """x-face (cell edge) x coordinates, shape (nx + 1,)."""
        return np.arange(self.nx + 1) * self.dx

    @property
    def yf(self) -> np.ndarray:
        """y-face (cell edge) y coordinates, shape (ny + 1,)."""
        return np.arange(self.ny + 1) * self.dy

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids (X, Y) of the cell centres, shape (nx, ny) each."""
        return np.meshgrid(self.xc, self.yc, indexing="ij")

    def u_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids of the u points, shape (nx + 1, ny)."""
        return np.meshgrid(self.xf, self.yc, indexing="ij")

    def v_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids of the v points, shape (nx, ny + 1)."""
        return np.meshgrid(self.xc, self.yf, indexing="ij")

    @property
    def n_u(self) -> int:
        return (self.nx + 1) * self.ny

    @property
    def n_v(self) -> int:
        return self.nx * (self.ny + 1)

    def pack(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Velocity unknown vector: u.ravel() then v.ravel()."""
        return np.concatenate((u.ravel(), v.ravel()))

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inverse of :meth:`pack` (views into ``x``)."""
        u = x[: self.n_u].reshape(self.nx + 1, self.ny)
        v = x[self.n_u :].reshape(self.nx, self.ny + 1)
        return u, v


@dataclass
class Boundary:
    """Boundary kind and prescribed velocities of each side (see module docstring)."""

    kinds: np.ndarray  # int64 (4,), codes NO_SLIP..INFLOW, order LEFT, RIGHT, BOTTOM, TOP
    normal: list[np.ndarray] = field(default_factory=list)
    tangential: list[np.ndarray] = field(default_factory=list)

    @classmethod
    def walls(cls, grid: Grid, kinds: tuple[int, int, int, int] | list[int] = (NO_SLIP,) * 4) -> Boundary:
        """Stationary walls (or open sides) with zero prescribed velocities."""
        normal = [np.zeros(grid.ny), np.zeros(grid.ny), np.zeros(grid.nx), np.zeros(grid.nx)]
        tangential = [np.zeros(grid.ny + 1), np.zeros(grid.ny + 1), np.zeros(grid.nx + 1), np.zeros(grid.nx + 1)]
        return cls(np.asarray(kinds, dtype=np.int64), normal, tangential)

    def closed(self) -> bool:
        """True when no side lets fluid in or out (water volume is then invariant)."""
        return bool(np.all((self.kinds == NO_SLIP) | (self.kinds == FREE_SLIP)))

    def has_open(self) -> bool:
        """True when some side fixes the pressure level (p = 0)."""
        return bool(np.any(self.kinds == OPEN))
