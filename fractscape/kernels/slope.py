"""Terrain slope in degrees (paper II.B, eq. (6))."""

from __future__ import annotations

import math

import numpy as np

from .._jit import helper, kernel

__all__ = ["height_gradient", "slope_deg"]


@helper()
def height_gradient(height, i, j, cell_x, cell_y):
    """(∂H/∂x east, ∂H/∂row south) at cell (i, j).

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights in metres, row 0 north.
    i, j : int
        The cell (row, col).
    cell_x : float
        Δx, the spacing of columns, metres.
    cell_y : float
        Δy, the spacing of rows, metres.

    Returns
    -------
    gx, gr : float
        ∂H/∂x (towards the east) and ∂H/∂row (towards the south), metres per metre.

    Notes
    -----
    Central differences (H_{j+1} − H_{j−1}) / 2Δ inside the grid, one-sided on its edges, zero
    along an axis of length 1 (the differences of eq. (6), :func:`slope_deg`).
    """
    rows, cols = height.shape
    if cols == 1:
        gx = 0.0
    elif j == 0:
        gx = (height[i, 1] - height[i, 0]) / cell_x
    elif j == cols - 1:
        gx = (height[i, j] - height[i, j - 1]) / cell_x
    else:
        gx = (height[i, j + 1] - height[i, j - 1]) / (2.0 * cell_x)
    if rows == 1:
        gr = 0.0
    elif i == 0:
        gr = (height[1, j] - height[0, j]) / cell_y
    elif i == rows - 1:
        gr = (height[i, j] - height[i - 1, j]) / cell_y
    else:
        gr = (height[i + 1, j] - height[i - 1, j]) / (2.0 * cell_y)
    return gx, gr


@kernel()
def _slope_kernel(height, cell_x, cell_y, out):
    rows, cols = height.shape
    to_deg = 180.0 / math.pi
    for i in range(rows):
        for j in range(cols):
            gx, gr = height_gradient(height, i, j, cell_x, cell_y)
            out[i, j] = math.atan(math.sqrt(gx * gx + gr * gr)) * to_deg


def slope_deg(height: np.ndarray, cell_size_m: float, cell_size_y_m: float | None = None) -> np.ndarray:
    """Slope angle α in degrees of every cell, eq. (6) of the paper.

    α = arctan(√((∂H/∂x)² + (∂H/∂y)²)) · 180°/π with Δx = Δy = the cell size in
    metres. Derivatives are central differences (H_{j+1} − H_{j−1}) / 2Δ in the
    interior, which are exact on planes and do not shift the slope by half a
    cell as the paper's forward difference H_{j+1} − H_j does, and one-sided
    differences on the edge rows and columns (docs/science.md).

    Parameters
    ----------
    height : ndarray, shape (rows, cols)
        Elevation in metres, row 0 north.
    cell_size_m : float
        Δx in metres; ``cell_size_y_m`` (default the same) is Δy.

    Returns
    -------
    slope : ndarray of float64, shape (rows, cols), degrees in [0, 90)

    Notes
    -----
    Computing a tile needs a one-cell halo of neighbours on each inner edge.
    """
    height = np.ascontiguousarray(height, dtype=np.float64)
    if height.ndim != 2 or height.size == 0:
        raise ValueError(f"height must be a non-empty 2-D array, got shape {height.shape}")
    cell_y = cell_size_m if cell_size_y_m is None else cell_size_y_m
    if not (cell_size_m > 0 and cell_y > 0):
        raise ValueError("cell sizes must be positive")
    out = np.empty_like(height)
    _slope_kernel(height, float(cell_size_m), float(cell_y), out)
    return out
