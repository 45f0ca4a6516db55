"""Rasterising site-frame geometry onto the grid (docs/site-frame.md)."""

from __future__ import annotations

import numpy as np

from .frame import SiteGrid
from .kernels.polygon import polygon_inside_and_distance


def polygon_mask(grid: SiteGrid, polygon, *, feather_m: float = 0.0, invert: bool = False) -> np.ndarray:
    """Weights in [0, 1] per cell: 1 for cell centres inside ``polygon`` (even-odd rule),
    falling linearly to 0 over ``feather_m`` metres of distance to the outline outside it.

    ``polygon`` is a sequence of (x, y) vertices in site metres, closed automatically;
    parts of it outside the site count like any other (the distance is to the true
    outline). With ``invert`` the weights are 1 − w.
    """
    inside, distance = polygon_inside_and_distance(grid.shape, grid.cell_size_m, polygon)
    weight = inside.astype(np.float64)
    if feather_m > 0:
        weight = np.where(inside, 1.0, np.clip(1.0 - distance / feather_m, 0.0, 1.0))
    return 1.0 - weight if invert else weight
