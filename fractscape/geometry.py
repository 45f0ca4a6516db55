"""Rasterising site-frame geometry onto the grid (docs/site-frame.md)."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from .frame import SiteGrid


def polygon_mask(grid: SiteGrid, polygon, *, feather_m: float = 0.0, invert: bool = False) -> np.ndarray:
    """Weights in [0, 1] per cell: 1 for cell centres inside ``polygon``, fading linearly to 0
    over ``feather_m`` metres outside it (Euclidean distance between cell centres).

    ``polygon`` is a sequence of (x, y) vertices in site metres, closed automatically.
    With ``invert`` the weights are 1 − w.
    """
    from matplotlib.path import Path

    x, y = grid.cell_centres()
    inside = Path(np.asarray(polygon, dtype=float)).contains_points(
        np.column_stack([x.ravel(), y.ravel()])).reshape(grid.shape)
    if feather_m > 0 and not inside.all():
        distance_m = distance_transform_edt(~inside) * grid.cell_size_m
        weight = np.clip(1.0 - distance_m / feather_m, 0.0, 1.0)
    else:
        weight = inside.astype(np.float64)
    return 1.0 - weight if invert else weight
