"""Surface normals of a height grid (the same differences as eq. (6))."""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from .slope import height_gradient

__all__ = ["surface_normals"]


@kernel()
def _normals_kernel(height, cell, out):
    rows, cols = height.shape
    for i in range(rows):
        for j in range(cols):
            gx, gr = height_gradient(height, i, j, cell, cell)
            gy = -gr                      # rows run north → south: ∂H/∂y (north) = −∂H/∂row
            norm = math.sqrt(gx * gx + gy * gy + 1.0)
            out[i, j, 0] = -gx / norm
            out[i, j, 1] = -gy / norm
            out[i, j, 2] = 1.0 / norm


def surface_normals(height: np.ndarray, cell_size_m: float) -> np.ndarray:
    """Unit normals (east, north, up) of every cell, shape (rows, cols, 3), float64.

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights h in metres, row 0 north.
    cell_size_m : float
        Cell edge, metres, > 0.

    Returns
    -------
    (rows, cols, 3) float64 array
        The unit normal (east, north, up) of every cell.

    Raises
    ------
    ValueError
        If ``height`` is not a non-empty 2-D grid or ``cell_size_m`` is not positive.

    Notes
    -----
    n = (−∂h/∂x, −∂h/∂y, 1) / √(…) with the central/one-sided differences of
    :func:`fractscape.kernels.slope.slope_deg`, so arccos(n_up) is exactly the
    slope of eq. (6).
    """
    height = np.ascontiguousarray(height, dtype=np.float64)
    if height.ndim != 2 or height.size == 0 or not cell_size_m > 0:
        raise ValueError("need a non-empty 2-D height grid and a positive cell size")
    out = np.empty(height.shape + (3,), dtype=np.float64)
    _normals_kernel(height, float(cell_size_m), out)
    return out
