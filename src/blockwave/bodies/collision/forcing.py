"""The volume force that drives a colliding body to its post-collision motion (eq. 21).

The paper (§2.2.2, eq. 21) changes a penalised body's motion by a volume force on its
cells, ``b = (V_target - V_current) / dt``, until the velocity is within 1 % of the target
("usually < 5 steps"), and stops it after 10 steps.

Eq. (21) is an acceleration: eq. (8) carries ``rho b``. The momentum equation solved here
adds ``b`` itself, a force per unit volume, so

    b(x) = rho_s [(V_target - V) + (omega_target - omega) e_z x (x - X)] / dt,

the rigid-motion difference at the point ``x`` of a body with centre ``X``, times the
solid density ``rho_s``. Over the body this is exactly the force ``m (V_target - V) / dt``
and the torque ``I (omega_target - omega) / dt``: a body free of other forces reaches its
target in one step. :meth:`VolumeForcing.force` returns it per body as the linear part
``rho_s (V_target - V) / dt`` (n, 2) and the angular part
``rho_s (omega_target - omega) / dt`` (n,); :mod:`.face_forces` spreads it on the faces.

Stopping test, per driven body, with the rigid-motion error measured at the rim
(``radius`` times the spin error):
``err = sqrt(|V - V_target|**2 + (r (omega - omega_target))**2) <= 1 % of
sqrt(|V_target - V_before|**2 + (r (omega_target - omega_before))**2)``,
the change the collision asked for: it is zero only when nothing is to be done, so a
target at rest (the striking disc of a head-on collision between equal masses) passes it,
where a test against 1 % of ``|V_target|`` would ask for ``|V| <= 0``. A drive ends when
the test passes or after ``max_steps`` forced steps; each end is logged with the steps used.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class DriveRecord(NamedTuple):
    """How one drive ended: the body id, the forced steps it took, whether it converged."""

    body: int
    steps: int
    converged: bool


class VolumeForcing:
    """Target velocities and spins of the bodies being driven, and the force that drives them."""

    def __init__(self, density, radius, tolerance: float = 0.01, max_steps: int = 10) -> None:
        self.radius = np.asarray(radius, dtype=np.float64)
        n = self.radius.shape[0]
        self.density = np.broadcast_to(np.asarray(density, dtype=np.float64), (n,)).copy()
        self.tolerance, self.max_steps = tolerance, max_steps
        self.active = np.zeros(n, dtype=bool)
        self.steps = np.zeros(n, dtype=np.int64)
        self.V_target, self.V_before = np.zeros((n, 2)), np.zeros((n, 2))
        self.omega_target, self.omega_before = np.zeros(n), np.zeros(n)
        self.log: list[DriveRecord] = []

    def drive(self, ids, V, omega, V_target, omega_target) -> None:
        """Start (or restart) driving bodies ``ids`` (1-based) from their current ``V``,
        ``omega`` (full (n, 2), (n,) arrays) to the targets (rows per id)."""
        k = np.asarray(ids, dtype=np.int64) - 1
        self.active[k] = True
        self.steps[k] = 0
        self.V_before[k], self.omega_before[k] = V[k], omega[k]
        self.V_target[k] = np.asarray(V_target, dtype=np.float64).reshape(-1, 2)
        self.omega_target[k] = omega_target

    STATE = ("active", "steps", "V_target", "V_before", "omega_target", "omega_before")

    def state_dict(self) -> dict:
        """What evolves (for a checkpoint): the drives, their counters and targets;
        ``log`` is history (callers read only what a step adds to it) and is not kept."""
        return {name: getattr(self, name).copy() for name in self.STATE}

    def load_state_dict(self, state: dict) -> None:
        for name in self.STATE:
            current = getattr(self, name)
            setattr(self, name, np.array(state[name], dtype=current.dtype).reshape(current.shape))

    def _rigid_norm(self, dV: np.ndarray, domega: np.ndarray) -> np.ndarray:
        return np.sqrt(np.sum(dV**2, axis=1) + (self.radius * domega) ** 2)

    def finish(self, V: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """End (and log) the drives whose motion ``V``, ``omega`` is within ``tolerance`` of
        the target or that have used ``max_steps``; returns the ended body ids (1-based).
        Counters are left alone (a caller that forces first and tests after the flow
        solve counts the step itself, :meth:`count_step`)."""
        error = self._rigid_norm(V - self.V_target, omega - self.omega_target)
        change = self._rigid_norm(self.V_target - self.V_before, self.omega_target - self.omega_before)
        converged = self.active & (error <= self.tolerance * change)
        ended = converged | (self.active & (self.steps >= self.max_steps))
        for k in np.flatnonzero(ended):
            self.log.append(DriveRecord(int(k) + 1, int(self.steps[k]), bool(converged[k])))
        self.active &= ~ended
        return np.flatnonzero(ended) + 1

    def stop(self, ids) -> None:
        """End (and log, as not converged) the drives of bodies ``ids`` (1-based) now."""
        for k in np.asarray(ids, dtype=np.int64).reshape(-1) - 1:
            if self.active[k]:
                self.log.append(DriveRecord(int(k) + 1, int(self.steps[k]), False))
                self.active[k] = False

    def count_step(self) -> None:
        """One more forced step for every active drive."""
        self.steps[self.active] += 1

    def follow(self, which: np.ndarray, change: np.ndarray) -> None:
        """Move the targets of the drives ``which`` (a mask (n,)) and the motion they started
        from by ``change`` (rows per driven body): the body's free motion after an impact,
        ``V+ + a (t - t_impact)``, keeps the change the drive asks for."""
        self.V_target[which] += change
        self.V_before[which] += change

    @property
    def driven(self) -> np.ndarray:
        """Which bodies are being driven: a read-only mask (n,)."""
        mask = self.active.view()
        mask.flags.writeable = False
        return mask

    @property
    def driving(self) -> bool:
        """Whether any drive runs."""
        return bool(self.active.any())

    def is_driven(self, ids):
        """Whether bodies ``ids`` (1-based, one or an array) are being driven."""
        return self.active[np.asarray(ids, dtype=np.int64) - 1]

    def steps_of(self, body: int) -> int:
        """The forced steps the drive of ``body`` (1-based) has taken."""
        return int(self.steps[body - 1])

    def driven_motion(self, V: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The motion the bodies are held to: the targets of the active drives, ``V`` (n, 2)
        and ``omega`` (n,) for the bodies not driven."""
        return (np.where(self.active[:, None], self.V_target, V), np.where(self.active, self.omega_target, omega))

    def mark(self) -> int:
        """A place in :attr:`log`, for :meth:`records_since`."""
        return len(self.log)

    def records_since(self, mark: int) -> list[DriveRecord]:
        """The records of the drives that ended since :meth:`mark` returned ``mark``, in order."""
        return self.log[mark:]

    def force(self, V: np.ndarray, omega: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Force densities ``rho_s (V_target - V) / dt`` (n, 2) and ``rho_s (omega_target -
        omega) / dt`` (n,) of the active drives (zeros elsewhere); no state changes, so it
        may be called again for the same step with another ``dt``."""
        on = self.active.astype(np.float64)
        linear = (on * self.density / dt)[:, None] * (self.V_target - V)
        angular = on * self.density / dt * (self.omega_target - omega)
        return linear, angular
