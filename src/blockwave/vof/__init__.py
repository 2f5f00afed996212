"""Interface tracking: PLIC reconstruction, split geometric advection of the water fraction,
and its redistribution within the cells' capacity next to solids."""

from .advect import advect, max_cfl, reconstruction_fraction, water_volume
from .capacity import excess_volume, redistribute_excess
from .plic import area_fraction, cut_area, line_alpha, myc_normal, reconstruct

__all__ = [
    "advect",
    "max_cfl",
    "water_volume",
    "reconstruction_fraction",
    "redistribute_excess",
    "excess_volume",
    "reconstruct",
    "area_fraction",
    "line_alpha",
    "cut_area",
    "myc_normal",
]
