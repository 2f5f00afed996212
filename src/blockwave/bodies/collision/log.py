"""The impact log of the contact model: one row per impact, the rows of ``collisions.csv``.

A row (:class:`CollisionRow`, columns :data:`COLLISION_COLUMNS`): ``t`` the predicted contact
instant, ids ``a`` (a body) and ``b`` (a body, an obstacle ``n + 1 ...``, a wall ``-1``
left, ``-2`` right, ``-3`` bottom, ``-4`` top), the normal ``(nx, ny)`` from ``a`` to ``b``,
both velocities before the impact ``(ua, va)``, ``(ub, vb)`` and after it (``_plus``; zero
for walls and obstacles), ``steps`` the forced steps of its drives (the largest of the two;
``-1`` until they end) and ``t_detect``, the start of the step that detected it. Resting
contacts are not impacts and have no row.

A row is final once the drives it waits for have ended (:meth:`CollisionLog.close_drive`);
:meth:`CollisionLog.drain` hands the final rows out in detection order, up to the first
unfinished one, so that a file written from it is in time order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

COLLISION_COLUMNS = (
    "t",
    "id_a",
    "id_b",
    "nx",
    "ny",
    "ua",
    "va",
    "ub",
    "vb",
    "ua_plus",
    "va_plus",
    "ub_plus",
    "vb_plus",
    "steps",
    "t_detect",
)
ROW_VECTORS = ("normal", "va", "vb", "va_plus", "vb_plus")


@dataclass
class CollisionRow:
    """One impact (see the module docstring for the fields)."""

    t: float
    id_a: int
    id_b: int
    normal: np.ndarray
    va: np.ndarray
    vb: np.ndarray
    va_plus: np.ndarray
    vb_plus: np.ndarray
    t_detect: float
    steps: int = -1
    pending: set = field(default_factory=set)  # body ids whose drives have not ended

    @property
    def finished(self) -> bool:
        return not self.pending

    def values(self) -> list:
        """The row in the order of :data:`COLLISION_COLUMNS`."""
        return [
            self.t,
            self.id_a,
            self.id_b,
            *map(float, self.normal),
            *map(float, self.va),
            *map(float, self.vb),
            *map(float, self.va_plus),
            *map(float, self.vb_plus),
            self.steps,
            self.t_detect,
        ]

    def as_dict(self) -> dict:
        return dict(zip(COLLISION_COLUMNS, self.values(), strict=True))


class CollisionLog(Sequence):
    """The impact rows of a run, in the order detected (a read-only sequence of
    :class:`CollisionRow`; ``steps`` is -1 while a row's drives run), which drives each row
    waits for, and how many rows were drained."""

    def __init__(self) -> None:
        self._rows: list[CollisionRow] = []
        self._drained = 0
        self._waiting: dict[int, list[int]] = {}  # body id -> rows waiting for its drive

    def __getitem__(self, index):
        return self._rows[index]

    def __len__(self) -> int:
        return len(self._rows)

    def add(self, row: CollisionRow, driven) -> None:
        """Log ``row``, to be final once the drives of the bodies ``driven`` (ids) end; with
        none to wait for it took no forced step."""
        row.pending.update(driven)
        if not row.pending:
            row.steps = 0
        self._rows.append(row)
        for body in row.pending:
            self._waiting.setdefault(body, []).append(len(self._rows) - 1)

    def close_drive(self, body: int, steps: int) -> None:
        """The drive of ``body`` ended (or is replaced) after ``steps`` forced steps."""
        for index in self._waiting.pop(body, []):
            row = self._rows[index]
            row.steps = max(row.steps, steps)
            row.pending.discard(body)

    def drain(self, final: bool = False) -> list[CollisionRow]:
        """Rows not returned before whose drives have all ended, in detection order up to the
        first unfinished one; ``final=True`` returns all the rest (unfinished rows keep the
        steps counted so far, or -1)."""
        out = []
        while self._drained < len(self._rows) and (final or self._rows[self._drained].finished):
            out.append(self._rows[self._drained])
            self._drained += 1
        return out

    def state_dict(self) -> dict:
        """The rows as arrays (``rows``: (m,) and (m, 2); its ``pending`` holds id_a, id_b where
        their drive still runs, else 0), ``drained`` and the rows waiting per drive
        (``drive_rows``: (body id, row index) pairs)."""
        rows = self._rows
        state = {
            "t": np.array([row.t for row in rows], dtype=np.float64),
            "ids": np.array([(row.id_a, row.id_b) for row in rows], dtype=np.int64).reshape(-1, 2),
            "t_detect": np.array([row.t_detect for row in rows], dtype=np.float64),
            "steps": np.array([row.steps for row in rows], dtype=np.int64),
            "pending": np.array(
                [[k if k in row.pending else 0 for k in (row.id_a, row.id_b)] for row in rows], dtype=np.int64
            ).reshape(-1, 2),
        }
        for name in ROW_VECTORS:
            state[name] = np.array([getattr(row, name) for row in rows], dtype=np.float64).reshape(-1, 2)
        waiting = [(body, index) for body, indices in self._waiting.items() for index in indices]
        return {"rows": state, "drained": self._drained, "drive_rows": np.array(waiting, dtype=np.int64).reshape(-1, 2)}

    def load_state_dict(self, state: dict) -> None:
        rows = state["rows"]
        vectors = [np.reshape(rows[name], (-1, 2)) for name in ROW_VECTORS]
        ids, pending = np.reshape(rows["ids"], (-1, 2)), np.reshape(rows["pending"], (-1, 2))
        self._rows = [
            CollisionRow(
                float(rows["t"][m]),
                int(ids[m, 0]),
                int(ids[m, 1]),
                *(v[m].copy() for v in vectors),
                float(rows["t_detect"][m]),
                int(rows["steps"][m]),
                {int(k) for k in pending[m] if k != 0},
            )
            for m in range(ids.shape[0])
        ]
        self._drained = int(state["drained"])
        self._waiting = {}
        for body, index in np.reshape(state["drive_rows"], (-1, 2)).tolist():
            self._waiting.setdefault(body, []).append(index)
