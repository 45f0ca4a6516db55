"""Rasterising site-frame geometry onto the grid (docs/site-frame.md)."""

from __future__ import annotations

import numpy as np

from .frame import SiteGrid
from ..kernels.polygon import polygon_inside_and_distance

__all__ = ["polygon_mask", "sample_nearest", "sample_bilinear"]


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


def sample_nearest(grid: np.ndarray, x, y, cell: float) -> np.ndarray:
    """Value of the cell holding each site point (x east, y north, metres; row 0 north)."""
    rows, cols = grid.shape
    c = np.clip((x / cell).astype(np.int64), 0, cols - 1)
    r = np.clip(((rows * cell - y) / cell).astype(np.int64), 0, rows - 1)
    return grid[r, c]


def sample_bilinear(height: np.ndarray, x, y, cell: float) -> np.ndarray:
    """A grid's value at (x, y) site metres, bilinear between cell centres (clamped at the edges)."""
    rows, cols = height.shape
    fc = np.clip(x / cell - 0.5, 0, cols - 1)
    fr = np.clip((rows * cell - y) / cell - 0.5, 0, rows - 1)
    c0 = np.minimum(fc.astype(np.int64), cols - 2 if cols > 1 else 0)
    r0 = np.minimum(fr.astype(np.int64), rows - 2 if rows > 1 else 0)
    c1, r1 = np.minimum(c0 + 1, cols - 1), np.minimum(r0 + 1, rows - 1)
    tc, tr = fc - c0, fr - r0
    top = height[r0, c0] * (1 - tc) + height[r0, c1] * tc
    bottom = height[r1, c0] * (1 - tc) + height[r1, c1] * tc
    return top * (1 - tr) + bottom * tr
