"""The ``[absorbing]`` section of a case: sponge layers along the sides of the domain.

Each side may hold a zone of a given length in which :mod:`blockwave.flow.absorbing` damps
the velocity and relaxes the surface toward the still-water ``level``; the zones must leave
part of the domain free (the two zones of an axis together shorter than the domain) and the
level must lie inside it.
"""

from __future__ import annotations

from pydantic import Field

from .errors import CaseError
from .section import Section


class Absorbing(Section):
    """Absorbing zones (sponge layers, :mod:`blockwave.flow.absorbing`) along the sides."""

    left: float = Field(default=0.0, ge=0, description="m of the zone along x = 0 (0: none)")
    right: float = Field(default=0.0, ge=0, description="m of the zone along x = Lx (0: none)")
    bottom: float = Field(default=0.0, ge=0, description="m of the zone along y = 0, velocity only (0: none)")
    top: float = Field(default=0.0, ge=0, description="m of the zone along y = Ly, velocity only (0: none)")
    level: float = Field(gt=0, description="still-water level y in m the left/right zones relax the surface to")
    damping: float | None = Field(default=None, gt=0, description="σ_max in 1/s at the side (default 2 √(g / level))")

    def check_fits(self, domain_size) -> None:
        """Refuse (:class:`CaseError`) zones that fill an axis, or a level outside the domain."""
        lx, ly = domain_size
        for first, second, extent in (("left", "right", lx), ("bottom", "top", ly)):
            length = getattr(self, first) + getattr(self, second)
            if length >= extent:
                raise CaseError(
                    f"absorbing.{first}",
                    getattr(self, first),
                    f"the {first} and {second} zones together ({length:g} m) must be shorter"
                    f" than the domain ({extent:g} m)",
                )
        if self.level >= ly:
            raise CaseError("absorbing.level", self.level, f"must be below the top of the domain, < {ly:g}")
